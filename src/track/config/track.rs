//! The `[track]` table: rail, pads, sleepers, ballast, foundation, contact, and how the
//! passage is run.

use serde::{Deserialize, Serialize};

use super::*;
use crate::field::{Bounded, Bounds, COORDINATE, DISTANCE, check_all, warnings_of};
use crate::soil::mesh::structured::BedLayer;
use crate::track::roughness::RoughnessConfig;

/// Rail bending stiffness EI (N m^2).
const RAIL_EI: Bounds = Bounds::positive(1e9, "N m^2").usually(
    1e6,
    1e7,
    "grooved and light rails to 60E1's 6.4 MN m^2 (EN 13674-1 and EN 14811 profiles)",
);
/// Rail mass per length (kg/m).
const RAIL_MASS: Bounds = Bounds::positive(1e3, "kg/m").usually(
    40.0,
    80.0,
    "EN 13674-1 rails, 49E1 to 60E1, and grooved tram rails",
);
/// Sleeper spacing (m): below 0.1 m no track, above 5 m no support of a rail.
const SLEEPER_SPACING: Bounds = Bounds::within(0.1, 5.0, "m").usually(
    0.5,
    0.75,
    "ballasted track: 0.6 m on European main lines, up to 0.75 m on light rail",
);
/// Half-sleeper mass (kg): from 1 mg, so that a near-massless sleeper can stand in for none
/// (the closed-form checks of `tests/track_dynamics.rs`); the usual range warns far above.
const SLEEPER_MASS: Bounds = Bounds::within(1e-6, 1e4, "kg").usually(
    30.0,
    200.0,
    "half a timber sleeper (about 45 kg) to half a heavy concrete monoblock",
);
/// Railpad stiffness (N/m).
const RAILPAD_STIFFNESS: Bounds = Bounds::within(1e5, 1e12, "N/m").usually(
    2e7,
    3e9,
    "soft to stiff railpads (Thompson, Railway Noise and Vibration, 2009, ch. 3)",
);
/// Ballast stiffness per rail and sleeper (N/m).
const BALLAST_STIFFNESS: Bounds = Bounds::within(1e5, 1e12, "N/m").usually(
    2e7,
    2e9,
    "the ballast under one rail's sleeper, soft to stiff (Thompson 2009, ch. 3; Watermael 361 MN/m)",
);
/// Ballast mass per rail and sleeper (kg).
const BALLAST_MASS: Bounds = Bounds::within(0.0, 1e4, "kg").usually(
    0.0,
    1000.0,
    "the ballast pyramid under half a sleeper, about 400 kg (Zhai, Wang and Lin 2004)",
);
/// A floating slab's bending stiffness per rail (N m^2).
const SLAB_EI: Bounds = Bounds::positive(1e12, "N m^2");
/// A floating slab's mass per length per rail (kg/m).
const SLAB_MASS: Bounds = Bounds::positive(1e5, "kg/m");
/// The rail beyond the outermost axles (m): at least 5 m.
const END_MARGIN: Bounds = Bounds::within(5.0, 1e5, "m");
/// A given track time step (s): the contact needs about 1e-5 s.
const TIME_STEP: Bounds = Bounds::within(1e-8, 1e-2, "s");
/// The recorded outputs' interval (s): a warning says when it is too coarse for the band.
const OUTPUT_INTERVAL: Bounds = Bounds::within(1e-6, 0.1, "s");
/// Most rail elements per sleeper bay.
const MAX_ELEMENTS_PER_BAY: usize = 100;

