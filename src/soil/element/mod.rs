//! The finite element as a type, in the manner of fenris: the element family (reference
//! nodes and shape functions, [`hex8`]), its quadrature apart ([`quadrature`]), and the
//! element integrals built from both ([`integrals`], the local assembly), and the
//! plane-wave dispersion of a uniform mesh of it ([`dispersion`]). The soil model is
//! built from one family, [`Soil`]; the node and dof counts below are the one place the rest
//! of the tree (mesh, model, loads, receivers, backends, writers) takes its array sizes from,
//! so a second family is a new module and a change of [`Soil`].

pub mod dispersion;
pub mod hex8;
pub mod integrals;
pub mod quadrature;

pub use hex8::Hex8;
pub use integrals::{
    DegenerateElement, ElementIntegrals, integrate, integrate_with, max_frequency,
};
pub use quadrature::StiffnessRule;

/// An isoparametric element family: its nodes on the reference cube [-1, 1]^3 and their
/// shape functions.
pub trait Element {
    /// Nodes per element.
    const NODES: usize;
    /// Reference coordinates of the nodes, in connectivity order.
    const REFERENCE: &'static [[f64; 3]];
    /// Shape functions N_a at reference point `p`, one per node, into `n`.
    fn shape(p: [f64; 3], n: &mut [f64]);
    /// Derivatives dN_a/dxi_i at reference point `p`, into `d`.
    fn shape_derivatives(p: [f64; 3], d: &mut [[f64; 3]]);
}

/// The element family of the soil model.
pub type Soil = Hex8;
/// Nodes per soil element.
pub const NODES: usize = <Soil as Element>::NODES;
/// Dofs per soil element: three displacement components per node, node-major
/// [n0x, n0y, n0z, n1x, ...].
pub const DOFS: usize = 3 * NODES;
/// Entries of one element matrix (DOFS x DOFS, row-major).
pub const MATRIX_LEN: usize = DOFS * DOFS;
/// Connectivity of one element: node indices in the family's reference order.
pub type Nodes = [u32; NODES];
/// Node coordinates of one element.
pub type Coords = [[f64; 3]; NODES];

/// Shape functions of the soil element at reference point `p`.
pub fn shape(p: [f64; 3]) -> [f64; NODES] {
    let mut n = [0.0; NODES];
    Soil::shape(p, &mut n);
    n
}

/// Shape-function derivatives dN_a/dxi_i of the soil element at reference point `p`.
pub fn shape_derivatives(p: [f64; 3]) -> [[f64; 3]; NODES] {
    let mut d = [[0.0; 3]; NODES];
    Soil::shape_derivatives(p, &mut d);
    d
}

/// Physical point at reference coordinates `p` of the element with node coordinates `x`.
pub fn map_point(x: &Coords, p: [f64; 3]) -> [f64; 3] {
    let n = shape(p);
    let mut out = [0.0; 3];
    for a in 0..NODES {
        for i in 0..3 {
            out[i] += n[a] * x[a][i];
        }
    }
    out
}

/// Jacobian dx_i/dxi_j (columns: d/dxi, d/deta, d/dzeta) from the shape derivatives `d`.
pub fn jacobian(x: &Coords, d: &[[f64; 3]; NODES]) -> [[f64; 3]; 3] {
    let mut j = [[0.0; 3]; 3];
    for a in 0..NODES {
        for r in 0..3 {
            for c in 0..3 {
                j[r][c] += x[a][r] * d[a][c];
            }
        }
    }
    j
}

/// Jacobian dx/dxi of the element with node coordinates `x` at reference point `p`.
pub fn jacobian_at(x: &Coords, p: [f64; 3]) -> [[f64; 3]; 3] {
    jacobian(x, &shape_derivatives(p))
}

/// Determinant of a 3x3 matrix.
pub fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Inverse of a 3x3 matrix with determinant `det`.
pub fn inv3(m: &[[f64; 3]; 3], det: f64) -> [[f64; 3]; 3] {
    let d = 1.0 / det;
    [
        [
            (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * d,
            (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * d,
            (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * d,
        ],
        [
            (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * d,
            (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * d,
            (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * d,
        ],
        [
            (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * d,
            (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * d,
            (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * d,
        ],
    ]
}

/// Newton inversion of the isoparametric map: the reference coordinates of physical point
/// `q` (None when Newton does not converge, e.g. far outside a distorted element).
pub fn inverse_map(x: &Coords, q: [f64; 3]) -> Option<[f64; 3]> {
    let mut p = [0.0; 3];
    for _ in 0..30 {
        let f = map_point(x, p);
        let r = [f[0] - q[0], f[1] - q[1], f[2] - q[2]];
        let j = jacobian_at(x, p);
        let det = det3(&j);
        if det.abs() < 1e-300 {
            return None;
        }
        let ji = inv3(&j, det);
        let mut step = 0.0f64;
        for i in 0..3 {
            let dp = ji[i][0] * r[0] + ji[i][1] * r[1] + ji[i][2] * r[2];
            p[i] -= dp;
            step = step.max(dp.abs());
        }
        if step < 1e-12 {
            return Some(p);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_map_recovers_reference_point() {
        let mut x: Coords = Soil::REFERENCE
            .iter()
            .map(|r| r.map(|c| 0.5 * (c + 1.0)))
            .collect::<Vec<_>>()
            .try_into()
            .unwrap();
        x[6][2] += 0.2;
        x[5][0] += 0.1;
        let p = [0.3, -0.4, 0.7];
        let q = map_point(&x, p);
        let back = inverse_map(&x, q).unwrap();
        for i in 0..3 {
            assert!((back[i] - p[i]).abs() < 1e-10);
        }
    }
}
