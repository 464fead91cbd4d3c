//! Pass `spectral_forces` (twin of `shaders/spectral_forces.wgsl`): the spectral elements'
//! matrix-free internal forces by sum factorisation. Per element, the displacement's
//! reference gradient is three one-dimensional derivative sweeps (P^4 operations each for
//! P = N + 1 points per direction, against P^6 for a dense element matrix), the stress
//! follows point by point (the material's, [`isotropic_stress`]), and the forces are the
//! transposed sweeps of the weighted stress:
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

use crate::soil::material::isotropic_stress;
use crate::soil::spectral::{Shape, SpectralModel};

/// Elements per rayon task (a few groups of [`LANES`]).
const CHUNK: usize = 32;

/// Elements processed together: the sweeps run with the inner loop over these lanes
/// (8 f32: one AVX2 register), so they vectorise whatever the order.
const LANES: usize = 8;

/// out = K x with `model`'s stiffness (component-major, f32), matrix-free; constrained dofs
/// are not excluded. The product the model's stable step iterates
/// ([`SpectralModel::assemble`] takes it).
pub fn apply_stiffness(model: &SpectralModel, x: &[f32], out: &mut [f32]) {
    forces(model, x, x, 0.0, out);
}

/// The internal forces of central differences with lagged stiffness-proportional damping,
/// out = K u + K_beta (u - u_prev) / dt = sum_e K_e (u + beta_e/dt (u - u_prev))
/// (component-major, f32): the hex8 model's form.
pub fn internal_forces(model: &SpectralModel, u: &[f32], u_prev: &[f32], out: &mut [f32]) {
    forces(model, u, u_prev, (1.0 / model.dt) as f32, out);
}

/// out = sum_e K_e (u + beta_e inv_dt (u - u_prev)).
fn forces(model: &SpectralModel, u: &[f32], u_prev: &[f32], inv_dt: f32, out: &mut [f32]) {
    let n3 = 3 * model.n_points;
    assert!(u.len() == n3 && u_prev.len() == n3 && out.len() == n3);
    out.fill(0.0);
    let ctx = Ctx {
        conn: &model.mesh.conn,
        element_shape: &model.element_shape,
        shapes: &model.shapes,
        derivative: model.derivative(),
        x: u.as_ptr(),
        x_prev: u_prev.as_ptr(),
        inv_dt,
        f: out.as_mut_ptr(),
        n_points: model.n_points,
    };
    // SAFETY: the three slices hold 3 n_points values (checked above), the connectivity's
    // points are < n_points by construction, the colours share no point, and the kernel is
    // selected for the model's order and this CPU.
    unsafe { apply(&ctx, &model.colours, select(model.order())) }
}

/// What the element kernel reads and writes.
struct Ctx<'a> {
    conn: &'a [u32],
    element_shape: &'a [u32],
    shapes: &'a [Shape],
    /// derivative[i][j] = l_j'(x_i), row-major P x P.
    derivative: &'a [f32],
    x: *const f32,
    /// u_{n-1} for the damping's lagged velocity; `x` itself for K x alone.
    x_prev: *const f32,
    /// 1 / dt for beta / dt.
    inv_dt: f32,
    f: *mut f32,
    n_points: usize,
}
// SAFETY: tasks of one colour write disjoint entries of f (no shared points) and only read
// x and x_prev.
unsafe impl Send for Ctx<'_> {}
unsafe impl Sync for Ctx<'_> {}

/// The kernel over a list of elements of one colour.
type Kernel = unsafe fn(&Ctx, &[u32]);

