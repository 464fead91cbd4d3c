//! Receiver traces and surface fields of a passage from the impulse responses:
//! v(n) = sum over sleepers k of sum_m h_k(n - m) F_k(m), with F_k sampled at the soil time
//! step exactly as the direct run samples it, summed in the frequency domain (real
//! transforms in f32, `Real`, zero-padded to at least the full linear convolution's length,
//! so nothing wraps). The loads are low-passed before they get here, so the sum runs over
//! the bins of their band only; the rest of each product is zero to the loads' round-off
//! (their linear interpolation onto the soil step leaves images near the load table's
//! rate, where the damped soil answers nothing).
//!
//! A prediction may have several models' shares (the near model and the far stretch's
//! coarser far model, [`super::far`]): each is convolved at its own step and its band, and
//! the sum is taken at the output's step over the passage's window of the record.

use rayon::prelude::*;
use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::collections::HashMap;
use std::sync::Arc;

use super::impulse::TransferFunctions;
use super::plan::{Tap, TransferPlan};
use crate::prediction::soil_run::FieldFrame;
use crate::soil::loads::TimeFunction;
use crate::solver::Traces;
use crate::track::SleeperLoads;

/// The precision of the transforms and the sums over sleepers: f32, as the responses it
/// convolves (the impulse runs record f32) and the traces it gives. On the default scenario
/// the traces stay within 2e-5 of each trace's peak of the f64 transforms' (1.8e-5 at the
/// smooth passage's farthest receivers, 1e-6 on the defect passage; its indicators the
/// same to 0.01 %), and the convolution takes 4.9 s instead of 6.4 s; the unit test
/// `the_f32_transforms_give_the_f64_direct_sum` holds it against the f64 sum.
pub(crate) type Real = f32;

/// Bins 0..=band of a real signal's transform, real and imaginary parts apart: the sums
/// over sleepers then vectorise without the shuffles interleaved complex numbers take.
#[derive(Clone)]
struct Spectrum {
    re: Vec<Real>,
    im: Vec<Real>,
}

impl Spectrum {
    fn zeros(bins: usize) -> Self {
        Spectrum {
            re: vec![0.0; bins],
            im: vec![0.0; bins],
        }
    }

    /// self += sign h f, bin by bin.
    fn add_product(&mut self, h: &Spectrum, f: &Spectrum, sign: Real) {
        let n = self.re.len();
        let (re, im) = (&mut self.re[..n], &mut self.im[..n]);
        let (hr, hi, fr, fi) = (&h.re[..n], &h.im[..n], &f.re[..n], &f.im[..n]);
        for k in 0..n {
            let (a, b) = (sign * fr[k], sign * fi[k]);
            re[k] += hr[k] * a - hi[k] * b;
            im[k] += hr[k] * b + hi[k] * a;
        }
    }
}
/// One passage's map row: peak per point, and per frame the row's velocities.
type RowFields = (Vec<f32>, Vec<Vec<[f32; 3]>>);

/// What a passage's sleeper loads give through the transfer functions.
pub struct PassageResponse {
    /// The receivers' velocities over the judged window.
    pub traces: Traces,
    /// Peak |v| (vector form) per map grid point (m/s).
    pub ppv: Vec<f32>,
    /// The grid's velocity at the requested frame steps.
    pub frames: Vec<FieldFrame>,
}