/// Discretely supported track, per rail (model.md, Watermael), and how the passage is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TrackConfig {
    /// Rail bending stiffness EI in N m^2. Default 6.42e6.
    #[schemars(transform = RAIL_EI.schema())]
    pub rail_bending_stiffness: f64,
    /// Rail mass per length in kg/m. Default 60.
    #[schemars(transform = RAIL_MASS.schema())]
    pub rail_mass: f64,
    /// Sleeper spacing in m. Default 0.60.
    #[schemars(transform = SLEEPER_SPACING.schema())]
    pub sleeper_spacing: f64,
    /// Sleeper type (sets `sleeper_mass` unless given): concrete-monoblock (the default) |
    /// twin-block | timber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sleeper: Option<SleeperType>,
    /// Mass of the half sleeper under one rail in kg. Default the sleeper type's (150 for the
    /// paper's concrete monoblock).
    #[schemars(transform = SLEEPER_MASS.schema())]
    pub sleeper_mass: Option<f64>,
    /// Railpad class (sets `railpad_stiffness` and `railpad_damping` unless given): soft |
    /// standard (the default, the paper's pad) | stiff.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub railpad: Option<RailpadClass>,
    /// Railpad stiffness in N/m. Default the class's (550e6).
    #[schemars(transform = RAILPAD_STIFFNESS.schema())]
    pub railpad_stiffness: Option<f64>,
    /// Railpad damping in N s/m. Default the class's (68e3).
    #[schemars(transform = DAMPING.schema())]
    pub railpad_damping: Option<f64>,
    /// Ballast stiffness in N/m. Default 361e6.
    #[schemars(transform = BALLAST_STIFFNESS.schema())]
    pub ballast_stiffness: f64,
    /// Ballast damping in N s/m. Default 55e3.
    #[schemars(transform = DAMPING.schema())]
    pub ballast_damping: f64,
    /// linear (default) | tensionless: the ballast's force law (see [`BallastLaw`]).
    pub ballast: BallastLaw,
    /// `[track.under_sleeper_pad]`: a resilient pad under each sleeper, between it and the
    /// ballast (per rail and sleeper). Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub under_sleeper_pad: Option<ResilientLayer>,
    /// `[track.ballast_mat]`: a sub-ballast mat under the ballast, between it and the ground
    /// (per rail and sleeper bay). Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ballast_mat: Option<ResilientLayer>,
    /// Mass of the ballast under one rail and sleeper (kg), lumped half at its top and half
    /// at its bottom. Default 0 (the paper's massless ballast spring), or, with an
    /// under-sleeper pad or a ballast mat, [`DEFAULT_BALLAST_MASS`] (they need a mass
    /// between them and the ballast).
    #[schemars(transform = BALLAST_MASS.schema())]
    pub ballast_mass: Option<f64>,
    /// `[track.floating_slab]`: the rail's fasteners on a concrete slab beam on discrete
    /// bearings, in place of sleepers and ballast. Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floating_slab: Option<FloatingSlab>,
    /// `[track.slab_track]`: the rail's fasteners on a concrete slab that is part of the
    /// soil mesh, in place of sleepers and ballast. Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slab_track: Option<SlabTrack>,
    /// Rail beam elements per sleeper bay. Default 3.
    pub elements_per_bay: usize,
    /// Position of one sleeper along x in m (sleepers at this + k * spacing). Default 0.3:
    /// a defect at x = 0 lies mid-bay.
    #[schemars(transform = COORDINATE.schema())]
    pub sleeper_origin: f64,
    /// Coupled lumped-mass foundation under the sleepers.
    pub foundation: FoundationConfig,
    /// Wheel/rail Hertz contact.
    pub contact: ContactConfig,
    /// Sleepers whose loads are exported: x in [export_from, export_to] (m). Default -15.
    #[schemars(transform = COORDINATE.schema())]
    pub export_from: f64,
    /// Upper end of the exported sleepers (m). Default 15.
    #[schemars(transform = COORDINATE.schema())]
    pub export_to: f64,
    /// The first axle starts this far before `export_from`, the last axle stops this far
    /// after `export_to` (m). Default 10.
    #[schemars(transform = DISTANCE.schema())]
    pub lead_in: f64,
    /// Rail beyond the outermost axles at start and end (m, at least 5): ends far enough not
    /// to disturb the result. Default 20.
    #[schemars(transform = END_MARGIN.schema())]
    pub end_margin: f64,
    /// Model only the rail around the train (default true): a track model reaching
    /// `end_margin` beyond the outermost axles moves with the train bay by bay, so a long
    /// loaded stretch costs steps, not dofs. false: one model of the whole travel. With the
    /// tensionless ballast the whole travel is always modelled: its sleepers lift off far
    /// ahead of and behind the train (the rail's waves after an impact), which a window
    /// would cut; nor with a floating slab ([`TrackConfig::window`]).
    pub moving_window: bool,
    /// Time step in s, taken throughout; default: chosen from the contact dynamics and the
    /// defect lengths, with coarse steps of about 5e-4 s while no wheel is near a rail
    /// defect (linear ballast, no wheel flat or roughness).
    #[schemars(transform = TIME_STEP.schema())]
    pub time_step: Option<f64>,
    /// Interval of the recorded outputs in s (sleeper loads, contact forces, vehicle);
    /// rounded to a whole number of steps. Default 1e-4.
    #[schemars(transform = OUTPUT_INTERVAL.schema())]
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
            sleeper: None,
            sleeper_mass: None,
            railpad: None,
            railpad_stiffness: None,
            railpad_damping: None,
            ballast_stiffness: 361e6,
            ballast_damping: 55e3,
            ballast: BallastLaw::Linear,
            under_sleeper_pad: None,
            ballast_mat: None,
            ballast_mass: None,
            floating_slab: None,
            slab_track: None,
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

