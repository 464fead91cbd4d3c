//! Serde configuration of the vehicle/track stage: the `[train]`, `[track]` and `[defects]`
//! tables of a scenario. Every field has a documented default (AM96 x 2 on the Watermael
//! track); `validate()` names the offending field and what would be valid.

use serde::{Deserialize, Serialize};

use super::TrackError;
use crate::field::FieldError;
use crate::track::roughness::RoughnessConfig;

/// Standard gravity (m/s^2).
pub const GRAVITY: f64 = 9.81;

/// Fastest plausible running speed (km/h): above the wheel-on-rail record.
pub const MAX_SPEED_KMH: f64 = 600.0;

fn positive(field: &str, value: f64) -> Result<(), TrackError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(TrackError::Field(FieldError::new(
            field,
            value,
            "must be a finite number > 0",
        )))
    }
}

fn non_negative(field: &str, value: f64) -> Result<(), TrackError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(TrackError::Field(FieldError::new(
            field,
            value,
            "must be a finite number >= 0",
        )))
    }
}

/// The train: a consist of cars repeated `units` times, running at constant speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Constant running speed in km/h (the paper's unit). Default 120.
    pub speed_kmh: f64,
    /// Wheel rolling radius Rw in m. Default 0.46 (920 mm new wheels, assumed).
    pub wheel_radius: f64,
    /// Built-in unit used when `cars` is empty. Default `am96` (HVBX, HVB, HVADX).
    pub preset: TrainPreset,
    /// Number of coupled units. Default 2.
    pub units: usize,
    /// Cars of one unit, front to rear; when non-empty they replace the preset.
    pub cars: Vec<CarConfig>,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            speed_kmh: 120.0,
            wheel_radius: 0.46,
            preset: TrainPreset::Am96,
            units: 2,
            cars: Vec::new(),
        }
    }
}

/// Built-in train units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrainPreset {
    /// SNCB AM96 electric multiple unit: HVBX (leading, motor bogies), HVB, HVADX.
    Am96,
}

/// One car: body, two two-axle bogies, four wheelsets. Masses and inertias are those of the
/// whole car; stiffness and damping are per connection (one wheelset to its bogie, one bogie
/// to the body), both sides of the vehicle together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarConfig {
    /// Label used in outputs (e.g. "HVBX").
    pub name: String,
    /// Length over couplers in m.
    pub length: f64,
    /// Axle positions in m from the car's front end, front to rear (four axles: two bogies).
    pub axles: [f64; 4],
    /// Car body mass in kg.
    pub body_mass: f64,
    /// Car body pitch radius of gyration in m.
    pub body_radius_of_gyration: f64,
    /// Mass of one bogie frame in kg.
    pub bogie_mass: f64,
    /// Bogie pitch radius of gyration in m.
    pub bogie_radius_of_gyration: f64,
    /// Mass of one wheelset in kg.
    pub wheelset_mass: f64,
    /// Primary suspension stiffness per wheelset connection in N/m.
    pub primary_stiffness: f64,
    /// Primary suspension damping per wheelset connection in N s/m.
    pub primary_damping: f64,
    /// Secondary suspension stiffness per bogie connection in N/m.
    pub secondary_stiffness: f64,
    /// Secondary suspension damping per bogie connection in N s/m.
    pub secondary_damping: f64,
}

impl CarConfig {
    fn validate(&self, at: &str) -> Result<(), TrackError> {
        positive(&format!("{at}.length"), self.length)?;
        positive(&format!("{at}.body_mass"), self.body_mass)?;
        positive(
            &format!("{at}.body_radius_of_gyration"),
            self.body_radius_of_gyration,
        )?;
        positive(&format!("{at}.bogie_mass"), self.bogie_mass)?;
        positive(
            &format!("{at}.bogie_radius_of_gyration"),
            self.bogie_radius_of_gyration,
        )?;
        positive(&format!("{at}.wheelset_mass"), self.wheelset_mass)?;
        positive(&format!("{at}.primary_stiffness"), self.primary_stiffness)?;
        non_negative(&format!("{at}.primary_damping"), self.primary_damping)?;
        positive(
            &format!("{at}.secondary_stiffness"),
            self.secondary_stiffness,
        )?;
        non_negative(&format!("{at}.secondary_damping"), self.secondary_damping)?;
        let a = self.axles;
        let ordered = a.iter().all(|x| x.is_finite())
            && a[0] >= 0.0
            && a[0] < a[1]
            && a[1] < a[2]
            && a[2] < a[3]
            && a[3] <= self.length;
        if !ordered {
            return Err(TrackError::Field(FieldError::new(
                format!("{at}.axles"),
                format!("{a:?}"),
                format!("need 0 <= a1 < a2 < a3 < a4 <= length = {}", self.length),
            )));
        }
        Ok(())
    }

