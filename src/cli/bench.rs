//! `railvib bench`: element-steps per second of every available backend (the CPU and each
//! adapter wgpu finds) on the benchmark case ([`BenchCase`]) at a few sizes, the CPU's also
//! as FLOP/s and bytes/s against this machine's measured FMA peak and triad bandwidth
//! ([`MachineLimits`]); with `--scenario`, the same on the model a scenario's run steps
//! longest ([`SteppedModel`]); with
//! `--dispersion` or `--lamb`, the accuracy of the stiffness rules instead
//! ([`super::accuracy`]).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::bail;
use serde::Serialize;

use crate::prediction::stepped_model::SteppedModel;
use crate::scenario::{
    LONG_RUN_S, MemoryLimit, SoilMethod, duration, hex8_model_bytes, hex8_seconds, in_units,
};
use crate::soil::loads::LoadSet;
use crate::solver::backend::Backend;
use crate::solver::benchmark::BenchCase;
use crate::solver::benchmark::spectral_case;
use crate::solver::gpu::{AdapterRequest, GpuDevice, list_adapters};
use crate::solver::machine::MachineLimits;
use crate::solver::stepper::{BackendError, Stepper};
use crate::solver::work::{StepWork, family};

/// Steps run before timing (pipeline compilation, first-touch of memory).
const WARM_UP_STEPS: usize = 2;

/// Options of `railvib bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Approximate element counts of the meshes, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = [10_000usize, 40_000, 160_000])]
    pub sizes: Vec<usize>,
    /// Timed steps per run.
    #[arg(long, default_value_t = 20)]
    pub steps: usize,
    /// Only the adapter whose name contains this (default: every adapter found).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Skip the GPU adapters.
    #[arg(long)]
    pub cpu_only: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Instead of timing: the plane-wave dispersion of each stiffness rule (Bloch analysis
    /// of the lumped hex8 lattice) and the point position that minimises it.
    #[arg(long)]
    pub dispersion: bool,
    /// Instead of timing: Lamb's problem against Pekeris with each stiffness rule at these
    /// element sizes (m, comma separated), errors and time loop wall times.
    #[arg(long, value_delimiter = ',')]
    pub lamb: Vec<f64>,
    /// Instead of timing: Lamb's problem on spectral elements of each of `--orders` at these
    /// element sizes (m, comma separated), errors and time loop wall times, on the CPU and
    /// on each GPU adapter (as for the timing: `--adapter`, `--cpu-only`).
    #[arg(long, value_delimiter = ',')]
    pub lamb_sem: Vec<f64>,
    /// Spectral orders N timed beside hex8 (2..6; on as many GLL points as hex8 has nodes).
    #[arg(long, value_delimiter = ',', default_values_t = [2usize, 3, 4])]
    pub spectral_orders: Vec<usize>,
    /// Spectral orders N of `--lamb-sem` (2..6).
    #[arg(long, value_delimiter = ',', default_values_t = [4usize])]
    pub orders: Vec<usize>,
    /// Margin (m) between the region of interest and the dashpots in `--lamb-sem` (default
    /// the test case's 10 m): how much of the error the boundary's reflections make.
    #[arg(long)]
    pub margin: Option<f64>,
    /// Instead of the bench's uniform block: the model this scenario's run steps longest
    /// (the near impulse run's quarter model, or each passage's direct model), built as the
    /// run builds it, its element family and order included, and timed `--steps` steps on
    /// each backend, with the run's time at that rate.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["preset", "sizes", "spectral_orders", "dispersion", "lamb", "lamb_sem"])]
    pub scenario: Option<PathBuf>,
    /// As `--scenario`, with a built-in scenario (`railvib init --list`).
    #[arg(long, conflicts_with_all = ["sizes", "spectral_orders", "dispersion", "lamb", "lamb_sem"])]
    pub preset: Option<String>,
    /// The soil-stage method of `--scenario`, as `railvib run --method` (which model is
    /// timed).
    #[arg(long, value_enum)]
    pub method: Option<SoilMethod>,
}

