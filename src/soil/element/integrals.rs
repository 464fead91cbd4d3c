//! Local assembly of the soil element: the two material-free stiffness parts K_lambda and
//! K_mu, the row-sum lumped mass, and the element's highest natural frequency (for the
//! stable time step).

use super::quadrature::{GAUSS_2X2X2_WEIGHT, gauss_2x2x2};
use super::{
    Coords, DOFS, Element, MATRIX_LEN, NODES, Soil, det3, inv3, jacobian, shape, shape_derivatives,
};

/// Geometry-only element integrals: K = lambda * k_lambda + mu * k_mu, M_a = rho * volume_share[a].
#[derive(Debug, Clone)]
pub struct ElementIntegrals {
    /// DOFS x DOFS row-major, dof order node-major [n0x, n0y, n0z, n1x, ...].
    pub k_lambda: [f64; MATRIX_LEN],
    pub k_mu: [f64; MATRIX_LEN],
    /// Integral of N_a over the element (row-sum lumped mass per unit density).
    pub volume_share: [f64; NODES],
}

/// Error for an element that is inverted or degenerate at a Gauss point.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("element has a non-positive Jacobian determinant {det:e} (inverted or degenerate)")]
pub struct DegenerateElement {
    pub det: f64,
}

/// Integrates the element with node coordinates `x` (2x2x2 Gauss).
pub fn integrate(x: &Coords) -> Result<ElementIntegrals, DegenerateElement> {
    let mut out = ElementIntegrals {
        k_lambda: [0.0; MATRIX_LEN],
        k_mu: [0.0; MATRIX_LEN],
        volume_share: [0.0; NODES],
    };
    for p in gauss_2x2x2() {
        let d = shape_derivatives(p);
        let j = jacobian(x, &d);
        let det = det3(&j);
        if det <= 0.0 {
            return Err(DegenerateElement { det });
        }
        let ji = inv3(&j, det);
        let det = det * GAUSS_2X2X2_WEIGHT;
        // Physical gradients g[a][i] = dN_a/dx_i = sum_k dN_a/dxi_k * dxi_k/dx_i.
        let mut g = [[0.0; 3]; NODES];
        for a in 0..NODES {
            for i in 0..3 {
                g[a][i] = d[a][0] * ji[0][i] + d[a][1] * ji[1][i] + d[a][2] * ji[2][i];
            }
        }
        let n = shape(p);
        for a in 0..NODES {
            out.volume_share[a] += n[a] * det;
            for b in 0..NODES {
                let dot = g[a][0] * g[b][0] + g[a][1] * g[b][1] + g[a][2] * g[b][2];
                for i in 0..3 {
                    for jj in 0..3 {
                        let idx = (3 * a + i) * DOFS + 3 * b + jj;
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

/// Highest natural angular frequency of the free element with stiffness `k` and lumped
/// nodal masses `m` (power iteration on M^-1/2 K M^-1/2). By Irons' theorem the assembled
/// mesh's highest frequency does not exceed the largest element value.
pub fn max_frequency(k: &[f64; MATRIX_LEN], m: &[f64; NODES]) -> f64 {
    let s: Vec<f64> = (0..DOFS).map(|i| 1.0 / m[i / 3].sqrt()).collect();
    // Start from an alternating pattern (close to the highest mode) plus a generic part.
    let mut v: Vec<f64> = (0..DOFS)
        .map(|i| {
            let r = Soil::REFERENCE[i / 3];
            r[0] * r[1] * r[2] + 0.1 * ((i * 7 % 11) as f64 - 5.0) / 5.0
        })
        .collect();
    let mut lambda = 0.0;
    for _ in 0..500 {
        let mut w = [0.0; DOFS];
        for i in 0..DOFS {
            let mut acc = 0.0;
            for j in 0..DOFS {
                acc += k[i * DOFS + j] * s[j] * v[j];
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
    use crate::soil::mesh::HEX8_REFERENCE;

    fn cube(h: f64) -> Coords {
        HEX8_REFERENCE.map(|r| {
            [
                0.5 * h * (r[0] + 1.0),
                0.5 * h * (r[1] + 1.0),
                0.5 * h * (r[2] + 1.0),
            ]
        })
    }

    #[test]
    fn rigid_motions_give_no_force_and_mass_sums_to_volume() {
        let x = cube(2.0);
        let e = integrate(&x).unwrap();
        // Volume 8: the lumped shares sum to it (round-off tolerance).
        assert!((e.volume_share.iter().sum::<f64>() - 8.0).abs() < 1e-12);
        // A rigid rotation about z (u = -y, v = x) produces no force.
        let mut u = [0.0; DOFS];
        for a in 0..NODES {
            u[3 * a] = -x[a][1];
            u[3 * a + 1] = x[a][0];
        }
        for k in [&e.k_lambda, &e.k_mu] {
            for i in 0..DOFS {
                let f: f64 = (0..DOFS).map(|j| k[i * DOFS + j] * u[j]).sum();
                assert!(f.abs() < 1e-12, "{f}");
            }
        }
    }
}