    /// The AM96 cars (model.md table and configuration drawing).
    pub fn am96_unit() -> Vec<CarConfig> {
        let car = |name: &str, axles, mb, mg, mw, k1, c1, c2| CarConfig {
            name: name.to_string(),
            length: 26.40,
            axles,
            body_mass: mb,
            body_radius_of_gyration: 7.09,
            bogie_mass: mg,
            bogie_radius_of_gyration: 0.47,
            wheelset_mass: mw,
            primary_stiffness: k1,
            primary_damping: c1,
            secondary_stiffness: 0.69e6,
            secondary_damping: c2,
        };
        // HVBX: 4.00 m overhangs, 18.40 m between outer axles. HVB/HVADX: 18.70 m, the
        // 3.70 m overhangs facing each other at their coupling (assumed, model.md).
        vec![
            car(
                "HVBX",
                [4.00, 6.56, 19.84, 22.40],
                25932.0,
                11800.0,
                2375.0,
                1.81e6,
                1.14e3,
                14.0e3,
            ),
            car(
                "HVB",
                [4.00, 6.56, 20.14, 22.70],
                25200.0,
                6900.0,
                1700.0,
                1.30e6,
                3.7e3,
                22.6e3,
            ),
            car(
                "HVADX",
                [3.70, 6.26, 19.84, 22.40],
                28900.0,
                7050.0,
                1700.0,
                1.30e6,
                3.7e3,
                22.6e3,
            ),
        ]
    }
}

impl TrainConfig {
    /// Speed in m/s.
    pub fn speed(&self) -> f64 {
        self.speed_kmh / 3.6
    }

    /// Cars of the whole train, front to rear.
    pub fn consist(&self) -> Vec<CarConfig> {
        let unit = self.unit();
        (0..self.units).flat_map(|_| unit.clone()).collect()
    }

    /// The cars of one unit: `cars`, or the preset's.
    pub fn unit(&self) -> Vec<CarConfig> {
        if self.cars.is_empty() {
            match self.preset {
                TrainPreset::Am96 => CarConfig::am96_unit(),
            }
        } else {
            self.cars.clone()
        }
    }

    /// Checks every field; the error names the field and the valid range.
    pub fn validate(&self) -> Result<(), TrackError> {
        positive("train.speed_kmh", self.speed_kmh)?;
        if self.speed_kmh > MAX_SPEED_KMH {
            return Err(TrackError::Field(FieldError::new(
                "train.speed_kmh",
                self.speed_kmh,
                format!(
                    "above {MAX_SPEED_KMH} km/h, faster than any train has run \
                 on rails (the record is 574.8 km/h); the speed is in km/h, not m/s"
                ),
            )));
        }
        positive("train.wheel_radius", self.wheel_radius)?;
        if self.units == 0 {
            return Err(TrackError::Field(FieldError::new(
                "train.units",
                0,
                "need at least one unit",
            )));
        }
        for (i, car) in self.cars.iter().enumerate() {
            car.validate(&format!("train.cars[{i}]"))?;
        }
        Ok(())
    }
}