/// The smallest 2^a 3^b 5^c >= n (sizes rustfft handles fast).
pub(super) fn fft_size(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut p5 = 1;
    while p5 < 2 * n {
        let mut p3 = p5;
        while p3 < 2 * n {
            let mut p = p3;
            while p < n {
                p *= 2;
            }
            best = best.min(p);
            p3 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// Real FFTs of one size (half the work of a complex one on real signals, their spectra
/// bins 0..=size / 2), shared by the threads.
struct Transforms {
    size: usize,
    /// Bins 0..=band carry the loads' band (the rest of each spectrum is dropped).
    band: usize,
    forward: Arc<dyn RealToComplex<Real>>,
    inverse: Arc<dyn ComplexToReal<Real>>,
}

impl Transforms {
    fn new(size: usize, band: usize) -> Self {
        let mut planner = RealFftPlanner::new();
        Transforms {
            size,
            band: band.min(size / 2),
            forward: planner.plan_fft_forward(size),
            inverse: planner.plan_fft_inverse(size),
        }
    }

    fn spectrum(&self, samples: impl Iterator<Item = Real>) -> Spectrum {
        let mut buf: Vec<Real> = samples.collect();
        buf.resize(self.size, 0.0);
        let mut bins = self.forward.make_output_vec();
        self.forward
            .process(&mut buf, &mut bins)
            .expect("buffers of the transform's own lengths");
        // A copy of the band alone: truncating would keep the whole transform's capacity
        // (size / (2 band) times the bytes: 0.4 GB over the default's loads and map).
        let band = &bins[..=self.band];
        Spectrum {
            re: band.iter().map(|c| c.re).collect(),
            im: band.iter().map(|c| c.im).collect(),
        }
    }

    /// The first `n` samples of the real signal whose bins 0..=band are `half`.
    fn samples(&self, half: &Spectrum, n: usize) -> Vec<Real> {
        let mut spectrum: Vec<Complex<Real>> = (half.re.iter().zip(&half.im))
            .map(|(&re, &im)| Complex::new(re, im))
            .collect();
        spectrum.resize(self.size / 2 + 1, Complex::default());
        // A real signal's bin 0 (and bin size / 2 of an even size) is real: what the sum
        // leaves there is round-off.
        spectrum[0].im = 0.0;
        if self.size.is_multiple_of(2) {
            spectrum[self.size / 2].im = 0.0;
        }
        let mut out = self.inverse.make_output_vec();
        self.inverse
            .process(&mut spectrum, &mut out)
            .expect("a real signal's spectrum in buffers of the transform's own lengths");
        let scale = 1.0 / self.size as Real;
        out.truncate(n);
        for v in &mut out {
            *v *= scale;
        }
        out
    }
}

/// Spectra of the three components of one recorded point's response.
fn point_spectra(t: &TransferFunctions, fft: &Transforms, point: usize) -> [Spectrum; 3] {
    let np = t.points.len();
    [0, 1, 2].map(|c| fft.spectrum((0..t.steps).map(|n| t.data[n * np + point][c])))
}

/// The spectra of every point the `taps` use.
fn spectra_of<'a>(
    t: &TransferFunctions,
    fft: &Transforms,
    taps: impl Iterator<Item = &'a Tap>,
) -> HashMap<u32, [Spectrum; 3]> {
    let mut h = HashMap::new();
    for tap in taps {
        h.entry(tap.point)
            .or_insert_with(|| point_spectra(t, fft, tap.point as usize));
    }
    h
}

/// sum over sleepers of sign * H_tap * F_k, per component, back in time (`n` samples).
fn sum_over_sleepers(
    taps: &[Tap],
    loads: &[Spectrum],
    fft: &Transforms,
    h: &HashMap<u32, [Spectrum; 3]>,
    n: usize,
) -> [Vec<Real>; 3] {
    let mut acc: [Spectrum; 3] = std::array::from_fn(|_| Spectrum::zeros(fft.band + 1));
    for (tap, f) in taps.iter().zip(loads) {
        let hs = &h[&tap.point];
        for (c, sign) in tap.signs().into_iter().enumerate() {
            acc[c].add_product(&hs[c], f, sign as Real);
        }
    }
    acc.map(|a| fft.samples(&a, n))
}

/// The sleeper forces sampled at t = n dt, n < `n_steps`, as the direct run samples them.
pub fn sample_loads(loads: &SleeperLoads, dt: f64, n_steps: usize) -> Vec<Vec<f64>> {
    loads
        .force
        .par_iter()
        .map(|f| {
            let tf = TimeFunction::Table {
                time: loads.times.clone(),
                value: f.clone(),
            };
            (0..n_steps).map(|n| tf.value(n as f64 * dt)).collect()
        })
        .collect()
}

/// One soil model's share of a prediction: its impulse responses, its plan, and the loads
/// it carries, `loads[passage][sleeper][m]` sampled at its own step `functions.dt` (in the
/// plan's sleeper order), band-limited to `band_hz`.
pub(crate) struct Share<'a> {
    pub functions: &'a TransferFunctions,
    pub plan: &'a TransferPlan,
    pub loads: Vec<Vec<Vec<f64>>>,
    pub band_hz: f64,
}

/// A share with its transforms and its loads' spectra.
struct Prepared<'a> {
    t: &'a TransferFunctions,
    plan: &'a TransferPlan,
    fft: Transforms,
    /// Per passage, per sleeper.
    spectra: Vec<Vec<Spectrum>>,
    /// Samples of the share's output, at its own step.
    n: usize,
}

