//! `[coupling]`: how the sleeper loads reach the soil (footprints, taper, low-pass), and
//! what is run (the reference passage, the tail after the loads). The prediction applies
//! it (`prediction::coupling`).

use serde::{Deserialize, Serialize};

use crate::field::FieldError;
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
    /// Length over which the sleeper loads fade in and out at the ends of the loaded
    /// stretch (m, cosine taper), so the train does not appear on the ground at once.
    /// Default 3.
    pub taper_length: f64,
    /// The sleeper loads are low-passed here before they reach the soil (Hz, zero phase,
    /// raised-cosine roll-off to 1.25 x): default the highest frequency the mesh resolves
    /// in the region of interest, since the mesh cannot carry more.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub low_pass: Option<f64>,
}

impl Default for CouplingConfig {
    fn default() -> Self {
        Self {
            footprint_length: 0.6,
            footprint_width: 2.6,
            reference: true,
            tail: 0.3,
            taper_length: 3.0,
            low_pass: None,
        }
    }
}

impl CouplingConfig {
    /// Checks every field; the message names it.
    pub fn validate(&self) -> Result<(), FieldError> {
        for (name, v) in [
            ("coupling.footprint_length", self.footprint_length),
            ("coupling.footprint_width", self.footprint_width),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(FieldError::new(name, v, "must be a positive length in m"));
            }
        }
        if !(self.tail.is_finite() && self.tail >= 0.0) {
            return Err(FieldError::new(
                "coupling.tail",
                self.tail,
                "must be >= 0 s",
            ));
        }
        if !(self.taper_length.is_finite() && self.taper_length >= 0.0) {
            return Err(FieldError::new(
                "coupling.taper_length",
                self.taper_length,
                "must be >= 0 m (0 = no taper)",
            ));
        }
        if let Some(f) = self.low_pass
            && !(f.is_finite() && f > 0.0)
        {
            return Err(FieldError::new(
                "coupling.low_pass",
                f,
                "must be a positive frequency in Hz",
            ));
        }
        Ok(())
    }

    /// Soil time needed to apply `loads` and let the waves travel on.
    pub fn duration(&self, loads: &SleeperLoads) -> f64 {
        self.record_length(loads.times.last().copied().unwrap_or(0.0))
    }

    /// Soil time for loads that end at `loads_end` (s): the loads plus `tail`, and never
    /// less than the indicators' shortest record (a fast or short train passes in less).
    pub fn record_length(&self, loads_end: f64) -> f64 {
        (loads_end + self.tail).max(crate::metrics::MIN_DURATION_S)
    }
}