/// A resilient layer in the track's support (per rail and sleeper).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ResilientLayer {
    /// Stiffness in N/m.
    #[schemars(transform = STIFFNESS.schema())]
    pub stiffness: f64,
    /// Damping in N s/m. Default 0.
    #[serde(default)]
    #[schemars(transform = DAMPING.schema())]
    pub damping: f64,
}

/// A floating slab, per rail (half the slab): a continuous Euler-Bernoulli beam under the
/// rail's fasteners (the railpads, at `sleeper_spacing`), on a bearing (steel spring or
/// elastomer) under every fastener, onto the ground. A design with bearings further apart
/// is entered with the same stiffness per metre of track; the slab's bounce frequency
/// f0 = sqrt(k_b / (m s)) / 2 pi is the same.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FloatingSlab {
    /// Bending stiffness EI in N m^2 (per rail).
    #[schemars(transform = SLAB_EI.schema())]
    pub bending_stiffness: f64,
    /// Mass per length in kg/m (per rail).
    #[schemars(transform = SLAB_MASS.schema())]
    pub mass: f64,
    /// Stiffness of the bearing under each fastener in N/m (per rail).
    #[schemars(transform = STIFFNESS.schema())]
    pub bearing_stiffness: f64,
    /// Damping of the bearing in N s/m. Default 0.
    #[serde(default)]
    #[schemars(transform = DAMPING.schema())]
    pub bearing_damping: f64,
}

impl FloatingSlab {
    /// The slab's bounce frequency on its bearings, rigid (Hz), with sleepers `spacing` m
    /// apart.
    pub fn bounce_hz(&self, spacing: f64) -> f64 {
        (self.bearing_stiffness / (self.mass * spacing)).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

/// A slab track: the rail on its fasteners (the railpads, `sleeper_spacing` apart) on a
/// concrete slab, on an optional hydraulically bonded base, both layers of the soil mesh
/// along the track (their materials in `soil.materials`). The track stage takes the support
/// under each fastener from the soil model that holds them (the foundation fitted to its
/// receptance at the footprints), so the slab is counted once, and hands the soil the
/// fastener forces on the slab's top.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SlabTrack {
    /// The concrete slab: material, full width and thickness (m).
    pub slab: BedLayer,
    /// The hydraulically bonded base under it (at least as wide). Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<BedLayer>,
}

impl SlabTrack {
    /// The layers from the top down, each with its scenario field, for the mesh generator.
    pub fn bed(&self) -> Vec<(&'static str, &BedLayer)> {
        std::iter::once(("track.slab_track.slab", &self.slab))
            .chain(self.base.as_ref().map(|b| ("track.slab_track.base", b)))
            .collect()
    }