/// Discretely supported track, per rail (model.md, Watermael), and how the passage is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackConfig {
    /// Rail bending stiffness EI in N m^2. Default 6.42e6.
    pub rail_bending_stiffness: f64,
    /// Rail mass per length in kg/m. Default 60.
    pub rail_mass: f64,
    /// Sleeper spacing in m. Default 0.60.
    pub sleeper_spacing: f64,
    /// Mass of the half sleeper under one rail in kg. Default 150.
    pub sleeper_mass: f64,
    /// Railpad stiffness in N/m. Default 550e6.
    pub railpad_stiffness: f64,
    /// Railpad damping in N s/m. Default 68e3.
    pub railpad_damping: f64,
    /// Ballast stiffness in N/m. Default 361e6.
    pub ballast_stiffness: f64,
    /// Ballast damping in N s/m. Default 55e3.
    pub ballast_damping: f64,
    /// linear (default) | tensionless: the ballast's force law (see [`BallastLaw`]).
    pub ballast: BallastLaw,
    /// Rail beam elements per sleeper bay. Default 3.
    pub elements_per_bay: usize,
    /// Position of one sleeper along x in m (sleepers at this + k * spacing). Default 0.3:
    /// a defect at x = 0 lies mid-bay.
    pub sleeper_origin: f64,
    /// Coupled lumped-mass foundation under the sleepers.
    pub foundation: FoundationConfig,
    /// Wheel/rail Hertz contact.
    pub contact: ContactConfig,
    /// Sleepers whose loads are exported: x in [export_from, export_to] (m). Default -15.
    pub export_from: f64,
    /// Upper end of the exported sleepers (m). Default 15.
    pub export_to: f64,
    /// The first axle starts this far before `export_from`, the last axle stops this far
    /// after `export_to` (m). Default 10.
    pub lead_in: f64,
    /// Rail beyond the outermost axles at start and end (m, at least 5): ends far enough not
    /// to disturb the result. Default 20.
    pub end_margin: f64,
    /// Model only the rail around the train (default true): a track model reaching
    /// `end_margin` beyond the outermost axles moves with the train bay by bay, so a long
    /// loaded stretch costs steps, not dofs. false: one model of the whole travel. With the
    /// tensionless ballast the whole travel is always modelled: its sleepers lift off far
    /// ahead of and behind the train (the rail's waves after an impact), which a window
    /// would cut.
    pub moving_window: bool,
    /// Time step in s; default: chosen from the contact dynamics and the defect lengths.
    pub time_step: Option<f64>,
    /// Interval of the recorded outputs in s (sleeper loads, contact forces, vehicle);
    /// rounded to a whole number of steps. Default 1e-4.
    pub output_interval: f64,
    /// `[track.roughness]`: a random vertical rail profile of a track spectrum, seen by
    /// every passage (the reference one too). Default none: an ideally smooth rail.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roughness: Option<RoughnessConfig>,
}

impl Default for TrackConfig {
    fn default() -> Self {
        Self {
            rail_bending_stiffness: 6.42e6,
            rail_mass: 60.0,
            sleeper_spacing: 0.60,
            sleeper_mass: 150.0,
            railpad_stiffness: 550e6,
            railpad_damping: 68e3,
            ballast_stiffness: 361e6,
            ballast_damping: 55e3,
            ballast: BallastLaw::Linear,
            elements_per_bay: 3,
            sleeper_origin: 0.3,
            foundation: FoundationConfig::default(),
            contact: ContactConfig::default(),
            export_from: -15.0,
            export_to: 15.0,
            lead_in: 10.0,
            end_margin: 20.0,
            moving_window: true,
            time_step: None,
            output_interval: 1e-4,
            roughness: None,
        }
    }
}

impl TrackConfig {
    /// The moving window's front margin (m), where the track model moves with the train.
    pub fn window(&self) -> Option<f64> {
        (self.moving_window && self.ballast == BallastLaw::Linear).then_some(self.end_margin)
    }