impl BenchArgs {
    /// Whether a scenario's model is timed in place of the bench's block.
    fn of_scenario(&self) -> bool {
        self.scenario.is_some() || self.preset.is_some()
    }
}

/// Refuses a benchmark past the machine's memory or [`LONG_RUN_S`] before anything is
/// built, naming the option: each `--sizes` case (its hex8 model and as many spectral
/// points, run `--steps` steps) and each `--lamb` element size (the 10 x 10 x 6 m region of
/// interest at that size and the steps of its stable step, about h / 2 c_p).
fn check_size(args: &BenchArgs) -> anyhow::Result<()> {
    let threads = rayon::current_num_threads();
    let limit = MemoryLimit::of(None).map_or(f64::INFINITY, MemoryLimit::bytes);
    let steps = (args.steps.max(1) + WARM_UP_STEPS) as f64;
    let sizes = args.sizes.iter().map(|&n| {
        let n = n as f64;
        (format!("--sizes {n}"), n, steps)
    });
    // Lamb's window is about 0.5 s; the quarter model's hex8 step about h / (2 x 187 m/s).
    let lamb = (args.lamb.iter().map(|&h| ("--lamb", h)))
        .chain(args.lamb_sem.iter().map(|&h| ("--lamb-sem", h)))
        .map(|(flag, h)| (format!("{flag} {h}"), 600.0 / h.powi(3), 0.5 * 374.0 / h));
    for (option, elements, steps) in sizes.chain(lamb) {
        // The hex8 model and the spectral one of as many points, both in memory.
        let bytes = 2.0 * hex8_model_bytes(elements, elements);
        let seconds =
            hex8_seconds(elements * steps, threads) * (1 + args.spectral_orders.len()) as f64;
        if bytes.is_nan() || bytes > limit {
            bail!(
                "{option}: the benchmark's model would need about {} but only {} are free (90 % of MemAvailable); give a smaller value",
                in_units(bytes),
                in_units(limit)
            );
        }
        if seconds.is_nan() || seconds > LONG_RUN_S {
            bail!(
                "{option} with --steps {}: the benchmark would take about {} on {threads} CPU thread(s), more than {:.0} min; give fewer steps or a smaller case",
                args.steps,
                duration(seconds),
                LONG_RUN_S / 60.0
            );
        }
    }
    Ok(())
}

/// One measurement.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// "hex8" or "spectral N = n".
    pub family: String,
    /// `cpu` or `gpu`.
    pub backend: &'static str,
    /// Adapter name (GPU) or thread count (CPU).
    pub device: String,
    /// Whether the GPU adapter is a software one (Mesa's lavapipe): not a GPU's speed.
    pub software: bool,
    /// Elements of the case's mesh.
    pub elements: usize,
    /// Nodes of the case's mesh.
    pub nodes: usize,
    /// Time steps timed.
    pub steps: usize,
    /// Wall time of those steps (s).
    pub seconds: f64,
    /// Elements times steps per second: the throughput figure.
    pub element_steps_per_second: f64,
    /// Nodes (hex8) or GLL points (spectral elements) times steps per second.
    pub point_steps_per_second: f64,
    /// Against the machine's measured limits (CPU rows: [`MachineLimits`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limits: Option<Fractions>,
    /// `--scenario`: the wall time (s) of the scenario's runs of this model at this rate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run_seconds: Option<f64>,
}

/// A run's arithmetic and memory rates and their fractions of the machine's measured
/// peak FMA rate and triad bandwidth.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Fractions {
    /// Floating-point operations per second, counted from the kernel's work per step.
    pub flops_per_second: f64,
    /// That rate over the machine's measured peak FMA rate.
    pub fraction_of_fma_peak: f64,
    /// Bytes moved per second, counted from the kernel's reads and writes.
    pub bytes_per_second: f64,
    /// That rate over the machine's measured triad bandwidth.
    pub fraction_of_bandwidth: f64,
}

