//! The native CPU backend (rayon): one file per pass, the twin of the WGSL pass of the same
//! name. Deterministic: within a cell colour no two elements share a node (see
//! `schedule`), so the scatter of each colour has no conflicts and every node sums its
//! element contributions in the same order whatever the thread count. Nothing is allocated
//! inside the time loop.

mod accumulate_ppv;
mod apply_loads;
mod damping_memory;
mod flush;
mod internal_forces;
mod record_receivers;
mod schedule;
mod spectral_forces;
mod update;

pub(crate) use damping_memory::{DampingMemory, lagged};
pub use spectral_forces::apply_stiffness as apply_spectral_stiffness;
pub(crate) use spectral_forces::internal_forces as spectral_internal_forces;
pub(crate) use update::central_difference;

use crate::observe::Progress;

use internal_forces::{BlockKernel, select_kernel};
pub use schedule::LANES;
use schedule::{Block, Schedule};

use crate::soil::loads::LoadSet;
use crate::soil::model::{ElementStiffness, SoilModel};
use crate::soil::receivers::Receiver;
use crate::solver::stepper::{BackendError, PassByPass, Stepper};
use crate::solver::{PassOutputs, RunOutput, SolverError, blown_up, check_histories};

/// Steps between checks for a non-finite or exploding solution.
const CHECK_EVERY: usize = 64;
/// Dofs per rayon task of the update's sweep (and so the blocks of the damping memory's
/// states).
const DOFS_PER_TASK: usize = 16 * 1024;

/// The instruction sets the passes have a compiled variant for; each pass picks its
/// variant from [`Isa::detect`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Isa {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2Fma,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Isa {
    /// The widest this CPU runs (AVX-512F implies AVX2 and FMA).
    fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                return Isa::Avx2Fma;
            }
        }
        Isa::Portable
    }
}

/// The state and passes of a CPU run.
pub struct CpuSolver<'a> {
    model: &'a SoilModel,
    loads: &'a LoadSet,
    receivers: &'a [Receiver],
    schedule: Schedule,
    kernel: BlockKernel,
    /// u_n, component-major.
    u: Vec<f32>,
    /// u_{n-1}.
    u_prev: Vec<f32>,
    /// f_int - f_ext: the loads are subtracted in place (no dense f_ext array).
    f_int: Vec<f32>,
    /// The band-limited damping's states; None: the kernels difference against u_{n-1}.
    memory: Option<DampingMemory>,
    step: usize,
    n_steps: usize,
    traces: Vec<[f32; 3]>,
    ppv: Vec<f32>,
}

impl<'a> CpuSolver<'a> {
    /// Prepares a run of `n_steps` steps from rest; `loads` must be resampled at `model.dt`.
    pub fn new(
        model: &'a SoilModel,
        loads: &'a LoadSet,
        receivers: &'a [Receiver],
        n_steps: usize,
    ) -> Result<Self, SolverError> {
        check_histories(loads, n_steps)?;
        let n3 = 3 * model.n_nodes;
        Ok(CpuSolver {
            model,
            loads,
            receivers,
            schedule: Schedule::of(model),
            kernel: select_kernel(),
            u: vec![0.0; n3],
            u_prev: vec![0.0; n3],
            f_int: vec![0.0; n3],
            memory: model
                .beta_form
                .mechanisms
                .as_ref()
                .map(|m| DampingMemory::new(m, n3)),
            step: 0,
            n_steps,
            traces: vec![[0.0; 3]; n_steps * receivers.len()],
            ppv: vec![0.0; model.surface_nodes.len()],
        })
    }

    /// Sets u_n and u_{n-1} (component-major), e.g. for free-vibration checks.
    pub fn set_state(&mut self, u: &[f32], u_prev: &[f32]) {
        self.u.copy_from_slice(u);
        self.u_prev.copy_from_slice(u_prev);
        if let Some(m) = &mut self.memory {
            m.start_from(u, u_prev);
        }
    }

    /// u_n (component-major).
    pub fn displacement(&self) -> &[f32] {
        &self.u
    }

    /// u_{n-1} (component-major).
    pub fn previous_displacement(&self) -> &[f32] {
        &self.u_prev
    }

    /// Steps done so far.
    pub fn steps_done(&self) -> usize {
        self.step
    }

    /// Velocity (u_{n+1} - u_n)/dt of `node` after the update (the shared piece of the two
    /// recording passes, as `shaders/node_velocity.wgsl` is on the GPU).
    fn node_velocity(&self, node: usize, inv_dt: f32) -> [f32; 3] {
        let n = self.model.n_nodes;
        [0, 1, 2].map(|c| (self.u[c * n + node] - self.u_prev[c * n + node]) * inv_dt)
    }