    /// The layers' total thickness (m).
    pub fn thickness(&self) -> f64 {
        self.bed().iter().map(|(_, l)| l.thickness).sum()
    }
}

/// The track bed of `track` in the soil mesh: its slab track's layers, or none.
pub fn track_bed(track: Option<&TrackConfig>) -> Vec<(&'static str, &BedLayer)> {
    track
        .and_then(|t| t.slab_track.as_ref())
        .map_or_else(Vec::new, SlabTrack::bed)
}

/// Ballast mass under one rail and sleeper when resilient layers need it (kg): the ballast
/// pyramid under half a concrete sleeper (0.35 m deep, spreading at 35 degrees, 1800
/// kg/m^3) after Zhai, Wang & Lin, "Modelling and experiment of railway ballast
/// vibrations", JSV 270 (2004) 673-683 (assumed dimensions).
pub const DEFAULT_BALLAST_MASS: f64 = 400.0;

/// Railpad classes: typical dynamic stiffnesses of soft (studded rubber, resilient
/// fastenings), standard and stiff (EVA, HDPE) pads, after the ranges in D. J. Thompson,
/// "Railway Noise and Vibration" (Elsevier 2009), ch. 3; standard is the paper's Watermael
/// pad. The damping keeps the paper's pad's ratio c / k = 1.24e-4 s (assumed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum RailpadClass {
    /// 100 MN/m, a resilient pad.
    Soft,
    /// 550 MN/m, the paper's Watermael pad.
    Standard,
    /// 1300 MN/m, a stiff pad.
    Stiff,
}

impl RailpadClass {
    /// (stiffness N/m, damping N s/m).
    pub fn values(self) -> (f64, f64) {
        const PAPER: (f64, f64) = (550e6, 68e3);
        let k = match self {
            RailpadClass::Soft => 100e6,
            RailpadClass::Standard => return PAPER,
            RailpadClass::Stiff => 1300e6,
        };
        (k, k * PAPER.1 / PAPER.0)
    }
}

/// Sleeper types by the mass under one rail: half a concrete monoblock (the paper's 150
/// kg), one block of a twin-block sleeper with half its tie bar (about 100 kg, assumed),
/// half a hardwood sleeper (about 45 kg, assumed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SleeperType {
    /// Half a concrete monoblock: 150 kg.
    ConcreteMonoblock,
    /// One block of a twin-block sleeper with half its tie bar: 100 kg.
    TwinBlock,
    /// Half a hardwood sleeper: 45 kg.
    Timber,
}

impl SleeperType {
    /// Mass under one rail (kg).
    pub fn mass(self) -> f64 {
        match self {
            SleeperType::ConcreteMonoblock => 150.0,
            SleeperType::TwinBlock => 100.0,
            SleeperType::Timber => 45.0,
        }
    }
}

impl TrackConfig {
    /// Half-sleeper mass (kg): given, or the sleeper type's.
    pub fn sleeper_mass(&self) -> f64 {
        self.sleeper_mass.unwrap_or_else(|| {
            self.sleeper
                .unwrap_or(SleeperType::ConcreteMonoblock)
                .mass()
        })
    }

    /// Railpad stiffness (N/m): given, or the class's.
    pub fn railpad_stiffness(&self) -> f64 {
        self.railpad_stiffness
            .unwrap_or_else(|| self.railpad.unwrap_or(RailpadClass::Standard).values().0)
    }

    /// Railpad damping (N s/m): given, or the class's.
    pub fn railpad_damping(&self) -> f64 {
        self.railpad_damping
            .unwrap_or_else(|| self.railpad.unwrap_or(RailpadClass::Standard).values().1)
    }

    /// An under-sleeper pad or a ballast mat is in the support.
    pub fn has_resilient_layers(&self) -> bool {
        self.under_sleeper_pad.is_some() || self.ballast_mat.is_some()
    }

    /// Ballast mass per rail and sleeper (kg).
    pub fn ballast_mass(&self) -> f64 {
        self.ballast_mass.unwrap_or(if self.has_resilient_layers() {
            DEFAULT_BALLAST_MASS
        } else {
            0.0
        })
    }

