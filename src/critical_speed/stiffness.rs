//! The layered ground in the wavenumber domain: the exact dynamic stiffness of each layer
//! and of the half-space for plane P-SV waves e^{i(omega t - k x)} (the stiffness-matrix
//! method of Kausel & Roësset, "Stiffness matrices for layered soils", BSSA 71 (1981)
//! 1743-1761), assembled over the interfaces.
//!
//! Each layer's matrix is built from its four partial waves, each referenced at the face
//! it leaves (down-going at the top, up-going at the bottom), so no exponential exceeds 1
//! and thick layers at high frequency lose no precision. Two uses: the determinant of the
//! free stack is the Rayleigh modes' secular function ([`secular`]), and the vertical
//! surface displacement under a unit vertical traction is the ground's Green's function
//! ([`surface_compliance`], a point load's in the 2D wavenumber domain at k = k_r).

use rustfft::num_complex::Complex64 as C;

use super::profile::{Profile, Stratum};

/// Vertical wavenumbers over k below this are nudged to it: at r = 0 the up- and down-going
/// partial waves coincide and the layer's matrix is singular, its stiffness is not.
const MIN_VERTICAL: f64 = 1e-7;

/// The Lamé constants of a stratum with the hysteretic damping ratio `xi` (complex moduli
/// (1 + 2 i xi), for omega > 0).
fn moduli(s: &Stratum, xi: f64) -> (C, C) {
    let f = C::new(1.0, 2.0 * xi);
    let mu = s.density * s.cs * s.cs;
    let lambda = s.density * s.cp * s.cp - 2.0 * mu;
    (f * lambda, f * mu)
}

/// The P and S vertical wavenumbers over k, sqrt(1 - (omega / (k c))^2), Re >= 0.
fn vertical(s: &Stratum, k: f64, omega: f64, xi: f64) -> (C, C) {
    let (lambda, mu) = moduli(s, xi);
    let w2 = C::from(s.density * omega * omega / (k * k));
    let nudge = |v: C| {
        if v.norm() < MIN_VERTICAL {
            C::new(MIN_VERTICAL, 0.0)
        } else {
            v
        }
    };
    (
        nudge((C::from(1.0) - w2 / (lambda + 2.0 * mu)).sqrt()),
        nudge((C::from(1.0) - w2 / mu).sqrt()),
    )
}

/// One partial wave: its displacement (u_x, u_z) per amplitude, the traction (sigma_zx,
/// sigma_zz) it carries on a horizontal plane, and its depth rate gamma (e^{k gamma z}).
struct Wave {
    u: [C; 2],
    t: [C; 2],
    gamma: C,
}

/// The four partial waves of a stratum: P down, P up, S down, S up.
fn waves(s: &Stratum, k: f64, omega: f64, xi: f64) -> [Wave; 4] {
    let (lambda, mu) = moduli(s, xi);
    let (r, q) = vertical(s, k, omega, xi);
    let i = C::i();
    let wave = |u: [C; 2], gamma: C| {
        // d/dz -> k gamma, d/dx -> -i k.
        let t = [
            k * mu * (gamma * u[0] - i * u[1]),
            k * (lambda * (-i * u[0] + gamma * u[1]) + 2.0 * mu * gamma * u[1]),
        ];
        Wave { u, t, gamma }
    };
    [
        wave([-i, -r], -r),
        wave([-i, r], r),
        wave([q, -i], -q),
        wave([-q, -i], q),
    ]
}

/// A square matrix of `n` rows and `m` right-hand sides beside it, row-major in one buffer
/// each: the stack's matrices are small (4 x 4 per layer) and built a million times per
/// site, so they live in two allocations instead of one per row.
struct System {
    n: usize,
    m: usize,
    a: Vec<C>,
    b: Vec<C>,
}

impl System {
    fn zeros(n: usize, m: usize) -> Self {
        System {
            n,
            m,
            a: vec![C::from(0.0); n * n],
            b: vec![C::from(0.0); n * m],
        }
    }

    /// Solves `a x = b` in place by Gaussian elimination with partial pivoting (x left in
    /// `b`); returns the determinant of `a` (0 when singular, `b` then left as it is).
    fn solve(&mut self) -> C {
        let System { n, m, a, b } = self;
        let (n, m) = (*n, *m);
        let zero = |z: C| z.re == 0.0 && z.im == 0.0;
        let mut det = C::from(1.0);
        for col in 0..n {
            // |z|^2 orders the pivots as |z| does, without its square root.
            let Some(p) = (col..n).max_by(|&x, &y| {
                a[x * n + col]
                    .norm_sqr()
                    .total_cmp(&a[y * n + col].norm_sqr())
            }) else {
                return C::from(0.0);
            };
            if zero(a[p * n + col]) {
                return C::from(0.0);
            }
            if p != col {
                for j in 0..n {
                    a.swap(p * n + j, col * n + j);
                }
                for j in 0..m {
                    b.swap(p * m + j, col * m + j);
                }
                det = -det;
            }
            let pivot = a[col * n + col];
            det *= pivot;
            for row in col + 1..n {
                let f = a[row * n + col] / pivot;
                if zero(f) {
                    continue;
                }
                for j in col..n {
                    let p = a[col * n + j];
                    a[row * n + j] -= f * p;
                }
                for j in 0..m {
                    let p = b[col * m + j];
                    b[row * m + j] -= f * p;
                }
            }
        }
        for row in (0..n).rev() {
            for c in 0..m {
                let mut v = b[row * m + c];
                for j in row + 1..n {
                    v -= a[row * n + j] * b[j * m + c];
                }
                b[row * m + c] = v / a[row * n + row];
            }
        }
        det
    }
}

