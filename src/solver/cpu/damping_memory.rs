//! Pass `damping_memory` (twin of `shaders/damping_memory.wgsl`), band-limited damping only:
//! after the update, each mechanism's memory state z_l = dt c_l s_l follows the step's
//! velocity exactly for a velocity constant over the step, z_l <- e_l z_l + g_l (u_{n+1} -
//! u_n), and the lagged displacement q = u_{n+1} - sum_l z_l is written, which the next
//! step's element kernels difference against in place of u_n (`soil::damping`). Shared by
//! the hex8 and the spectral solver; on the CPU the pass runs inside the update's sweep over
//! the dofs (the update's `central_difference`), where u_n and u_{n+1} are at hand; this
//! module holds its states.

use super::DOFS_PER_TASK;
use crate::soil::damping::{Coefficients, Mechanisms, steady_memory};

/// The memory states of a run with band-limited damping.
pub(crate) struct DampingMemory {
    coefficients: Vec<Coefficients>,
    /// c_l, for a state set from a displacement pair.
    weights: Vec<f32>,
    /// z, by the update's tasks of [`DOFS_PER_TASK`] dofs and within a task by mechanism:
    /// `z[task_start * L + l * task_len + k]` for dof `task_start + k`, so that the update's
    /// sweep reads each mechanism's states as one vector of dofs.
    z: Vec<f32>,
    /// q = u - sum_l z_l per dof, component-major.
    lagged: Vec<f32>,
}

impl DampingMemory {
    /// The memory of `dofs` dofs at rest for `mechanisms`.
    pub fn new(mechanisms: &Mechanisms, dofs: usize) -> Self {
        let coefficients = mechanisms.coefficients();
        DampingMemory {
            weights: mechanisms.weights.iter().map(|&c| c as f32).collect(),
            z: vec![0.0; dofs * coefficients.len()],
            lagged: vec![0.0; dofs],
            coefficients,
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        4 * (self.z.len() + self.lagged.len() + self.weights.len()) + 8 * self.coefficients.len()
    }

    /// The coefficients, the states and the lagged displacement, for the update's sweep.
    pub fn parts(&mut self) -> (&[Coefficients], &mut [f32], &mut [f32]) {
        (&self.coefficients, &mut self.z, &mut self.lagged)
    }

    /// The states of a motion that has kept the velocity (u - u_prev)/dt for long
    /// ([`steady_memory`]), for a state set from outside.
    pub fn start_from(&mut self, u: &[f32], u_prev: &[f32]) {
        let (z, lagged) = steady_memory(&self.weights, u, u_prev);
        let l = self.coefficients.len();
        for (start, task) in (0..u.len())
            .step_by(DOFS_PER_TASK)
            .zip(self.z.chunks_mut(DOFS_PER_TASK * l))
        {
            let len = task.len() / l;
            for (k, dof) in z[start * l..(start + len) * l].chunks_exact(l).enumerate() {
                for (m, &zm) in dof.iter().enumerate() {
                    task[m * len + k] = zm;
                }
            }
        }
        self.lagged = lagged;
    }
}

/// What the element kernels difference u_n against: the band-limited damping's lagged
/// displacement where there is a `memory`, else u_{n-1} (`u_prev`).
pub(crate) fn lagged<'a>(memory: Option<&'a DampingMemory>, u_prev: &'a [f32]) -> &'a [f32] {
    memory.map_or(u_prev, |m| &m.lagged)
}