impl<'a> Prepared<'a> {
    fn new(share: &Share<'a>) -> Self {
        let t = share.functions;
        let n = share
            .loads
            .first()
            .and_then(|p| p.first())
            .map_or(0, Vec::len);
        let size = fft_size(n + t.steps);
        // One bin of margin over the band's edge.
        let band = (share.band_hz * size as f64 * t.dt).ceil() as usize + 1;
        let fft = Transforms::new(size, band);
        let spectra = share
            .loads
            .iter()
            .map(|p| {
                p.par_iter()
                    .map(|f| fft.spectrum(f.iter().map(|&v| v as Real)))
                    .collect()
            })
            .collect();
        Prepared {
            t,
            plan: share.plan,
            fft,
            spectra,
            n,
        }
    }

    /// Adds this share's response of passage `p` at the point whose taps are `taps` onto
    /// `acc` (three components at (n + 1/2) `dt`).
    fn add_to(
        &self,
        acc: &mut [Vec<f64>; 3],
        taps: &[Tap],
        p: usize,
        h: &HashMap<u32, [Spectrum; 3]>,
        dt: f64,
    ) {
        let v = sum_over_sleepers(taps, &self.spectra[p], &self.fft, h, self.n);
        for (a, v) in acc.iter_mut().zip(&v) {
            add_resampled(a, v, dt / self.t.dt);
        }
    }
}

/// Adds `v`, samples at (m + 1/2) dt_s, onto `acc`, samples at (n + 1/2) dt with
/// `ratio` = dt / dt_s: as they are on the same grid, else linearly interpolated (the far
/// model's band is far below its sampling rate: at 1/50 of it linear interpolation is
/// within 0.2 % of the band-limited signal; before the first sample v rises from 0).
fn add_resampled(acc: &mut [f64], v: &[Real], ratio: f64) {
    if ratio == 1.0 {
        for (a, &v) in acc.iter_mut().zip(v) {
            *a += f64::from(v);
        }
        return;
    }
    // v with a zero on either side: index m + 1 of it, m = (n + 1/2) ratio - 1/2 >= -1/2,
    // is positive, so a truncating cast floors it (f64::floor is a libm call on the
    // baseline x86-64 target, the loop's largest cost).
    let mut padded = Vec::with_capacity(v.len() + 2);
    padded.push(0.0);
    padded.extend(v.iter().map(|&v| f64::from(v)));
    padded.push(0.0);
    for (n, a) in acc.iter_mut().enumerate() {
        let m = (n as f64 + 0.5) * ratio + 0.5;
        let i = m as usize;
        if i + 1 >= padded.len() {
            break; // past v's last sample: the rest adds nothing
        }
        let frac = m - i as f64;
        *a += padded[i] * (1.0 - frac) + padded[i + 1] * frac;
    }
}