/// `t u^-1` for square `u`, `t` (`n` x `n`, row-major): the stiffness of waves whose face
/// displacements are `u` and face forces `t`, row-major.
fn stiffness_of(n: usize, u: &[C], t: &[C]) -> Vec<C> {
    // K = T U^-1  <=>  U^T K^T = T^T.
    let mut system = System::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            system.a[i * n + j] = u[j * n + i];
            system.b[i * n + j] = t[j * n + i];
        }
    }
    system.solve();
    let kt = &system.b;
    (0..n * n).map(|ij| kt[(ij % n) * n + ij / n]).collect()
}

/// The 4x4 stiffness of a layer of `thickness` (dofs: u_x, u_z at the top, then at the
/// bottom; forces on the layer per unit area), row-major.
fn layer(s: &Stratum, thickness: f64, k: f64, omega: f64, xi: f64) -> Vec<C> {
    let w = waves(s, k, omega, xi);
    // Down-going waves are referenced at the top, up-going ones at the bottom: every
    // factor is e^{-k h r} or 1.
    let (mut u, mut t) = ([C::from(0.0); 16], [C::from(0.0); 16]);
    for (j, wave) in w.iter().enumerate() {
        let down = j % 2 == 0;
        let across = (wave.gamma * if down { k * thickness } else { -k * thickness }).exp();
        let (top, bottom) = if down {
            (C::from(1.0), across)
        } else {
            (across, C::from(1.0))
        };
        for d in 0..2 {
            u[d * 4 + j] = wave.u[d] * top;
            u[(2 + d) * 4 + j] = wave.u[d] * bottom;
            t[d * 4 + j] = -wave.t[d] * top;
            t[(2 + d) * 4 + j] = wave.t[d] * bottom;
        }
    }
    stiffness_of(4, &u, &t)
}

/// The 2x2 stiffness of the half-space at its top (its down-going waves only), row-major.
fn half_space(s: &Stratum, k: f64, omega: f64, xi: f64) -> Vec<C> {
    let w = waves(s, k, omega, xi);
    let (mut u, mut t) = ([C::from(0.0); 4], [C::from(0.0); 4]);
    for (j, wave) in [&w[0], &w[2]].into_iter().enumerate() {
        for d in 0..2 {
            u[d * 2 + j] = wave.u[d];
            t[d * 2 + j] = -wave.t[d];
        }
    }
    stiffness_of(2, &u, &t)
}

/// The assembled stiffness of the stack (2 dofs per interface, the surface first), with
/// `rhs` right-hand sides at zero beside it.
fn assembled(p: &Profile, k: f64, omega: f64, xi: f64, rhs: usize) -> System {
    let n = 2 * (p.layers.len() + 1);
    let mut g = System::zeros(n, rhs);
    let mut add = |at: usize, size: usize, m: &[C]| {
        for i in 0..size {
            for j in 0..size {
                g.a[(at + i) * n + at + j] += m[i * size + j];
            }
        }
    };
    for (j, (s, h)) in p.layers.iter().enumerate() {
        add(2 * j, 4, &layer(s, *h, k, omega, xi));
    }
    add(n - 2, 2, &half_space(&p.half_space, k, omega, xi));
    g
}

/// The Rayleigh modes' secular function of the free, undamped stack at wavenumber `k` and
/// phase velocity `c`: det K, real below the half-space's S speed (the vertical
/// displacements in quadrature with the horizontal ones make K Hermitian-congruent to a
/// real matrix); its zeros are the modes, its poles the layers' clamped-clamped resonances.
pub fn secular(p: &Profile, k: f64, c: f64) -> f64 {
    let mut g = assembled(p, k, k * c, 0.0, 0);
    // Scaled by the half-space's S modulus and k per dof, so the value stays near 1.
    let scale = C::from(p.half_space.density * p.half_space.cs.powi(2) * k);
    for v in g.a.iter_mut() {
        *v /= scale;
    }
    g.solve().re
}

/// The vertical surface displacement under a unit vertical traction e^{i(omega t - k x)}
/// (m/Pa) on the stack with hysteretic damping `xi`: the ground's Green's function at
/// radial wavenumber k.
pub fn surface_compliance(p: &Profile, k: f64, omega: f64, xi: f64) -> C {
    let mut g = assembled(p, k, omega, xi, 1);
    g.b[1] = C::from(1.0);
    g.solve();
    g.b[1]
}
