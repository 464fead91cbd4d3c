//! Pass `accumulate_ppv` (twin of `shaders/accumulate_ppv.wgsl`).

use super::CpuSolver;

impl CpuSolver<'_> {
    /// Pass 5: ppv = max(ppv, |v|) at the surface nodes.
    pub fn accumulate_ppv(&mut self) {
        let inv_dt = (1.0 / self.model.dt) as f32;
        for i in 0..self.ppv.len() {
            let v = self.node_velocity(self.model.surface_nodes[i] as usize, inv_dt);
            self.ppv[i] = self.ppv[i].max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
        }
    }
}
