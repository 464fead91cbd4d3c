//! Pass `update` (twin of `shaders/update.wgsl`).
//!
//! The sweep over the dofs is cut into tasks of [`DOFS_PER_TASK`] dofs, and each task into
//! tiles that stay in the L1 cache while the update and the damping memory pass over them
//! loop by loop (each loop vectorises across dofs; an AVX2 or AVX-512 copy is chosen at
//! run time where present).

use rayon::prelude::*;

use super::damping_memory::DampingMemory;
use super::flush::flushed;
use super::{CpuSolver, DOFS_PER_TASK, Isa};
use crate::soil::damping::Coefficients;

/// Dofs per tile: the task's arrays of one tile (about ten) fit in a 48 KiB L1 cache.
const TILE: usize = 1024;

impl CpuSolver<'_> {
    /// Pass 3: u_{n+1} = a u_n - b u_{n-1} + c (f_ext - f_int), written over u_{n-1}; then the
    /// buffers rotate so `u` holds u_{n+1} and `u_prev` holds u_n; the band-limited
    /// damping's memory (pass `damping_memory`) follows in the same sweep.
    pub fn update(&mut self) {
        let m = self.model;
        central_difference(
            &self.u,
            &mut self.u_prev,
            &self.f_int,
            [&m.update_a, &m.update_b, &m.update_c],
            self.memory.as_mut(),
        );
        std::mem::swap(&mut self.u, &mut self.u_prev);
    }
}

/// One task's dofs: the inputs, u_{n-1} overwritten by u_{n+1}, and with band-limited
/// damping the memory's lagged displacement and states (`z`: one plane of the task's dofs
/// per mechanism, [`DampingMemory`]'s layout).
struct Task<'a> {
    u: &'a [f32],
    f: &'a [f32],
    abc: [&'a [f32]; 3],
    u_prev: &'a mut [f32],
    memory: Option<(&'a [Coefficients], &'a mut [f32], &'a mut [f32])>,
}

/// The sweep over one task, one variant per instruction set.
type TaskSweep = unsafe fn(Task);

/// u_{n+1} = a u_n - b u_{n-1} - c f per dof (f = f_int - f_ext), written over `u_prev`
/// (u_{n-1}); `abc` the per-dof coefficients; with band-limited damping the `memory` pass
/// in the same sweep over the dofs (it reads u_n and u_{n+1} while they are in cache).
/// The hex8 and the spectral solver's update.
pub(crate) fn central_difference(
    u: &[f32],
    u_prev: &mut [f32],
    f: &[f32],
    abc: [&[f32]; 3],
    memory: Option<&mut DampingMemory>,
) {
    let sweep = select_sweep();
    // One task: its slices of the inputs beside its u_{n-1} and memory.
    let run = |ti: usize, u_prev: &mut [f32], memory| {
        let r = ti * DOFS_PER_TASK..ti * DOFS_PER_TASK + u_prev.len();
        let task = Task {
            u: &u[r.clone()],
            f: &f[r.clone()],
            abc: abc.map(|x| &x[r.clone()]),
            u_prev,
            memory,
        };
        // SAFETY: the sweep matches the CPU's features.
        unsafe { sweep(task) }
    };
    match memory {
        None => u_prev
            .par_chunks_mut(DOFS_PER_TASK)
            .enumerate()
            .for_each(|(ti, u_prev)| run(ti, u_prev, None)),
        Some(m) => {
            let (coefficients, z, lagged) = m.parts();
            let l = coefficients.len();
            u_prev
                .par_chunks_mut(DOFS_PER_TASK)
                .zip(lagged.par_chunks_mut(DOFS_PER_TASK))
                .zip(z.par_chunks_mut(DOFS_PER_TASK * l))
                .enumerate()
                .for_each(|(ti, ((u_prev, lagged), z))| {
                    run(ti, u_prev, Some((coefficients, lagged, z)))
                });
        }
    }
}

/// The fastest sweep variant this CPU runs.
fn select_sweep() -> TaskSweep {
    match Isa::detect() {
        Isa::Portable => sweep_portable,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2Fma => sweep_avx2,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => sweep_avx512,
    }
}

/// # Safety
/// None beyond the type's.
unsafe fn sweep_portable(task: Task) {
    sweep_body(task)
}

/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn sweep_avx2(task: Task) {
    sweep_body(task)
}

/// # Safety
/// The CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn sweep_avx512(task: Task) {
    sweep_body(task)
}

