//! The train-to-receiver prediction, two steps one way coupled (Kouroussis et al. 2015):
//! the vehicle/track stage gives each sleeper's ground force; those forces act over the
//! sleeper footprints on the embankment crest of the soil model ([`coupling`]); the soil
//! stage gives the receiver velocities and surface fields ([`soil_run`]); the indicators
//! judge them; [`report`] writes the run folder.
//!
//! A defect passage and, unless switched off, the smooth-track reference passage run on the
//! same soil model, so every difference between them is the defect's.

mod assess;
pub mod coupling;
mod direct;
pub mod error;
pub mod fields;
pub mod foundation;
pub mod ground;
mod impulse_run;
pub mod report;
mod soil_method;
pub mod soil_only;
pub mod soil_run;
mod soil_stage;
pub mod stepped_model;
mod track_stage;
pub mod transfer;
mod transfer_stage;

pub use assess::{assessment_config, measured_vector_ppv, vector_ppv};
pub use error::PredictionError;
pub use impulse_run::{PreparedTransfer, prepare_transfer};
pub use track_stage::{Passage, given_sleepers};

use std::path::PathBuf;

use crate::critical_speed::{CriticalSpeed, ProfileError};
use crate::metrics::assessment::ReceiverIndicators;
use crate::metrics::decay::DecayFit;
use crate::metrics::spectrum::TrainGeometry;
use crate::observe::Observer;
use crate::scenario::{Built, CouplingConfig, Scenario, SoilMethod};
use crate::solver::Traces;
use crate::solver::backend::Backend;
use crate::track::{SleeperLoads, StageOutput};
use fields::{SurfaceSamples, VolumeCells};
use soil_run::FieldFrame;
use transfer::{MethodChoice, TransferUse};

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
        /// The defect passage's sleeper loads.
        defect: SleeperLoads,
        /// The smooth-track reference passage's, if it runs.
        reference: Option<SleeperLoads>,
    },
}

/// Everything one passage produced.
pub struct PassageResult {
    /// Which passage: the defect's or the smooth-track reference.
    pub kind: PassageKind,
    /// The vehicle/track stage's output (None when the loads were given); its sleeper loads
    /// are in `loads`.
    pub track: Option<StageOutput>,
    /// The sleeper loads of the vehicle/track stage (before the taper and the low-pass
    /// that condition them for the soil).
    pub loads: SleeperLoads,
    /// Receiver velocities, in the scenario's receiver order.
    pub traces: Traces,
    /// Peak |v| (vector form) at each point of `Prediction::surface` (m/s).
    pub ppv_map: Vec<f32>,
    /// The surface (and volume) velocity fields at the steps `fields` asks for.
    pub frames: Vec<FieldFrame>,
    /// Indicators per receiver, in the scenario's receiver order.
    pub indicators: Vec<ReceiverIndicators>,
    /// PPV (vector form) against distance fitted as A d^-q, when >= 2 distances.
    pub decay: Option<DecayFit>,
    /// The scenario's `[[buildings]]`, indoor beside the free field, in their order.
    pub buildings: Vec<crate::building::IndoorAssessment>,
}