    /// Checks every field; the error names the field and the valid range.
    pub fn validate(&self) -> Result<(), TrackError> {
        positive("track.rail_bending_stiffness", self.rail_bending_stiffness)?;
        positive("track.rail_mass", self.rail_mass)?;
        positive("track.sleeper_spacing", self.sleeper_spacing)?;
        positive("track.sleeper_mass", self.sleeper_mass)?;
        positive("track.railpad_stiffness", self.railpad_stiffness)?;
        non_negative("track.railpad_damping", self.railpad_damping)?;
        positive("track.ballast_stiffness", self.ballast_stiffness)?;
        non_negative("track.ballast_damping", self.ballast_damping)?;
        if self.elements_per_bay == 0 {
            return Err(TrackError::Field(FieldError::new(
                "track.elements_per_bay",
                0,
                "need at least 1 (3 or more recommended)",
            )));
        }
        if !self.sleeper_origin.is_finite() {
            return Err(TrackError::Field(FieldError::new(
                "track.sleeper_origin",
                self.sleeper_origin,
                "must be finite",
            )));
        }
        if !(self.export_from.is_finite()
            && self.export_to.is_finite()
            && self.export_from <= self.export_to)
        {
            return Err(TrackError::Field(FieldError::new(
                "track.export_from",
                self.export_from,
                format!(
                    "need finite values with export_from <= track.export_to = {}",
                    self.export_to
                ),
            )));
        }
        non_negative("track.lead_in", self.lead_in)?;
        if self.end_margin.is_nan() || self.end_margin < 5.0 {
            return Err(TrackError::Field(FieldError::new(
                "track.end_margin",
                self.end_margin,
                "need at least 5 m of rail beyond the outermost axles",
            )));
        }
        if let Some(dt) = self.time_step {
            positive("track.time_step", dt)?;
        }
        positive("track.output_interval", self.output_interval)?;
        if let Some(r) = &self.roughness {
            r.validate()?;
        }
        self.foundation.validate()?;
        self.contact.validate()
    }
}

/// The force law of the ballast (the spring and damper between each sleeper and its
/// foundation mass).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BallastLaw {
    /// Linear Kelvin-Voigt spring and damper: it pulls on a sleeper that rises past the
    /// point where the track's self-weight and the wheel loads are taken off (the paper's
    /// track model).
    #[default]
    Linear,
    /// Compression only: the total force (the self-weight of rail and sleeper, the wheel
    /// loads and the dynamic part) never becomes tensile. Where the linear law would pull,
    /// the sleeper leaves the ballast, whose surface relaxes through its own spring and
    /// damper, and takes load again when it comes back down onto that surface.
    Tensionless,
}

impl BallastLaw {
    /// The name used in scenario files ("tensionless").
    pub fn name(self) -> &'static str {
        match self {
            BallastLaw::Linear => "linear",
            BallastLaw::Tensionless => "tensionless",
        }
    }
}

/// How the foundation values left out of `[track.foundation]` are derived.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FoundationDerivation {
    /// Fitted to the soil model's own receptance at the sleeper footprints (an impulse run
    /// of the generated site); Lysmer's analog where the site cannot be fitted (a mesh read
    /// from a file, a trench) or the loads are given.
    #[default]
    Fit,
    /// Lysmer's analog of a rigid footprint on a half-space of the top soil.
    Lysmer,
}

/// Coupled lumped-mass foundation, per rail and sleeper: a mass on a spring and damper to a
/// fixed base, coupled to its neighbours by springs and dampers. Any value left out is
/// derived as `derive` says (fitted to the soil model, or Lysmer's analog, see
/// `Foundation::from_config`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FoundationConfig {
    /// fit (default) | lysmer: how left-out values are derived.
    pub derive: FoundationDerivation,
    /// Top soil layer Young's modulus in Pa. Default 120e6 (Watermael).
    pub soil_young: f64,
    /// Top soil layer Poisson's ratio. Default 0.3.
    pub soil_poisson: f64,
    /// Top soil layer density in kg/m^3. Default 1600.
    pub soil_density: f64,
    /// Footprint of one sleeper per rail on the foundation, along the track (m). Default 0.6.
    pub footprint_length: f64,
    /// Footprint width per rail, across the track (m). Default 1.3 (half a 2.6 m sleeper).
    pub footprint_width: f64,
    /// Foundation mass in kg (default: soil under the footprint down to depth r0).
    pub mass: Option<f64>,
    /// Spring to the fixed base in N/m (default: Lysmer 4 G r0 / (1 - nu)).
    pub stiffness: Option<f64>,
    /// Damper to the fixed base in N s/m (default: Lysmer 3.4 r0^2 sqrt(rho G) / (1 - nu)).
    pub damping: Option<f64>,
    /// Spring to each neighbouring foundation mass in N/m (default: shear stiffness
    /// G * width * r0 / length of the soil between two footprints).
    pub coupling_stiffness: Option<f64>,
    /// Damper to each neighbour in N s/m (default: coupling_stiffness * damping / stiffness).
    pub coupling_damping: Option<f64>,
}

