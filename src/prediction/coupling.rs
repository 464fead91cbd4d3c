//! The one-way coupling of the two steps: each sleeper's ground force (vehicle/track stage)
//! acts as a uniform traction over that sleeper's footprint on the embankment crest of the
//! soil model.

use rayon::prelude::*;

use crate::scenario::CouplingConfig;
use crate::soil::loads::{Footprint, LoadError, LoadSet, Placement, TimeFunction};
use crate::track::SleeperLoads;

/// Where each sleeper's load reaches the ground: `near[k]` of it through the soil model of
/// the loaded stretch (the direct run's mesh or the transfer method's fine impulse run),
/// `far[k]` through the far model (transfer method, `transfer.far_length`). Without a far
/// stretch every load is faded in and out over `taper_length` at the ends of the loaded
/// stretch, so the train does not appear on the ground at once; with one the near weights
/// fade out the same way at the near stretch's ends while the far weights take the
/// complement there, so near + far is 1 from end to end of the far stretch, where it fades
/// out over its own, longer taper: the ground sees no end where the two models meet, and
/// the far ends' quasi-static transient is spread over many wavelengths.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadSplit {
    /// Per sleeper, the share of its load the near model carries (0-1).
    pub near: Vec<f64>,
    /// Per sleeper, the share of its load the far model carries (0-1).
    pub far: Vec<f64>,
    /// The sleepers the near model carries: those of the near stretch.
    pub near_sleepers: Vec<usize>,
    /// The sleepers the far model carries: those of weight `far[k]` > 0.
    pub far_sleepers: Vec<usize>,
}

impl LoadSplit {
    /// The split of sleepers at `x` (sorted) whose near stretch is `near` = [from, to] (m);
    /// sleepers outside it go to the far model when `far_taper` (the far stretch's taper
    /// length, m) is given and nowhere otherwise.
    pub fn new(x: &[f64], near: [f64; 2], taper_length: f64, far_taper: Option<f64>) -> Self {
        let near_sleepers = in_stretch(x, near);
        let s = spacing_of(x);
        let ends = |first: Option<&usize>, last: Option<&usize>| match (first, last) {
            (Some(&a), Some(&b)) => [x[a], x[b]],
            _ => [0.0, 0.0],
        };
        let near_ends = ends(near_sleepers.first(), near_sleepers.last());
        let mut near_w = vec![0.0; x.len()];
        for &k in &near_sleepers {
            near_w[k] = taper(x[k], near_ends, taper_length, s);
        }
        let far_w: Vec<f64> = match far_taper {
            Some(t) => {
                let all = [
                    x.first().copied().unwrap_or(0.0),
                    x.last().copied().unwrap_or(0.0),
                ];
                x.iter()
                    .zip(&near_w)
                    .map(|(&v, w)| (1.0 - w) * taper(v, all, t, s))
                    .collect()
            }
            None => vec![0.0; x.len()],
        };
        LoadSplit {
            far_sleepers: (0..x.len()).filter(|&k| far_w[k] > 0.0).collect(),
            near: near_w,
            far: far_w,
            near_sleepers,
        }
    }

    /// True when some load goes to the far model.
    pub fn has_far(&self) -> bool {
        !self.far_sleepers.is_empty()
    }
}

/// Indices of the sleepers at `x` within the stretch [from, to] (m).
pub fn in_stretch(x: &[f64], [from, to]: [f64; 2]) -> Vec<usize> {
    let eps = 1e-9;
    (0..x.len())
        .filter(|&k| x[k] >= from - eps && x[k] <= to + eps)
        .collect()
}

/// Weight 1 from `taper_length` inside the end sleepers `[lo, hi]` on, rising as a half
/// cosine that would reach 0 one `spacing` beyond the end sleeper.
fn taper(x: f64, [lo, hi]: [f64; 2], taper_length: f64, spacing: f64) -> f64 {
    let d = (x - lo).min(hi - x).max(0.0);
    if d >= taper_length {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * (d + spacing) / (taper_length + spacing)).cos())
    }
}

/// The loads of `sleepers` (indices into `loads`) as they reach one soil model: each
/// weighted by `weight[k]`, then low-passed at `cutoff` (Hz; gain 1 below it, a raised
/// cosine to 0 at 1.25 `cutoff`, zero phase, zero-padded so nothing wraps around).
pub fn condition(
    loads: &SleeperLoads,
    sleepers: &[usize],
    weight: &[f64],
    cutoff: f64,
) -> SleeperLoads {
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
    // Each sleeper's transform pair on its own (the far model's share is some 340 of them).
    let force = sleepers
        .par_iter()
        .map(|&k| {
            let w = weight[k];
            let mut buf: Vec<rustfft::num_complex::Complex<f64>> = loads.force[k]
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
        x: sleepers.iter().map(|&k| loads.x[k]).collect(),
        force,
    }
}

/// Spacing of the sleepers at `x` (m), 0 with fewer than two.
fn spacing_of(x: &[f64]) -> f64 {
    match x {
        [a, b, ..] => b - a,
        _ => 0.0,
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
/// down), on the hex8 model's nodes or on spectral elements' GLL points (`on`).
pub fn sleeper_load_set(
    on: Placement,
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
            on,
            fp,
            [0.0, 0.0, -1.0],
            f,
            &format!("sleeper {k} at x = {x:.3} m"),
        )?;
    }
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::LoadSplit;

    #[test]
    fn near_and_far_weights_hand_over_without_a_seam() {
        let x: Vec<f64> = (-60..60).map(|k| 0.3 + 0.6 * k as f64).collect();
        let alone = LoadSplit::new(&x, [-13.0, 13.0], 3.0, None);
        let both = LoadSplit::new(&x, [-13.0, 13.0], 3.0, Some(10.0));
        // The near model's weights do not depend on whether a far model takes the rest.
        assert_eq!(alone.near, both.near);
        assert!(!alone.has_far() && both.has_far());
        for (k, &v) in x.iter().enumerate() {
            let sum = both.near[k] + both.far[k];
            let inside = v.abs() <= 13.0;
            assert_eq!(both.near[k] > 0.0, inside, "x = {v}");
            // One from end to end but for the far stretch's own taper at its ends.
            if v.abs() <= 35.7 - 10.0 + 1e-9 {
                assert!((sum - 1.0).abs() < 1e-12, "x = {v}: {sum}");
            }
            assert!((0.0..=1.0 + 1e-12).contains(&sum), "x = {v}: {sum}");
        }
        // Where the near weights fade out the far ones fade in.
        let k = x.iter().position(|&v| (v - 12.3).abs() < 1e-9).unwrap();
        assert!(both.near[k] > 0.0 && both.near[k] < 1.0 && both.far[k] > 0.0);
        assert_eq!(both.near_sleepers.len(), 44);
        assert_eq!(
            both.far_sleepers.len(),
            x.len() - both.near_sleepers.len() + 10
        );
    }
}
