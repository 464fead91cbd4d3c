//! Matrix-free internal forces of the spectral elements by sum factorisation: per element,
//! the displacement's reference gradient is three one-dimensional derivative sweeps
//! (P^4 operations each for P = N + 1 points per direction, against P^6 for a dense element
//! matrix), the stress follows point by point, and the forces are the transposed sweeps of
//! the weighted stress:
//!   f_{a c} = sum_q w_q det J_q sigma_{cb}(q) dphi_a/dx_b(q)
//!           = sum_q sum_r F_{c r}(q) dphi_a/dxi_r(q),  F_{c r} = w det J sigma_{cb} dxi_r/dx_b.
//! Deterministic: elements of one colour share no GLL point (elements sharing a point
//! share a hex8 vertex, and the colouring separates those), so each colour's scatter is
//! free of conflicts and every point sums its elements' contributions in colour order,
//! whatever the thread count.

use rayon::prelude::*;

/// Elements per rayon task.
const CHUNK: usize = 16;

/// The geometry and material of a set of congruent elements (equal up to translation),
/// per GLL point in local order: dxi_r/dx_b row-major (r, b) and w det J.
#[derive(Debug, Clone)]
pub struct Shape {
    pub geometry: Vec<[f32; 10]>,
    pub lambda: f32,
    pub mu: f32,
}

/// What the element kernel reads and writes.
pub(super) struct Ctx<'a> {
    pub conn: &'a [u32],
    pub element_shape: &'a [u32],
    pub shapes: &'a [Shape],
    /// derivative[i][j] = l_j'(x_i), row-major P x P.
    pub derivative: &'a [f32],
    pub x: *const f32,
    pub f: *mut f32,
    pub n_points: usize,
}
// SAFETY: tasks of one colour write disjoint entries of f (no shared points) and only read x.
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

/// One point's weighted stress F_{c r} from its reference gradient g[c][r] = du_c/dxi_r.
#[inline(always)]
fn weighted_stress<const FMA: bool>(
    g: [[f32; 3]; 3],
    geo: &[f32; 10],
    lam: f32,
    mu: f32,
) -> [[f32; 3]; 3] {
    // du_c/dx_b = sum_r du_c/dxi_r dxi_r/dx_b.
    let mut grad = [[0.0f32; 3]; 3];
    for c in 0..3 {
        for b in 0..3 {
            let mut s = 0.0;
            for r in 0..3 {
                s = fma::<FMA>(g[c][r], geo[3 * r + b], s);
            }
            grad[c][b] = s;
        }
    }
    let div = grad[0][0] + grad[1][1] + grad[2][2];
    let mut sigma = [[0.0f32; 3]; 3];
    for c in 0..3 {
        for b in 0..3 {
            sigma[c][b] = mu * (grad[c][b] + grad[b][c]);
        }
        sigma[c][c] += lam * div;
    }
    let w = geo[9];
    let mut out = [[0.0f32; 3]; 3];
    for c in 0..3 {
        for r in 0..3 {
            let mut s = 0.0;
            for b in 0..3 {
                s = fma::<FMA>(sigma[c][b], geo[3 * r + b], s);
            }
            out[c][r] = w * s;
        }
    }
    out
}

/// Gather x, f = K_e x_e by sum factorisation, scatter-add into f, for each element.
///
/// # Safety
/// See [`apply`].
// The sweeps index several arrays by the same tensor indices (i, j, k, m): index loops are
// the clearest form of the sums.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
unsafe fn elements_body<const P: usize, const FMA: bool>(ctx: &Ctx, elements: &[u32]) {
    let n = ctx.n_points;
    let mut d = [[0.0f32; P]; P];
    for i in 0..P {
        for j in 0..P {
            d[i][j] = ctx.derivative[i * P + j];
        }
    }
    // Local arrays indexed [component][k][j][i].
    let mut u = [[[[0.0f32; P]; P]; P]; 3];
    // Reference gradient du_c/dxi_r, then (in place) the weighted stress F_{c r}.
    let mut g = [[[[[0.0f32; P]; P]; P]; 3]; 3];
    let mut out = [[[[0.0f32; P]; P]; P]; 3];
    for &e in elements {
        let e = e as usize;
        let conn = unsafe { ctx.conn.get_unchecked(e * P * P * P..(e + 1) * P * P * P) };
        let shape = unsafe {
            ctx.shapes
                .get_unchecked(*ctx.element_shape.get_unchecked(e) as usize)
        };
        for k in 0..P {
            for j in 0..P {
                for i in 0..P {
                    let p = conn[i + P * (j + P * k)] as usize;
                    for (c, uc) in u.iter_mut().enumerate() {
                        uc[k][j][i] = unsafe { *ctx.x.add(c * n + p) };
                    }
                }
            }
        }
        // Three derivative sweeps per component.
        for c in 0..3 {
            for k in 0..P {
                for j in 0..P {
                    for i in 0..P {
                        let (mut s0, mut s1, mut s2) = (0.0f32, 0.0f32, 0.0f32);
                        for m in 0..P {
                            s0 = fma::<FMA>(d[i][m], u[c][k][j][m], s0);
                            s1 = fma::<FMA>(d[j][m], u[c][k][m][i], s1);
                            s2 = fma::<FMA>(d[k][m], u[c][m][j][i], s2);
                        }
                        g[c][0][k][j][i] = s0;
                        g[c][1][k][j][i] = s1;
                        g[c][2][k][j][i] = s2;
                    }
                }
            }
        }
        // Pointwise stress.
        for k in 0..P {
            for j in 0..P {
                for i in 0..P {
                    let geo = unsafe { shape.geometry.get_unchecked(i + P * (j + P * k)) };
                    let mut gp = [[0.0f32; 3]; 3];
                    for c in 0..3 {
                        for r in 0..3 {
                            gp[c][r] = g[c][r][k][j][i];
                        }
                    }
                    let fp = weighted_stress::<FMA>(gp, geo, shape.lambda, shape.mu);
                    for c in 0..3 {
                        for r in 0..3 {
                            g[c][r][k][j][i] = fp[c][r];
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
                        let mut s = 0.0f32;
                        for m in 0..P {
                            s = fma::<FMA>(d[m][i], g[c][0][k][j][m], s);
                            s = fma::<FMA>(d[m][j], g[c][1][k][m][i], s);
                            s = fma::<FMA>(d[m][k], g[c][2][m][j][i], s);
                        }
                        out[c][k][j][i] = s;
                    }
                }
            }
        }
        for k in 0..P {
            for j in 0..P {
                for i in 0..P {
                    let p = conn[i + P * (j + P * k)] as usize;
                    for (c, oc) in out.iter().enumerate() {
                        unsafe { *ctx.f.add(c * n + p) += oc[k][j][i] };
                    }
                }
            }
        }
    }
}