impl Default for FoundationConfig {
    fn default() -> Self {
        Self {
            derive: FoundationDerivation::Fit,
            soil_young: 120e6,
            soil_poisson: 0.3,
            soil_density: 1600.0,
            footprint_length: 0.6,
            footprint_width: 1.3,
            mass: None,
            stiffness: None,
            damping: None,
            coupling_stiffness: None,
            coupling_damping: None,
        }
    }
}

impl FoundationConfig {
    /// True when every foundation value is given, so nothing is derived.
    pub fn all_given(&self) -> bool {
        self.mass.is_some()
            && self.stiffness.is_some()
            && self.damping.is_some()
            && self.coupling_stiffness.is_some()
            && self.coupling_damping.is_some()
    }

    /// The same soil and footprint with every foundation value left out (to be derived).
    pub fn without_values(&self) -> Self {
        Self {
            mass: None,
            stiffness: None,
            damping: None,
            coupling_stiffness: None,
            coupling_damping: None,
            ..self.clone()
        }
    }

    /// Fills the values left out with `f`'s.
    pub fn fill_from(&mut self, f: &super::track::Foundation) {
        self.mass.get_or_insert(f.mass);
        self.stiffness.get_or_insert(f.stiffness);
        self.damping.get_or_insert(f.damping);
        self.coupling_stiffness.get_or_insert(f.coupling_stiffness);
        self.coupling_damping.get_or_insert(f.coupling_damping);
    }

    fn validate(&self) -> Result<(), TrackError> {
        positive("track.foundation.soil_young", self.soil_young)?;
        if !(self.soil_poisson > -1.0 && self.soil_poisson < 0.5) {
            return Err(TrackError::Field(FieldError::new(
                "track.foundation.soil_poisson",
                self.soil_poisson,
                "Poisson's ratio must be in (-1, 0.5)",
            )));
        }
        positive("track.foundation.soil_density", self.soil_density)?;
        positive("track.foundation.footprint_length", self.footprint_length)?;
        positive("track.foundation.footprint_width", self.footprint_width)?;
        if let Some(m) = self.mass {
            positive("track.foundation.mass", m)?;
        }
        if let Some(k) = self.stiffness {
            positive("track.foundation.stiffness", k)?;
        }
        if let Some(c) = self.damping {
            non_negative("track.foundation.damping", c)?;
        }
        if let Some(k) = self.coupling_stiffness {
            non_negative("track.foundation.coupling_stiffness", k)?;
        }
        if let Some(c) = self.coupling_damping {
            non_negative("track.foundation.coupling_damping", c)?;
        }
        Ok(())
    }
}

/// Wheel/rail Hertz contact. `hertz_constant` overrides the value computed from the radii
/// and elastic constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactConfig {
    /// K_H in N/m^1.5; default from Hertz theory (about 9.4e10 for the defaults).
    pub hertz_constant: Option<f64>,
    /// Rail crown (transverse) radius in m. Default 0.30 (UIC60, assumed).
    pub rail_crown_radius: f64,
    /// Young's modulus of wheel and rail steel in Pa. Default 210e9.
    pub young: f64,
    /// Poisson's ratio of the steel. Default 0.3.
    pub poisson: f64,
}

impl Default for ContactConfig {
    fn default() -> Self {
        Self {
            hertz_constant: None,
            rail_crown_radius: 0.30,
            young: 210e9,
            poisson: 0.3,
        }
    }
}

