//! Matrix-free internal forces of the spectral elements by sum factorisation: per element,
//! the displacement's reference gradient is three one-dimensional derivative sweeps
//! (P^4 operations each for P = N + 1 points per direction, against P^6 for a dense element
//! matrix), the stress follows point by point, and the forces are the transposed sweeps of
//! the weighted stress:
//!   f_{a c} = sum_q w_q det J_q sigma_{cb}(q) dphi_a/dx_b(q)
//!           = sum_q sum_r F_{c r}(q) dphi_a/dxi_r(q),  F_{c r} = w det J sigma_{cb} dxi_r/dx_b.
//! The kernel takes [`LANES`] elements at once, the inner loops over them, so the sweeps
//! vectorise for every order (the (N + 1)-long lines of one element are too short: the
//! per-element version ran 2-3 x slower).
//! Stiffness-proportional (Rayleigh beta) damping enters as the hex8 model's does, through
//! the lagged velocity: the kernel takes w = u_n + (beta/dt)(u_n - u_{n-1}) per element, so
//! K_beta costs no second sweep.
//! Deterministic: elements of one colour share no GLL point (elements sharing a point
//! share a hex8 vertex, and the colouring separates those), so each colour's scatter is
//! free of conflicts and every point sums its elements' contributions in colour order,
//! whatever the thread count.

use rayon::prelude::*;

/// Elements per rayon task (a few groups of [`LANES`]).
const CHUNK: usize = 32;

/// The geometry and material of a set of congruent elements (equal up to translation),
/// per GLL point in local order: dxi_r/dx_b row-major (r, b) and w det J.
#[derive(Debug, Clone)]
pub struct Shape {
    pub geometry: Vec<[f32; 10]>,
    pub lambda: f32,
    pub mu: f32,
    /// Stiffness-proportional damping coefficient (s).
    pub beta: f32,
}

/// What the element kernel reads and writes.
pub(super) struct Ctx<'a> {
    pub conn: &'a [u32],
    pub element_shape: &'a [u32],
    pub shapes: &'a [Shape],
    /// derivative[i][j] = l_j'(x_i), row-major P x P.
    pub derivative: &'a [f32],
    pub x: *const f32,
    /// u_{n-1} for the damping's lagged velocity; `x` itself for K x alone.
    pub x_prev: *const f32,
    /// 1 / dt for beta / dt.
    pub inv_dt: f32,
    pub f: *mut f32,
    pub n_points: usize,
}
// SAFETY: tasks of one colour write disjoint entries of f (no shared points) and only read
// x and x_prev.
unsafe impl Send for Ctx<'_> {}
unsafe impl Sync for Ctx<'_> {}

/// The kernel over a list of elements of one colour.
pub(super) type Kernel = unsafe fn(&Ctx, &[u32]);

/// The kernel for `order`, the fastest variant this CPU runs.
pub(super) fn select(order: usize) -> Kernel {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return match order {
                2 => elements_avx2::<3>,
                3 => elements_avx2::<4>,
                4 => elements_avx2::<5>,
                5 => elements_avx2::<6>,
                _ => elements_avx2::<7>,
            };
        }
    }
    match order {
        2 => elements_portable::<3>,
        3 => elements_portable::<4>,
        4 => elements_portable::<5>,
        5 => elements_portable::<6>,
        _ => elements_portable::<7>,
    }
}

/// f += K x over the elements of each colour in turn (f is not cleared).
///
/// # Safety
/// `ctx` pointers cover 3 n_points values, every point index is < n_points, no two elements
/// of one colour share a point, and the kernel matches the CPU's features.
pub(super) unsafe fn apply(ctx: &Ctx, colours: &[Vec<u32>], kernel: Kernel) {
    for elements in colours {
        elements.par_chunks(CHUNK).for_each(|chunk| {
            // SAFETY: as the caller guarantees.
            unsafe { kernel(ctx, chunk) }
        });
    }
}

/// # Safety
/// See [`elements_body`].
unsafe fn elements_portable<const P: usize>(ctx: &Ctx, elements: &[u32]) {
    unsafe { elements_body::<P, false>(ctx, elements) }
}

/// # Safety
/// See [`elements_body`]; the CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn elements_avx2<const P: usize>(ctx: &Ctx, elements: &[u32]) {
    unsafe { elements_body::<P, true>(ctx, elements) }
}

/// a * b + c, fused where the CPU has FMA (a library call otherwise, so not used there).
#[inline(always)]
fn fma<const FMA: bool>(a: f32, b: f32, c: f32) -> f32 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// Elements processed together: the sweeps run with the inner loop over these lanes
/// (8 f32: one AVX2 register), so they vectorise whatever the order.
pub const LANES: usize = 8;

