//! The `[defects]` table: the local rail and wheel defects of a run.

use serde::{Deserialize, Serialize};

use super::*;

/// The local defects of a run (empty list = smooth track). Identical and in phase on both
/// rails.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DefectConfig {
    /// Defects, in any order; rail defects that overlap or lie within a wheel's reach of each
    /// other are combined into one rail shape (a switch: a step-up then a pulse; a crossing:
    /// two gaps).
    pub list: Vec<DefectSpec>,
}

/// One local defect; `x` is its place along the track in m: the start of a ramp, pulse or
/// gap, the joint of a step, dipped or battered joint, the wheel's transfer to the nose of a
/// crossing, and for a flat where the flat's centre first meets the rail (it repeats every 2
/// pi Rw). `kind` is written in snake case ("step_up"); the sweep file's kebab case
/// ("step-up", "negative-pulse") is accepted too.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[schemars(transform = kind_aliases)]
pub enum DefectSpec {
    /// Rail level rises linearly by `height` over `length` (foundation transition).
    Ramp {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Rise of the rail level (m).
        #[schemars(transform = HEIGHT.schema())]
        height: f64,
        /// Length of the rise (m).
        #[schemars(transform = RAMP_LENGTH.schema())]
        length: f64,
    },
    /// Rail level rises by `height` at `x`.
    #[serde(alias = "step-up")]
    StepUp {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Rise of the rail level (m).
        #[schemars(transform = STEP_HEIGHT.schema())]
        height: f64,
    },
    /// Rail level drops by `height` at `x`.
    #[serde(alias = "step-down")]
    StepDown {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Drop of the rail level (m).
        #[schemars(transform = STEP_HEIGHT.schema())]
        height: f64,
    },
    /// A bump of `height` and `length` starting at `x`.
    Pulse {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Height of the bump (m).
        #[schemars(transform = STEP_HEIGHT.schema())]
        height: f64,
        /// Length of the bump (m).
        #[schemars(transform = RAMP_LENGTH.schema())]
        length: f64,
    },
    /// A gap of `length` starting at `x` (negative pulse; the wheel bridges it).
    #[serde(alias = "negative-pulse")]
    Gap {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Length of the gap (m).
        #[schemars(transform = CHORD.schema())]
        length: f64,
    },
    /// A flat of chord `length` on wheelset `wheelset` (0 = leading), meeting the rail at `x`.
    #[serde(alias = "wheel-flat")]
    WheelFlat {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Chord of the flat (m).
        #[schemars(transform = CHORD.schema())]
        length: f64,
        /// The wheelset with the flat, 0 the leading one.
        #[serde(deserialize_with = "wheelset_index")]
        wheelset: usize,
    },
    /// A dipped rail joint, the classic P1/P2 case: both rail ends bent down to `depth` at
    /// the joint `x`, each over 4 depth / angle as -depth (1 - u)^2 (u the distance from the
    /// joint over that length), so they meet at the total dip angle `angle` (rad, Jenkins et
    /// al.'s 2 alpha) and join the level rail with zero slope.
    #[serde(alias = "dipped-joint")]
    DippedJoint {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Total dip angle at the joint (rad).
        #[schemars(transform = DIP_ANGLE.schema())]
        angle: f64,
        /// Depth of the rail ends at the joint (m).
        #[schemars(transform = HEIGHT.schema())]
        depth: f64,
    },
    /// A step-up joint whose receiving rail end is battered: at `x` the rail rises to
    /// `height - depth` (a dip where `depth > height`), then linearly to `height` over
    /// `length`, the chamfer the wheels have worn into the rail end.
    #[serde(alias = "battered-joint")]
    BatteredJoint {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Rise of the receiving rail over the joint (m).
        #[schemars(transform = HEIGHT.schema())]
        height: f64,
        /// Depth of the chamfer at the rail end (m).
        #[schemars(transform = HEIGHT.schema())]
        depth: f64,
        /// Length of the chamfer (m).
        #[schemars(transform = SLOPE_LENGTH.schema())]
        length: f64,
    },
    /// The wheel's path over a crossing: its contact on the wing rail falls by `depth` over
    /// `length` to the transfer point `x`, where the nose takes it and lifts it back over
    /// `nose_length`, each side bent as a dipped joint's: a kink of 2 depth (1 / length + 1 /
    /// nose_length) at the transfer.
    #[serde(alias = "crossing-nose")]
    CrossingNose {
        /// Where along the track (m).
        #[schemars(transform = crate::field::COORDINATE.schema())]
        x: f64,
        /// Fall of the wheel's contact on the wing rail (m).
        #[schemars(transform = HEIGHT.schema())]
        depth: f64,
        /// Length of the wing rail's slope (m).
        #[schemars(transform = SLOPE_LENGTH.schema())]
        length: f64,
        /// Length of the nose's slope (m).
        #[schemars(transform = SLOPE_LENGTH.schema())]
        nose_length: f64,
    },
}

