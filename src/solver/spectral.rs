//! The CPU time loop of the spectral-element model (`soil::spectral`): explicit central
//! differences in the form of the hex8 solver (u_{n+1} = a u_n - b u_{n-1} - c (f_int -
//! f_ext), f_int = K (u_n + beta/dt (u_n - u_{n-1})), the coefficients folding in the
//! diagonal damping), loads as the hex8 solver's [`LoadSet`] on GLL point dofs, receivers
//! interpolated with the element's Lagrange basis. Deterministic: the internal forces sum in
//! colour order (see `soil::spectral::forces`), everything else is per dof. The GPU twin is
//! `solver::gpu::spectral`; [`run_on`] runs either.

use indicatif::ProgressBar;

use crate::soil::element;
use crate::soil::loads::LoadSet;
use crate::soil::spectral::SpectralModel;
use crate::solver::backend::{Backend, BackendError};
use crate::solver::cpu::central_difference;
use crate::solver::{SolverError, Traces, blown_up, check_histories};

/// Steps between checks for a non-finite or exploding solution.
const CHECK_EVERY: usize = 64;

/// The GLL point nearest `x` (the generator's meshes have a vertex where a point source is
/// meant to be); a point force there is `LoadSet::add_nodal` with weight 1.
pub fn nearest_point(model: &SpectralModel, x: [f64; 3]) -> u32 {
    let d2 = |p: &[f64; 3]| (0..3).map(|i| (p[i] - x[i]).powi(2)).sum::<f64>();
    (0..model.n_points)
        .min_by(|&a, &b| d2(&model.mesh.points[a]).total_cmp(&d2(&model.mesh.points[b])))
        .unwrap() as u32
}

/// A receiver: the element holding it and the Lagrange weights of its points there.
#[derive(Debug, Clone)]
pub struct SpectralReceiver {
    pub name: String,
    pub element: u32,
    /// l_i(xi) l_j(eta) l_k(zeta), local order.
    pub weights: Vec<f32>,
}

/// A receiver position outside every element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("receiver '{name}' at {x:?} lies in no element of the mesh")]
pub struct OutsideMesh {
    pub name: String,
    pub x: [f64; 3],
}

impl SpectralReceiver {
    /// The receiver at physical point `x`: the first element whose trilinear map holds it,
    /// the weights from the reference coordinates there.
    pub fn at(model: &SpectralModel, name: &str, x: [f64; 3]) -> Result<Self, OutsideMesh> {
        (0..model.corners.len())
            .find_map(|e| Self::in_element(model, name, e, x))
            .ok_or(OutsideMesh {
                name: name.into(),
                x,
            })
    }

    /// The receiver at `x` in element `e` (None when the element does not hold it).
    pub fn in_element(model: &SpectralModel, name: &str, e: usize, x: [f64; 3]) -> Option<Self> {
        const TOL: f64 = 1e-9;
        let r = element::inverse_map(&model.corners[e], x)?;
        if r.iter().any(|v| v.abs() > 1.0 + TOL) {
            return None;
        }
        Some(SpectralReceiver {
            name: name.into(),
            element: e as u32,
            weights: model
                .mesh
                .gll
                .tensor_weights(r)
                .iter()
                .map(|&w| w as f32)
                .collect(),
        })
    }
}

/// The state of a spectral run.
pub struct SpectralSolver<'a> {
    model: &'a SpectralModel,
    loads: &'a LoadSet,
    /// u_n, component-major.
    u: Vec<f32>,
    /// u_{n-1}.
    u_prev: Vec<f32>,
    /// f_int - f_ext.
    f: Vec<f32>,
    step: usize,
}

impl<'a> SpectralSolver<'a> {
    /// A solver at rest for up to `n_steps` steps of `loads` (resampled at `model.dt`;
    /// refused when their histories are shorter).
    pub fn new(
        model: &'a SpectralModel,
        loads: &'a LoadSet,
        n_steps: usize,
    ) -> Result<Self, SolverError> {
        check_histories(loads, n_steps)?;
        let n3 = 3 * model.n_points;
        Ok(SpectralSolver {
            model,
            loads,
            u: vec![0.0; n3],
            u_prev: vec![0.0; n3],
            f: vec![0.0; n3],
            step: 0,
        })
    }

    /// Sets u_n and u_{n-1} (component-major).
    pub fn set_state(&mut self, u: &[f32], u_prev: &[f32]) {
        self.u.copy_from_slice(u);
        self.u_prev.copy_from_slice(u_prev);
    }

    /// u_n (component-major).
    pub fn displacement(&self) -> &[f32] {
        &self.u
    }

    /// The internal forces of the current state, K (u_n + beta/dt (u_n - u_{n-1}))
    /// (component-major; what the GPU's first pass leaves in f_int).
    pub fn internal_forces(&self) -> Vec<f32> {
        let mut f = vec![0.0; self.u.len()];
        self.model.internal_forces(&self.u, &self.u_prev, &mut f);
        f
    }

    /// One step with the loads at t_n = n dt.
    pub fn step(&mut self) {
        let m = self.model;
        m.internal_forces(&self.u, &self.u_prev, &mut self.f);
        for e in &self.loads.entries {
            self.f[e.dof as usize] -= e.weight * self.loads.histories[e.load as usize][self.step];
        }
        central_difference(
            &self.u,
            &mut self.u_prev,
            &self.f,
            [&m.update_a, &m.update_b, &m.update_c],
        );
        std::mem::swap(&mut self.u, &mut self.u_prev);
        self.step += 1;
    }