/// A complete prediction.
pub struct Prediction {
    /// The soil model that ran (for the transfer method, the impulse run's quarter model)
    /// and the scenario with every default resolved (written to the run folder).
    pub built: Built,
    /// Time step of the receivers' records and frames (s): the step of the model that ran
    /// (the spectral model's on spectral elements, the impulse run's for the transfer method).
    pub dt: f64,
    /// Steps of the soil stage's records.
    pub n_steps: usize,
    /// Where the surface fields (`ppv_map`, frames) are given.
    pub surface: SurfaceSamples,
    /// Where the volume frames are given (a direct run that reads them).
    pub volume: Option<VolumeCells>,
    /// The spectral elements the soil stage ran on (the direct runs or the impulse run), in
    /// words (None: the hex8 model the summary describes).
    pub engine: Option<String>,
    /// Distance of each receiver from the track centre line (m).
    pub distances: Vec<f64>,
    /// The defect passage, then the reference passage when it ran.
    pub passages: Vec<PassageResult>,
    /// Times of the first-bogie snapshots (s).
    pub snapshot_times: Vec<f64>,
    /// Wall time of each stage (s).
    pub stage_times: Vec<(String, f64)>,
    /// The soil-stage method that ran, and why.
    pub method: MethodChoice,
    /// The transfer functions used (transfer method).
    pub transfer: Option<TransferUse>,
    /// The far model's transfer functions (transfer method with `transfer.far_length`).
    pub far_transfer: Option<TransferUse>,
    /// The far model's band (Hz): the far stretch's loads are low-passed to it.
    pub far_low_pass_hz: Option<f64>,
    /// The sleeper loads' low-pass frequency (Hz).
    pub low_pass_hz: f64,
    /// The point and line-source transfer mobilities at the receivers (transfer method:
    /// from its transfer functions; None for the direct method, which has none).
    pub mobility: Option<transfer::mobility::Mobility>,
    /// The vehicle/track stage's foundation and its origin (None when the loads were given).
    pub foundation: Option<foundation::FoundationChoice>,
    /// The site's critical speeds and the train's fraction of them, or why the scenario
    /// gives no layer profile (a mesh file).
    pub critical_speed: Result<CriticalSpeed, ProfileError>,
}

/// How a prediction is run, beyond its scenario.
#[derive(Debug, Clone, Default)]
pub struct PredictOptions {
    /// Overrides the scenario's `transfer.method`.
    pub method: Option<SoilMethod>,
    /// Take the transfer functions from this folder (a run's `transfer/` or a cache entry);
    /// refused unless its key is the one this scenario needs.
    pub transfer_dir: Option<PathBuf>,
    /// Cache of transfer functions, looked up by key and filled (None: no cache).
    pub cache: Option<PathBuf>,
}

/// Where a prediction's soil runs go, how, and who hears of its progress.
#[derive(Clone, Copy)]
pub struct RunContext<'a> {
    /// Where the soil runs go (CPU or GPU).
    pub backend: &'a Backend,
    /// The method override, the given transfer functions and the cache.
    pub opts: &'a PredictOptions,
    /// Receives the stages, notes, warnings and progress counts; nothing is printed.
    pub observer: &'a dyn Observer,
}

/// The train's geometry and speed, for the passage frequencies on the spectra.
pub(super) fn train_geometry(s: &Scenario) -> Option<TrainGeometry> {
    let train = s.train.as_ref()?;
    let car = train.unit().into_iter().next()?;
    let (_, wheelbase) = car.leading_bogie()?;
    Some(TrainGeometry {
        speed_m_s: train.speed(),
        carriage_length_m: car.length,
        bogie_spacing_m: car.bogie_spacing()?,
        axle_spacing_m: wheelbase,
    })
}

/// Times at which the first bogie crosses the section of the first defect (or x = 0): from
/// half a wheelbase before its leading axle until half a wheelbase after its trailing one.
pub(super) fn snapshot_times(s: &Scenario, count: usize) -> Vec<f64> {
    let (Some(train), Some(track)) = (&s.train, &s.track) else {
        return Vec::new();
    };
    let Some((axle, wheelbase)) = train.unit().first().and_then(|c| c.leading_bogie()) else {
        return Vec::new();
    };
    let x_defect = s.defect_section();
    let first_axle = track.export_from - track.lead_in;
    let t_front = (x_defect - first_axle + axle) / train.speed();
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
        if let Some(train) = &mut self.train {
            train.resolve();
            self.track.get_or_insert_with(Default::default).resolve();
            self.defects.get_or_insert_with(Default::default);
            self.coupling.get_or_insert_with(Default::default);
            self.transfer.get_or_insert_with(Default::default);
        }
        self.assessment.get_or_insert_with(Default::default);
        self.fields.get_or_insert_with(Default::default);
    }
}