impl ContactConfig {
    fn validate(&self) -> Result<(), TrackError> {
        if let Some(k) = self.hertz_constant {
            positive("track.contact.hertz_constant", k)?;
        }
        positive("track.contact.rail_crown_radius", self.rail_crown_radius)?;
        positive("track.contact.young", self.young)?;
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(TrackError::Field(FieldError::new(
                "track.contact.poisson",
                self.poisson,
                "Poisson's ratio must be in (-1, 0.5)",
            )));
        }
        Ok(())
    }
}

/// The local defects of a run (empty list = smooth track). Identical and in phase on both
/// rails.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DefectConfig {
    /// Defects, in any order; rail defects that overlap or lie within a wheel's reach of each
    /// other are combined into one rail shape (a switch: a step-up then a pulse; a crossing:
    /// two gaps).
    pub list: Vec<DefectSpec>,
}

/// One local defect; `x` is its start along the track in m (for a flat: where the flat's
/// centre first meets the rail; it repeats every 2 pi Rw). `kind` is written in snake case
/// ("step_up"); the sweep file's kebab case ("step-up", "negative-pulse") is accepted too.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DefectSpec {
    /// Rail level rises linearly by `height` over `length` (foundation transition).
    Ramp { x: f64, height: f64, length: f64 },
    /// Rail level rises by `height` at `x`.
    #[serde(alias = "step-up")]
    StepUp { x: f64, height: f64 },
    /// Rail level drops by `height` at `x`.
    #[serde(alias = "step-down")]
    StepDown { x: f64, height: f64 },
    /// A bump of `height` and `length` starting at `x`.
    Pulse { x: f64, height: f64, length: f64 },
    /// A gap of `length` starting at `x` (negative pulse; the wheel bridges it).
    #[serde(alias = "negative-pulse")]
    Gap { x: f64, length: f64 },
    /// A flat of chord `length` on wheelset `wheelset` (0 = leading), meeting the rail at `x`.
    #[serde(alias = "wheel-flat")]
    WheelFlat {
        x: f64,
        length: f64,
        wheelset: usize,
    },
}

impl DefectSpec {
    /// Where the defect starts along the track (m).
    pub fn x(&self) -> f64 {
        match *self {
            DefectSpec::Ramp { x, .. }
            | DefectSpec::StepUp { x, .. }
            | DefectSpec::StepDown { x, .. }
            | DefectSpec::Pulse { x, .. }
            | DefectSpec::Gap { x, .. }
            | DefectSpec::WheelFlat { x, .. } => x,
        }
    }
}

impl std::fmt::Display for DefectSpec {
    /// E.g. "ramp 5 mm over 200 mm at x = 0.00 m".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mm = |v: f64| v * 1e3;
        match *self {
            DefectSpec::Ramp { height, length, .. } => {
                write!(f, "ramp {:.1} mm over {:.0} mm", mm(height), mm(length))?
            }
            DefectSpec::StepUp { height, .. } => write!(f, "step-up joint {:.1} mm", mm(height))?,
            DefectSpec::StepDown { height, .. } => {
                write!(f, "step-down joint {:.1} mm", mm(height))?
            }
            DefectSpec::Pulse { height, length, .. } => {
                write!(f, "pulse joint {:.1} mm x {:.0} mm", mm(height), mm(length))?
            }
            DefectSpec::Gap { length, .. } => write!(f, "gap {:.0} mm", mm(length))?,
            DefectSpec::WheelFlat {
                length, wheelset, ..
            } => write!(f, "wheel flat {:.0} mm on wheelset {wheelset}", mm(length))?,
        }
        write!(f, " at x = {:.2} m", self.x())
    }
}

