//! The one-way coupling of the two steps: each sleeper's ground force (vehicle/track stage)
//! acts as a uniform traction over that sleeper's footprint on the embankment crest of the
//! soil model.

use serde::{Deserialize, Serialize};

use crate::soil::loads::{Footprint, LoadError, LoadSet, TimeFunction};
use crate::soil::model::SoilModel;
use crate::track::SleeperLoads;

/// `[coupling]`: how the sleeper loads reach the soil, and what is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CouplingConfig {
    /// Footprint of one sleeper on the ground along the track (m). Default 0.6: the ballast
    /// spreads each sleeper's load over its whole bay (sleeper spacing), so the footprints
    /// tile the track (assumed; the paper does not say).
    pub footprint_length: f64,
    /// Footprint across the track (m, centred on the track). Default 2.6 (sleeper length).
    pub footprint_width: f64,
    /// Also run the smooth-track reference passage beside the defect one. Default true.
    pub reference: bool,
    /// Soil time simulated after the last sleeper-load sample (s), so the waves reach the
    /// farthest receiver. Default 0.3.
    pub tail: f64,
}

impl Default for CouplingConfig {
    fn default() -> Self {
        Self {
            footprint_length: 0.6,
            footprint_width: 2.6,
            reference: true,
            tail: 0.3,
        }
    }
}

impl CouplingConfig {
    /// Checks every field; the message names it.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("coupling.footprint_length", self.footprint_length),
            ("coupling.footprint_width", self.footprint_width),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v}: must be a positive length in m"));
            }
        }
        if !(self.tail.is_finite() && self.tail >= 0.0) {
            return Err(format!("coupling.tail = {}: must be >= 0 s", self.tail));
        }
        Ok(())
    }

    /// Soil time needed to apply `loads` and let the waves travel on.
    pub fn duration(&self, loads: &SleeperLoads) -> f64 {
        loads.times.last().copied().unwrap_or(0.0) + self.tail
    }
}

/// One footprint load per sleeper, with its force history (N, positive pushing the ground
/// down). On a half model (symmetry plane y = 0) only the half footprint y >= 0 is meshed:
/// it carries half the sleeper's force.
pub fn sleeper_load_set(
    model: &SoilModel,
    loads: &SleeperLoads,
    cfg: &CouplingConfig,
    half_model: bool,
) -> Result<LoadSet, LoadError> {
    let half_width = cfg.footprint_width / 2.0;
    let (y, share) = if half_model {
        ([0.0, half_width], 0.5)
    } else {
        ([-half_width, half_width], 1.0)
    };
    let mut set = LoadSet::default();
    for (k, (&x, force)) in loads.x.iter().zip(&loads.force).enumerate() {
        let fp = Footprint {
            x: [
                x - cfg.footprint_length / 2.0,
                x + cfg.footprint_length / 2.0,
            ],
            y,
        };
        let f = TimeFunction::Table {
            time: loads.times.clone(),
            value: force.iter().map(|f| f * share).collect(),
        };
        set.add_footprint(
            model,
            fp,
            [0.0, 0.0, -1.0],
            f,
            &format!("sleeper {k} at x = {x:.3} m"),
        )?;
    }
    Ok(set)
}