/// The resolved scenario of a train scenario's prediction, written to its run folder: the
/// defaults filled here (train tables, mesh sizes), and what each stage decides recorded
/// into it after that stage; the stages only read it. With its coupling, checked, and the
/// warnings of implausible values (found before the mesh sizes are filled).
fn resolve(
    scenario: &Scenario,
) -> Result<(Scenario, CouplingConfig, Vec<String>), PredictionError> {
    let mut s = scenario.clone();
    s.resolve_train_tables();
    let Some(coupling) = s.coupling.clone().filter(|_| s.train.is_some()) else {
        return Err(PredictionError::NoTrain);
    };
    coupling.validate()?;
    let implausible = s.warnings();
    s.resolve_mesh_sizes();
    Ok((s, coupling, implausible))
}

/// Runs the whole prediction of a train scenario on `backend`, reporting its stages,
/// notes, warnings and progress to `observer` (it prints nothing).
pub fn predict(
    scenario: &Scenario,
    source: LoadsSource,
    backend: &Backend,
    opts: &PredictOptions,
    observer: &dyn Observer,
) -> Result<Prediction, PredictionError> {
    let ctx = RunContext {
        backend,
        opts,
        observer,
    };
    let (mut s, coupling, implausible) = resolve(scenario)?;
    for w in &implausible {
        observer.warn(w.clone());
    }
    let mut stage_times = Vec::new();

    let (foundation, prepared) =
        track_stage::foundation(&s, &coupling, &source, ctx, &mut stage_times)?;
    track_stage::resolve_foundation(&mut s, foundation.as_ref(), prepared.as_ref());
    let far_track = match source {
        LoadsSource::VehicleTrack => soil_stage::far_track(&s, opts.method, &coupling)?,
        LoadsSource::Given { .. } => None,
    };

    let clock = observer.stage("vehicle/track");
    let passages = track_stage::passages(&s, far_track.as_ref(), &coupling, source, observer)?;
    stage_times.push(clock.end());

    let clock = observer.stage("soil");
    let plan = soil_stage::SoilPlan::of(&s, &passages, &coupling, ctx)?;
    plan.resolve(&mut s);
    let mut soil = soil_stage::run(&s, &plan, &passages, &coupling, prepared, far_track, ctx)?;
    stage_times.append(&mut soil.times);
    stage_times.push(clock.end());
    soil.built.warnings.splice(0..0, implausible);
    for p in &passages {
        for w in p.track.iter().flat_map(|o| o.quality_warnings()) {
            let w = format!("{} passage: {w}", p.kind.label());
            observer.warn(w.clone());
            soil.built.warnings.push(w);
        }
    }

    let clock = observer.stage("indicators");
    let (results, distances) = assess::passages(&soil.built, passages, soil.passages, soil.dt)?;
    stage_times.push(clock.end());

    // The site's critical speed, for the summary and its warning: a train near it runs
    // where the linear, subcritical model stops holding.
    let clock = observer.stage("critical speed");
    let critical_speed = CriticalSpeed::of(&s);
    if let Some(w) = critical_speed
        .as_ref()
        .ok()
        .and_then(CriticalSpeed::warning)
    {
        observer.warn(w.clone());
        soil.built.warnings.push(w);
    }
    stage_times.push(clock.end());
    Ok(Prediction {
        built: soil.built,
        dt: soil.dt,
        n_steps: soil.n_steps,
        surface: soil.surface,
        volume: soil.volume,
        engine: soil.engine,
        distances,
        passages: results,
        snapshot_times: soil.snapshot_times,
        stage_times,
        method: plan.method,
        transfer: soil.transfer,
        far_transfer: soil.far_transfer,
        far_low_pass_hz: soil.far_low_pass_hz,
        low_pass_hz: soil.low_pass_hz,
        mobility: soil.mobility,
        foundation,
        critical_speed,
    })
}