    /// The discrete energy after a step with no external load, staggered in time:
    /// E_{n+1/2} = 1/2 v^T M v + 1/2 u_{n+1}^T K u_n, v = (u_{n+1} - u_n) / dt (K with the
    /// boundary springs; f holds K u_n only without damping: call it on undamped models).
    /// For undamped central differences it is exactly conserved (it equals
    /// 1/2 v^T (M - dt^2 K / 4) v + 1/2 ubar^T K ubar, ubar the mid-step mean, positive
    /// below the stability limit), so its drift measures round-off alone.
    pub fn staggered_energy(&self) -> f64 {
        let m = self.model;
        let n = m.n_points;
        let mut e = 0.0;
        for i in 0..3 * n {
            let v = (self.u[i] as f64 - self.u_prev[i] as f64) / m.dt;
            // f = K u_n: the boundary springs' k u_n beside it.
            let ku = self.f[i] as f64 + m.boundary_stiffness[i] * self.u_prev[i] as f64;
            e += 0.5 * m.mass[i % n] * v * v + 0.5 * self.u[i] as f64 * ku;
        }
        e
    }

    /// Velocity (u_{n+1} - u_n) / dt at a receiver after the step.
    fn velocity(&self, r: &SpectralReceiver) -> [f32; 3] {
        let m = self.model;
        let n = m.n_points;
        let inv_dt = (1.0 / m.dt) as f32;
        let mut v = [0.0f32; 3];
        for (w, &p) in r.weights.iter().zip(m.mesh.element(r.element as usize)) {
            for (c, vc) in v.iter_mut().enumerate() {
                let i = c * n + p as usize;
                *vc += w * (self.u[i] - self.u_prev[i]) * inv_dt;
            }
        }
        v
    }
}

/// Runs `n_steps` steps from rest and returns the receivers' velocity traces (at
/// (n + 1/2) dt, as the hex8 solver records them).
pub fn run(
    model: &SpectralModel,
    loads: &LoadSet,
    receivers: &[SpectralReceiver],
    n_steps: usize,
    progress: Option<&ProgressBar>,
) -> Result<Traces, SolverError> {
    let mut s = SpectralSolver::new(model, loads, n_steps)?;
    let mut data = Vec::with_capacity(n_steps * receivers.len());
    for step in 0..n_steps {
        s.step();
        data.extend(receivers.iter().map(|r| s.velocity(r)));
        let check = (step + 1).is_multiple_of(CHECK_EVERY) || step + 1 == n_steps;
        if check {
            if blown_up(&s.u) {
                return Err(SolverError::unstable(step + 1, model.dt));
            }
            if let Some(pb) = progress {
                pb.set_position(step as u64 + 1);
            }
        }
    }
    Ok(traces(model, receivers, n_steps, data))
}

/// [`run`] on `backend`: the CPU loop above or the WGSL passes of `solver::gpu::spectral`.
pub fn run_on(
    backend: &Backend,
    model: &SpectralModel,
    loads: &LoadSet,
    receivers: &[SpectralReceiver],
    n_steps: usize,
    progress: Option<&ProgressBar>,
) -> Result<Traces, BackendError> {
    Prepared::on(backend, model, loads, receivers, n_steps)?.run(progress)
}

/// A run set up on its backend (on the GPU: the model uploaded and the shaders built), so
/// that timing [`Prepared::run`] times the steps alone.
pub enum Prepared<'a> {
    Cpu {
        model: &'a SpectralModel,
        loads: &'a LoadSet,
        receivers: &'a [SpectralReceiver],
        n_steps: usize,
    },
    Gpu(Box<crate::solver::gpu::spectral::SpectralGpuSolver<'a>>),
}

impl<'a> Prepared<'a> {
    /// Sets up `n_steps` steps of `model` on `backend`.
    pub fn on(
        backend: &'a Backend,
        model: &'a SpectralModel,
        loads: &'a LoadSet,
        receivers: &'a [SpectralReceiver],
        n_steps: usize,
    ) -> Result<Self, BackendError> {
        Ok(match backend {
            Backend::Cpu => Prepared::Cpu {
                model,
                loads,
                receivers,
                n_steps,
            },
            Backend::Gpu(device) => Prepared::Gpu(Box::new(
                crate::solver::gpu::spectral::SpectralGpuSolver::new(
                    device, model, loads, receivers, n_steps,
                )?,
            )),
        })
    }

    /// Runs the steps and returns the receivers' traces.
    pub fn run(self, progress: Option<&ProgressBar>) -> Result<Traces, BackendError> {
        Ok(match self {
            Prepared::Cpu {
                model,
                loads,
                receivers,
                n_steps,
            } => run(model, loads, receivers, n_steps, progress)?,
            Prepared::Gpu(solver) => solver.run(progress)?,
        })
    }
}

/// The traces of a run from its step-major record.
pub(crate) fn traces(
    model: &SpectralModel,
    receivers: &[SpectralReceiver],
    n_steps: usize,
    data: Vec<[f32; 3]>,
) -> Traces {
    Traces {
        names: receivers.iter().map(|r| r.name.clone()).collect(),
        time: (0..n_steps).map(|s| (s as f64 + 0.5) * model.dt).collect(),
        data,
    }
}