/// The update, then the memory pass, tile by tile. The memory pass is the per-dof
/// `z_l <- e_l z_l + g_l (u_{n+1} - u_n)`, `q = u_{n+1} - sum_l z_l` (module
/// `damping_memory`), summed in the same order, loop by loop: the sum accumulates in `q`.
#[inline(always)]
fn sweep_body(task: Task) {
    let Task {
        u,
        f,
        abc: [a, b, c],
        u_prev,
        mut memory,
    } = task;
    let n = u.len();
    for start in (0..n).step_by(TILE) {
        let r = start..(start + TILE).min(n);
        let next = &mut u_prev[r.clone()];
        let inputs = u[r.clone()]
            .iter()
            .zip(&f[r.clone()])
            .zip(a[r.clone()].iter().zip(&b[r.clone()]).zip(&c[r.clone()]));
        for (p, ((&un, &net), ((&a, &b), &c))) in next.iter_mut().zip(inputs) {
            *p = flushed(a * un - b * *p - c * net);
        }
        let Some((coefficients, lagged, z)) = memory.as_mut() else {
            continue;
        };
        let (now, q) = (&u[r.clone()], &mut lagged[r.clone()]);
        for (l, k) in coefficients.iter().enumerate() {
            let z = &mut z[l * n + r.start..l * n + r.end];
            for (((z, q), &p), &un) in z.iter_mut().zip(q.iter_mut()).zip(&*next).zip(now) {
                *z = flushed(k.decay * *z + k.gain * (p - un));
                *q = if l == 0 { *z } else { *q + *z };
            }
        }
        for (q, &p) in q.iter_mut().zip(&*next) {
            *q = p - *q;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::soil::damping::{Band, Mechanisms, steady_memory};

    /// Over several tasks and a short last one, the tiled sweep gives, bit for bit, the
    /// per-dof update and memory pass in the order `soil::damping` states them (z dof-major,
    /// summed mechanism by mechanism): the blocked layout of the states and the tiles change
    /// nothing but the order of the loops.
    #[test]
    fn tiled_sweep_is_the_per_dof_update() {
        let n = 2 * DOFS_PER_TASK + 3 * TILE + 77;
        let value = |i: usize, p: usize, s: f32| ((i * p % 1009) as f32 / 504.5 - 1.0) * s;
        let u: Vec<f32> = (0..n).map(|i| value(i, 37, 1e-3)).collect();
        let u_prev: Vec<f32> = (0..n).map(|i| value(i, 53, 1e-3)).collect();
        let f: Vec<f32> = (0..n).map(|i| value(i, 71, 1e2)).collect();
        let abc: [Vec<f32>; 3] = [
            (0..n).map(|i| 2.0 - value(i, 11, 1e-3).abs()).collect(),
            (0..n).map(|i| 1.0 - value(i, 13, 1e-3).abs()).collect(),
            (0..n).map(|i| 1e-9 * (1.0 + value(i, 17, 0.5))).collect(),
        ];
        let mechanisms = Mechanisms {
            rates: vec![60.0, 700.0, 5000.0],
            weights: vec![0.3, 0.5, 0.9],
            band: Band::up_to(80.0),
            dt: 2e-4,
            max_error: 0.0,
        };
        let mut memory = DampingMemory::new(&mechanisms, n);
        memory.start_from(&u, &u_prev);
        let mut next = u_prev.clone();
        central_difference(
            &u,
            &mut next,
            &f,
            abc.each_ref().map(|x| x.as_slice()),
            Some(&mut memory),
        );

        let weights: Vec<f32> = mechanisms.weights.iter().map(|&c| c as f32).collect();
        let (mut z, _) = steady_memory(&weights, &u, &u_prev);
        let coefficients = mechanisms.coefficients();
        let l = coefficients.len();
        let (_, states, lagged) = memory.parts();
        for i in 0..n {
            let p = flushed(abc[0][i] * u[i] - abc[1][i] * u_prev[i] - abc[2][i] * f[i]);
            assert_eq!(next[i], p, "u_(n+1) at dof {i}");
            let mut sum = 0.0;
            for (m, k) in coefficients.iter().enumerate() {
                let zm = &mut z[i * l + m];
                *zm = flushed(k.decay * *zm + k.gain * (p - u[i]));
                sum += *zm;
            }
            assert_eq!(lagged[i], p - sum, "lagged displacement at dof {i}");
            let (task, k) = (i / DOFS_PER_TASK, i % DOFS_PER_TASK);
            let len = DOFS_PER_TASK.min(n - task * DOFS_PER_TASK);
            for m in 0..l {
                let blocked = states[task * DOFS_PER_TASK * l + m * len + k];
                assert_eq!(blocked, z[i * l + m], "state {m} at dof {i}");
            }
        }
    }
}