/// The kernel for `order`, the fastest variant this CPU runs: AVX2 also where AVX-512 is
/// present (its 8 lanes are one AVX2 register).
fn select(order: usize) -> Kernel {
    #[cfg(target_arch = "x86_64")]
    {
        if super::Isa::detect() != super::Isa::Portable {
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
unsafe fn apply(ctx: &Ctx, colours: &[Vec<u32>], kernel: Kernel) {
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

/// One value per GLL point of an element, per lane: indexed [k][j][i][lane].
type Points<const P: usize> = [[[[f32; LANES]; P]; P]; P];

/// Gather w = x + (beta/dt)(x - x_prev), f = K_e w_e by sum factorisation, scatter-add into
/// f, `LANES` elements at a time. Each lane's arithmetic is the same sequence of operations
/// whatever its position, so the result of an element does not depend on its neighbours in
/// the group.
///
/// # Safety
/// See [`apply`].
#[inline(always)]
unsafe fn elements_body<const P: usize, const FMA: bool>(ctx: &Ctx, elements: &[u32]) {
    let mut d = [[0.0f32; P]; P];
    for (i, row) in d.iter_mut().enumerate() {
        row.copy_from_slice(&ctx.derivative[i * P..(i + 1) * P]);
    }
    // Local arrays indexed [component][k][j][i][lane].
    let mut u = [[[[[0.0f32; LANES]; P]; P]; P]; 3];
    // Reference gradient du_c/dxi_r, then (in place) the weighted stress F_{c r}.
    let mut g = [[[[[[0.0f32; LANES]; P]; P]; P]; 3]; 3];
    let mut out = [[[[[0.0f32; LANES]; P]; P]; P]; 3];
    for group in elements.chunks(LANES) {
        let len = group.len();
        // Padding lanes repeat the first element's shape with zero displacement; their
        // forces are not scattered.
        let mut shape = [0usize; LANES];
        let mut lam = [0.0f32; LANES];
        let mut mu = [0.0f32; LANES];
        let mut beta_dt = [0.0f32; LANES];
        for l in 0..LANES {
            let e = group[l.min(len - 1)] as usize;
            shape[l] = unsafe { *ctx.element_shape.get_unchecked(e) } as usize;
            let sh = unsafe { ctx.shapes.get_unchecked(shape[l]) };
            lam[l] = sh.lambda;
            mu[l] = sh.mu;
            beta_dt[l] = sh.beta * ctx.inv_dt;
        }
        unsafe { gather::<P>(ctx, group, &beta_dt, &mut u) };
        reference_gradient::<P, FMA>(&d, &u, &mut g);
        unsafe { weighted_stress::<P, FMA>(ctx, &shape, &lam, &mu, &mut g) };
        transposed_sweeps::<P, FMA>(&d, &g, &mut out);
        unsafe { scatter::<P>(ctx, group, &out) };
    }
}

/// The group's w = x + (beta/dt)(x - x_prev) at its elements' points, zero in the padding
/// lanes.
///
/// # Safety
/// See [`apply`].
// The loops index several arrays by the same tensor indices: index loops are the clearest
// form.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
unsafe fn gather<const P: usize>(
    ctx: &Ctx,
    group: &[u32],
    beta_dt: &[f32; LANES],
    u: &mut [Points<P>; 3],
) {
    let (n, len) = (ctx.n_points, group.len());
    for k in 0..P {
        for j in 0..P {
            for i in 0..P {
                let q = i + P * (j + P * k);
                for l in 0..LANES {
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
}

/// du_c/dxi_r at every point: three derivative sweeps per component.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn reference_gradient<const P: usize, const FMA: bool>(
    d: &[[f32; P]; P],
    u: &[Points<P>; 3],
    g: &mut [[Points<P>; 3]; 3],
) {
    for c in 0..3 {
        for k in 0..P {
            for j in 0..P {
                for i in 0..P {
                    let (mut s0, mut s1, mut s2) =
                        ([0.0f32; LANES], [0.0f32; LANES], [0.0f32; LANES]);
                    for m in 0..P {
                        for l in 0..LANES {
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
}

/// The reference gradient `g` replaced point by point by the weighted stress
/// F_{c r} = w det J sigma_{cb} dxi_r/dx_b, each lane with its own geometry and material.
///
/// # Safety
/// Every `shape` indexes `ctx.shapes`, whose geometry has P^3 points.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
unsafe fn weighted_stress<const P: usize, const FMA: bool>(
    ctx: &Ctx,
    shape: &[usize; LANES],
    lam: &[f32; LANES],
    mu: &[f32; LANES],
    g: &mut [[Points<P>; 3]; 3],
) {
    for k in 0..P {
        for j in 0..P {
            for i in 0..P {
                let q = i + P * (j + P * k);
                let mut geo = [[0.0f32; LANES]; 10];
                for l in 0..LANES {
                    let gq =
                        unsafe { ctx.shapes.get_unchecked(shape[l]).geometry.get_unchecked(q) };
                    for a in 0..10 {
                        geo[a][l] = gq[a];
                    }
                }
                // du_c/dx_b = sum_r du_c/dxi_r dxi_r/dx_b.
                let mut grad = [[[0.0f32; LANES]; 3]; 3];
                for c in 0..3 {
                    for b in 0..3 {
                        for r in 0..3 {
                            for l in 0..LANES {
                                grad[c][b][l] = fma::<FMA>(
                                    g[c][r][k][j][i][l],
                                    geo[3 * r + b][l],
                                    grad[c][b][l],
                                );
                            }
                        }
                    }
                }
                let sigma = isotropic_stress(&grad, lam, mu);
                for c in 0..3 {
                    for r in 0..3 {
                        let mut s = [0.0f32; LANES];
                        for b in 0..3 {
                            for l in 0..LANES {
                                s[l] = fma::<FMA>(sigma[c][b][l], geo[3 * r + b][l], s[l]);
                            }
                        }
                        for l in 0..LANES {
                            g[c][r][k][j][i][l] = geo[9][l] * s[l];
                        }
                    }
                }
            }
        }
    }
}

/// Transposed sweeps: f_{(i,j,k) c} = sum_m D[m][i] F_c0(m,j,k) + D[m][j] F_c1(i,m,k)
/// + D[m][k] F_c2(i,j,m).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn transposed_sweeps<const P: usize, const FMA: bool>(
    d: &[[f32; P]; P],
    g: &[[Points<P>; 3]; 3],
    out: &mut [Points<P>; 3],
) {
    for c in 0..3 {
        for k in 0..P {
            for j in 0..P {
                for i in 0..P {
                    let mut s = [0.0f32; LANES];
                    for m in 0..P {
                        for l in 0..LANES {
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
}

/// f += the group's element forces at their points (the real lanes only).
///
/// # Safety
/// See [`apply`].
#[inline(always)]
unsafe fn scatter<const P: usize>(ctx: &Ctx, group: &[u32], out: &[Points<P>; 3]) {
    let n = ctx.n_points;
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
