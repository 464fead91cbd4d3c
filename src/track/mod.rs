//! Vehicle/track stage: a multibody train runs at constant speed over a discretely supported
//! flexible track; the Hertz wheel/rail contact carries the local defects; the stage returns
//! the force each sleeper's ballast transmits to the ground.
//!
//! One rail is modelled with half the train (defects identical and in phase on both rails);
//! sleeper loads are reported for both rails together. The passage starts from static
//! equilibrium under the train's weight. Entry points: [`run`], [`static_state`],
//! [`moving_load`].

mod ballast;
mod band;
pub mod config;
pub mod contact;
pub mod defects;
mod error;
mod factor;
pub mod foundation_fit;
mod integrator;
pub mod loads;
pub mod roughness;
mod step;
#[allow(clippy::module_inception)]
pub mod track;
pub mod vehicle;

use std::time::Instant;

pub use config::{
    BallastLaw, BogieConfig, CarConfig, ConsistEntry, ContactConfig, DefectConfig, DefectSpec,
    FoundationConfig, FoundationDerivation, MAX_DEFECT_CHORD, MAX_DEFECT_HEIGHT, MAX_DIP_ANGLE,
    MAX_JOINT_SLOPE_LENGTH, MAX_SPEED_KMH, RailpadClass, ResilientLayer, SlabTrack, SleeperType,
    Speed, TrackConfig, TrainConfig, TrainPreset,
};
pub use error::TrackError;
pub use loads::{SleeperLoads, Tension};
pub use track::Foundation;

use crate::observe::{Observer, Progress};
use contact::Hertz;
use defects::SeenProfile;
use integrator::{History, Simulation};
use step::{coarse_factor, contact_and_step};
use track::Track;
use vehicle::Vehicle;

/// Contact force of every wheel on the modelled rail (one wheel of each wheelset).
#[derive(Debug, Clone)]
pub struct ContactForces {
    /// Output times in s.
    pub times: Vec<f64>,
    /// Wheel labels, leading first ("HVBX#1 axle 1").
    pub labels: Vec<String>,
    /// `force[j][n]`: wheel `j` at `times[n]` (N).
    pub force: Vec<Vec<f64>>,
    /// Static contact force per wheel (N).
    pub static_force: Vec<f64>,
    /// Static Hertz compression per wheel (m).
    pub static_compression: Vec<f64>,
    /// Largest force per wheel over every time step (N).
    pub max: Vec<f64>,
    /// Smallest force per wheel over every time step (N; 0 = contact lost).
    pub min: Vec<f64>,
    /// Total time each wheel spent out of contact (s).
    pub time_without_contact: Vec<f64>,
}

/// Vehicle responses: displacement and acceleration of every vehicle dof (m, rad, m/s^2,
/// rad/s^2; z up; displacements from the unloaded position, so they include the static
/// deflection).
#[derive(Debug, Clone)]
pub struct VehicleResponse {
    /// Output times in s.
    pub times: Vec<f64>,
    /// Dof labels ("HVB#2 bogie 1 pitch").
    pub labels: Vec<String>,
    /// `displacement[i][n]`.
    pub displacement: Vec<Vec<f64>>,
    /// `acceleration[i][n]`.
    pub acceleration: Vec<Vec<f64>>,
}

impl VehicleResponse {
    /// Writes `vehicle.csv`-style columns: `<label> z` displacement then `<label> acc` for
    /// every dof, one row per output time.
    pub fn write_csv(&self, path: &std::path::Path) -> Result<(), TrackError> {
        let mut headers: Vec<String> = self
            .labels
            .iter()
            .map(|l| format!("{l} [m or rad]"))
            .collect();
        headers.extend(self.labels.iter().map(|l| format!("{l} acceleration")));
        let columns: Vec<Vec<f64>> = self
            .displacement
            .iter()
            .chain(&self.acceleration)
            .cloned()
            .collect();
        loads::write_columns(path, &headers, &self.times, &columns)
    }
}

