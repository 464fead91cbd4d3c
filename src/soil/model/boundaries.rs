//! Assembly step 3: the boundaries: Lysmer dashpots on the absorbing faces, symmetry
//! constraints, and the top surface (receivers, footprint loads, the PPV map).

use super::colouring::Order;
use super::{ModelOptions, SurfaceFace};
use crate::soil::face::{face_coords, face_point, face_quadrature};
use crate::soil::material::Material;
use crate::soil::mesh::{FaceKind, HEX8_FACES, Mesh};

/// Adds the dashpots of the faces tagged `Absorbing` (when `opts.dashpots`) to the per-dof
/// damping `damp` and marks the dofs normal to a symmetry face with NaN (constrained, for
/// `SoilModel::set_coefficients`).
pub(super) fn add_dashpots_and_symmetry(
    mesh: &Mesh,
    materials: &[Material],
    element_material: &[u16],
    opts: &ModelOptions,
    damp: &mut [f64],
) {
    let n_nodes = mesh.nodes.len();
    let mut fixed = vec![false; 3 * n_nodes];
    for bf in &mesh.boundary {
        let e = bf.element as usize;
        let xf = face_coords(&mesh.element_coords(e), bf.face as usize);
        let nodes = HEX8_FACES[bf.face as usize].map(|a| mesh.elements[e][a] as usize);
        match bf.kind {
            FaceKind::Absorbing if opts.dashpots => {
                let m = &materials[element_material[e] as usize];
                let (zp, zs) = (m.density * m.cp(), m.density * m.cs());
                for p in face_quadrature(&xf, 2, [-1.0, 1.0], [-1.0, 1.0]) {
                    for q in 0..4 {
                        for c in 0..3 {
                            // Diagonal Lysmer dashpot: rho c_p along the normal, rho c_s
                            // across it (exact for axis-aligned faces).
                            let nn = p.normal[c] * p.normal[c];
                            damp[c * n_nodes + nodes[q]] +=
                                p.area * p.shape[q] * (zs + (zp - zs) * nn);
                        }
                    }
                }
            }
            FaceKind::Symmetry => {
                let p = face_point(&xf, 0.0, 0.0);
                let c = (0..3)
                    .max_by(|&i, &j| p.normal[i].abs().total_cmp(&p.normal[j].abs()))
                    .unwrap();
                for n in nodes {
                    fixed[c * n_nodes + n] = true;
                }
            }
            _ => {}
        }
    }
    for (d, fixed) in damp.iter_mut().zip(fixed) {
        if fixed {
            *d = f64::NAN;
        }
    }
}

/// The free and loaded top faces in model element numbering, and their sorted, deduplicated
/// nodes.
pub(super) fn surface(mesh: &Mesh, order: &Order) -> (Vec<SurfaceFace>, Vec<u32>) {
    let faces: Vec<SurfaceFace> = mesh
        .boundary
        .iter()
        .filter(|b| matches!(b.kind, FaceKind::FreeSurface | FaceKind::Loaded(_)))
        .map(|b| SurfaceFace {
            element: order.new_index[b.element as usize],
            face: b.face,
        })
        .collect();
    let mut nodes: Vec<u32> = faces
        .iter()
        .flat_map(|f| {
            HEX8_FACES[f.face as usize]
                .map(|a| mesh.elements[order.elements[f.element as usize] as usize][a])
        })
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    (faces, nodes)
}
