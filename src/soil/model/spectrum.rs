//! The highest eigenvalue of the assembled M^-1 K_w, K_w = sum_e w_e K_e (w_e = 1: the
//! stiffness; w_e = beta_e: the stiffness-proportional damping), for the stable step:
//! Lanczos on the symmetric M^-1/2 K_w M^-1/2 over the free dofs, matrix-free with the
//! model's f32 element matrices. Deterministic for any thread count: each element's
//! product is made alone, each node sums its elements' shares in element order, and dot
//! products sum fixed chunks in order. The same for any numbering of the same mesh: the
//! start vector is drawn from node positions, and the estimate is rounded up to a grid
//! coarser than round-off.

use rayon::prelude::*;

use super::ElementStiffness;
use super::incidence::Incidence;
use crate::soil::element::{DOFS, Nodes};

/// Nodes per rayon task of the product, and dofs per partial sum of a dot product.
const CHUNK: usize = 4096;
/// Lanczos steps at least and at most.
const MIN_STEPS: usize = 20;
const MAX_STEPS: usize = 100;
/// Stop once the Ritz value rose by less than `TOLERANCE` (relative) over the last `WINDOW`
/// steps: a window, not one step, so that a short plateau before a rise does not stop it.
const WINDOW: usize = 10;
const TOLERANCE: f64 = 1e-3;
/// The Ritz value approaches the largest eigenvalue from below; the estimate adds this
/// relative margin and the last window's rise. Measured remaining errors at the stop: about
/// the window's rise on the default site's 750 k-element quarter model (1.1e-3 after 40
/// steps: the error about halves per window there), below 1e-4 on the box meshes of
/// `tests/soil_stable_step.rs`; the margin covers either five times over.
const MARGIN: f64 = 5e-3;
/// Grid points per octave the estimate is rounded up to (a relative step of 1.7e-4).
const GRID: f64 = 4096.0;

/// M^-1/2 K_w M^-1/2 with constrained dofs removed, applied element row by element row.
pub(super) struct Operator<'a> {
    coords: &'a [[f64; 3]],
    conn: &'a [Nodes],
    stiffness_of: &'a [u32],
    matrices: &'a [ElementStiffness],
    /// The (element, local node) pairs at each node, in element order.
    incidence: Incidence,
    /// 1/sqrt(m) per dof, node-major; 0 on constrained and massless dofs.
    scale: Vec<f64>,
    /// k / m per dof of a diagonal stiffness added to K (the boundary springs), node-major;
    /// empty when there is none.
    diagonal: Vec<f64>,
}

/// A largest-eigenvalue estimate: the value with its margin, and the products it took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Estimate {
    pub lambda: f64,
    pub products: usize,
}

impl<'a> Operator<'a> {
    /// `free[c * n + node]`: whether that dof moves (component-major, as the model stores
    /// its damping); `mass` per node; `springs` a diagonal stiffness per dof added to K
    /// (component-major).
    pub fn new(
        coords: &'a [[f64; 3]],
        conn: &'a [Nodes],
        stiffness_of: &'a [u32],
        matrices: &'a [ElementStiffness],
        mass: &[f64],
        springs: &[f64],
        free: impl Fn(usize) -> bool,
    ) -> Self {
        let n = mass.len();
        let scale: Vec<f64> = (0..3 * n)
            .map(|i| {
                let (node, c) = (i / 3, i % 3);
                if mass[node] > 0.0 && free(c * n + node) {
                    1.0 / mass[node].sqrt()
                } else {
                    0.0
                }
            })
            .collect();
        let diagonal = if springs.iter().any(|&k| k != 0.0) {
            (0..3 * n)
                .map(|i| springs[(i % 3) * n + i / 3] * scale[i] * scale[i])
                .collect()
        } else {
            Vec::new()
        };
        Operator {
            coords,
            conn,
            stiffness_of,
            matrices,
            incidence: Incidence::new(conn, n),
            scale,
            diagonal,
        }
    }