/// Gather w = x + (beta/dt)(x - x_prev), f = K_e w_e by sum factorisation, scatter-add into f, `LANES` elements at a
/// time. Each lane's arithmetic is the same sequence of operations whatever its position,
/// so the result of an element does not depend on its neighbours in the group.
///
/// # Safety
/// See [`apply`].
// The sweeps index several arrays by the same tensor indices (i, j, k, m): index loops are
// the clearest form of the sums.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
unsafe fn elements_body<const P: usize, const FMA: bool>(ctx: &Ctx, elements: &[u32]) {
    const L: usize = LANES;
    let n = ctx.n_points;
    let mut d = [[0.0f32; P]; P];
    for i in 0..P {
        for j in 0..P {
            d[i][j] = ctx.derivative[i * P + j];
        }
    }
    // Local arrays indexed [component][k][j][i][lane].
    let mut u = [[[[[0.0f32; L]; P]; P]; P]; 3];
    // Reference gradient du_c/dxi_r, then (in place) the weighted stress F_{c r}.
    let mut g = [[[[[[0.0f32; L]; P]; P]; P]; 3]; 3];
    let mut out = [[[[[0.0f32; L]; P]; P]; P]; 3];
    for group in elements.chunks(L) {
        let len = group.len();
        // Padding lanes repeat the first element's shape with zero displacement; their
        // forces are not scattered.
        let mut shape = [0usize; L];
        let mut lam = [0.0f32; L];
        let mut mu = [0.0f32; L];
        let mut beta_dt = [0.0f32; L];
        for l in 0..L {
            let e = group[l.min(len - 1)] as usize;
            shape[l] = unsafe { *ctx.element_shape.get_unchecked(e) } as usize;
            let sh = unsafe { ctx.shapes.get_unchecked(shape[l]) };
            lam[l] = sh.lambda;
            mu[l] = sh.mu;
            beta_dt[l] = sh.beta * ctx.inv_dt;
        }
        for k in 0..P {
            for j in 0..P {
                for i in 0..P {
                    let q = i + P * (j + P * k);
                    for l in 0..L {
                        for c in 0..3 {
                            u[c][k][j][i][l] = if l < len {
                                let e = group[l] as usize;
                                let p = unsafe { *ctx.conn.get_unchecked(e * P * P * P + q) };
                                let at = c * n + p as usize;
                                let (x, xp) = unsafe { (*ctx.x.add(at), *ctx.x_prev.add(at)) };
                                // x_prev = x (no damping input) leaves x's bits.
                                x + beta_dt[l] * (x - xp)
                            } else {
                                0.0
                            };
                        }
                    }
                }
            }
        }
        // Three derivative sweeps per component.
        for c in 0..3 {
            for k in 0..P {
                for j in 0..P {
                    for i in 0..P {
                        let (mut s0, mut s1, mut s2) = ([0.0f32; L], [0.0f32; L], [0.0f32; L]);
                        for m in 0..P {
                            for l in 0..L {
                                s0[l] = fma::<FMA>(d[i][m], u[c][k][j][m][l], s0[l]);
                                s1[l] = fma::<FMA>(d[j][m], u[c][k][m][i][l], s1[l]);
                                s2[l] = fma::<FMA>(d[k][m], u[c][m][j][i][l], s2[l]);
                            }
                        }
                        g[c][0][k][j][i] = s0;
                        g[c][1][k][j][i] = s1;
                        g[c][2][k][j][i] = s2;
                    }
                }
            }
        }
        // Pointwise stress, each lane with its own geometry.
        for k in 0..P {
            for j in 0..P {
                for i in 0..P {
                    let q = i + P * (j + P * k);
                    let mut geo = [[0.0f32; L]; 10];
                    for l in 0..L {
                        let gq =
                            unsafe { ctx.shapes.get_unchecked(shape[l]).geometry.get_unchecked(q) };
                        for a in 0..10 {
                            geo[a][l] = gq[a];
                        }
                    }
                    // du_c/dx_b = sum_r du_c/dxi_r dxi_r/dx_b.
                    let mut grad = [[[0.0f32; L]; 3]; 3];
                    for c in 0..3 {
                        for b in 0..3 {
                            for r in 0..3 {
                                for l in 0..L {
                                    grad[c][b][l] = fma::<FMA>(
                                        g[c][r][k][j][i][l],
                                        geo[3 * r + b][l],
                                        grad[c][b][l],
                                    );
                                }
                            }
                        }
                    }
                    let mut sigma = [[[0.0f32; L]; 3]; 3];
                    for l in 0..L {
                        let div = grad[0][0][l] + grad[1][1][l] + grad[2][2][l];
                        for c in 0..3 {
                            for b in 0..3 {
                                sigma[c][b][l] = mu[l] * (grad[c][b][l] + grad[b][c][l]);
                            }
                            sigma[c][c][l] += lam[l] * div;
                        }
                    }
                    for c in 0..3 {
                        for r in 0..3 {
                            let mut s = [0.0f32; L];
                            for b in 0..3 {
                                for l in 0..L {
                                    s[l] = fma::<FMA>(sigma[c][b][l], geo[3 * r + b][l], s[l]);
                                }
                            }
                            for l in 0..L {
                                g[c][r][k][j][i][l] = geo[9][l] * s[l];
                            }
                        }
                    }
                }
            }
        }
        // Transposed sweeps: f_{(i,j,k) c} = sum_m D[m][i] F_c0(m,j,k) + D[m][j] F_c1(i,m,k)
        // + D[m][k] F_c2(i,j,m).
        for c in 0..3 {
            for k in 0..P {
                for j in 0..P {
                    for i in 0..P {
                        let mut s = [0.0f32; L];
                        for m in 0..P {
                            for l in 0..L {
                                s[l] = fma::<FMA>(d[m][i], g[c][0][k][j][m][l], s[l]);
                                s[l] = fma::<FMA>(d[m][j], g[c][1][k][m][i][l], s[l]);
                                s[l] = fma::<FMA>(d[m][k], g[c][2][m][j][i][l], s[l]);
                            }
                        }
                        out[c][k][j][i] = s;
                    }
                }
            }
        }
        for (l, &e) in group.iter().enumerate() {
            let conn = unsafe {
                ctx.conn
                    .get_unchecked(e as usize * P * P * P..(e as usize + 1) * P * P * P)
            };
            for k in 0..P {
                for j in 0..P {
                    for i in 0..P {
                        let p = conn[i + P * (j + P * k)] as usize;
                        for (c, oc) in out.iter().enumerate() {
                            unsafe { *ctx.f.add(c * n + p) += oc[k][j][i][l] };
                        }
                    }
                }
            }
        }
    }
}