    /// Bytes per element held by the model and this solver together (all arrays).
    pub fn bytes_per_element(&self) -> f64 {
        let m = self.model;
        let model = std::mem::size_of_val(m.coords.as_slice())
            + std::mem::size_of_val(m.connectivity.as_slice())
            + std::mem::size_of_val(m.element_stiffness.as_slice())
            + std::mem::size_of_val(m.mesh_element.as_slice())
            + m.stiffnesses.len() * std::mem::size_of::<ElementStiffness>()
            + (m.mass.len()
                + m.damping.len()
                + m.boundary_stiffness.len()
                + m.update_a.len()
                + m.update_b.len()
                + m.update_c.len())
                * 4
            + m.surface_nodes.len() * 4
            + m.surface_faces.len() * 8;
        let solver = std::mem::size_of_val(self.schedule.conn.as_slice())
            + self.schedule.blocks.len() * std::mem::size_of::<Block>()
            + (self.u.len() + self.u_prev.len() + self.f_int.len() + self.ppv.len()) * 4
            + self.memory.as_ref().map_or(0, DampingMemory::bytes)
            + self.traces.len() * 12;
        (model + solver) as f64 / m.connectivity.len() as f64
    }

    /// One time step: the five passes.
    pub fn step(&mut self) {
        self.internal_forces();
        self.apply_loads();
        self.update();
        self.record_receivers();
        self.accumulate_ppv();
        self.step += 1;
    }

    /// Runs `steps` more steps (fewer if the run ends first), checking for blow-up every few
    /// steps and at the end.
    pub fn advance(
        &mut self,
        steps: usize,
        progress: Option<&dyn Progress>,
    ) -> Result<(), SolverError> {
        let end = (self.step + steps).min(self.n_steps);
        let every = (self.n_steps / 200).max(1);
        while self.step < end {
            self.step();
            if self.step.is_multiple_of(CHECK_EVERY) {
                self.check()?;
            }
            if let Some(pb) = progress
                && (self.step.is_multiple_of(every) || self.step == self.n_steps)
            {
                pb.set(self.step as u64);
            }
        }
        self.check()
    }

    /// Runs the remaining steps (see [`CpuSolver::advance`]).
    pub fn run(&mut self, progress: Option<&dyn Progress>) -> Result<(), SolverError> {
        self.advance(self.n_steps - self.step, progress)
    }

    fn check(&self) -> Result<(), SolverError> {
        if blown_up(&self.u) || self.ppv.iter().any(|x| !x.is_finite()) {
            return Err(SolverError::unstable(self.step, self.model.dt));
        }
        Ok(())
    }

    /// The recorded traces and PPV map.
    pub fn finish(mut self) -> RunOutput {
        self.traces.truncate(self.step * self.receivers.len());
        RunOutput::new(self.model, self.receivers, self.step, self.traces, self.ppv)
    }
}

impl Stepper for CpuSolver<'_> {
    fn advance(
        &mut self,
        steps: usize,
        progress: Option<&dyn Progress>,
    ) -> Result<(), BackendError> {
        Ok(CpuSolver::advance(self, steps, progress)?)
    }

    fn displacement(&self) -> Result<Vec<f32>, BackendError> {
        Ok(self.u.clone())
    }

    fn set_state(&mut self, u: &[f32], u_prev: &[f32]) -> Result<(), BackendError> {
        CpuSolver::set_state(self, u, u_prev);
        Ok(())
    }

    fn finish(
        mut self: Box<Self>,
        progress: Option<&dyn Progress>,
    ) -> Result<RunOutput, BackendError> {
        self.run(progress)?;
        Ok(CpuSolver::finish(*self))
    }
}

impl PassByPass for CpuSolver<'_> {
    fn step_by_pass(&mut self) -> Result<PassOutputs, BackendError> {
        self.internal_forces();
        let internal_forces = self.f_int.clone();
        self.apply_loads();
        let apply_loads = self.f_int.clone();
        self.update();
        let update = self.u.clone();
        self.record_receivers();
        let nr = self.receivers.len();
        let record_receivers = self.traces[self.step * nr..(self.step + 1) * nr].to_vec();
        self.accumulate_ppv();
        self.step += 1;
        Ok(PassOutputs {
            internal_forces,
            apply_loads,
            update,
            record_receivers,
            accumulate_ppv: self.ppv.clone(),
        })
    }
}

/// Runs `n_steps` steps from rest on the CPU and returns traces and PPV map.
pub fn run(
    model: &SoilModel,
    loads: &LoadSet,
    receivers: &[Receiver],
    n_steps: usize,
    progress: Option<&dyn Progress>,
) -> Result<RunOutput, SolverError> {
    let mut s = CpuSolver::new(model, loads, receivers, n_steps)?;
    s.run(progress)?;
    Ok(s.finish())
}
