//! The explicit soil stage: central difference on a [`SoilModel`], one backend per module.
//!
//! One time step is five passes (six with band-limited damping), with the same names on
//! every backend:
//! 1. `internal_forces`: f_int = sum_e K_kind w_e, colour by colour, with
//!    w = u_n + (beta/dt)(u_n - q) (stiffness-proportional damping): q = u_{n-1} for the
//!    explicit form (lagged velocity), the lagged displacement of `damping_memory` for the
//!    band-limited one (`soil::damping`);
//! 2. `apply_loads`: `f_ext[dof]` = sum of `weight * history[load][step]` over the load entries
//!    (the CPU subtracts these from f_int in place instead of keeping a dense f_ext);
//! 3. `update`: u_{n+1} = a u_n - b u_{n-1} + c (f_ext - f_int), then the buffers rotate;
//!    `damping_memory` (band-limited damping only) then advances the memory states and q;
//! 4. `record_receivers`: v = (u_{n+1} - u_n) / dt interpolated with the receiver weights;
//!    this central-difference velocity belongs to t_{n+1/2} = (n + 1/2) dt, the time written
//!    in the traces;
//! 5. `accumulate_ppv`: `ppv[node] = max(ppv[node], |v|)` over the surface nodes.
//!
//! Loads are applied at t_n = n dt (history sample `step`) to advance from u_n to u_{n+1}.
//!
//! Each pass is one file per backend (`cpu/<pass>.rs`, `gpu/passes/<pass>.rs` with its
//! bindings, `shaders/<pass>.wgsl`); both backends run behind one stepping interface,
//! [`backend::Stepper`], and share what a run checks and returns (below).
//!
//! One difference in loop structure, on the CPU only: `internal_forces` walks cache cells
//! coloured by index parity (see `cpu`) instead of the model's fine `colour_ranges`, which
//! are kept for the GPU (one thread per element needs the fine colours; a CPU core needs
//! locality). Both orders are fixed, so each backend is deterministic; they differ from each
//! other only by f32 summation order.

pub mod backend;
pub mod benchmark;
pub mod cpu;
pub mod gpu;
pub mod lamb;
pub mod machine;
pub mod spectral;
pub mod stepper;
pub mod work;

use std::fmt::Write as _;

use rayon::prelude::*;

use crate::soil::loads::LoadSet;
use crate::soil::model::SoilModel;
use crate::soil::receivers::Receiver;

/// Displacement magnitude (m) taken as a blow-up.
const BLOW_UP: f32 = 1.0e3;

/// Whether a displacement field is non-finite or has exploded.
fn blown_up(u: &[f32]) -> bool {
    u.par_iter().any(|x| !x.is_finite() || x.abs() > BLOW_UP)
}

/// Refuses load histories that end before the run does.
fn check_histories(loads: &LoadSet, n_steps: usize) -> Result<(), SolverError> {
    if let Some(h) = loads.histories.iter().find(|h| h.len() < n_steps) {
        return Err(SolverError::Histories {
            have: h.len(),
            need: n_steps,
        });
    }
    if loads.histories.len() < loads.len() {
        return Err(SolverError::Histories {
            have: 0,
            need: n_steps,
        });
    }
    Ok(())
}

/// Receiver velocities of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Traces {
    /// The receivers' names, in record order.
    pub names: Vec<String>,
    /// Time of each recorded sample (s): (n + 1/2) dt.
    pub time: Vec<f64>,
    /// Velocity (m/s), step-major: `data[step * names.len() + receiver] = [vx, vy, vz]`.
    pub data: Vec<[f32; 3]>,
}

impl Traces {
    /// The record of `steps` steps of `dt` (step-major `data`) of the receivers `names`, on
    /// the time axis (n + 1/2) dt of central-difference velocities.
    pub(crate) fn recorded(names: Vec<String>, dt: f64, steps: usize, data: Vec<[f32; 3]>) -> Self {
        Traces {
            names,
            time: (0..steps).map(|s| (s as f64 + 0.5) * dt).collect(),
            data,
        }
    }

    /// The component `c` (0..3) history of receiver `r`.
    pub fn component(&self, r: usize, c: usize) -> Vec<f64> {
        let n = self.names.len();
        (0..self.time.len())
            .map(|s| self.data[s * n + r][c] as f64)
            .collect()
    }

