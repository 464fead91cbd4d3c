//! `[transfer]`: the soil-stage method (transfer functions, direct, or auto) and the
//! transfer functions' extent; `prediction::transfer` computes and uses them.

use serde::{Deserialize, Serialize};

use crate::field::FieldError;

/// How the soil stage of a prediction runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SoilMethod {
    /// Transfer functions where the model is invariant along the track, direct otherwise.
    #[default]
    Auto,
    /// One impulse run, then every passage by convolution (refused on a non-invariant mesh).
    Transfer,
    /// The sleeper loads drive the soil model directly, one run per passage.
    Direct,
}

impl SoilMethod {
    /// Name as written in scenarios and summaries.
    pub fn name(self) -> &'static str {
        match self {
            SoilMethod::Auto => "auto",
            SoilMethod::Transfer => "transfer",
            SoilMethod::Direct => "direct",
        }
    }
}

/// `[transfer]`: the soil-stage method and the transfer functions' extent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransferConfig {
    /// auto (default) | transfer | direct.
    pub method: SoilMethod,
    /// Length of the impulse responses (s). Default: the slowest surface wave's travel time
    /// over the farthest sleeper-point pair plus `ring` (written out once resolved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Time added to the farthest travel time for the default `duration` (s): the ringing
    /// of the layers after the waves have passed. Default 0.5.
    pub ring: f64,
    /// Along-track extent of the surface fields (PPV map, snapshots, VTU series), centred on
    /// the defect's section (m). Default 16.
    pub map_length: f64,
    /// Across-track extent of the surface fields from the track centre line (m). Default:
    /// the region of interest's width.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map_width: Option<f64>,
}

impl Default for TransferConfig {
    fn default() -> Self {
        Self {
            method: SoilMethod::Auto,
            duration: None,
            ring: 0.5,
            map_length: 16.0,
            map_width: None,
        }
    }
}

impl TransferConfig {
    /// Checks every field; the message names it.
    pub fn validate(&self) -> Result<(), FieldError> {
        if let Some(d) = self.duration
            && !(d.is_finite() && d > 0.0)
        {
            return Err(FieldError::new(
                "transfer.duration",
                d,
                "must be a positive time in s",
            ));
        }
        for (name, v) in [
            ("transfer.ring", self.ring),
            ("transfer.map_length", self.map_length),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(FieldError::new(name, v, "must be >= 0"));
            }
        }
        if let Some(w) = self.map_width
            && !(w.is_finite() && w >= 0.0)
        {
            return Err(FieldError::new("transfer.map_width", w, "must be >= 0 m"));
        }
        Ok(())
    }
}