    /// Fills the defaults, so the resolved scenario names every value used.
    pub fn resolve(&mut self) {
        // A slab track has no sleeper: its mass stays out of the resolved scenario.
        if self.slab_track.is_none() {
            self.sleeper_mass = Some(self.sleeper_mass());
        }
        self.railpad_stiffness = Some(self.railpad_stiffness());
        self.railpad_damping = Some(self.railpad_damping());
        self.ballast_mass = Some(self.ballast_mass());
        if let Some(r) = self.roughness.as_mut() {
            r.resolve();
        }
    }

    /// The moving window's front margin (m), where the track model moves with the train.
    /// A floating slab spreads a wheel's load over metres (its characteristic length
    /// (4 EI s / k_b)^(1/4), about 5 m for a typical slab), so it is still deflected where
    /// a window would add undisturbed track ahead: the whole travel is modelled.
    pub fn window(&self) -> Option<f64> {
        (self.moving_window && self.ballast == BallastLaw::Linear && self.floating_slab.is_none())
            .then_some(self.end_margin)
    }

    /// The bounded values of the track, its layers, slab, foundation and contact.
    fn bounded(&self) -> Vec<Bounded> {
        let f = |name: &str| format!("track.{name}");
        let mut b = vec![
            (
                f("rail_bending_stiffness"),
                self.rail_bending_stiffness,
                RAIL_EI,
            ),
            (f("rail_mass"), self.rail_mass, RAIL_MASS),
            (f("sleeper_spacing"), self.sleeper_spacing, SLEEPER_SPACING),
            (f("sleeper_mass"), self.sleeper_mass(), SLEEPER_MASS),
            (
                f("railpad_stiffness"),
                self.railpad_stiffness(),
                RAILPAD_STIFFNESS,
            ),
            (f("railpad_damping"), self.railpad_damping(), DAMPING),
            (
                f("ballast_stiffness"),
                self.ballast_stiffness,
                BALLAST_STIFFNESS,
            ),
            (f("ballast_damping"), self.ballast_damping, DAMPING),
            (f("ballast_mass"), self.ballast_mass(), BALLAST_MASS),
            (f("sleeper_origin"), self.sleeper_origin, COORDINATE),
            (f("export_from"), self.export_from, COORDINATE),
            (f("export_to"), self.export_to, COORDINATE),
            (f("lead_in"), self.lead_in, DISTANCE),
            (f("end_margin"), self.end_margin, END_MARGIN),
            (f("output_interval"), self.output_interval, OUTPUT_INTERVAL),
        ];
        b.extend(self.time_step.map(|dt| (f("time_step"), dt, TIME_STEP)));
        for (name, layer) in [
            ("under_sleeper_pad", &self.under_sleeper_pad),
            ("ballast_mat", &self.ballast_mat),
        ] {
            if let Some(l) = layer {
                b.push((f(&format!("{name}.stiffness")), l.stiffness, STIFFNESS));
                b.push((f(&format!("{name}.damping")), l.damping, DAMPING));
            }
        }
        if let Some(slab) = &self.floating_slab {
            b.extend([
                (
                    f("floating_slab.bending_stiffness"),
                    slab.bending_stiffness,
                    SLAB_EI,
                ),
                (f("floating_slab.mass"), slab.mass, SLAB_MASS),
                (
                    f("floating_slab.bearing_stiffness"),
                    slab.bearing_stiffness,
                    STIFFNESS,
                ),
                (
                    f("floating_slab.bearing_damping"),
                    slab.bearing_damping,
                    DAMPING,
                ),
            ]);
        }
        b.extend(self.foundation.bounded());
        b.extend(self.contact.bounded());
        b
    }

