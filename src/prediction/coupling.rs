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
        if !(self.taper_length.is_finite() && self.taper_length >= 0.0) {
            return Err(format!(
                "coupling.taper_length = {}: must be >= 0 m (0 = no taper)",
                self.taper_length
            ));
        }
        if let Some(f) = self.low_pass
            && !(f.is_finite() && f > 0.0)
        {
            return Err(format!(
                "coupling.low_pass = {f}: must be a positive frequency in Hz"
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

/// The sleeper loads as they reach the soil: faded in and out over `cfg.taper_length` at
/// the ends of the loaded stretch, then low-passed at `cutoff` (Hz; gain 1 below it, a
/// raised cosine to 0 at 1.25 `cutoff`, zero phase, zero-padded so nothing wraps around).
pub fn condition(loads: &SleeperLoads, cfg: &CouplingConfig, cutoff: f64) -> SleeperLoads {
    let (lo, hi) = (
        loads.x.first().copied().unwrap_or(0.0),
        loads.x.last().copied().unwrap_or(0.0),
    );
    // Weight 1 from taper_length inside the end sleepers on, rising as a half cosine that
    // would reach 0 one spacing beyond the end sleeper.
    let s = spacing(loads);
    let taper = |x: f64| {
        let d = (x - lo).min(hi - x).max(0.0);
        if d >= cfg.taper_length {
            1.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * (d + s) / (cfg.taper_length + s)).cos())
        }
    };
    let n = loads.times.len();
    let dt = loads.time_step();
    let size = (2 * n).max(2);
    let mut planner = rustfft::FftPlanner::<f64>::new();
    let (fwd, inv) = (
        planner.plan_fft_forward(size),
        planner.plan_fft_inverse(size),
    );
    let gain: Vec<f64> = (0..size)
        .map(|k| {
            let f = k.min(size - k) as f64 / (size as f64 * dt);
            low_pass_gain(f, cutoff)
        })
        .collect();
    let force = loads
        .x
        .iter()
        .zip(&loads.force)
        .map(|(&x, f)| {
            let w = taper(x);
            let mut buf: Vec<rustfft::num_complex::Complex<f64>> = f
                .iter()
                .map(|&v| rustfft::num_complex::Complex::new(v * w, 0.0))
                .chain(std::iter::repeat_n(Default::default(), size - n))
                .collect();
            fwd.process(&mut buf);
            for (b, g) in buf.iter_mut().zip(&gain) {
                *b *= *g / size as f64;
            }
            inv.process(&mut buf);
            buf[..n].iter().map(|c| c.re).collect()
        })
        .collect();
    SleeperLoads {
        times: loads.times.clone(),
        x: loads.x.clone(),
        force,
    }
}

/// Sleeper spacing of `loads` (m), 0 with fewer than two sleepers.
fn spacing(loads: &SleeperLoads) -> f64 {
    if loads.x.len() > 1 {
        loads.x[1] - loads.x[0]
    } else {
        0.0
    }
}

/// Where the sleeper-load low-pass of `cutoff` reaches zero (Hz).
pub fn low_pass_stop(cutoff: f64) -> f64 {
    1.25 * cutoff
}

/// Gain of the sleeper-load low-pass at `f` (Hz): 1 up to `cutoff`, a raised cosine down
/// to 0 at 1.25 `cutoff`.
pub fn low_pass_gain(f: f64, cutoff: f64) -> f64 {
    let stop = low_pass_stop(cutoff);
    if f <= cutoff {
        1.0
    } else if f >= stop {
        0.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * (f - cutoff) / (stop - cutoff)).cos())
    }
}

/// The footprint of the sleeper at `x` and the share of its force the meshed part carries:
/// on a half model (symmetry plane y = 0) only the half y >= 0 is meshed and carries half.
pub fn sleeper_footprint(x: f64, cfg: &CouplingConfig, half_model: bool) -> (Footprint, f64) {
    let half_width = cfg.footprint_width / 2.0;
    let (y, share) = if half_model {
        ([0.0, half_width], 0.5)
    } else {
        ([-half_width, half_width], 1.0)
    };
    let fp = Footprint {
        x: [
            x - cfg.footprint_length / 2.0,
            x + cfg.footprint_length / 2.0,
        ],
        y,
    };
    (fp, share)
}

/// One footprint load per sleeper, with its force history (N, positive pushing the ground
/// down).
pub fn sleeper_load_set(
    model: &SoilModel,
    loads: &SleeperLoads,
    cfg: &CouplingConfig,
    half_model: bool,
) -> Result<LoadSet, LoadError> {
    let mut set = LoadSet::default();
    for (k, (&x, force)) in loads.x.iter().zip(&loads.force).enumerate() {
        let (fp, share) = sleeper_footprint(x, cfg, half_model);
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
