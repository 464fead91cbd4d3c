//! Lamb's problem, the accuracy case of the soil stage (`tests/lamb.rs`, `railvib bench
//! --lamb`): a vertical Ricker point force on a homogeneous half-space (Poisson 0.25),
//! vertical surface velocity at three distances against the Pekeris closed form, on a
//! quarter model (symmetry planes x = 0 and y = 0) with dashpots.

use std::time::Instant;

use crate::soil::element::StiffnessRule;
use crate::soil::loads::{LoadSet, TimeFunction};
use crate::soil::material::Material;
use crate::soil::mesh::Mesh;
use crate::soil::mesh::structured::{Layer, MeshSpec, generate};
use crate::soil::model::{ModelOptions, SoilModel};
use crate::soil::receivers::SurfaceLocator;
use crate::soil::spectral::{SpectralModel, SpectralOptions};
use crate::solver::backend::Backend;
use crate::solver::cpu::apply_spectral_stiffness;
use crate::solver::spectral::{self, SpectralReceiver};
use crate::solver::{Traces, cpu};

const CS: f64 = 100.0;
const RHO: f64 = 2000.0;
const F0: f64 = 8.0;
const T0: f64 = 1.5 / F0;
/// Total force of the full (unsymmetric) problem (N).
const P: f64 = 1.0e6;
/// Receiver distances from the load (m).
pub const DISTANCES: [f64; 3] = [4.0, 6.0, 8.0];
/// Shortest S wavelength of the load: c_s / (2.5 f0) (the Ricker spectrum is negligible
/// above 2.5 f0) (m).
pub const SHORTEST_WAVELENGTH: f64 = CS / (2.5 * F0);

/// Pekeris (1955) vertical surface displacement for a step point load P H(t), nu = 1/4, in
/// units of P / (pi mu r), as a function of tau = c_s t / r; positive along the load.
/// The pieces join continuously at tau = 1/sqrt 3 and tau = 1, and tend to the static
/// Boussinesq value (1 - nu)/2 = 3/8.
pub mod pekeris {
    /// The P wave's arrival, tau = c_s / c_p = 1/sqrt 3.
    pub const TAU_P: f64 = 0.577_350_269_189_625_8;
    /// The Rayleigh wave's arrival, tau = c_s / c_R = sqrt(3 + sqrt 3) / 2.
    pub fn gamma() -> f64 {
        0.5 * (3.0 + 3f64.sqrt()).sqrt()
    }
    /// Regular part on (1/sqrt 3, 1) (singular term excluded: it vanishes here).
    pub fn g1(t: f64) -> f64 {
        let s3 = 3f64.sqrt();
        let t2 = t * t;
        (6.0 - s3 / (t2 - 0.25).sqrt() - (3.0 * s3 + 5.0).sqrt() / (0.75 + 0.25 * s3 - t2).sqrt()
            + (3.0 * s3 - 5.0).sqrt() / (t2 - 0.75 + 0.25 * s3).sqrt())
            / 32.0
    }
    /// Coefficient A of the Rayleigh singularity -A/sqrt(gamma^2 - tau^2) on (1, gamma).
    pub fn a2() -> f64 {
        (3.0 * 3f64.sqrt() + 5.0).sqrt() / 16.0
    }
}

/// Ricker derivatives f'(t), f''(t) of (1 - 2a) exp(-a), a = (pi f0 (t - t0))^2.
fn ricker_d1(t: f64) -> f64 {
    let b = (std::f64::consts::PI * F0).powi(2);
    let s = t - T0;
    (-6.0 * b * s + 4.0 * b * b * s.powi(3)) * (-b * s * s).exp()
}
fn ricker_d2(t: f64) -> f64 {
    let b = (std::f64::consts::PI * F0).powi(2);
    let s = t - T0;
    (-6.0 * b + 24.0 * b * b * s * s - 8.0 * b.powi(3) * s.powi(4)) * (-b * s * s).exp()
}

