//! Pass `apply_loads` (twin of `shaders/apply_loads.wgsl`).

use super::CpuSolver;

impl CpuSolver<'_> {
    /// Pass 2: the load entries at history sample `step`, subtracted from f_int in place
    /// (the update needs only f_ext - f_int, so no dense f_ext array is kept).
    pub fn apply_loads(&mut self) {
        for e in &self.loads.entries {
            self.f_int[e.dof as usize] -=
                e.weight * self.loads.histories[e.load as usize][self.step];
        }
    }
}