impl DefectConfig {
    /// The paper's reference size of each defect type, at `x`.
    pub fn reference(kind: &str, x: f64) -> Option<DefectSpec> {
        Some(match kind {
            "ramp" => DefectSpec::Ramp {
                x,
                height: 0.010,
                length: 0.200,
            },
            "step_up" | "step-up" => DefectSpec::StepUp { x, height: 0.005 },
            "step_down" | "step-down" => DefectSpec::StepDown { x, height: 0.005 },
            "pulse" => DefectSpec::Pulse {
                x,
                height: 0.005,
                length: 0.010,
            },
            "gap" | "negative-pulse" => DefectSpec::Gap { x, length: 0.020 },
            "wheel_flat" | "wheel-flat" => DefectSpec::WheelFlat {
                x,
                length: 0.030,
                wheelset: 0,
            },
            _ => return None,
        })
    }

    /// Checks every defect against the wheel radius and the number of wheelsets.
    pub fn validate(&self, wheel_radius: f64, wheelsets: usize) -> Result<(), TrackError> {
        for (i, d) in self.list.iter().enumerate() {
            let at = format!("defects.list[{i}]");
            match *d {
                DefectSpec::Ramp { x, height, length }
                | DefectSpec::Pulse { x, height, length } => {
                    finite(&format!("{at}.x"), x)?;
                    local(&format!("{at}.height"), height, MAX_DEFECT_HEIGHT)?;
                    positive(&format!("{at}.length"), length)?;
                }
                DefectSpec::StepUp { x, height } | DefectSpec::StepDown { x, height } => {
                    finite(&format!("{at}.x"), x)?;
                    positive(&format!("{at}.height"), height)?;
                    if height >= wheel_radius {
                        return Err(TrackError::Field(FieldError::new(
                            format!("{at}.height"),
                            height,
                            format!("a step must be lower than the wheel radius {wheel_radius}"),
                        )));
                    }
                    local(&format!("{at}.height"), height, MAX_DEFECT_HEIGHT)?;
                }
                DefectSpec::Gap { x, length } => {
                    finite(&format!("{at}.x"), x)?;
                    positive(&format!("{at}.length"), length)?;
                    if length >= 2.0 * wheel_radius {
                        return Err(TrackError::Field(FieldError::new(
                            format!("{at}.length"),
                            length,
                            format!(
                                "a gap must be shorter than the wheel diameter {}",
                                2.0 * wheel_radius
                            ),
                        )));
                    }
                    local(&format!("{at}.length"), length, MAX_DEFECT_CHORD)?;
                }
                DefectSpec::WheelFlat {
                    x,
                    length,
                    wheelset,
                } => {
                    finite(&format!("{at}.x"), x)?;
                    positive(&format!("{at}.length"), length)?;
                    let circumference = 2.0 * std::f64::consts::PI * wheel_radius;
                    if length >= 2.0 * wheel_radius {
                        return Err(TrackError::Field(FieldError::new(
                            format!("{at}.length"),
                            length,
                            format!(
                                "a flat's chord must be shorter than the wheel diameter {} (circumference {circumference:.3})",
                                2.0 * wheel_radius
                            ),
                        )));
                    }
                    local(&format!("{at}.length"), length, MAX_DEFECT_CHORD)?;
                    if wheelset >= wheelsets {
                        return Err(TrackError::Field(FieldError::new(
                            format!("{at}.wheelset"),
                            wheelset,
                            format!("the train has wheelsets 0..{}", wheelsets.saturating_sub(1)),
                        )));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Largest height of a rail defect (m): beyond it the contact model of a local defect does
/// not apply (a 1 m ramp gave 1270 x the static wheel load).
pub const MAX_DEFECT_HEIGHT: f64 = 0.05;
/// Largest gap length or wheel-flat chord (m).
pub const MAX_DEFECT_CHORD: f64 = 0.1;

/// A positive size of a local defect, at most `max`.
fn local(field: &str, value: f64, max: f64) -> Result<(), TrackError> {
    positive(field, value)?;
    if value > max {
        return Err(TrackError::Field(FieldError::new(
            field,
            format!("{value} m"),
            format!(
                "a local defect is at most {max} m ({} mm); larger ones are not local irregularities the contact model covers",
                max * 1e3
            ),
        )));
    }
    Ok(())
}

fn finite(field: &str, value: f64) -> Result<(), TrackError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TrackError::Field(FieldError::new(
            field,
            value,
            "must be finite",
        )))
    }
}
