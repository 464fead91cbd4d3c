//! `railvib sweep <sweep.toml>`: the paper's parameter study (defect type x size x speed),
//! each case a full prediction in its own run folder, then the study tables and plots;
//! `--collect` builds those from shard folders run apart.

use std::path::Path;

use anyhow::Context;
use clap::Args;

use super::soil_method::SoilMethodArgs;
use crate::prediction::{self, LoadsSource, vector_ppv};
use crate::report::run_folder::{RunFolder, scenario_hash};
use crate::scenario::presets::preset;
use crate::scenario::{MemoryLimit, Scenario, parse_memory};
use crate::solver::backend::{Backend, BackendSelection};
use crate::sweep::{
    BaseScenario, Case, CaseResult, DefectKind, StudyIndicators, SweepArgs, SweepSpec,
    check_distances, collect_sweep, run_sweep,
};
use crate::track::DefectSpec;

/// Arguments of `railvib sweep`.
#[derive(Debug, Args)]
pub struct SweepCommand {
    #[command(flatten)]
    pub sweep: SweepArgs,
    #[command(flatten)]
    pub backend: BackendSelection,
    #[command(flatten)]
    pub soil: SoilMethodArgs,
    /// Most memory all cases running at once may take (e.g. 8G; default: what the machine
    /// has free); a case estimated past its share is refused before it is built.
    #[arg(long, value_parser = parse_memory)]
    pub max_memory: Option<f64>,
}

/// The base scenario of a sweep, validated.
fn base_scenario(spec: &SweepSpec, sweep_file: &Path) -> anyhow::Result<Scenario> {
    let dir = sweep_file.parent().unwrap_or(Path::new("."));
    let s = match spec.base(dir) {
        BaseScenario::Preset(name) => preset(&name)?.scenario()?,
        BaseScenario::File(path) => {
            Scenario::load(&path).with_context(|| format!("base scenario {}", path.display()))?
        }
    };
    if s.train.is_none() {
        anyhow::bail!(
            "the sweep's base scenario has no [train] table: a sweep varies the train's defect and speed"
        );
    }
    Ok(s)
}

/// The base scenario with the case's defect (at the base's first defect position, or x = 0)
/// and speed; one passage, no field series (the study needs the indicators only), and the
/// surface PPV map only for the reference-size cases at the reference speed, the ones the
/// study shows (the map is most of a case's convolution).
pub fn case_scenario(base: &Scenario, case: &Case) -> Scenario {
    let mut s = base.clone();
    s.resolve_train_tables();
    let x = s.defect_section();
    let (h, l) = (case.size_m, case.length_m.unwrap_or(case.size_m));
    let defect = match case.defect {
        DefectKind::Ramp => DefectSpec::Ramp {
            x,
            height: h,
            length: l,
        },
        DefectKind::StepUp => DefectSpec::StepUp { x, height: h },
        DefectKind::StepDown => DefectSpec::StepDown { x, height: h },
        DefectKind::Pulse => DefectSpec::Pulse {
            x,
            height: h,
            length: l,
        },
        DefectKind::Gap => DefectSpec::Gap { x, length: h },
        DefectKind::WheelFlat => DefectSpec::WheelFlat {
            x,
            length: h,
            wheelset: 0,
        },
    };
    s.title = format!("{} ({})", base.title, case.id);
    if let Some(t) = s.train.as_mut() {
        t.speed_kmh = case.speed_kmh();
    }
    if let Some(d) = s.defects.as_mut() {
        d.list = vec![defect];
    }
    if let Some(c) = s.coupling.as_mut() {
        c.reference = false;
    }
    if let Some(f) = s.fields.as_mut() {
        f.snapshots = false;
        f.vtu_interval = 0.0;
    }
    s.output.ppv_map &= case.is_reference_size && case.is_reference_speed;
    s
}

/// The study's four indicators at every receiver of the defect passage.
fn study_result(p: &prediction::Prediction) -> CaseResult {
    let r = &p.passages[0];
    CaseResult {
        receivers: r
            .indicators
            .iter()
            .zip(&p.distances)
            .map(|(i, &d)| StudyIndicators {
                name: i.receiver.clone(),
                distance_m: d,
                a_w: i.iso2631.a_w_rms,
                a_rms: i.iso2631.a_rms,
                // DIN 4150-2 KB values are velocities in mm/s (dimensionless); the study
                // results hold SI m/s.
                kb_fmax: i.din4150_2.kb_f_max * 1e-3,
                ppv: vector_ppv(i),
                ppv_max_component: i.ppv.max_component.value,
                vdb: i.fta.levels.overall_vdb_re_5e8_m_s,
            })
            .collect(),
    }
}

/// Executes `railvib sweep`.
pub fn run(args: &SweepCommand) -> anyhow::Result<()> {
    let (spec, text) = SweepSpec::load(&args.sweep.sweep_file)?;
    let base = base_scenario(&spec, &args.sweep.sweep_file)?;
    let base_hash = scenario_hash(&base.to_toml());
    if !args.sweep.collect.is_empty() {
        let out = args.sweep.out_dir();
        let files = collect_sweep(&spec, &text, &args.sweep.collect, &out, &base_hash)?;
        if !args.sweep.quiet {
            println!(
                "sweep: collected {} shard folder(s), {} table and plot files in {}",
                args.sweep.collect.len(),
                files.len(),
                out.display()
            );
        }
        return Ok(());
    }
    let distances: Vec<f64> = base.receivers.iter().map(|r| r.y.abs()).collect();
    check_distances(&spec, &distances)?;
    let backend: Backend = args.backend.resolve()?;
    if !args.sweep.quiet {
        eprintln!("soil backend: {}", backend.record());
    }
    let limit = MemoryLimit::of(args.max_memory).map(|l| l.per_job(args.sweep.jobs));
    // Every case on the same site shares one set of transfer functions through the cache.
    let opts = args.soil.options(true);
    let runner = |case: &Case, folder: &mut RunFolder| -> anyhow::Result<CaseResult> {
        let s = case_scenario(&base, case);
        if let Some(limit) = limit {
            s.budget(None)?.check(limit)?;
        }
        let p = match prediction::predict(&s, LoadsSource::VehicleTrack, &backend, &opts) {
            Err(e) if args.backend.falls_back() && matches!(backend, Backend::Gpu(_)) => {
                let Some(why) = e.gpu_refusal() else {
                    return Err(e.into());
                };
                eprintln!(
                    "case {}: --backend auto: {why}; running it on the CPU",
                    case.id
                );
                prediction::predict(&s, LoadsSource::VehicleTrack, &Backend::Cpu, &opts)?
            }
            r => r?,
        };
        prediction::report::write(&p, folder)?;
        Ok(study_result(&p))
    };
    let outcome = run_sweep(&spec, &text, &args.sweep.options(&base_hash), &runner)?;
    for (id, why) in &outcome.stale {
        eprintln!("warning: case {id} was left \"running\": {why}; marked failed and rerun");
    }
    if !args.sweep.quiet {
        println!(
            "sweep: {} cases run, {} skipped (complete), {} failed, {} not yet run; folder {}",
            outcome.ran.len(),
            outcome.skipped.len(),
            outcome.failed.len(),
            outcome.incomplete,
            args.sweep.out_dir().display()
        );
    }
    outcome.check()?;
    Ok(())
}