    /// y = M^-1/2 (K_w + s K_d) M^-1/2 x (node-major, constrained dofs zero), `w` the
    /// element weight, `s` that of the diagonal stiffness K_d; `products` holds one row of
    /// DOFS per element between the two passes.
    fn apply(
        &self,
        weight: &(impl Fn(&ElementStiffness) -> f64 + Sync),
        s: f64,
        x: &[f64],
        y: &mut [f64],
        products: &mut [[f32; DOFS]],
    ) {
        let sx: Vec<f64> = x.iter().zip(&self.scale).map(|(x, s)| x * s).collect();
        // Each element's w K_e x_e once, then each node sums its elements' rows in element
        // order. Gathering K_e's rows at each of its 8 nodes instead streams every matrix 8
        // times (1.9x slower on the default's 750 k elements). The products are computed
        // and kept in f32, as the matrices are: half the memory, no conversion per entry
        // (1.85 -> 1.39 s for the default's 41 products), and a relative error of 6e-8
        // per operation against the estimate's margin of 5e-3.
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::is_x86_feature_detected!("avx2");
        products
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(t, chunk)| {
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    // SAFETY: the CPU supports AVX2 (checked above).
                    return unsafe { element_products_avx2(self, weight, &sx, t * CHUNK, chunk) };
                }
                element_products(self, weight, &sx, t * CHUNK, chunk)
            });
        let products = &*products;
        y.par_chunks_mut(3 * CHUNK).enumerate().for_each(|(t, ys)| {
            for (i, yi) in ys.chunks_exact_mut(3).enumerate() {
                let node = t * CHUNK + i;
                let mut acc = [0.0f64; 3];
                for (e, a) in self.incidence.at(node) {
                    for (c, v) in acc.iter_mut().zip(&products[e][3 * a..3 * a + 3]) {
                        *c += f64::from(*v);
                    }
                }
                for c in 0..3 {
                    yi[c] = self.scale[3 * node + c] * acc[c];
                    if s != 0.0 && !self.diagonal.is_empty() {
                        yi[c] += s * self.diagonal[3 * node + c] * x[3 * node + c];
                    }
                }
            }
        });
    }

    /// Estimates the largest eigenvalue of M^-1 (K_w + s K_d) by Lanczos from a
    /// pseudo-random start fixed by the node positions (no reorthogonalisation: the extreme
    /// Ritz value stays inside the spectrum); None when no dof is free.
    pub fn largest(
        &self,
        weight: impl Fn(&ElementStiffness) -> f64 + Sync,
        s: f64,
    ) -> Option<Estimate> {
        let mut q: Vec<f64> = self
            .scale
            .iter()
            .enumerate()
            .map(|(i, &s)| {
                let p = self.coords[i / 3];
                let seed = [p[0].to_bits(), p[1].to_bits(), p[2].to_bits(), i as u64 % 3]
                    .iter()
                    .fold(0u64, |h, &v| mix(h ^ v));
                if s > 0.0 { unit(seed) } else { 0.0 }
            })
            .collect();
        let norm = dot(&q, &q).sqrt();
        if norm == 0.0 {
            return None;
        }
        q.iter_mut().for_each(|v| *v /= norm);
        let mut q_prev = vec![0.0; q.len()];
        let mut w = vec![0.0; q.len()];
        let mut products = vec![[0.0f32; DOFS]; self.conn.len()];
        let (mut alpha, mut beta) = (Vec::new(), Vec::new());
        let mut theta = Vec::new();
        for step in 1..=MAX_STEPS {
            self.apply(&weight, s, &q, &mut w, &mut products);
            let b_prev = beta.last().copied().unwrap_or(0.0);
            let a = dot(&q, &w);
            w.par_iter_mut()
                .zip(&q)
                .zip(&q_prev)
                .for_each(|((w, q), qp)| *w -= a * q + b_prev * qp);
            alpha.push(a);
            let b = dot(&w, &w).sqrt();
            theta.push(largest_of_tridiagonal(&alpha, &beta));
            let last = theta[step - 1];
            // An exhausted Krylov space (b ~ 0) holds its largest eigenvalue exactly.
            let exhausted = b <= 1e-12 * last;
            let rise = if exhausted {
                0.0
            } else {
                last - theta[step.saturating_sub(WINDOW + 1)]
            };
            if exhausted || (step >= MIN_STEPS && rise <= TOLERANCE * last) || step == MAX_STEPS {
                let lambda = last * (1.0 + MARGIN) + rise;
                return Some(Estimate {
                    lambda: ((lambda.log2() * GRID).ceil() / GRID).exp2(),
                    products: step,
                });
            }
            beta.push(b);
            std::mem::swap(&mut q_prev, &mut q);
            q.par_iter_mut().zip(&w).for_each(|(q, w)| *q = w / b);
        }
        unreachable!("the loop returns at MAX_STEPS")
    }
}