fn simpson(n: usize, a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// Exact upward surface velocity at distance r for the downward force P f(t):
/// v = -(P / (pi mu r)) [T int G(tau) f''(t - tau T) dtau], the tail tau > gamma (G = 3/8)
/// integrated in closed form and the Rayleigh singularity removed by tau = gamma - u^2.
pub fn exact_velocity(r: f64, t: f64) -> f64 {
    let mu = RHO * CS * CS;
    let tt = r / CS;
    let g = pekeris::gamma();
    let n = 4000;
    let i1 = simpson(n, pekeris::TAU_P, 1.0, |tau| {
        pekeris::g1(tau) * ricker_d2(t - tau * tt)
    });
    let regular = simpson(n, 1.0, g, |tau| 6.0 / 16.0 * ricker_d2(t - tau * tt));
    // int_1^gamma f''(t - tau T) / sqrt(gamma^2 - tau^2) dtau with tau = gamma - u^2.
    let umax = (g - 1.0).sqrt();
    let singular = simpson(n, 0.0, umax, |u| {
        let tau = g - u * u;
        2.0 * ricker_d2(t - tau * tt) / (g + tau).sqrt()
    });
    let w_rate = tt * (i1 + regular - pekeris::a2() * singular) + 3.0 / 8.0 * ricker_d1(t - g * tt);
    -P / (std::f64::consts::PI * mu * r) * w_rate
}

/// One Lamb run: its size, cost and normalised L2 errors.
#[derive(Debug, Clone, PartialEq)]
pub struct LambRun {
    /// Element size in the region of interest (m).
    pub h: f64,
    /// Elements of the model.
    pub elements: usize,
    /// Nodes (hex8) or GLL points (spectral): a third of the unknowns.
    pub points: usize,
    /// Time steps run.
    pub steps: usize,
    /// Normalised L2 error of the vertical velocity at each of [`DISTANCES`].
    pub errors: [f64; 3],
    /// Wall time of the time loop (s).
    pub seconds: f64,
    /// Wall time of what the run needs before its loop (s): the mesh, the model with its
    /// stable step, the receivers and the loads (on a GPU also the upload and the shader
    /// build). With `seconds`, a whole run but for writing its results.
    pub setup_seconds: f64,
}

impl LambRun {
    /// The largest of the three errors.
    pub fn worst(&self) -> f64 {
        self.errors.iter().copied().fold(0.0, f64::max)
    }
}

/// The half-space's material.
fn material() -> Material {
    Material::from_wave_speed("soil", CS, 0.25, RHO)
}

/// Width of the graded margin between the region of interest and the dashpots (m).
pub const MARGIN: f64 = 10.0;

/// The quarter model's mesh: element size `h` (graded to 2h over a margin of `absorbing`
/// beyond the 10 m x 10 m x 6 m region of interest).
fn mesh(h: f64, absorbing: f64) -> Result<Mesh, Box<dyn std::error::Error + Send + Sync>> {
    let roi = 10.0;
    let spec = MeshSpec {
        half_model: true,
        x_symmetry: true,
        length: roi + absorbing,
        width: roi + absorbing,
        depth: 6.0 + absorbing,
        element_size: h,
        max_element_size: Some(2.0 * h),
        grading: 1.1,
        roi_length: Some(roi),
        roi_width: Some(roi),
        roi_depth: Some(6.0),
        elements_per_wavelength: 10.0,
        frequency_max: None,
    };
    Ok(generate(&spec, &[Layer::homogeneous("soil")], None)?)
}

/// Receiver positions on the surface, at [`DISTANCES`] along azimuth 20 degrees.
fn receiver_positions() -> [[f64; 3]; 3] {
    let theta = 20f64.to_radians();
    DISTANCES.map(|r| [r * theta.cos(), r * theta.sin(), 0.0])
}

/// The load on the quarter model: a quarter of the force, downward, Ricker in time.
fn load() -> ([f64; 3], TimeFunction) {
    (
        [0.0, 0.0, -0.25 * P],
        TimeFunction::Ricker {
            f0: F0,
            t0: T0,
            amplitude: 1.0,
        },
    )
}

/// Steps to the end of the window (the Rayleigh wave past the farthest receiver) at `dt`.
fn steps(dt: f64) -> usize {
    let t_end = T0 + pekeris::gamma() * DISTANCES[2] / CS + 1.2 / F0;
    (t_end / dt).ceil() as usize
}

/// Normalised L2 error of the vertical velocity of each receiver's trace against Pekeris.
fn errors(traces: &Traces) -> [f64; 3] {
    std::array::from_fn(|i| {
        let r = DISTANCES[i];
        let fe = traces.component(i, 2);
        let ex: Vec<f64> = traces.time.iter().map(|&t| exact_velocity(r, t)).collect();
        let num: f64 = fe.iter().zip(&ex).map(|(a, b)| (a - b).powi(2)).sum();
        let den: f64 = ex.iter().map(|b| b * b).sum();
        (num / den).sqrt()
    })
}

/// Runs Lamb's problem with element size `h` and the stiffness `rule`, hex8 on the CPU.
pub fn run(
    h: f64,
    rule: StiffnessRule,
) -> Result<LambRun, Box<dyn std::error::Error + Send + Sync>> {
    let setup = Instant::now();
    let mesh = mesh(h, MARGIN)?;
    let opts = ModelOptions {
        dashpots: true,
        // Dashpots only: the Rayleigh wave reaches about one wavelength (11 m at f0) deep, so
        // damping layers below the 6 m region of interest would attenuate the signal itself
        // (tests/absorbing.rs measures the layers).
        absorbing: None,
        dt: None,
        safety: 0.9,
        stiffness_rule: rule,
        // The pulse has no static part: the pinned errors are those of the dashpots alone.
        spring_source: None,
        // The half-space is elastic (beta = 0).
        band_limited: None,
    };
    let model = SoilModel::assemble(&mesh, &[material()], &opts)?;
    let surface = SurfaceLocator::new(&model);
    let receivers = receiver_positions()
        .iter()
        .zip(DISTANCES)
        .map(|(x, r)| surface.locate(&format!("r{r}"), x[0], x[1]))
        .collect::<Result<Vec<_>, _>>()?;
    let mut loads = LoadSet::default();
    let (force, function) = load();
    loads.add_point(&model, [0.0, 0.0, 0.0], force, function, "load")?;
    let n_steps = steps(model.dt);
    loads.resample(model.dt, n_steps);
    let setup_seconds = setup.elapsed().as_secs_f64();
    let start = Instant::now();
    let out = cpu::run(&model, &loads, &receivers, n_steps, None)?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(LambRun {
        h,
        elements: model.connectivity.len(),
        points: model.n_nodes,
        steps: n_steps,
        errors: errors(&out.traces),
        seconds,
        setup_seconds,
    })
}

/// Runs the same case (mesh of element size `h`, receivers, load, window, error measure)
/// on spectral elements of order `order` on the CPU, with dashpots by GLL face quadrature.
pub fn run_spectral(
    h: f64,
    order: usize,
) -> Result<LambRun, Box<dyn std::error::Error + Send + Sync>> {
    run_spectral_with_margin(h, order, MARGIN, &Backend::Cpu)
}

/// [`run_spectral`] with a margin of `margin` (m) in place of [`MARGIN`] between the region
/// of interest and the dashpots (how much of the error the boundary's reflections make), on
/// `backend`.
pub fn run_spectral_with_margin(
    h: f64,
    order: usize,
    margin: f64,
    backend: &Backend,
) -> Result<LambRun, Box<dyn std::error::Error + Send + Sync>> {
    let setup = Instant::now();
    let mesh = mesh(h, margin)?;
    let opts = SpectralOptions {
        order,
        ..SpectralOptions::default()
    };
    let model = SpectralModel::assemble(&mesh, &[material()], &opts, apply_spectral_stiffness)?;
    let receivers = receiver_positions()
        .iter()
        .zip(DISTANCES)
        .map(|(&x, r)| SpectralReceiver::at(&model, &format!("r{r}"), x))
        .collect::<Result<Vec<_>, _>>()?;
    let (force, function) = load();
    let mut loads = LoadSet::default();
    let source = spectral::nearest_point(&model, [0.0; 3]);
    loads.add_nodal(model.n_points, &[(source, 1.0)], force, function);
    let n_steps = steps(model.dt);
    loads.resample(model.dt, n_steps);
    // The GPU's upload and shader build are not the time loop.
    let run = backend.spectral_stepper(&model, &loads, &receivers, &[], n_steps)?;
    let setup_seconds = setup.elapsed().as_secs_f64();
    let start = Instant::now();
    let traces = run.finish(None)?.traces;
    let seconds = start.elapsed().as_secs_f64();
    Ok(LambRun {
        h,
        elements: mesh.elements.len(),
        points: model.n_points,
        steps: n_steps,
        errors: errors(&traces),
        seconds,
        setup_seconds,
    })
}
