//! `railvib run <scenario.toml>`: build the soil stage, integrate it on the CPU backend and
//! write the run folder (resolved scenario, receivers.csv, ppv_map.csv, summary.txt).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::scenario::Scenario;
use crate::solver::cpu::CpuSolver;

/// Arguments of `railvib run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Output folder; must not exist yet. Default: a new folder runs/<scenario>-NNN.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// No progress bar and no statistics on the terminal (warnings still go to stderr).
    #[arg(long, short)]
    pub quiet: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// A fresh run folder: `requested` if it does not exist, else the first free runs/<stem>-NNN.
fn run_folder(requested: Option<&Path>, scenario: &Path) -> anyhow::Result<PathBuf> {
    if let Some(p) = requested {
        if p.exists() {
            bail!(
                "--output {}: the folder exists; choose a new one (runs are never overwritten)",
                p.display()
            );
        }
        return Ok(p.to_path_buf());
    }
    let stem = scenario
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("run");
    (1..10_000)
        .map(|i| PathBuf::from("runs").join(format!("{stem}-{i:03}")))
        .find(|p| !p.exists())
        .context("no free run folder name under runs/")
}

/// Executes `railvib run`.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("--threads")?;
    }
    let scenario = Scenario::load(&args.scenario)?;
    let built = scenario.build()?;
    for w in &built.warnings {
        eprintln!("warning: {w}");
    }
    let model = &built.model;
    if !args.quiet {
        println!("{}", model.stats);
        println!(
            "region of interest resolves up to {:.1} Hz at {} elements per S wavelength",
            built.roi_frequency,
            built.resolved.mesh.elements_per_wavelength()
        );
        println!(
            "time step {:.4e} s (stability limit {:.4e} s), {} steps",
            model.dt, model.dt_limit, built.n_steps
        );
    }
    let folder = run_folder(args.output.as_deref(), &args.scenario)?;
    std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
    std::fs::write(
        folder.join("scenario.resolved.toml"),
        built.resolved.to_toml(),
    )?;

    let pb = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(built.n_steps as u64), ProgressDrawTarget::stderr())
    };
    pb.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {elapsed} elapsed, ETA {eta}")
            .expect("valid template"),
    );
    let start = Instant::now();
    let mut solver = CpuSolver::new(model, &built.loads, &built.receivers, built.n_steps)?;
    solver.run(Some(&pb))?;
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let out = solver.finish();

    std::fs::write(folder.join("receivers.csv"), out.traces.to_csv())?;
    if built.resolved.output.ppv_map {
        std::fs::write(folder.join("ppv_map.csv"), out.ppv.to_csv(model))?;
    }
    let rate = (model.connectivity.len() * out.steps) as f64 / wall;
    let mut summary = format!(
        "{}\n{}\ndt = {:e} s, {} steps, wall {wall:.2} s ({:.1} M element-steps/s)\n",
        built.resolved.title,
        model.stats,
        out.dt,
        out.steps,
        rate / 1e6
    );
    for (i, name) in out.traces.names.iter().enumerate() {
        let peak = (0..out.traces.time.len())
            .map(|s| {
                let v = out.traces.data[s * out.traces.names.len() + i];
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
            })
            .fold(0.0f32, f32::max);
        summary.push_str(&format!("receiver {name}: PPV (vector) {peak:.4e} m/s\n"));
    }
    std::fs::write(folder.join("summary.txt"), &summary)?;
    if !args.quiet {
        print!("{summary}");
        println!("results in {}", folder.display());
    }
    Ok(())
}