impl ContactForces {
    /// Writes `time_s` then the contact force of every wheel in N (`contact_forces.csv`).
    pub fn write_csv(&self, path: &std::path::Path) -> Result<(), TrackError> {
        let headers: Vec<String> = self.labels.iter().map(|l| format!("{l} [N]")).collect();
        loads::write_columns(path, &headers, &self.times, &self.force)
    }
}

/// Numbers describing a run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StageSummary {
    /// Integration time step in s.
    pub time_step: f64,
    /// Whether it is the automatic step (`track.time_step` left out).
    pub time_step_automatic: bool,
    /// The longer step taken where no wheel is near a rail defect (s), if any (see
    /// `Setup::coarse`).
    pub coarse_time_step: Option<f64>,
    /// Steps taken, fine and coarse.
    pub steps: usize,
    /// Of them, steps at `coarse_time_step`.
    pub coarse_steps: usize,
    /// Track extent in m: from the model's rear end at the start to its front end at the
    /// end (with `track.moving_window` it covers less of this at any time).
    pub track_from: f64,
    /// Track extent in m.
    pub track_to: f64,
    /// Length of track modelled at any one time (m).
    pub track_model_length: f64,
    /// Total dofs (track + half-train).
    pub dofs: usize,
    /// Hertz constant in N/m^1.5.
    pub hertz_constant: f64,
    /// Foundation values used (per rail and sleeper).
    pub foundation: Foundation,
    /// Weight of the train in N.
    pub train_weight: f64,
    /// Most contact correction solves needed in one step.
    pub max_contact_iterations: usize,
    /// Hertz energy error of the trapezoidal rule relative to the contact work.
    pub contact_energy_error: f64,
    /// The ballast's force law.
    pub ballast: BallastLaw,
    /// Sleepers of the whole track whose total ballast force (self-weight included) went
    /// tensile (linear law) or to zero, lifted off (tensionless), at some step.
    pub ballast_unloaded_sleepers: usize,
    /// Longest continuous time any one sleeper spent so (s).
    pub ballast_longest_unloaded_s: f64,
    /// Smallest total ballast force of any sleeper at any step (N, per rail, self-weight
    /// included; negative: the ballast pulls).
    pub ballast_min_total_force_n: f64,
    /// Wall-clock time of the integration in s.
    pub wall_seconds: f64,
}

/// The Hertz energy error (of the contact work) above which a run's step is called too
/// coarse. It is a loose gauge of the loads (the convergence study of [`CONTACT_STEP`] in
/// docs/method/vehicle-track.md): the automatic step's 1.7-2.1 % at a step-up, a bump and a
/// wheel flat went with indicators within 1 % of a four to ten times shorter step's, and 1.8
/// to 7.3 % (1.5 and 2 times that step) with up to 1.8 %.
const MAX_ENERGY_ERROR: f64 = 0.03;

/// Everything the stage produces.
#[derive(Debug, Clone)]
pub struct StageOutput {
    /// Loads at the exported sleepers (both rails).
    pub sleeper_loads: SleeperLoads,
    /// Wheel/rail contact forces.
    pub contact: ContactForces,
    /// Vehicle responses.
    pub vehicle: VehicleResponse,
    /// Run description.
    pub summary: StageSummary,
}

impl StageOutput {
    /// Writes `sleeper_loads.csv`, `contact_forces.csv`, `vehicle.csv` and `track_summary.json`
    /// ([`StageOutput::summary_json`]) into `dir`, which must exist.
    pub fn write(&self, dir: &std::path::Path) -> Result<(), TrackError> {
        self.sleeper_loads
            .write_csv(&dir.join("sleeper_loads.csv"))?;
        self.contact.write_csv(&dir.join("contact_forces.csv"))?;
        self.vehicle.write_csv(&dir.join("vehicle.csv"))?;
        let path = dir.join("track_summary.json");
        std::fs::write(&path, self.summary_json())
            .map_err(|e| TrackError::Io(path.display().to_string(), e))
    }

