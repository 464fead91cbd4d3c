//! The vehicle/track stage's time steps: the contact's fine step (automatic or
//! `track.time_step`) and, where the passage takes them, the coarse one away from the rail
//! defects.

use super::config::BallastLaw;
use super::contact::{self, Hertz};
use super::defects::SeenProfile;
use super::vehicle::Vehicle;
use super::{
    DefectConfig, TrackConfig, TrackError, TrainConfig, first_axle_start, roughness, travel,
};

/// The Hertz contact, the defect profile the wheels see and the integration step
/// (`track.time_step` or the automatic one). `vehicle` is the whole consist or one unit of
/// it: the lightest wheelset and the mean wheel load are the same. `span` is the train's
/// from its first axle to its last: the wheels run over the stretch a measured roughness
/// profile must cover.
pub(super) fn contact_and_step(
    train: &TrainConfig,
    track: &TrackConfig,
    defects: &DefectConfig,
    vehicle: &Vehicle,
    span: f64,
) -> Result<(SeenProfile, Hertz, f64), TrackError> {
    let roughness = match &track.roughness {
        Some(r) => {
            let r = roughness::Roughness::new(r)?;
            let start = first_axle_start(track);
            r.check_covers([start - span, start + travel(track, span)])?;
            Some(r)
        }
        None => None,
    };
    let profile = SeenProfile::new(&defects.list, train.wheel_radius()).with_roughness(roughness);
    let hertz = Hertz {
        constant: contact::hertz_constant(&track.contact, train.wheel_radius()),
    };
    let wheel_mass = vehicle
        .wheels
        .iter()
        .map(|w| vehicle.mass[w.dof])
        .fold(f64::INFINITY, f64::min);
    let wheel_load = 0.5 * vehicle.weight / vehicle.wheels.len() as f64;
    let dt = track.time_step.unwrap_or_else(|| {
        auto_time_step(
            &hertz,
            wheel_load,
            wheel_mass,
            track,
            profile.shortest_feature(),
            train.speed(),
        )
    });
    Ok((profile, hertz, dt))
}

/// omega dt of the automatic step at the contact's frequency (a wheel on the linearised
/// Hertz spring against one bay of rail): about 10 steps per period, whose period error (3 %
/// at about 1 kHz for AM96) the trapezoidal rule keeps without amplitude error. The loads
/// the soil takes lie far below it: at a ramp, a step-up, a bump and a wheel flat the
/// indicators were within 1 % of those of a step four to ten times shorter, the peak
/// contact forces within 1.8 % (docs/method/vehicle-track.md); 0.3 (20 steps a period) took
/// twice the time.
const CONTACT_STEP: f64 = 0.6;

/// The step away from rail defects (s; the whole number of fine steps nearest it), where
/// the wheels roll on level rail: the loads there are the train's weight passing the
/// sleepers (55 Hz at 120 km/h) and the track's response to it, 20 steps a period at
/// 100 Hz. The smooth-track passage, every step coarse, moved the indicators by under
/// 0.5 % against the contact's 1e-4 s throughout (docs/method/vehicle-track.md, "Coarse
/// steps away from the defects").
const COARSE_STEP: f64 = 5e-4;

/// The fine steps in a coarse one ([`COARSE_STEP`] / `dt`, at least 2) where the passage
/// takes coarse steps away from the defects: the automatic step (`track.time_step` not
/// given), the linear `ballast` and rail defects only (no flat, no roughness: `profile`).
pub(super) fn coarse_factor(
    dt: f64,
    automatic_step: bool,
    ballast: BallastLaw,
    profile: &SeenProfile,
) -> Option<usize> {
    let q = (COARSE_STEP / dt).round() as usize;
    let eligible =
        automatic_step && ballast == BallastLaw::Linear && profile.rail_spans().is_some();
    (eligible && q >= 2).then_some(q)
}

/// Time step for the contact dynamics: [`CONTACT_STEP`] / omega of the contact, and at
/// least eight steps across the shortest defect feature the wheel's centre sees
/// ([`SeenProfile::shortest_feature`]).
fn auto_time_step(
    hertz: &Hertz,
    wheel_load: f64,
    wheel_mass: f64,
    track: &TrackConfig,
    feature: Option<f64>,
    speed: f64,
) -> f64 {
    let k = hertz.tangent(hertz.compression(wheel_load));
    let rail = track.rail_mass * track.sleeper_spacing;
    let omega = (k * (1.0 / wheel_mass + 1.0 / rail)).sqrt();
    let contact = CONTACT_STEP / omega;
    feature.map_or(contact, |l| contact.min(l / (8.0 * speed)))
}
