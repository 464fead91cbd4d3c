//! The isoparametric hex8 element: shape functions, 2x2x2 Gauss integration, the two
//! material-free stiffness parts K_lambda and K_mu, the row-sum lumped mass, and the
//! element's highest natural frequency (for the stable time step).

use crate::soil::mesh::HEX8_REFERENCE;

/// Gauss abscissa of the 2-point rule.
const G: f64 = 0.577_350_269_189_625_8;

/// Trilinear shape functions at reference point `p`.
pub fn shape(p: [f64; 3]) -> [f64; 8] {
    let mut n = [0.0; 8];
    for (a, r) in HEX8_REFERENCE.iter().enumerate() {
        n[a] = 0.125 * (1.0 + r[0] * p[0]) * (1.0 + r[1] * p[1]) * (1.0 + r[2] * p[2]);
    }
    n
}

/// Derivatives dN_a/dxi_i at reference point `p`.
pub fn shape_derivatives(p: [f64; 3]) -> [[f64; 3]; 8] {
    let mut d = [[0.0; 3]; 8];
    for (a, r) in HEX8_REFERENCE.iter().enumerate() {
        let f = [1.0 + r[0] * p[0], 1.0 + r[1] * p[1], 1.0 + r[2] * p[2]];
        d[a] = [
            0.125 * r[0] * f[1] * f[2],
            0.125 * f[0] * r[1] * f[2],
            0.125 * f[0] * f[1] * r[2],
        ];
    }
    d
}

/// Physical point at reference coordinates `p` of the element with corner coordinates `x`.
pub fn map_point(x: &[[f64; 3]; 8], p: [f64; 3]) -> [f64; 3] {
    let n = shape(p);
    let mut out = [0.0; 3];
    for a in 0..8 {
        for i in 0..3 {
            out[i] += n[a] * x[a][i];
        }
    }
    out
}