    /// What makes this run's loads untrustworthy, as sentences naming the field to change:
    /// a Hertz energy error above 3 % of the contact work (the step is too coarse for the
    /// contact), and loads sampled below 250 Hz (they cannot carry the indicators' band up
    /// to 80-100 Hz).
    pub fn quality_warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let (e, dt) = (self.summary.contact_energy_error, self.summary.time_step);
        if e > MAX_ENERGY_ERROR {
            let remedy = if self.summary.time_step_automatic {
                format!(
                    "the automatic step is too coarse for this contact: set track.time_step to {:.1e} s or less",
                    0.5 * dt
                )
            } else {
                "leave it out for the automatic step".to_string()
            };
            w.push(format!(
                "vehicle/track stage: the Hertz contact's energy error is {:.1} % of the contact work (above {:.0} %): track.time_step = {dt:.3e} s is too coarse for the contact; {remedy}",
                100.0 * e,
                100.0 * MAX_ENERGY_ERROR,
            ));
        }
        // The contact forces are sampled with the loads (which a prediction moves out).
        let dt = loads::sampling_interval(&self.contact.times);
        if dt > 1.0 / 250.0 {
            w.push(format!(
                "vehicle/track stage: track.output_interval = {dt:.3e} s samples the sleeper loads at {:.0} Hz, too coarse for the indicators' band (1-80 Hz; impacts vanish between samples): use at most 4e-3 s (default 5e-4 s)",
                1.0 / dt
            ));
        }
        w
    }

    /// The run summary plus, per wheel, the static, largest and smallest contact force and
    /// the time without contact, as pretty JSON.
    pub fn summary_json(&self) -> String {
        let c = &self.contact;
        let wheels: Vec<_> = (0..c.labels.len())
            .map(|j| {
                serde_json::json!({
                    "wheel": c.labels[j],
                    "static_force_n": c.static_force[j],
                    "max_force_n": c.max[j],
                    "min_force_n": c.min[j],
                    "time_without_contact_s": c.time_without_contact[j],
                })
            })
            .collect();
        let json = serde_json::json!({ "summary": self.summary, "wheels": wheels });
        serde_json::to_string_pretty(&json).expect("plain JSON values serialise")
    }
}

/// Static equilibrium of the train on the track at its starting position.
#[derive(Debug, Clone)]
pub struct StaticState {
    /// Contact force per wheel (N, one rail).
    pub contact_force: Vec<f64>,
    /// Hertz compression per wheel (m).
    pub compression: Vec<f64>,
    /// Sum of the ballast forces of all sleepers, both rails (N).
    pub sleeper_sum: f64,
    /// Weight of the train (N).
    pub train_weight: f64,
    /// Hertz constant used.
    pub hertz_constant: f64,
}

/// Response of the track to a constant force moving at constant speed (no vehicle).
#[derive(Debug, Clone)]
pub struct MovingLoadResponse {
    /// Rail node positions in m.
    pub x: Vec<f64>,
    /// Static rail deflection with the load at x = 0 (m, up positive).
    pub static_deflection: Vec<f64>,
    /// Rail deflection at the end of the run (m).
    pub final_deflection: Vec<f64>,
    /// Load position at the end of the run (m).
    pub load_x: f64,
}

/// The pieces of a run and where the train starts.
struct Setup {
    track: Track,
    vehicle: Vehicle,
    profile: SeenProfile,
    hertz: Hertz,
    speed: f64,
    first_axle: f64,
    duration: f64,
    dt: f64,
    /// `dt` is the automatic step (`track.time_step` left out).
    automatic_step: bool,
    sleepers: Vec<usize>,
    /// The moving window's front margin (`track.moving_window`), if on.
    window: Option<f64>,
}

/// Where the first axle starts (m): `lead_in` before the exported sleepers.
fn first_axle_start(track: &TrackConfig) -> f64 {
    track.export_from - track.lead_in
}

/// Distance the first axle travels: from `lead_in` before the exported sleepers until the
/// last axle (`span` behind it) is `lead_in` past them.
fn travel(track: &TrackConfig, span: f64) -> f64 {
    track.export_to - track.export_from + 2.0 * track.lead_in + span
}

/// How far ahead of the first axle's start the track model reaches, beyond `end_margin`:
/// the whole `travel`, or with the moving window one bay (it moves when the axle comes
/// within `end_margin` of its end).
fn reach_ahead(track: &TrackConfig, travel: f64) -> f64 {
    match track.window() {
        Some(_) => track.sleeper_spacing,
        None => travel,
    }
}

