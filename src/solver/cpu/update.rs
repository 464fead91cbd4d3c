//! Pass `update` (twin of `shaders/update.wgsl`).

use rayon::prelude::*;

use super::CpuSolver;

/// Dofs per rayon task.
const DOFS_PER_TASK: usize = 16 * 1024;
/// Displacements below this (m) are set to zero: ahead of a wave front the explicit scheme
/// leaves values decaying toward f32 subnormals, whose arithmetic is ~100x slower on x86.
const FLUSH: f32 = 1.0e-30;

impl CpuSolver<'_> {
    /// Pass 3: u_{n+1} = a u_n - b u_{n-1} + c (f_ext - f_int), written over u_{n-1}; then the
    /// buffers rotate so `u` holds u_{n+1} and `u_prev` holds u_n.
    pub fn update(&mut self) {
        let m = self.model;
        let (u, fi) = (&self.u, &self.f_int);
        self.u_prev
            .par_chunks_mut(DOFS_PER_TASK)
            .enumerate()
            .for_each(|(ti, up)| {
                let o = ti * DOFS_PER_TASK;
                let r = o..o + up.len();
                let it = up.iter_mut().zip(&u[r.clone()]).zip(&fi[r.clone()]);
                let co = m.update_a[r.clone()]
                    .iter()
                    .zip(&m.update_b[r.clone()])
                    .zip(&m.update_c[r]);
                for (((p, &un), &net), ((&a, &b), &c)) in it.zip(co) {
                    let next = a * un - b * *p - c * net;
                    *p = if next.abs() < FLUSH { 0.0 } else { next };
                }
            });
        std::mem::swap(&mut self.u, &mut self.u_prev);
    }
}
