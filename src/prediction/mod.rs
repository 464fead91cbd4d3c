//! The train-to-receiver prediction, two steps one way coupled (Kouroussis et al. 2015):
//! the vehicle/track stage gives each sleeper's ground force; those forces act over the
//! sleeper footprints on the embankment crest of the soil model ([`coupling`]); the soil
//! stage gives the receiver velocities and surface fields ([`soil_run`]); the indicators
//! judge them; [`report`] writes the run folder.
//!
//! A defect passage and, unless switched off, the smooth-track reference passage run on the
//! same soil model, so every difference between them is the defect's.

pub mod coupling;
pub mod fields;
pub mod report;
pub mod soil_run;

use std::time::Instant;

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::metrics::assessment::{AssessmentConfig, ReceiverIndicators, assess_receiver};
use crate::metrics::decay::{DecayFit, fit_decay};
use crate::metrics::record::ReceiverTrace;
use crate::metrics::spectrum::TrainPassage;
use crate::scenario::{Built, Scenario};
use crate::solver::backend::Backend;
use crate::track::{DefectConfig, SleeperLoads, StageOutput};
use soil_run::{FieldFrame, run_with_frames};

/// Which passage of a prediction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PassageKind {
    /// The scenario's defects.
    Defect,
    /// The same train on smooth track.
    Reference,
}

impl PassageKind {
    /// Folder and legend name.
    pub fn label(self) -> &'static str {
        match self {
            PassageKind::Defect => "defect",
            PassageKind::Reference => "reference",
        }
    }
}

/// Where the sleeper loads come from.
pub enum LoadsSource {
    /// Run the vehicle/track stage.
    VehicleTrack,
    /// Reuse earlier results: the defect passage's loads and, if given, the reference's.
    Given {
        defect: SleeperLoads,
        reference: Option<SleeperLoads>,
    },
}

/// Everything one passage produced.
pub struct PassageResult {
    pub kind: PassageKind,
    /// The vehicle/track stage's output (None when the loads were given).
    pub track: Option<StageOutput>,
    pub loads: SleeperLoads,
    pub soil: crate::solver::RunOutput,
    pub frames: Vec<FieldFrame>,
    /// Indicators per receiver, in the scenario's receiver order.
    pub indicators: Vec<ReceiverIndicators>,
    /// PPV (vector form) against distance fitted as A d^-q, when >= 2 distances.
    pub decay: Option<DecayFit>,
}

/// A complete prediction.
pub struct Prediction {
    /// The scenario with every default resolved (written to the run folder).
    pub built: Built,
    /// Distance of each receiver from the track centre line (m).
    pub distances: Vec<f64>,
    pub passages: Vec<PassageResult>,
    /// Times of the first-bogie snapshots (s).
    pub snapshot_times: Vec<f64>,
    /// Wall time of each stage (s).
    pub stage_times: Vec<(String, f64)>,
}

/// Progress bar of one stage, hidden when `quiet`.
pub fn stage_bar(quiet: bool, len: u64, stage: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template(
            "{prefix:>22} {bar:36} {percent:>3}%  {elapsed} elapsed, ETA {eta}",
        )
        .expect("valid template"),
    );
    pb.set_prefix(stage.to_string());
    pb
}

/// The train's passage frequencies, for the spectra.
fn train_passage(s: &Scenario) -> Option<TrainPassage> {
    let train = s.train.as_ref()?;
    let car = train.consist().into_iter().next()?;
    Some(TrainPassage {
        speed_m_s: train.speed(),
        carriage_length_m: car.length,
        bogie_spacing_m: car.axles[2] - car.axles[0],
        axle_spacing_m: car.axles[1] - car.axles[0],
    })
}

/// Times at which the first bogie crosses the section of the first defect (or x = 0): from
/// half a wheelbase before its leading axle until half a wheelbase after its trailing one.
fn snapshot_times(s: &Scenario, count: usize) -> Vec<f64> {
    let (Some(train), Some(track)) = (&s.train, &s.track) else {
        return Vec::new();
    };
    let Some(car) = train.consist().into_iter().next() else {
        return Vec::new();
    };
    let x_defect = s.defect_section();
    let first_axle = track.export_from - track.lead_in;
    let wheelbase = car.axles[1] - car.axles[0];
    let t_front = (x_defect - first_axle + car.axles[0]) / train.speed();
    let (t0, t1) = (
        t_front - 0.5 * wheelbase / train.speed(),
        t_front + 1.5 * wheelbase / train.speed(),
    );
    (0..count)
        .map(|k| t0 + (t1 - t0) * k as f64 / (count.max(2) - 1) as f64)
        .collect()
}

impl Scenario {
    /// Fills the train tables' defaults (a train scenario) so the resolved scenario names
    /// every value used.
    pub fn resolve_train_tables(&mut self) {
        if self.train.is_some() {
            self.track.get_or_insert_with(Default::default);
            self.defects.get_or_insert_with(Default::default);
            self.coupling.get_or_insert_with(Default::default);
        }
        self.assessment.get_or_insert_with(Default::default);
        self.fields.get_or_insert_with(Default::default);
    }
}