impl Setup {
    fn new(
        train: &TrainConfig,
        track: &TrackConfig,
        defects: &DefectConfig,
    ) -> Result<Self, TrackError> {
        train.validate()?;
        track.validate()?;
        let vehicle = Vehicle::new(&train.all_cars())?;
        defects.validate(train.wheel_radius(), vehicle.wheels.len())?;
        let speed = train.speed();
        let span = vehicle.axle_span;
        let first_axle = first_axle_start(track);
        let travel = travel(track, span);
        let mesh = Track::new(
            track,
            first_axle - span - track.end_margin,
            first_axle + reach_ahead(track, travel) + track.end_margin,
        );
        let (profile, hertz, dt) = contact_and_step(train, track, defects, &vehicle, span)?;
        // Sleepers numbered from the model's first at the start, beyond it if need be.
        let eps = 1e-9;
        let at = |x: f64| (x - mesh.x0) / track.sleeper_spacing;
        let first = at(track.export_from - eps).ceil().max(0.0) as usize;
        let last = at(track.export_to + eps).floor();
        let sleepers = (first..)
            .take_while(|&k| k as f64 <= last)
            .collect::<Vec<_>>();
        if sleepers.is_empty() {
            return Err(TrackError::Field(crate::field::FieldError::new(
                "track.export_from",
                track.export_from,
                format!(
                    "no sleeper between it and track.export_to = {} (sleepers at {} + k * {} m)",
                    track.export_to, track.sleeper_origin, track.sleeper_spacing
                ),
            )));
        }
        Ok(Self {
            track: mesh,
            vehicle,
            profile,
            hertz,
            speed,
            first_axle,
            duration: travel / speed,
            dt,
            automatic_step: track.time_step.is_none(),
            sleepers,
            window: track.window(),
        })
    }

    /// The coarse steps' length in steps (`Simulation::coarse`): with the automatic step,
    /// linear ballast and no feature that acts everywhere (a wheel flat, a roughness), the
    /// whole number of steps nearest [`COARSE_STEP`], if at least 2. A given
    /// `track.time_step` is the step throughout.
    fn coarse(&self) -> Option<usize> {
        coarse_factor(
            self.dt,
            self.automatic_step,
            self.track.ballast_law,
            &self.profile,
        )
    }

    fn simulation<'a>(
        &'a self,
        steps: usize,
        stride: usize,
        progress: Option<&'a dyn Progress>,
    ) -> Simulation<'a> {
        Simulation {
            track: &self.track,
            vehicle: &self.vehicle,
            profile: &self.profile,
            hertz: self.hertz,
            speed: self.speed,
            first_axle: self.first_axle,
            loads: Vec::new(),
            dt: self.dt,
            steps,
            stride,
            sleepers: self.sleepers.clone(),
            window: self.window,
            coarse: self.coarse(),
            progress,
        }
    }
}

/// The sizes of a passage, known before anything is allocated (the run's budget).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassagePlan {
    /// Simulated time of the passage (s).
    pub duration: f64,
    /// Time step (s): `track.time_step` or the automatic one.
    pub dt: f64,
    /// Time steps of `dt` the passage spans.
    pub steps: f64,
    /// About how many coarse steps (each several `dt`: `track_summary.json`'s
    /// `coarse_time_step`) it takes away from the rail defects, from when each wheel of the
    /// consist is near one; a wheel thrown off the rail keeps the steps fine for longer
    /// than this counts.
    pub coarse_steps: f64,
    /// The steps of `dt` it takes: `steps` less those the coarse steps span.
    pub fine_steps: f64,
    /// Output rows (one every `track.output_interval`).
    pub rows: f64,
    /// Sleepers whose loads go to the soil.
    pub exported_sleepers: f64,
    /// Degrees of freedom of the track model and of the train.
    pub track_dofs: f64,
    /// Degrees of freedom of the train.
    pub train_dofs: f64,
    /// Wheels on the modelled rail.
    pub wheels: f64,
}

