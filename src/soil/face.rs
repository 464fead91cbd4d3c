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
    /// Face coordinates (s, t) of the point.
    pub st: [f64; 2],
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
        st: [s, t],
    }
}

/// Gauss points (n x n) over the sub-rectangle [s0, s1] x [t0, t1] of the face (exact for
/// polynomials of degree 2n - 1 in each of s and t).
pub fn face_quadrature(
    x: &[[f64; 3]; 4],
    n: usize,
    s_range: [f64; 2],
    t_range: [f64; 2],
) -> Vec<FacePoint> {
    let (pts, wts) = gauss_legendre(n);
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

/// The n-point Gauss-Legendre rule on [-1, 1] (n >= 1): the tabulated rules up to 3 (the
/// hex8 loads' bits), Newton on the Legendre polynomial above.
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    match n {
        0 | 1 => (vec![0.0], vec![2.0]),
        2 => (
            vec![-0.577_350_269_189_625_8, 0.577_350_269_189_625_8],
            vec![1.0, 1.0],
        ),
        3 => (
            vec![-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
            vec![5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0],
        ),
        _ => {
            let (mut pts, mut wts) = (vec![0.0; n], vec![0.0; n]);
            for i in 0..n {
                // Chebyshev-like start, then Newton on P_n.
                let mut x = -(std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                let mut dp = 1.0;
                for _ in 0..100 {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                        (p0, p1) = (p1, p2);
                    }
                    dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-15 {
                        break;
                    }
                }
                pts[i] = x;
                wts[i] = 2.0 / ((1.0 - x * x) * dp * dp);
            }
            (pts, wts)
        }
    }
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

#[cfg(test)]
mod tests {
    use super::gauss_legendre;

    /// The n-point rule integrates x^k exactly for k <= 2n - 1 (1e-14) and not x^2n.
    #[test]
    fn gauss_legendre_is_exact_to_degree_2n_minus_1() {
        for n in 1..=8 {
            let (x, w) = gauss_legendre(n);
            assert_eq!(x.len(), n);
            for k in 0..=2 * n {
                let exact = if k % 2 == 0 {
                    2.0 / (k + 1) as f64
                } else {
                    0.0
                };
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k as i32)).sum();
                if k < 2 * n {
                    assert!((q - exact).abs() < 1e-14, "n = {n}, x^{k}: {q} vs {exact}");
                } else {
                    assert!((q - exact).abs() > 1e-6, "n = {n}, x^{k}: {q} vs {exact}");
                }
            }
        }
    }
}