    /// A slab track given with what belongs to a ballasted track or to a floating slab: the
    /// first such field is named.
    fn validate_slab_track(&self) -> Result<(), TrackError> {
        let d = TrackConfig::default();
        let given = [
            ("track.floating_slab", self.floating_slab.is_some()),
            ("track.under_sleeper_pad", self.under_sleeper_pad.is_some()),
            ("track.ballast_mat", self.ballast_mat.is_some()),
            ("track.ballast", self.ballast == BallastLaw::Tensionless),
            ("track.ballast_mass", self.ballast_mass() > 0.0),
            (
                "track.ballast_stiffness",
                self.ballast_stiffness != d.ballast_stiffness,
            ),
            (
                "track.ballast_damping",
                self.ballast_damping != d.ballast_damping,
            ),
            ("track.sleeper", self.sleeper.is_some()),
            ("track.sleeper_mass", self.sleeper_mass.is_some()),
        ];
        if let Some((field, _)) = given.iter().find(|(_, given)| *given) {
            return Err(TrackError::Field(FieldError::about(
                *field,
                "a slab track has the rail's fasteners on the slab, no sleepers and no \
                 ballast: leave out floating_slab, under_sleeper_pad, ballast_mat, the \
                 ballast's values and law, sleeper and sleeper_mass (the railpads are the \
                 fasteners, sleeper_spacing their spacing)",
            )));
        }
        if self.foundation.derive == FoundationDerivation::Lysmer && !self.foundation.all_given() {
            return Err(TrackError::Field(FieldError::new(
                "track.foundation.derive",
                "lysmer",
                "a slab track's support is the soil model with its slab: derive = \"fit\" \
                 fits it to that model's receptance at the fasteners (or give every \
                 track.foundation value); Lysmer's analog of the top soil leaves the slab out",
            )));
        }
        Ok(())
    }

    /// The values outside their usual range, as warnings (after [`TrackConfig::validate`]).
    pub fn warnings(&self) -> Vec<String> {
        warnings_of(&self.bounded())
    }

    /// Checks every field; the error names the field and the valid range.
    pub fn validate(&self) -> Result<(), TrackError> {
        check_all(&self.bounded())?;
        let mass = self.ballast_mass();

        if self.has_resilient_layers() && mass == 0.0 {
            return Err(TrackError::Field(FieldError::new(
                "track.ballast_mass",
                0,
                format!(
                    "an under-sleeper pad or a ballast mat acts against the ballast's mass: \
                     give it (e.g. {DEFAULT_BALLAST_MASS} kg per rail and sleeper) or leave \
                     it out"
                ),
            )));
        }
        if self.floating_slab.is_some() {
            // Name the part of the ballasted support that was given beside the slab.
            let given = [
                ("track.under_sleeper_pad", self.under_sleeper_pad.is_some()),
                ("track.ballast_mat", self.ballast_mat.is_some()),
                ("track.ballast", self.ballast == BallastLaw::Tensionless),
                ("track.ballast_mass", self.ballast_mass() > 0.0),
            ];
            if let Some((field, _)) = given.iter().find(|(_, given)| *given) {
                return Err(TrackError::Field(FieldError::about(
                    *field,
                    "a floating slab replaces the sleepers and the ballast: leave out \
                     under_sleeper_pad, ballast_mat, ballast_mass and the tensionless ballast",
                )));
            }
        }
        if self.slab_track.is_some() {
            self.validate_slab_track()?;
        }
        if self.has_resilient_layers() && self.ballast == BallastLaw::Tensionless {
            return Err(TrackError::Field(FieldError::about(
                "track.ballast",
                "the tensionless ballast is modelled between the sleeper and the ground: \
                 with an under-sleeper pad or a ballast mat use the linear ballast",
            )));
        }
        if !(1..=MAX_ELEMENTS_PER_BAY).contains(&self.elements_per_bay) {
            return Err(TrackError::Field(FieldError::new(
                "track.elements_per_bay",
                self.elements_per_bay,
                format!("need 1 to {MAX_ELEMENTS_PER_BAY} (3 or more recommended)"),
            )));
        }
        if self.export_from > self.export_to {
            return Err(TrackError::Field(FieldError::new(
                "track.export_from",
                self.export_from,
                format!("must be at most track.export_to = {}", self.export_to),
            )));
        }
        if let Some(r) = &self.roughness {
            r.validate()?;
        }
        self.foundation.validate()?;
        self.contact.validate()
    }
}

/// The force law of the ballast (the spring and damper between each sleeper and its
/// foundation mass).
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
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