/// Plans a passage from the configuration alone: one unit of the train is built, not the
/// consist, and no track (so an absurd `train.units` or track length costs nothing here).
pub fn plan(
    train: &TrainConfig,
    track: &TrackConfig,
    defects: &DefectConfig,
) -> Result<PassagePlan, TrackError> {
    train.validate()?;
    track.validate()?;
    let unit_cars = train.unit();
    let unit = Vehicle::new(&unit_cars)?;
    let units = train.units() as f64;
    let wheels = units * unit.wheels.len() as f64;
    defects.validate(train.wheel_radius(), wheels.min(usize::MAX as f64) as usize)?;
    let unit_length: f64 = unit_cars.iter().map(|c| c.length).sum();
    let span = (units - 1.0) * unit_length + unit.axle_span;
    let travel = travel(track, span);
    let speed = train.speed();
    let (profile, _, dt) = contact_and_step(train, track, defects, &unit, span)?;
    let duration = travel / speed;
    let steps = (duration / dt).ceil();
    let first_axle = first_axle_start(track);
    let starts = (0..train.units()).flat_map(|k| {
        unit.wheels
            .iter()
            .map(move |w| first_axle + w.offset - k as f64 * unit_length)
    });
    let factor = coarse_factor(dt, track.time_step.is_none(), track.ballast, &profile);
    let coarse_steps = match (factor, profile.rail_spans()) {
        (Some(q), Some(stretches)) if speed > 0.0 => {
            let fine: f64 = integrator::fine_spans(&stretches, starts, speed)
                .iter()
                .map(|&(a, b)| (b.min(duration) - a.max(0.0)).max(0.0))
                .sum();
            ((duration - fine) / (q as f64 * dt)).floor()
        }
        _ => 0.0,
    };
    let modelled = reach_ahead(track, travel) + span + 2.0 * track.end_margin;
    let sleepers = (modelled / track.sleeper_spacing).ceil() + 2.0;
    let nodes = (sleepers - 1.0) * track.elements_per_bay as f64 + 1.0;
    Ok(PassagePlan {
        duration,
        dt,
        steps,
        coarse_steps,
        fine_steps: (steps - factor.unwrap_or(1) as f64 * coarse_steps).max(0.0),
        rows: steps / (track.output_interval / dt).round().max(1.0),
        exported_sleepers: ((track.export_to - track.export_from) / track.sleeper_spacing).floor()
            + 1.0,
        track_dofs: 2.0 * nodes + 2.0 * sleepers,
        train_dofs: units * unit.mass.len() as f64,
        wheels,
    })
}

/// Runs the vehicle/track stage: the whole train passes the exported sleepers (from its first
/// axle `lead_in` before `export_from` until its last axle is `lead_in` past `export_to`).
/// Its time steps are counted on `observer` as the stage `stage`.
pub fn run(
    train: &TrainConfig,
    track: &TrackConfig,
    defects: &DefectConfig,
    observer: &dyn Observer,
    stage: &str,
) -> Result<StageOutput, TrackError> {
    let setup = Setup::new(train, track, defects)?;
    let steps = (setup.duration / setup.dt).ceil() as usize;
    let stride = ((track.output_interval / setup.dt).round() as usize).max(1);
    let start = Instant::now();
    let progress = observer.progress(stage, steps as u64);
    let simulation = setup.simulation(steps, stride, Some(&*progress));
    let coarse = simulation.coarse.map(|q| q as f64 * setup.dt);
    let history = simulation.run()?;
    let wall = start.elapsed().as_secs_f64();
    Ok(output(&setup, history, coarse, wall))
}

/// Positions (m) of the sleepers whose loads the stage exports, in the order of its
/// [`SleeperLoads`], without running it.
pub fn exported_sleepers(
    train: &TrainConfig,
    track: &TrackConfig,
    defects: &DefectConfig,
) -> Result<Vec<f64>, TrackError> {
    let setup = Setup::new(train, track, defects)?;
    Ok(setup
        .sleepers
        .iter()
        .map(|&k| setup.track.sleeper_x(k))
        .collect())
}

