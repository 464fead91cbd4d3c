//! The one-way coupling of the two steps: each sleeper's ground force (vehicle/track stage)
//! acts as a uniform traction over that sleeper's footprint on the embankment crest of the
//! soil model.

use crate::scenario::CouplingConfig;
use crate::soil::loads::{Footprint, LoadError, LoadSet, TimeFunction};
use crate::soil::model::SoilModel;
use crate::track::SleeperLoads;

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
