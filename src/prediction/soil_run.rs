//! One soil run on either backend, advanced in segments so that surface fields can be read
//! at chosen steps (the only readbacks inside the time loop besides the backends' own
//! chunked receiver records).

use indicatif::ProgressBar;

use super::fields::FramePlan;
use crate::soil::loads::LoadSet;
use crate::soil::model::SoilModel;
use crate::soil::receivers::Receiver;
use crate::solver::RunOutput;
use crate::solver::backend::{Backend, BackendError};

/// The velocity field at one step n: (u_n - u_{n-1}) / dt.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldFrame {
    pub step: usize,
    /// Time of the velocity sample (s): (n - 1/2) dt.
    pub time: f64,
    /// [vx, vy, vz] per surface node, `model.surface_nodes` order (m/s).
    pub surface: Vec<[f32; 3]>,
    /// [vx, vy, vz] per model node, at the volume steps only (m/s).
    pub volume: Option<Vec<[f32; 3]>>,
}

/// A run with frames captured at the requested steps.
pub struct FramedRun {
    pub output: RunOutput,
    pub frames: Vec<FieldFrame>,
}

/// Runs `n_steps` steps of `model` from rest on `backend`, reading the velocity
/// (u_n - u_{n-1}) / dt at every step n of `plan`: on the surface, and over the whole volume
/// at its volume steps.
pub fn run_with_frames(
    backend: &Backend,
    model: &SoilModel,
    loads: &LoadSet,
    receivers: &[Receiver],
    n_steps: usize,
    plan: &FramePlan,
    pb: Option<&ProgressBar>,
) -> Result<FramedRun, BackendError> {
    let mut stepper = backend.stepper(model, loads, receivers, n_steps)?;
    let mut done = 0;
    let mut frames = Vec::with_capacity(plan.steps.len());
    for &n in plan.steps.iter().filter(|&&n| n >= 1 && n <= n_steps) {
        stepper.advance(n - 1 - done, pb)?;
        let before = stepper.displacement()?;
        stepper.advance(1, pb)?;
        let after = stepper.displacement()?;
        done = n;
        let nn = model.n_nodes;
        let inv_dt = 1.0 / model.dt as f32;
        let velocity =
            |i: usize| [0, 1, 2].map(|c| (after[c * nn + i] - before[c * nn + i]) * inv_dt);
        frames.push(FieldFrame {
            step: n,
            time: (n as f64 - 0.5) * model.dt,
            surface: model
                .surface_nodes
                .iter()
                .map(|&i| velocity(i as usize))
                .collect(),
            volume: plan
                .volume
                .contains(&n)
                .then(|| (0..nn).map(velocity).collect()),
        });
    }
    Ok(FramedRun {
        output: stepper.finish(pb)?,
        frames,
    })
}