/// [`element_products`] compiled for AVX2: four lanes where the baseline x86-64 target
/// has two, the same operations in the same order (no fused multiply-adds), so the same
/// bits.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn element_products_avx2<W: Fn(&ElementStiffness) -> f64>(
    op: &Operator,
    weight: &W,
    sx: &[f64],
    first: usize,
    out: &mut [[f32; DOFS]],
) {
    element_products(op, weight, sx, first, out);
}

/// w K_e x_e for the elements `first..first + out.len()`, `sx` the scaled x.
#[inline(always)]
fn element_products<W: Fn(&ElementStiffness) -> f64>(
    op: &Operator,
    weight: &W,
    sx: &[f64],
    first: usize,
    out: &mut [[f32; DOFS]],
) {
    for (i, out) in out.iter_mut().enumerate() {
        let e = first + i;
        let k = &op.matrices[op.stiffness_of[e] as usize];
        let w = weight(k);
        if w == 0.0 {
            *out = [0.0; DOFS];
            continue;
        }
        let mut xe = [0.0f32; DOFS];
        for (b, &nb) in op.conn[e].iter().enumerate() {
            for (x, &v) in xe[3 * b..3 * b + 3]
                .iter_mut()
                .zip(&sx[3 * nb as usize..][..3])
            {
                *x = v as f32;
            }
        }
        // K_e is symmetric: its row c is its column c, so the product adds whole columns,
        // one independent lane per output row (a dot product per row would chain each add
        // on the one before).
        let mut acc = [0.0f32; DOFS];
        for (column, &xc) in k.matrix.chunks_exact(DOFS).zip(&xe) {
            for (a, &kc) in acc.iter_mut().zip(column) {
                *a += kc * xc;
            }
        }
        let w = w as f32;
        *out = acc.map(|v| w * v);
    }
}

/// x . y summed over fixed chunks in order (the same bits for any thread count).
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.par_chunks(CHUNK)
        .zip(y.par_chunks(CHUNK))
        .map(|(a, b)| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>())
        .collect::<Vec<f64>>()
        .iter()
        .sum()
}

/// SplitMix64's finaliser.
fn mix(i: u64) -> u64 {
    let mut z = i.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A value in [-1, 1) from the hash `h`.
fn unit(h: u64) -> f64 {
    (h >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Largest eigenvalue of the symmetric tridiagonal matrix with diagonal `a` and
/// off-diagonal `b` (one shorter).
fn largest_of_tridiagonal(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len();
    let t = nalgebra::DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => a[i],
        1 => b[i.min(j)],
        _ => 0.0,
    });
    t.symmetric_eigenvalues().max()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tridiagonal_largest_eigenvalue() {
        // The n x n second-difference matrix [2, -1]: largest eigenvalue 2 + 2 cos(pi/(n+1)).
        let n = 7;
        let l = largest_of_tridiagonal(&vec![2.0; n], &vec![-1.0; n - 1]);
        let exact = 2.0 + 2.0 * (std::f64::consts::PI / (n as f64 + 1.0)).cos();
        assert!((l - exact).abs() < 1e-12, "{l} {exact}");
    }

    #[test]
    fn noise_is_in_range_and_varies() {
        let v: Vec<f64> = (0..1000).map(|i| unit(mix(i))).collect();
        assert!(v.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        assert!(mean.abs() < 0.1, "{mean}");
    }
}