/// Runs the whole prediction of a train scenario on `backend`.
pub fn predict(
    scenario: &Scenario,
    source: LoadsSource,
    backend: &Backend,
    quiet: bool,
) -> anyhow::Result<Prediction> {
    let mut s = scenario.clone();
    s.resolve_train_tables();
    let (Some(train), Some(track), Some(defects), Some(coupling)) =
        (&s.train, &s.track, &s.defects, &s.coupling)
    else {
        bail!(
            "the scenario has no [train] table: `railvib run` on a point-load scenario runs the soil stage alone"
        );
    };
    coupling.validate().map_err(anyhow::Error::msg)?;
    let mut stage_times = Vec::new();

    // Step 1: vehicle/track, defect and reference passages.
    let start = Instant::now();
    let mut passages: Vec<(PassageKind, Option<StageOutput>, SleeperLoads)> = Vec::new();
    match source {
        LoadsSource::VehicleTrack => {
            let mut kinds = vec![(PassageKind::Defect, defects.clone())];
            if coupling.reference && !defects.list.is_empty() {
                kinds.push((PassageKind::Reference, DefectConfig::default()));
            }
            for (kind, d) in kinds {
                if !quiet {
                    eprintln!("vehicle/track stage: {} passage", kind.label());
                }
                let out = crate::track::run(train, track, &d, quiet)
                    .with_context(|| format!("vehicle/track stage, {} passage", kind.label()))?;
                let loads = out.sleeper_loads.clone();
                passages.push((kind, Some(out), loads));
            }
        }
        LoadsSource::Given { defect, reference } => {
            passages.push((PassageKind::Defect, None, defect));
            if let Some(r) = reference {
                passages.push((PassageKind::Reference, None, r));
            }
        }
    }
    stage_times.push(("vehicle/track".to_string(), start.elapsed().as_secs_f64()));

    // Step 2: soil, one model for every passage.
    let start = Instant::now();
    let duration = passages
        .iter()
        .map(|p| coupling.duration(&p.2))
        .fold(0.0, f64::max);
    s.solver.duration.get_or_insert(duration);
    let built = s.build()?;
    for w in &built.warnings {
        eprintln!("warning: {w}");
    }
    let model = &built.model;
    let half_model = built.extent.half_model;
    let snapshot_times = if built.resolved.fields.as_ref().is_some_and(|f| f.snapshots) {
        snapshot_times(&built.resolved, 6)
    } else {
        Vec::new()
    };
    let fields = built.resolved.fields.clone().unwrap_or_default();
    let plan = fields.frame_plan(model.dt, built.n_steps, &snapshot_times);
    if !quiet {
        eprintln!(
            "{}; region of interest resolves {:.1} Hz",
            model.stats, built.roi_frequency
        );
        eprintln!(
            "soil stage: time step {:.4e} s (stability limit {:.4e} s), {} steps, {:.2} s simulated",
            model.dt,
            model.dt_limit,
            built.n_steps,
            built.n_steps as f64 * model.dt
        );
    }
    let mut soil_runs = Vec::new();
    for (kind, _, loads) in &passages {
        let mut set =
            coupling::sleeper_load_set(model, loads, coupling, half_model).with_context(|| {
                format!(
                    "applying the {} passage's sleeper loads to the soil model",
                    kind.label()
                )
            })?;
        set.resample(model.dt, built.n_steps);
        let pb = stage_bar(
            quiet,
            built.n_steps as u64,
            &format!("soil ({})", kind.label()),
        );
        let run = run_with_frames(
            backend,
            model,
            &set,
            &built.receivers,
            built.n_steps,
            &plan,
            Some(&pb),
        )
        .with_context(|| format!("soil stage, {} passage", kind.label()))?;
        pb.finish_and_clear();
        soil_runs.push(run);
    }
    stage_times.push(("soil".to_string(), start.elapsed().as_secs_f64()));

    // Step 3: indicators.
    let start = Instant::now();
    let mut cfg: AssessmentConfig = built.resolved.assessment.clone().unwrap_or_default();
    if cfg.train.is_none() {
        cfg.train = train_passage(&built.resolved);
    }
    let distances: Vec<f64> = built.resolved.receivers.iter().map(|r| r.y.abs()).collect();
    let mut results = Vec::new();
    for ((kind, track_out, loads), run) in passages.into_iter().zip(soil_runs) {
        let traces = &run.output.traces;
        let mut indicators = Vec::new();
        for (r, name) in traces.names.iter().enumerate() {
            let [vx, vy, vz] = [0, 1, 2].map(|c| traces.component(r, c));
            let trace = ReceiverTrace::xyz(name, &vx, &vy, &vz);
            indicators.push(
                assess_receiver(&trace, run.output.dt, &cfg).with_context(|| {
                    format!("indicators of receiver '{name}', {} passage", kind.label())
                })?,
            );
        }
        let points: Vec<(f64, f64)> = distances
            .iter()
            .zip(&indicators)
            .filter(|(d, _)| **d > 0.0)
            .map(|(d, i)| (*d, vector_ppv(i)))
            .collect();
        let decay = if points.len() >= 2 {
            fit_decay(&points).ok()
        } else {
            None
        };
        results.push(PassageResult {
            kind,
            track: track_out,
            loads,
            soil: run.output,
            frames: run.frames,
            indicators,
            decay,
        });
    }
    stage_times.push(("indicators".to_string(), start.elapsed().as_secs_f64()));
    Ok(Prediction {
        built,
        distances,
        passages: results,
        snapshot_times,
        stage_times,
    })
}

/// PPV in vector form (Swiss standard), the PPV the prediction reports and maps.
pub fn vector_ppv(i: &ReceiverIndicators) -> f64 {
    i.ppv
        .vector
        .as_ref()
        .map_or(i.ppv.max_component.value, |p| p.value)
}