/// Each `kind` with its `#[serde(alias)]` above, the sweep file's kebab-case spelling.
const KIND_ALIASES: [(&str, &str); 7] = [
    ("step_up", "step-up"),
    ("step_down", "step-down"),
    ("gap", "negative-pulse"),
    ("wheel_flat", "wheel-flat"),
    ("dipped_joint", "dipped-joint"),
    ("battered_joint", "battered-joint"),
    ("crossing_nose", "crossing-nose"),
];

/// The schema of each variant's `kind` accepts its alias too, as the loader does.
fn kind_aliases(schema: &mut schemars::Schema) {
    let Some(serde_json::Value::Array(variants)) = schema.get_mut("oneOf") else {
        return;
    };
    for variant in variants {
        let Some(serde_json::Value::Object(kind)) = variant.pointer_mut("/properties/kind") else {
            continue;
        };
        let name = kind.get("const").and_then(|c| c.as_str()).unwrap_or("");
        if let Some(&(name, alias)) = KIND_ALIASES.iter().find(|(n, _)| *n == name) {
            kind.remove("const");
            kind.insert("enum".into(), serde_json::json!([name, alias]));
        }
    }
}

/// A wheel flat's wheelset: a whole number from 0 (serde's own message inside a tagged
/// table names neither the key nor its line).
fn wheelset_index<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    let v = f64::deserialize(d)?;
    if v >= 0.0 && v.fract() == 0.0 && v <= 1e6 {
        Ok(v as usize)
    } else {
        Err(serde::de::Error::custom(format!(
            "wheelset = {}: must be a wheelset's index along the train, 0 (the leading one) or more",
            crate::field::number(v)
        )))
    }
}

impl DefectSpec {
    /// A dipped joint's total dip angle 2 alpha where a sweep or `reference` does not give
    /// it (rad): 20 mrad, a typical worn joint (Jenkins et al. 1974 measured up to 30).
    pub const DIP_ANGLE: f64 = 0.02;
    /// A battered joint's chamfer depth where not given (m), assumed: 3 mm, deeper than its
    /// reference 2 mm step, so the wheel first drops.
    pub const BATTER_DEPTH: f64 = 0.003;
    /// A crossing's nose slope length where not given (m), assumed.
    pub const NOSE_LENGTH: f64 = 0.15;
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
            | DefectSpec::WheelFlat { x, .. }
            | DefectSpec::DippedJoint { x, .. }
            | DefectSpec::BatteredJoint { x, .. }
            | DefectSpec::CrossingNose { x, .. } => x,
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
            DefectSpec::DippedJoint { angle, depth, .. } => write!(
                f,
                "dipped joint {:.1} mm deep, dip angle {:.1} mrad",
                mm(depth),
                angle * 1e3
            )?,
            DefectSpec::BatteredJoint {
                height,
                depth,
                length,
                ..
            } => write!(
                f,
                "battered joint: {:.1} mm step-up battered {:.1} mm over {:.0} mm",
                mm(height),
                mm(depth),
                mm(length)
            )?,
            DefectSpec::CrossingNose {
                depth,
                length,
                nose_length,
                ..
            } => write!(
                f,
                "crossing nose: {:.1} mm dip over {:.0} mm, nose {:.0} mm",
                mm(depth),
                mm(length),
                mm(nose_length)
            )?,
        }
        write!(f, " at x = {:.2} m", self.x())
    }
}