impl Fractions {
    fn of(work: StepWork, steps: usize, seconds: f64, machine: &MachineLimits) -> Self {
        let rate = steps as f64 / seconds;
        Fractions {
            flops_per_second: work.flops * rate,
            fraction_of_fma_peak: work.flops * rate / machine.fma_flops,
            bytes_per_second: work.bytes * rate,
            fraction_of_bandwidth: work.bytes * rate / machine.bandwidth,
        }
    }
}

/// What `--json` prints: the machine's limits, the scenario's model (`--scenario`) and
/// the rows.
#[derive(Debug, Clone, Serialize)]
struct BenchReport {
    machine: MachineLimits,
    #[serde(skip_serializing_if = "Option::is_none")]
    scenario: Option<ScenarioModel>,
    rows: Vec<BenchRow>,
}

/// The model `--scenario` times.
#[derive(Debug, Clone, Serialize)]
struct ScenarioModel {
    /// The scenario's name: its file's stem, or the preset's.
    scenario: String,
    /// The model's part in the scenario's run.
    role: String,
    /// The model, in words.
    model: String,
    /// Steps of one run of it.
    run_steps: usize,
    /// Runs of it (the passages of a direct run).
    runs: usize,
    /// The content key of the near impulse run's responses: its cache entry's name.
    #[serde(skip_serializing_if = "Option::is_none")]
    key: Option<String>,
}

impl ScenarioModel {
    fn describe(&self) -> String {
        let runs = match self.runs {
            1 => String::new(),
            n => format!(", run {n} times"),
        };
        format!(
            "scenario {}: {}{runs}\n  {}",
            self.scenario, self.role, self.model
        )
    }
}

/// `--scenario`: the scenario's longest-stepped model, built as its run builds it, timed on
/// each of `backends`; each row with the run's time at its rate. Refused before anything is
/// built where the scenario's run would not fit in memory.
fn scenario_rows(
    args: &BenchArgs,
    backends: &[Backend],
    machine: &MachineLimits,
    threads: &str,
) -> anyhow::Result<(ScenarioModel, Vec<BenchRow>)> {
    let (scenario, name) =
        super::run::scenario_of(args.scenario.as_deref(), args.preset.as_deref())?;
    let budget = scenario.budget(None)?;
    if let Some(limit) = MemoryLimit::of(None) {
        budget.check(limit)?;
    }
    let timed = args.steps.max(1) + WARM_UP_STEPS;
    let seconds = budget.soil_seconds(timed as f64, rayon::current_num_threads());
    if seconds.is_nan() || seconds > LONG_RUN_S {
        bail!(
            "--steps {}: {timed} steps of the scenario's model would take about {}; give fewer",
            args.steps,
            duration(seconds)
        );
    }
    let model = SteppedModel::of(&scenario, args.method, &budget)?;
    let ground = &model.ground;
    let run_steps = ground.n_steps();
    if run_steps < timed {
        bail!(
            "--steps {}: the scenario's run of this model has only {run_steps} steps; give at most {}",
            args.steps,
            run_steps.saturating_sub(WARM_UP_STEPS)
        );
    }
    let steps = args.steps.max(1);
    let mut rows = time_family(
        &ground.family(),
        (ground.elements(), ground.n_points()),
        ground.work(),
        steps,
        backends,
        machine,
        threads,
        |backend| model.stepper(backend),
    )?;
    for r in &mut rows {
        r.run_seconds = Some((model.runs * run_steps) as f64 * r.seconds / steps as f64);
    }
    let about = ScenarioModel {
        scenario: name,
        role: model.role.clone(),
        model: ground.in_words(),
        run_steps,
        runs: model.runs,
        key: model.key.clone(),
    };
    Ok((about, rows))
}

