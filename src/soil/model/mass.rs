//! Assembly step 2: row-sum lumped mass and the diagonal mass-proportional damping
//! (Rayleigh alpha and the absorbing layers).

use super::AbsorbingLayers;
use super::stiffness::Stiffnesses;
use crate::soil::element;
use crate::soil::face::face_coords;
use crate::soil::material::Material;
use crate::soil::mesh::{FaceKind, Mesh};

/// Mass-proportional damping of the absorbing layers (Caughey absorbing layer method):
/// alpha_max (d / thickness)^2 at depth d into a layer along a bounding-box side that
/// carries faces tagged `Absorbing`.
pub(crate) struct LayerProfile {
    layers: Option<AbsorbingLayers>,
    absorbing_side: [[bool; 2]; 3],
    lo: [f64; 3],
    hi: [f64; 3],
}

impl LayerProfile {
    pub fn new(
        mesh: &Mesh,
        layers: Option<AbsorbingLayers>,
        (lo, hi): ([f64; 3], [f64; 3]),
    ) -> Self {
        let tol = 1e-9 * (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
        let mut absorbing_side = [[false; 2]; 3];
        for bf in mesh
            .boundary
            .iter()
            .filter(|b| b.kind == FaceKind::Absorbing)
        {
            let x = face_coords(&mesh.element_coords(bf.element as usize), bf.face as usize);
            for i in 0..3 {
                if x.iter().all(|p| (p[i] - lo[i]).abs() <= tol) {
                    absorbing_side[i][0] = true;
                }
                if x.iter().all(|p| (p[i] - hi[i]).abs() <= tol) {
                    absorbing_side[i][1] = true;
                }
            }
        }
        LayerProfile {
            layers,
            absorbing_side,
            lo,
            hi,
        }
    }

    /// The layers' damping (1/s) at point `c` (0 outside them).
    pub fn alpha(&self, c: [f64; 3]) -> f64 {
        let Some(l) = self.layers else { return 0.0 };
        let mut d: f64 = 0.0;
        for (i, [low, high]) in self.absorbing_side.into_iter().enumerate() {
            if low {
                d = d.max(l.thickness - (c[i] - self.lo[i]));
            }
            if high {
                d = d.max(l.thickness - (self.hi[i] - c[i]));
            }
        }
        let r = (d / l.thickness).clamp(0.0, 1.0);
        l.alpha_max * r * r
    }
}

/// Lumped nodal mass and per-dof damping (component-major), each element's alpha (its
/// material's plus the layers' at its centroid) times its nodal masses.
pub(super) fn lumped(
    mesh: &Mesh,
    materials: &[Material],
    element_material: &[u16],
    stiffness: &Stiffnesses,
    layers: &LayerProfile,
) -> (Vec<f64>, Vec<f64>) {
    let n_nodes = mesh.nodes.len();
    let mut mass = vec![0.0f64; n_nodes];
    let mut damp = vec![0.0f64; 3 * n_nodes];
    for (e, &k) in stiffness.of_element.iter().enumerate() {
        let m = &materials[element_material[e] as usize];
        let centroid = element::map_point(&mesh.element_coords(e), [0.0; 3]);
        let alpha = m.alpha + layers.alpha(centroid);
        for (a, &n) in mesh.elements[e].iter().enumerate() {
            let ma = m.density * stiffness.volume_shares[k as usize][a];
            mass[n as usize] += ma;
            for c in 0..3 {
                damp[c * n_nodes + n as usize] += alpha * ma;
            }
        }
    }
    (mass, damp)
}