/// The receiver traces and map fields of each passage over the steps `window` of the
/// record (times re-based to its start: sample n at (n + 1/2) `dt`), the sum of every
/// share's response (the first share's plan gives the receivers and the map grid; every
/// share's plan holds the same ones), with frames at `frame_steps` of the window (frame n
/// is the velocity (u_n - u_{n-1}) / dt, as in a direct run). `names` are the receivers'.
/// Without `map` the map fields are left empty (and no frames made).
pub(crate) fn respond(
    shares: &[Share],
    dt: f64,
    window: std::ops::Range<usize>,
    frame_steps: &[usize],
    names: &[String],
    map: bool,
) -> Vec<PassageResponse> {
    let prepared: Vec<Prepared> = shares.iter().map(Prepared::new).collect();
    let plan = shares[0].plan;
    let passages = shares[0].loads.len();
    let n_steps = window.len();
    let time: Vec<f64> = (0..n_steps).map(|n| (n as f64 + 0.5) * dt).collect();
    let zero = || -> [Vec<f64>; 3] { std::array::from_fn(|_| vec![0.0; window.end]) };

    // Receivers: each receiver's point spectra made once per share, for every passage.
    let per_receiver: Vec<Vec<[Vec<f64>; 3]>> = (0..plan.receivers.len())
        .into_par_iter()
        .map(|r| {
            let mut v: Vec<[Vec<f64>; 3]> = (0..passages).map(|_| zero()).collect();
            for share in &prepared {
                let taps = &share.plan.receivers[r];
                let h = spectra_of(share.t, &share.fft, taps.iter());
                for (p, acc) in v.iter_mut().enumerate() {
                    share.add_to(acc, taps, p, &h, dt);
                }
            }
            v.into_iter()
                .map(|a| a.map(|c| c[window.clone()].to_vec()))
                .collect()
        })
        .collect();
    let nr = per_receiver.len();
    let mut out: Vec<PassageResponse> = (0..passages)
        .map(|p| {
            let mut data = vec![[0.0f32; 3]; n_steps * nr];
            for (r, v) in per_receiver.iter().map(|v| &v[p]).enumerate() {
                for n in 0..n_steps {
                    data[n * nr + r] = [0, 1, 2].map(|c| v[c][n] as f32);
                }
            }
            PassageResponse {
                traces: Traces {
                    names: names.to_vec(),
                    time: time.clone(),
                    data,
                },
                ppv: vec![0.0; if map { plan.map.len() } else { 0 }],
                frames: frame_steps
                    .iter()
                    .filter(|&&s| map && s >= 1 && s <= n_steps)
                    .map(|&s| FieldFrame {
                        step: s,
                        time: (s as f64 - 0.5) * dt,
                        surface: vec![[0.0; 3]; plan.map.len()],
                        volume: None,
                    })
                    .collect(),
            }
        })
        .collect();

    // Map: row by row, so each recorded point's spectra are made once per row and freed.
    let nx = plan.map.x.len();
    let ny = if map { plan.map.y.len() } else { 0 };
    let rows: Vec<Vec<RowFields>> = (0..ny)
        .into_par_iter()
        .map(|j| {
            let h: Vec<_> = prepared
                .iter()
                .map(|share| {
                    let row = &share.plan.map.taps[j * nx..(j + 1) * nx];
                    spectra_of(share.t, &share.fft, row.iter().flatten())
                })
                .collect();
            out.iter()
                .enumerate()
                .map(|(p, o)| {
                    let mut ppv = Vec::with_capacity(nx);
                    let mut frames = vec![Vec::with_capacity(nx); o.frames.len()];
                    for i in 0..nx {
                        let mut v = zero();
                        for (share, h) in prepared.iter().zip(&h) {
                            share.add_to(&mut v, &share.plan.map.taps[j * nx + i], p, h, dt);
                        }
                        let v = v.map(|c| c[window.clone()].to_vec());
                        let peak = (0..n_steps)
                            .map(|n| (v[0][n].powi(2) + v[1][n].powi(2) + v[2][n].powi(2)).sqrt())
                            .fold(0.0, f64::max);
                        ppv.push(peak as f32);
                        for (fr, frame) in frames.iter_mut().zip(&o.frames) {
                            fr.push([0, 1, 2].map(|c| v[c][frame.step - 1] as f32));
                        }
                    }
                    (ppv, frames)
                })
                .collect()
        })
        .collect();
    for (j, row) in rows.into_iter().enumerate() {
        for (o, (ppv, frames)) in out.iter_mut().zip(row) {
            o.ppv[j * nx..(j + 1) * nx].copy_from_slice(&ppv);
            for (frame, values) in o.frames.iter_mut().zip(frames) {
                frame.surface[j * nx..(j + 1) * nx].copy_from_slice(&values);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{Real, Share, add_resampled, fft_size, respond};
    use crate::prediction::transfer::TransferFunctions;
    use crate::prediction::transfer::plan::{MapGrid, Tap, TransferPlan};

    /// The transforms' precision: a passage of 60 sleepers, each loaded by an axle's 80 kN
    /// bump with a 2 kN ripple (the static load the smooth passage's quasi-static field
    /// nearly cancels), through velocity responses that integrate to zero, against the
    /// linear convolution summed directly in f64: measured 4.4e-7 of the peak (f32
    /// round-off, 6e-8 per operation, over the transform's 13 stages and the sum).
    #[test]
    fn the_f32_transforms_give_the_f64_direct_sum() {
        let (dt, steps, n, sleepers) = (2e-4, 600, 3000, 60);
        let points: Vec<[f64; 2]> = (0..4).map(|p| [p as f64, 5.0]).collect();
        let response = |p: usize, m: usize| -> [f32; 3] {
            // The derivative of a pulse arriving later at farther points, and a ring.
            let (a, w) = (40.0 + 30.0 * p as f64, 12.0);
            let x = (m as f64 - a) / w;
            let pulse = -x * (-0.5 * x * x).exp();
            let ring = (-(m as f64) / 150.0).exp() * (m as f64 * 0.09).sin() * 0.05;
            [0.3, 0.1, 1.0].map(|s| (1e-9 * s * (pulse + ring)) as f32)
        };
        let data = (0..steps)
            .flat_map(|m| (0..points.len()).map(move |p| response(p, m)))
            .collect();
        let functions = TransferFunctions {
            key: String::new(),
            dt,
            steps,
            points: points.clone(),
            data,
        };
        let taps: Vec<Tap> = (0..sleepers)
            .map(|k| Tap {
                point: (k % 4) as u32,
                mirror_x: k % 3 == 0,
                mirror_y: k % 5 == 0,
            })
            .collect();
        let plan = TransferPlan {
            points,
            sleepers: (0..sleepers).map(|k| 0.6 * k as f64).collect(),
            receivers: vec![taps.clone()],
            map: MapGrid::default(),
            footprints: Vec::new(),
        };
        let loads: Vec<Vec<f64>> = (0..sleepers)
            .map(|k| {
                (0..n)
                    .map(|m| {
                        let x = (m as f64 - 400.0 - 35.0 * k as f64) / 60.0;
                        8e4 * (-x * x).exp() + 2e3 * (m as f64 * 0.37 + k as f64).sin()
                    })
                    .collect()
            })
            .collect();
        let share = Share {
            functions: &functions,
            plan: &plan,
            loads: vec![loads.clone()],
            band_hz: 0.5 / dt,
        };
        let out = respond(&[share], dt, 0..n, &[], &["r".to_string()], false);
        let traces = &out[0].traces;
        let mut worst = 0.0f64;
        let mut peak = 0.0f64;
        for i in 0..n {
            let mut direct = [0.0f64; 3];
            for (tap, f) in taps.iter().zip(&loads) {
                let sign = tap.signs();
                let first = i.saturating_sub(steps - 1);
                for (m, &fm) in f.iter().enumerate().take(i + 1).skip(first) {
                    let h = response(tap.point as usize, i - m);
                    for ((d, s), h) in direct.iter_mut().zip(sign).zip(h) {
                        *d += s * f64::from(h) * fm;
                    }
                }
            }
            for (d, v) in direct.iter().zip(traces.data[i]) {
                peak = peak.max(d.abs());
                worst = worst.max((f64::from(v) - d).abs());
            }
        }
        eprintln!(
            "f32 transforms against the f64 sum: {:.2e} of the peak",
            worst / peak
        );
        assert!(worst < 1e-5 * peak, "{:.2e} of the peak", worst / peak);
    }

    #[test]
    fn resampling_interpolates_between_grids() {
        // A line sampled at (m + 1/2) * 3 onto (n + 1/2) * 1: exact inside, 0 before.
        let v: Vec<Real> = (0..10).map(|m| (m as Real + 0.5) * 3.0).collect();
        let mut acc = vec![0.0; 20];
        add_resampled(&mut acc, &v, 1.0 / 3.0);
        for (n, a) in acc.iter().enumerate().skip(2) {
            assert!((a - (n as f64 + 0.5)).abs() < 1e-12, "{n}: {a}");
        }
        let mut same = vec![1.0; 3];
        add_resampled(&mut same, &[1.0, 2.0, 3.0], 1.0);
        assert_eq!(same, [2.0, 3.0, 4.0]);
    }

    #[test]
    fn fft_sizes_are_smooth_and_large_enough() {
        for n in [1, 7, 100, 1000, 45_001, 65_537] {
            let s = fft_size(n);
            assert!(s >= n);
            let mut r = s;
            for p in [2, 3, 5] {
                while r.is_multiple_of(p) {
                    r /= p;
                }
            }
            assert_eq!(r, 1, "{s} is 5-smooth");
            assert!(s < 2 * n.max(2), "{s} for {n}");
        }
    }
}