/// Static equilibrium of the train at its starting position (no time stepping).
pub fn static_state(
    train: &TrainConfig,
    track: &TrackConfig,
    defects: &DefectConfig,
) -> Result<StaticState, TrackError> {
    let mut setup = Setup::new(train, track, defects)?;
    setup.sleepers = (0..setup.track.sleeper.len()).collect();
    let h = setup.simulation(0, 1, None).run()?;
    Ok(StaticState {
        contact_force: h.static_contact,
        compression: h.static_compression,
        sleeper_sum: 2.0 * h.static_ballast.iter().sum::<f64>(),
        train_weight: setup.vehicle.weight,
        hertz_constant: setup.hertz.constant,
    })
}

/// A constant downward `force` (N, on one rail) starting at x = 0 and moving at `speed` (m/s)
/// for `distance` (m), on a track reaching `track.end_margin` beyond both ends.
pub fn moving_load(
    track: &TrackConfig,
    force: f64,
    speed: f64,
    distance: f64,
) -> Result<MovingLoadResponse, TrackError> {
    track.validate()?;
    let mesh = Track::new(track, -track.end_margin, distance + track.end_margin);
    let vehicle = Vehicle::new(&[])?;
    let profile = SeenProfile::new(&[], 0.46);
    let dt = track.time_step.unwrap_or(1e-4);
    let steps = if speed > 0.0 {
        (distance / speed / dt).round() as usize
    } else {
        0
    };
    let simulation = Simulation {
        track: &mesh,
        vehicle: &vehicle,
        profile: &profile,
        hertz: Hertz { constant: 1.0 },
        speed,
        first_axle: 0.0,
        loads: vec![(0.0, force)],
        dt,
        steps,
        stride: steps.max(1),
        sleepers: Vec::new(),
        window: None,
        coarse: None,
        progress: None,
    };
    let h = simulation.run()?;
    Ok(MovingLoadResponse {
        x: (0..mesh.rail.len())
            .map(|i| mesh.x0 + i as f64 * mesh.h)
            .collect(),
        static_deflection: h.static_rail,
        final_deflection: h.final_rail,
        load_x: speed * steps as f64 * dt,
    })
}

fn output(setup: &Setup, h: History, coarse_step: Option<f64>, wall: f64) -> StageOutput {
    let sleeper_loads = SleeperLoads {
        times: h.times.clone(),
        x: setup
            .sleepers
            .iter()
            .map(|&k| setup.track.sleeper_x(k))
            .collect(),
        force: h
            .ballast
            .iter()
            .map(|s| s.iter().map(|f| 2.0 * f).collect())
            .collect(),
    };
    let contact = ContactForces {
        times: h.times.clone(),
        labels: setup
            .vehicle
            .wheels
            .iter()
            .map(|w| w.label.clone())
            .collect(),
        force: h.contact,
        static_force: h.static_contact,
        static_compression: h.static_compression,
        max: h.contact_max,
        min: h.contact_min,
        time_without_contact: h.lost_time,
    };
    let vehicle = VehicleResponse {
        times: h.times,
        labels: setup.vehicle.labels.clone(),
        displacement: h.vehicle,
        acceleration: h.vehicle_acceleration,
    };
    let summary = StageSummary {
        time_step: setup.dt,
        time_step_automatic: setup.automatic_step,
        coarse_time_step: coarse_step,
        steps: h.steps_taken,
        coarse_steps: h.coarse_steps,
        track_from: setup.track.x0,
        track_to: setup.track.end() + h.moved_bays as f64 * setup.track.spacing(),
        track_model_length: setup.track.end() - setup.track.x0,
        dofs: setup.track.dofs + setup.vehicle.dofs(),
        hertz_constant: setup.hertz.constant,
        foundation: setup.track.found,
        train_weight: setup.vehicle.weight,
        max_contact_iterations: h.max_iterations,
        contact_energy_error: h.contact_energy_error,
        ballast: setup.track.ballast_law,
        ballast_unloaded_sleepers: h.lift_off.sleepers,
        ballast_longest_unloaded_s: h.lift_off.longest,
        ballast_min_total_force_n: h.lift_off.min_force,
        wall_seconds: wall,
    };
    StageOutput {
        sleeper_loads,
        contact,
        vehicle,
        summary,
    }
}
