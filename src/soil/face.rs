//! Bilinear quadrilateral faces of hex8 elements: quadrature with shape weights, area and
//! normal, and the mapping from face coordinates back to the element's reference cube.

use crate::soil::element::Coords;
use crate::soil::mesh::{HEX8_FACES, HEX8_REFERENCE};

/// One quadrature point on a face.
#[derive(Debug, Clone, Copy)]
pub struct FacePoint {
    /// Bilinear face shape functions at the point (order of the face's four nodes).
    pub shape: [f64; 4],
    /// Physical position.
    pub x: [f64; 3],
    /// Weight times the area Jacobian |x_s x x_t| (m^2).
    pub area: f64,
    /// Unit outward normal.
    pub normal: [f64; 3],
}

const FACE_REF: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// Face shape functions at (s, t).
pub fn face_shape(s: f64, t: f64) -> [f64; 4] {
    FACE_REF.map(|r| 0.25 * (1.0 + r[0] * s) * (1.0 + r[1] * t))
}

/// The point (s, t) of the face with corner coordinates `x`.
pub fn face_point(x: &[[f64; 3]; 4], s: f64, t: f64) -> FacePoint {
    let n = face_shape(s, t);
    let mut p = [0.0; 3];
    let mut xs = [0.0; 3];
    let mut xt = [0.0; 3];
    for q in 0..4 {
        for i in 0..3 {
            p[i] += n[q] * x[q][i];
            xs[i] += 0.25 * FACE_REF[q][0] * (1.0 + FACE_REF[q][1] * t) * x[q][i];
            xt[i] += 0.25 * FACE_REF[q][1] * (1.0 + FACE_REF[q][0] * s) * x[q][i];
        }
    }
    let c = [
        xs[1] * xt[2] - xs[2] * xt[1],
        xs[2] * xt[0] - xs[0] * xt[2],
        xs[0] * xt[1] - xs[1] * xt[0],
    ];
    let a = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    FacePoint {
        shape: n,
        x: p,
        area: a,
        normal: [c[0] / a, c[1] / a, c[2] / a],
    }
}

/// Gauss points (n x n) over the sub-rectangle [s0, s1] x [t0, t1] of the face.
pub fn face_quadrature(
    x: &[[f64; 3]; 4],
    n: usize,
    s_range: [f64; 2],
    t_range: [f64; 2],
) -> Vec<FacePoint> {
    let (pts, wts): (&[f64], &[f64]) = match n {
        1 => (&[0.0], &[2.0]),
        2 => (
            &[-0.577_350_269_189_625_8, 0.577_350_269_189_625_8],
            &[1.0, 1.0],
        ),
        _ => (
            &[-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
            &[5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0],
        ),
    };
    let hs = 0.5 * (s_range[1] - s_range[0]);
    let ht = 0.5 * (t_range[1] - t_range[0]);
    let mut out = Vec::with_capacity(pts.len() * pts.len());
    for (i, gs) in pts.iter().enumerate() {
        for (j, gt) in pts.iter().enumerate() {
            let s = 0.5 * (s_range[0] + s_range[1]) + hs * gs;
            let t = 0.5 * (t_range[0] + t_range[1]) + ht * gt;
            let mut p = face_point(x, s, t);
            p.area *= wts[i] * wts[j] * hs * ht;
            out.push(p);
        }
    }
    out
}

/// Reference-cube coordinates of face point (s, t) on local face `face`.
pub fn face_to_reference(face: usize, s: f64, t: f64) -> [f64; 3] {
    let n = face_shape(s, t);
    let mut p = [0.0; 3];
    for (q, &a) in HEX8_FACES[face].iter().enumerate() {
        for i in 0..3 {
            p[i] += n[q] * HEX8_REFERENCE[a][i];
        }
    }
    p
}

/// Physical corner coordinates of local face `face` of an element with nodes `x`.
pub fn face_coords(x: &Coords, face: usize) -> [[f64; 3]; 4] {
    HEX8_FACES[face].map(|a| x[a])
}
