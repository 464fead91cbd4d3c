//! Receiver traces and surface fields of a passage from the impulse responses:
//! v(n) = sum over sleepers k of sum_m h_k(n - m) F_k(m), with F_k sampled at the soil time
//! step exactly as the direct run samples it, summed in the frequency domain (f64,
//! zero-padded to at least the full linear convolution's length, so nothing wraps). The
//! loads are low-passed before they get here, so the sum runs over the bins of their band
//! only; the rest of each product is zero to the loads' round-off (their linear
//! interpolation onto the soil step leaves images near the load table's rate, where the
//! damped soil answers nothing).

use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::collections::HashMap;
use std::sync::Arc;

use super::impulse::TransferFunctions;
use super::plan::{Tap, TransferPlan};
use crate::prediction::soil_run::FieldFrame;
use crate::soil::loads::TimeFunction;
use crate::solver::Traces;
use crate::track::SleeperLoads;

type Spectrum = Vec<Complex<f64>>;
/// One passage's map row: peak per point, and per frame the row's velocities.
type RowFields = (Vec<f32>, Vec<Vec<[f32; 3]>>);

/// What a passage's sleeper loads give through the transfer functions.
pub struct PassageResponse {
    pub traces: Traces,
    /// Peak |v| (vector form) per map grid point (m/s).
    pub ppv: Vec<f32>,
    /// The grid's velocity at the requested frame steps.
    pub frames: Vec<FieldFrame>,
}

/// The smallest 2^a 3^b 5^c >= n (sizes rustfft handles fast).
fn fft_size(n: usize) -> usize {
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

/// FFTs of one size, shared by the threads.
struct Transforms {
    size: usize,
    /// Bins 0..=band carry the loads' band (the rest of each spectrum is dropped).
    band: usize,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl Transforms {
    fn new(size: usize, band: usize) -> Self {
        let mut planner = FftPlanner::new();
        Transforms {
            size,
            band: band.min(size / 2),
            forward: planner.plan_fft_forward(size),
            inverse: planner.plan_fft_inverse(size),
        }
    }

    fn spectrum(&self, samples: impl Iterator<Item = f64>) -> Spectrum {
        let mut buf: Spectrum = samples.map(|v| Complex::new(v, 0.0)).collect();
        buf.resize(self.size, Complex::default());
        self.forward.process(&mut buf);
        buf.truncate(self.band + 1);
        buf
    }

    /// The first `n` samples of the real signal whose bins 0..=band are `half`.
    fn samples(&self, half: Spectrum, n: usize) -> Vec<f64> {
        let mut spectrum = half;
        spectrum.resize(self.size, Complex::default());
        for k in 1..=self.band {
            spectrum[self.size - k] = spectrum[k].conj();
        }
        self.inverse.process(&mut spectrum);
        let scale = 1.0 / self.size as f64;
        spectrum[..n].iter().map(|c| c.re * scale).collect()
    }
}

/// Spectra of the three components of one recorded point's response.
fn point_spectra(t: &TransferFunctions, fft: &Transforms, point: usize) -> [Spectrum; 3] {
    let np = t.points.len();
    [0, 1, 2].map(|c| fft.spectrum((0..t.steps).map(|n| t.data[n * np + point][c] as f64)))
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
) -> [Vec<f64>; 3] {
    let mut acc: [Spectrum; 3] = std::array::from_fn(|_| vec![Complex::default(); fft.band + 1]);
    for (tap, f) in taps.iter().zip(loads) {
        let hs = &h[&tap.point];
        for (c, sign) in tap.signs().into_iter().enumerate() {
            for ((a, hv), fv) in acc[c].iter_mut().zip(&hs[c]).zip(f) {
                *a += hv * fv * sign;
            }
        }
    }
    acc.map(|a| fft.samples(a, n))
}

/// The sleeper forces sampled at t = n dt, n < `n_steps`, as the direct run samples them.
pub fn sample_loads(loads: &SleeperLoads, dt: f64, n_steps: usize) -> Vec<Vec<f64>> {
    loads
        .force
        .iter()
        .map(|f| {
            let tf = TimeFunction::Table {
                time: loads.times.clone(),
                value: f.clone(),
            };
            (0..n_steps).map(|n| tf.value(n as f64 * dt)).collect()
        })
        .collect()
}

/// The receiver traces and map fields of each passage (`loads[passage][sleeper][n]`, at
/// the soil time step, `n_steps` samples, band-limited to `band_hz`), with frames at
/// `frame_steps` (frame n is the velocity (u_n - u_{n-1}) / dt, as in a direct run).
/// `names` are the receivers'.
pub fn respond(
    t: &TransferFunctions,
    plan: &TransferPlan,
    loads: &[Vec<Vec<f64>>],
    band_hz: f64,
    n_steps: usize,
    frame_steps: &[usize],
    names: &[String],
) -> Vec<PassageResponse> {
    let size = fft_size(n_steps + t.steps);
    // One bin of margin over the band's edge.
    let band = (band_hz * size as f64 * t.dt).ceil() as usize + 1;
    let fft = Transforms::new(size, band);
    let spectra: Vec<Vec<Spectrum>> = loads
        .iter()
        .map(|p| {
            p.par_iter()
                .map(|f| fft.spectrum(f.iter().copied()))
                .collect()
        })
        .collect();
    let time: Vec<f64> = (0..n_steps).map(|n| (n as f64 + 0.5) * t.dt).collect();

    // Receivers: each receiver's point spectra made once, for every passage.
    let per_receiver: Vec<Vec<[Vec<f64>; 3]>> = plan
        .receivers
        .par_iter()
        .map(|taps| {
            let h = spectra_of(t, &fft, taps.iter());
            spectra
                .iter()
                .map(|f| sum_over_sleepers(taps, f, &fft, &h, n_steps))
                .collect()
        })
        .collect();
    let nr = per_receiver.len();
    let mut out: Vec<PassageResponse> = (0..spectra.len())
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
                ppv: vec![0.0; plan.map.len()],
                frames: frame_steps
                    .iter()
                    .filter(|&&s| s >= 1 && s <= n_steps)
                    .map(|&s| FieldFrame {
                        step: s,
                        time: (s as f64 - 0.5) * t.dt,
                        surface: vec![[0.0; 3]; plan.map.len()],
                        volume: None,
                    })
                    .collect(),
            }
        })
        .collect();

    // Map: row by row, so each recorded point's spectra are made once per row and freed.
    let nx = plan.map.x.len();
    let rows: Vec<Vec<RowFields>> = (0..plan.map.y.len())
        .into_par_iter()
        .map(|j| {
            let row = &plan.map.taps[j * nx..(j + 1) * nx];
            let h = spectra_of(t, &fft, row.iter().flatten());
            spectra
                .iter()
                .zip(&out)
                .map(|(f, o)| {
                    let mut ppv = Vec::with_capacity(nx);
                    let mut frames = vec![Vec::with_capacity(nx); o.frames.len()];
                    for taps in row {
                        let v = sum_over_sleepers(taps, f, &fft, &h, n_steps);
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
    use super::fft_size;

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
