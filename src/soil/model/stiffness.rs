//! Assembly step 1: one stiffness matrix per distinct element geometry x material.

use std::collections::HashMap;

use super::{ElementStiffness, ModelError};
use crate::soil::element::{self, Coords, DOFS, MATRIX_LEN, NODES, StiffnessRule};
use crate::soil::material::Material;
use crate::soil::mesh::Mesh;

/// The distinct stiffnesses of a mesh and which one each element uses.
pub(super) struct Stiffnesses {
    pub matrices: Vec<ElementStiffness>,
    /// Integral of N_a over the element per stiffness (the lumped mass per unit density).
    pub volume_shares: Vec<[f64; NODES]>,
    /// Index into `matrices` per mesh element.
    pub of_element: Vec<u32>,
}

/// Integrates each element geometry (relative to its node 0, quantised to 1e-7 of the
/// mesh's extent) x material once, its stiffness by `rule`: a structured mesh has a
/// handful of them.
pub(super) fn deduplicate(
    mesh: &Mesh,
    materials: &[Material],
    element_material: &[u16],
    (lo, hi): ([f64; 3], [f64; 3]),
    rule: StiffnessRule,
) -> Result<Stiffnesses, ModelError> {
    let mut index_of: HashMap<([i64; KEY], u16), u32> = HashMap::new();
    let mut out = Stiffnesses {
        matrices: Vec::new(),
        volume_shares: Vec::new(),
        of_element: vec![0; mesh.elements.len()],
    };
    let quantum = shape_quantum((lo, hi));
    for (e, &mat) in element_material.iter().enumerate() {
        let x = mesh.element_coords(e);
        let key = shape_key(&x, quantum);
        let next = out.matrices.len() as u32;
        let k = *index_of.entry((key, mat)).or_insert(next);
        if k == next {
            let ints = element::integrate_with(&x, rule)
                .map_err(|source| ModelError::Degenerate { element: e, source })?;
            let m = &materials[mat as usize];
            let k64 = combine(m, &ints.k_lambda, &ints.k_mu);
            let masses = ints.volume_share.map(|v| v * m.density);
            let matrix = k64.map(|v| v as f32);
            // The kernels hold K in f32: a stiffness past its range has no frequency and no
            // stable step, and would turn the run into infinities.
            if matrix.iter().any(|v| !v.is_finite()) {
                return Err(ModelError::StiffnessOutOfRange {
                    material: m.name.clone(),
                    young: m.young,
                });
            }
            out.matrices.push(ElementStiffness {
                matrix,
                beta: m.beta as f32,
                material: mat,
                omega_max: element::max_frequency(&k64, &masses),
            });
            out.volume_shares.push(ints.volume_share);
        }
        out.of_element[e] = k;
    }
    Ok(out)
}

/// Length of a [`shape_key`].
pub(crate) const KEY: usize = 3 * (NODES - 1);

/// The geometry of an element up to translation: its nodes relative to node 0 in units of
/// `quantum` (elements with equal keys share their element integrals).
pub(crate) fn shape_key(x: &Coords, quantum: f64) -> [i64; KEY] {
    let mut key = [0i64; KEY];
    for a in 1..NODES {
        for i in 0..3 {
            key[3 * (a - 1) + i] = ((x[a][i] - x[0][i]) / quantum).round() as i64;
        }
    }
    key
}

/// The quantum of [`shape_key`] for a mesh with bounding box (`lo`, `hi`): 1e-7 of its
/// largest extent.
pub(crate) fn shape_quantum((lo, hi): ([f64; 3], [f64; 3])) -> f64 {
    1e-7 * (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max)
}

/// K = lambda K_lambda + mu K_mu of `material`.
pub(super) fn combine(
    material: &Material,
    k_lambda: &[f64; MATRIX_LEN],
    k_mu: &[f64; MATRIX_LEN],
) -> [f64; MATRIX_LEN] {
    let (lam, mu) = (material.lambda(), material.mu());
    let mut k = [0.0f64; DOFS * DOFS];
    for ((k, kl), km) in k.iter_mut().zip(k_lambda).zip(k_mu) {
        *k = lam * kl + mu * km;
    }
    k
}