/// One family's case of `elements` elements and `points` nodes or GLL points timed on each
/// of `backends`, a row each: `start` begins a run of `WARM_UP_STEPS` + `steps` steps on a
/// backend; `steps` are timed after the warm-up until the state is read back (the GPU's
/// steps are done then). The CPU's row carries the step's `work` against `machine`.
#[allow(clippy::too_many_arguments)]
fn time_family<'b: 'r, 'r>(
    family: &str,
    (elements, points): (usize, usize),
    work: StepWork,
    steps: usize,
    backends: &'b [Backend],
    machine: &MachineLimits,
    threads: &str,
    start: impl Fn(&'b Backend) -> Result<Box<dyn Stepper + 'r>, BackendError>,
) -> anyhow::Result<Vec<BenchRow>> {
    let mut rows = Vec::new();
    for backend in backends {
        let (kind, device, software) = match backend.device() {
            None => ("cpu", threads.to_string(), false),
            Some(d) => ("gpu", d.adapter().name.clone(), d.adapter().software),
        };
        let mut run = start(backend)?;
        run.advance(WARM_UP_STEPS, None)?;
        let t = Instant::now();
        run.advance(steps, None)?;
        run.displacement()?;
        let seconds = t.elapsed().as_secs_f64();
        rows.push(BenchRow {
            family: family.to_string(),
            backend: kind,
            device,
            software,
            elements,
            nodes: points,
            steps,
            seconds,
            element_steps_per_second: (elements * steps) as f64 / seconds,
            point_steps_per_second: (points * steps) as f64 / seconds,
            limits: backend
                .device()
                .is_none()
                .then(|| Fractions::of(work, steps, seconds, machine)),
            run_seconds: None,
        });
    }
    Ok(rows)
}

/// The spectral elements of `order` on the case, as many GLL points as the hex8 case of
/// `size` elements has nodes (size / N^3 elements), timed on each of `backends`.
fn spectral_rows(
    size: usize,
    order: usize,
    steps: usize,
    backends: &[Backend],
    machine: &MachineLimits,
    threads: &str,
) -> anyhow::Result<Vec<BenchRow>> {
    let elements = (size / order.pow(3)).max(16);
    let model = spectral_case(elements, order).map_err(|e| anyhow::anyhow!(e))?;
    let loads = LoadSet::default();
    // A state to step from (the kernels do the same work on any values).
    let u: Vec<f32> = (0..3 * model.n_points)
        .map(|i| 1e-6 * ((i % 97) as f32 / 97.0 - 0.5))
        .collect();
    time_family(
        &family(Some(order)),
        (model.corners.len(), model.n_points),
        StepWork::spectral(&model),
        steps,
        backends,
        machine,
        threads,
        |backend| {
            let n = steps + WARM_UP_STEPS;
            let mut run = backend.spectral_stepper(&model, &loads, &[], &[], n)?;
            run.set_state(&u, &u)?;
            Ok(run)
        },
    )
}

/// The CPU, then the GPU adapters to time: `--adapter`'s, or every one wgpu finds; none
/// with `--cpu-only`.
fn backends(args: &BenchArgs) -> anyhow::Result<Vec<Backend>> {
    let mut backends = vec![Backend::Cpu];
    backends.extend(
        devices(args)?
            .into_iter()
            .map(|d| Backend::Gpu(Box::new(d))),
    );
    Ok(backends)
}

/// The GPU adapters of [`backends`].
fn devices(args: &BenchArgs) -> anyhow::Result<Vec<GpuDevice>> {
    let mut devices = Vec::new();
    if !args.cpu_only {
        let names: Vec<String> = match &args.adapter {
            Some(a) => vec![a.clone()],
            None => list_adapters().into_iter().map(|a| a.name).collect(),
        };
        for name in names {
            devices.push(GpuDevice::request(&AdapterRequest::NameContains(name))?);
        }
        if devices.is_empty() {
            eprintln!("bench: wgpu found no adapter, CPU only (see `railvib adapters`)");
        }
    }
    Ok(devices)
}