impl DefectConfig {
    /// The paper's reference size of each defect type, at `x` (for the joints and the
    /// crossing added since: typical sizes, assumed).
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
            "dipped_joint" | "dipped-joint" => DefectSpec::DippedJoint {
                x,
                angle: DefectSpec::DIP_ANGLE,
                depth: 0.005,
            },
            "battered_joint" | "battered-joint" => DefectSpec::BatteredJoint {
                x,
                height: 0.002,
                depth: DefectSpec::BATTER_DEPTH,
                length: 0.150,
            },
            "crossing_nose" | "crossing-nose" => DefectSpec::CrossingNose {
                x,
                depth: 0.0015,
                length: 0.500,
                nose_length: DefectSpec::NOSE_LENGTH,
            },
            _ => return None,
        })
    }

    /// Checks every defect against the wheel radius and the number of wheelsets.
    pub fn validate(&self, wheel_radius: f64, wheelsets: usize) -> Result<(), TrackError> {
        for (i, d) in self.list.iter().enumerate() {
            let at = format!("defects.list[{i}]");
            match *d {
                DefectSpec::Ramp { x, height, length } => {
                    finite(&format!("{at}.x"), x)?;
                    local(&format!("{at}.height"), height, MAX_DEFECT_HEIGHT)?;
                    RAMP_LENGTH.check(&format!("{at}.length"), length)?;
                }
                DefectSpec::Pulse { x, height, length } => {
                    finite(&format!("{at}.x"), x)?;
                    corner_height(&format!("{at}.height"), height, wheel_radius, "a bump")?;
                    RAMP_LENGTH.check(&format!("{at}.length"), length)?;
                }
                DefectSpec::StepUp { x, height } | DefectSpec::StepDown { x, height } => {
                    finite(&format!("{at}.x"), x)?;
                    corner_height(&format!("{at}.height"), height, wheel_radius, "a step")?;
                }
                DefectSpec::Gap { x, length } => {
                    finite(&format!("{at}.x"), x)?;
                    CHORD.check(&format!("{at}.length"), length)?;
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
                    CHORD.check(&format!("{at}.length"), length)?;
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
                DefectSpec::DippedJoint { x, angle, depth } => {
                    finite(&format!("{at}.x"), x)?;
                    local(&format!("{at}.depth"), depth, MAX_DEFECT_HEIGHT)?;
                    positive(&format!("{at}.angle"), angle)?;
                    if angle > MAX_DIP_ANGLE {
                        return Err(TrackError::Field(FieldError::new(
                            format!("{at}.angle"),
                            angle,
                            format!(
                                "a dip angle (rad, both sides together) is at most {MAX_DIP_ANGLE}; a steeper dip is a step"
                            ),
                        )));
                    }
                    // A side too short is a depth too small; one too long, an angle too small.
                    let side = 4.0 * depth / angle;
                    let blamed = if side < MIN_SLOPE_LENGTH {
                        "depth"
                    } else {
                        "angle"
                    };
                    slope(
                        &format!("{at}.{blamed}"),
                        side,
                        "each side (4 depth / angle)",
                    )?;
                }
                DefectSpec::BatteredJoint {
                    x,
                    height,
                    depth,
                    length,
                } => {
                    finite(&format!("{at}.x"), x)?;
                    local(&format!("{at}.height"), height, MAX_DEFECT_HEIGHT)?;
                    local(&format!("{at}.depth"), depth, MAX_DEFECT_HEIGHT)?;
                    positive(&format!("{at}.length"), length)?;
                    slope(&format!("{at}.length"), length, "the chamfer")?;
                }
                DefectSpec::CrossingNose {
                    x,
                    depth,
                    length,
                    nose_length,
                } => {
                    finite(&format!("{at}.x"), x)?;
                    local(&format!("{at}.depth"), depth, MAX_DEFECT_HEIGHT)?;
                    for (name, l) in [("length", length), ("nose_length", nose_length)] {
                        positive(&format!("{at}.{name}"), l)?;
                        slope(&format!("{at}.{name}"), l, "a crossing's slope")?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// A ramp's or pulse's length (m): a shorter one is a step (its slope past any wheel's
/// reach), a longer change of level is track geometry.
const RAMP_LENGTH: crate::field::Bounds = crate::field::Bounds::within(1e-3, 100.0, "m");

/// A gap's length or a wheel flat's chord (m): a shorter one is below the contact patch's
/// size (about 1 cm), so the wheel never feels it, and its time step would vanish.
/// The largest, [`MAX_DEFECT_CHORD`], is checked after the wheel's diameter, each with its
/// own message.
const CHORD: crate::field::Bounds = crate::field::Bounds::within(1e-3, 1e5, "m");

/// Shortest slope of a joint or crossing (m).
const MIN_SLOPE_LENGTH: f64 = 1e-3;

/// Lowest step or bump (m): its corner's chord sqrt(2 R h) is then about 1 mm on a 0.46 m
/// wheel.
const MIN_STEP_HEIGHT: f64 = 1e-6;
/// The schema's bounds of a step's or a bump's height, as [`corner_height`] checks them
/// (the wheel radius, a bound of its own, aside).
const STEP_HEIGHT: crate::field::Bounds =
    crate::field::Bounds::within(MIN_STEP_HEIGHT, MAX_DEFECT_HEIGHT, "m");

/// The schema's bounds of what `validate` checks by [`local`] and [`slope`]: a defect's
/// height or depth, a dip angle, a joint's or crossing's slope length.
const HEIGHT: crate::field::Bounds = crate::field::Bounds::positive(MAX_DEFECT_HEIGHT, "m");
const DIP_ANGLE: crate::field::Bounds = crate::field::Bounds::positive(MAX_DIP_ANGLE, "rad");
const SLOPE_LENGTH: crate::field::Bounds =
    crate::field::Bounds::within(MIN_SLOPE_LENGTH, MAX_JOINT_SLOPE_LENGTH, "m");

/// The height of a step or a bump (`what`, in words): positive, at least
/// [`MIN_STEP_HEIGHT`], below the wheel radius and at most [`MAX_DEFECT_HEIGHT`].
fn corner_height(
    field: &str,
    height: f64,
    wheel_radius: f64,
    what: &str,
) -> Result<(), TrackError> {
    positive(field, height)?;
    // The wheel climbs the corner on a chord of sqrt(2 R h), which sets the automatic step:
    // below a micrometre (rail roughness) it would ask for steps too short to integrate.
    if height < MIN_STEP_HEIGHT {
        return Err(TrackError::Field(FieldError::new(
            field,
            height,
            format!(
                "{what} must be at least {MIN_STEP_HEIGHT} m high (lower is roughness: [track.roughness])"
            ),
        )));
    }
    if height >= wheel_radius {
        return Err(TrackError::Field(FieldError::new(
            field,
            height,
            format!("{what} must be lower than the wheel radius {wheel_radius}"),
        )));
    }
    local(field, height, MAX_DEFECT_HEIGHT)
}

/// A joint's or crossing's slope length `length` (m), what it is in words, at most
/// [`MAX_JOINT_SLOPE_LENGTH`].
fn slope(field: &str, length: f64, what: &str) -> Result<(), TrackError> {
    if length < MIN_SLOPE_LENGTH {
        return Err(TrackError::Field(FieldError::about(
            field,
            format!(
                "{what} is {} m long, at least {MIN_SLOPE_LENGTH} m; a shorter one is a step (its time step would vanish)",
                crate::field::number(length)
            ),
        )));
    }
    if length > MAX_JOINT_SLOPE_LENGTH {
        return Err(TrackError::Field(FieldError::about(
            field,
            format!(
                "{what} is {length} m long, at most {MAX_JOINT_SLOPE_LENGTH} m; a longer dip is track geometry, which [track.roughness] describes"
            ),
        )));
    }
    Ok(())
}
