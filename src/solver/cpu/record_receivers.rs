//! Pass `record_receivers` (twin of `shaders/record_receivers.wgsl`).

use super::CpuSolver;

impl CpuSolver<'_> {
    /// Pass 4: receiver velocities (u_{n+1} - u_n)/dt, stored for this step.
    pub fn record_receivers(&mut self) {
        let inv_dt = (1.0 / self.model.dt) as f32;
        let nr = self.receivers.len();
        for (r, rec) in self.receivers.iter().enumerate() {
            let nodes = self.model.connectivity[rec.element as usize];
            let mut v = [0.0f32; 3];
            for (a, &node) in nodes.iter().enumerate() {
                let vn = self.node_velocity(node as usize, inv_dt);
                for c in 0..3 {
                    v[c] += rec.weights[a] * vn[c];
                }
            }
            self.traces[self.step * nr + r] = v;
        }
    }
}