    /// Peak speed of receiver `r` over the record, max |v| (m/s): its vector-form PPV.
    pub fn peak_speed(&self, r: usize) -> f64 {
        let n = self.names.len();
        self.data[r..]
            .iter()
            .step_by(n)
            .map(|v| f64::from(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max)
    }

    /// CSV with header `time_s,<name>.vx,<name>.vy,<name>.vz,...`, velocities in m/s.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("time_s");
        for n in &self.names {
            s.push_str(&format!(",{n}.vx,{n}.vy,{n}.vz"));
        }
        s.push('\n');
        let n = self.names.len();
        let rows = crate::io::csv::rows(self.time.len(), |i, row| {
            write!(row, "{:.9e}", self.time[i]).unwrap();
            for v in &self.data[i * n..(i + 1) * n] {
                write!(row, ",{:.6e},{:.6e},{:.6e}", v[0], v[1], v[2]).unwrap();
            }
            row.push('\n');
        });
        s.extend(rows);
        s
    }
}

/// Peak particle velocity (vector form, max |v|) at the model's surface nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct PpvMap {
    /// Node indices (the model's `surface_nodes`).
    pub nodes: Vec<u32>,
    /// Peak |v| (m/s) per node.
    pub ppv: Vec<f32>,
}

/// The results of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    /// The receivers' velocities.
    pub traces: Traces,
    /// The surface's peak particle velocity.
    pub ppv: PpvMap,
    /// The step run at (s).
    pub dt: f64,
    /// Steps run.
    pub steps: usize,
}

impl RunOutput {
    /// The output of `steps` steps of `model`: receiver velocities `data` (step-major) on the
    /// time axis (n + 1/2) dt, and the PPV map at the surface nodes.
    fn new(
        model: &SoilModel,
        receivers: &[Receiver],
        steps: usize,
        data: Vec<[f32; 3]>,
        ppv: Vec<f32>,
    ) -> Self {
        let names = receivers.iter().map(|r| r.name.clone()).collect();
        RunOutput {
            traces: Traces::recorded(names, model.dt, steps, data),
            ppv: PpvMap {
                nodes: model.surface_nodes.clone(),
                ppv,
            },
            dt: model.dt,
            steps,
        }
    }
}

/// What each pass of one step leaves behind, read right after that pass: the backends are
/// compared pass by pass (`tests/gpu_vs_cpu.rs`), so a disagreement names its pass.
#[derive(Debug, Clone, PartialEq)]
pub struct PassOutputs {
    /// `internal_forces`: f_int, component-major.
    pub internal_forces: Vec<f32>,
    /// `apply_loads`: the net force f_int - f_ext the update takes.
    pub apply_loads: Vec<f32>,
    /// `update`: u_{n+1}.
    pub update: Vec<f32>,
    /// `record_receivers`: this step's velocity of each receiver.
    pub record_receivers: Vec<[f32; 3]>,
    /// `accumulate_ppv`: the PPV map so far.
    pub accumulate_ppv: Vec<f32>,
}

/// A run that had to stop.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// The state became non-finite or grew without bound.
    #[error(
        "the solution became non-finite or exploded at step {step} (t = {time:.6} s): the time step is too large for the mesh or a parameter is invalid"
    )]
    Unstable {
        /// The step it was found at.
        step: usize,
        /// Its time (s).
        time: f64,
    },
    /// Load histories shorter than the run.
    #[error(
        "load histories hold {have} samples but the run needs {need}: call LoadSet::resample(dt, steps)"
    )]
    Histories {
        /// Samples held.
        have: usize,
        /// Samples the run needs.
        need: usize,
    },
}

impl SolverError {
    /// The run blew up at `step` of a run with step `dt`.
    fn unstable(step: usize, dt: f64) -> Self {
        SolverError::Unstable {
            step,
            time: step as f64 * dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Traces;

    #[test]
    fn peak_speed_is_the_largest_vector_magnitude_of_one_receiver() {
        let traces = Traces {
            names: vec!["a".into(), "b".into()],
            time: vec![0.5, 1.5, 2.5],
            data: vec![
                [3.0, 4.0, 0.0],
                [9.0, 0.0, 0.0],
                [0.0, -2.0, 2.0],
                [0.0, 0.0, -1.0],
                [1.0, 2.0, -2.0],
                [0.0, 0.0, 0.0],
            ],
        };
        assert_eq!(traces.peak_speed(0), 5.0);
        assert_eq!(traces.peak_speed(1), 9.0);
    }
}