/// Runs the benchmark and prints the table (or JSON).
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    if !args.of_scenario() {
        if args.method.is_some() {
            bail!("--method: it chooses the model of --scenario or --preset; give one of them");
        }
        check_size(args)?;
    }
    if args.dispersion {
        super::accuracy::dispersion();
    }
    if !args.lamb.is_empty() {
        super::accuracy::lamb_table(&args.lamb)?;
    }
    if !args.lamb_sem.is_empty() {
        let backends = backends(args)?;
        super::accuracy::lamb_spectral_table(&args.lamb_sem, &args.orders, args.margin, &backends)?;
    }
    if args.dispersion || !args.lamb.is_empty() || !args.lamb_sem.is_empty() {
        return Ok(());
    }
    let backends = backends(args)?;
    let machine = MachineLimits::measure();
    let threads = format!("{} threads", rayon::current_num_threads());
    let (scenario, rows) = if args.of_scenario() {
        let (about, rows) = scenario_rows(args, &backends, &machine, &threads)?;
        (Some(about), rows)
    } else {
        (None, case_rows(args, &backends, &machine, &threads)?)
    };
    let report = BenchReport {
        machine,
        scenario,
        rows,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

/// The bench's block of each of `--sizes`, hex8 and each of `--spectral-orders`, timed on
/// each of `backends`.
fn case_rows(
    args: &BenchArgs,
    backends: &[Backend],
    machine: &MachineLimits,
    threads: &str,
) -> anyhow::Result<Vec<BenchRow>> {
    let mut rows = Vec::new();
    let steps = args.steps.max(1);
    for &size in &args.sizes {
        let BenchCase {
            model,
            loads,
            receivers,
        } = BenchCase::new(size, steps + WARM_UP_STEPS).map_err(|e| anyhow::anyhow!(e))?;
        rows.extend(time_family(
            &family(None),
            (model.connectivity.len(), model.n_nodes),
            StepWork::hex8(&model),
            steps,
            backends,
            machine,
            threads,
            |backend| {
                let run = backend.stepper(&model, &loads, &receivers, steps + WARM_UP_STEPS)?;
                Ok(run as Box<dyn Stepper>)
            },
        )?);
        for &order in &args.spectral_orders {
            rows.extend(spectral_rows(
                size, order, steps, backends, machine, threads,
            )?);
        }
        if !args.json {
            eprintln!("bench: {} elements done", model.connectivity.len());
        }
    }
    Ok(rows)
}

/// The table of `report`: the machine's limits, the scenario's model, a row per run, and
/// the scenario's run time at each row's rate.
fn print_table(report: &BenchReport) {
    println!("{}", report.machine.describe());
    if let Some(s) = &report.scenario {
        println!("{}", s.describe());
    }
    println!(
        "{:<14} {:<4} {:<30} {:>9} {:>9} {:>6} {:>9} {:>16} {:>16} {:>15}",
        "family",
        "",
        "device",
        "elements",
        "points",
        "steps",
        "time s",
        "element-steps/s",
        "GFLOP/s (peak)",
        "GB/s (triad)"
    );
    for r in &report.rows {
        let (flops, bytes) = r.limits.map_or(("-".into(), "-".into()), |f| {
            (
                format!(
                    "{:.1} ({:.0} %)",
                    f.flops_per_second / 1e9,
                    100.0 * f.fraction_of_fma_peak
                ),
                format!(
                    "{:.1} ({:.0} %)",
                    f.bytes_per_second / 1e9,
                    100.0 * f.fraction_of_bandwidth
                ),
            )
        });
        println!(
            "{:<14} {:<4} {:<30} {:>9} {:>9} {:>6} {:>9.3} {:>16.3e} {:>16} {:>15}",
            r.family,
            r.backend,
            r.device_name(),
            r.elements,
            r.nodes,
            r.steps,
            r.seconds,
            r.element_steps_per_second,
            flops,
            bytes
        );
    }
    if let Some(s) = &report.scenario {
        for r in &report.rows {
            if let Some(t) = r.run_seconds {
                println!(
                    "{} {}: the run's {} steps{} at this rate: about {}",
                    r.backend,
                    r.device_name(),
                    s.run_steps,
                    if s.runs > 1 {
                        format!(" x {}", s.runs)
                    } else {
                        String::new()
                    },
                    duration(t)
                );
            }
        }
    }
}

impl BenchRow {
    /// The device, marked when it is a software adapter.
    fn device_name(&self) -> String {
        if self.software {
            format!("{} (software)", self.device)
        } else {
            self.device.clone()
        }
    }
}