/// Jacobian dx_i/dxi_j at `p`.
fn jacobian(x: &[[f64; 3]; 8], d: &[[f64; 3]; 8]) -> [[f64; 3]; 3] {
    let mut j = [[0.0; 3]; 3];
    for a in 0..8 {
        for r in 0..3 {
            for c in 0..3 {
                j[r][c] += x[a][r] * d[a][c];
            }
        }
    }
    j
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

fn inv3(m: &[[f64; 3]; 3], det: f64) -> [[f64; 3]; 3] {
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

/// Newton inversion of the trilinear map: the reference coordinates of physical point `q`
/// (None when Newton does not converge, e.g. far outside a distorted element).
pub fn inverse_map(x: &[[f64; 3]; 8], q: [f64; 3]) -> Option<[f64; 3]> {
    let mut p = [0.0; 3];
    for _ in 0..30 {
        let f = map_point(x, p);
        let r = [f[0] - q[0], f[1] - q[1], f[2] - q[2]];
        let j = jacobian(x, &shape_derivatives(p));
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

/// Gauss points of the 2x2x2 rule (all weights are 1).
fn gauss_points() -> [[f64; 3]; 8] {
    HEX8_REFERENCE.map(|r| [r[0] * G, r[1] * G, r[2] * G])
}

/// Geometry-only element integrals: K = lambda * k_lambda + mu * k_mu, M_a = rho * volume_share[a].
#[derive(Debug, Clone)]
pub struct ElementIntegrals {
    /// 24x24 row-major, dof order node-major [n0x, n0y, n0z, n1x, ...].
    pub k_lambda: [f64; 576],
    pub k_mu: [f64; 576],
    /// Integral of N_a over the element (row-sum lumped mass per unit density).
    pub volume_share: [f64; 8],
}

/// Error for an element that is inverted or degenerate at a Gauss point.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("element has a non-positive Jacobian determinant {det:e} (inverted or degenerate)")]
pub struct DegenerateElement {
    pub det: f64,
}

/// Integrates the element with corner coordinates `x` (2x2x2 Gauss).
pub fn integrate(x: &[[f64; 3]; 8]) -> Result<ElementIntegrals, DegenerateElement> {
    let mut out = ElementIntegrals { k_lambda: [0.0; 576], k_mu: [0.0; 576], volume_share: [0.0; 8] };
    for p in gauss_points() {
        let d = shape_derivatives(p);
        let j = jacobian(x, &d);
        let det = det3(&j);
        if det <= 0.0 {
            return Err(DegenerateElement { det });
        }
        let ji = inv3(&j, det);
        // Physical gradients g[a][i] = dN_a/dx_i = sum_k dN_a/dxi_k * dxi_k/dx_i.
        let mut g = [[0.0; 3]; 8];
        for a in 0..8 {
            for i in 0..3 {
                g[a][i] = d[a][0] * ji[0][i] + d[a][1] * ji[1][i] + d[a][2] * ji[2][i];
            }
        }
        let n = shape(p);
        for a in 0..8 {
            out.volume_share[a] += n[a] * det;
            for b in 0..8 {
                let dot = g[a][0] * g[b][0] + g[a][1] * g[b][1] + g[a][2] * g[b][2];
                for i in 0..3 {
                    for jj in 0..3 {
                        let idx = (3 * a + i) * 24 + 3 * b + jj;
                        out.k_lambda[idx] += g[a][i] * g[b][jj] * det;
                        let delta = if i == jj { dot } else { 0.0 };
                        out.k_mu[idx] += (delta + g[a][jj] * g[b][i]) * det;
                    }
                }
            }
        }
    }
    Ok(out)
}

/// Highest natural angular frequency of the free element with stiffness `k` (24x24) and
/// lumped nodal masses `m` (power iteration on M^-1/2 K M^-1/2). By Irons' theorem the
/// assembled mesh's highest frequency does not exceed the largest element value.
pub fn max_frequency(k: &[f64; 576], m: &[f64; 8]) -> f64 {
    let s: Vec<f64> = (0..24).map(|i| 1.0 / m[i / 3].sqrt()).collect();
    // Start from an alternating pattern (close to the highest mode) plus a generic part.
    let mut v: Vec<f64> = (0..24)
        .map(|i| {
            let r = HEX8_REFERENCE[i / 3];
            r[0] * r[1] * r[2] + 0.1 * ((i * 7 % 11) as f64 - 5.0) / 5.0
        })
        .collect();
    let mut lambda = 0.0;
    for _ in 0..500 {
        let mut w = vec![0.0; 24];
        for i in 0..24 {
            let mut acc = 0.0;
            for j in 0..24 {
                acc += k[i * 24 + j] * s[j] * v[j];
            }
            w[i] = s[i] * acc;
        }
        let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        let new_lambda = norm / v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v = w.iter().map(|x| x / norm).collect();
        if (new_lambda - lambda).abs() <= 1e-12 * new_lambda {
            lambda = new_lambda;
            break;
        }
        lambda = new_lambda;
    }
    lambda.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(h: f64) -> [[f64; 3]; 8] {
        HEX8_REFERENCE.map(|r| [0.5 * h * (r[0] + 1.0), 0.5 * h * (r[1] + 1.0), 0.5 * h * (r[2] + 1.0)])
    }

    #[test]
    fn rigid_motions_give_no_force_and_mass_sums_to_volume() {
        let x = cube(2.0);
        let e = integrate(&x).unwrap();
        // Volume 8: the lumped shares sum to it (round-off tolerance).
        assert!((e.volume_share.iter().sum::<f64>() - 8.0).abs() < 1e-12);
        // A rigid rotation about z (u = -y, v = x) produces no force.
        let mut u = [0.0; 24];
        for a in 0..8 {
            u[3 * a] = -x[a][1];
            u[3 * a + 1] = x[a][0];
        }
        for k in [&e.k_lambda, &e.k_mu] {
            for i in 0..24 {
                let f: f64 = (0..24).map(|j| k[i * 24 + j] * u[j]).sum();
                assert!(f.abs() < 1e-12, "{f}");
            }
        }
    }

    #[test]
    fn inverse_map_recovers_reference_point() {
        let mut x = cube(1.0);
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
