//! The ground's receptance at the sleeper footprints, from the impulse run: the mean
//! vertical response of footprint n to a unit force on footprint 0, in the frequency domain.
//! It is what the coupled lumped-mass foundation of the vehicle/track stage is fitted to.

use rustfft::num_complex::Complex64;

use super::{TransferFunctions, TransferPlan};
use crate::track::foundation_fit::FootprintReceptance;

/// Lowest frequency of the foundation fit (Hz): below it the impulse record (a fraction of
/// a second) no longer holds a whole period of the response.
pub const FIT_MIN_HZ: f64 = 2.0;
/// Highest frequency of the foundation fit (Hz), when the mesh resolves more.
pub const FIT_MAX_HZ: f64 = 100.0;

/// Per rail receptances H_n at 1 Hz steps over [`FIT_MIN_HZ`, min(`max_hz`, `FIT_MAX_HZ`)]
/// (m/N, downward force and displacement). The impulse set is per newton of a whole
/// sleeper's force, which both rails share: per rail the receptance is twice that.
pub fn footprint_receptance(
    t: &TransferFunctions,
    plan: &TransferPlan,
    max_hz: f64,
) -> FootprintReceptance {
    let top = max_hz.min(FIT_MAX_HZ);
    let freq_hz: Vec<f64> = (0..)
        .map(|k| FIT_MIN_HZ + f64::from(k))
        .take_while(|f| *f <= top + 1e-9)
        .collect();
    let np = t.points.len();
    let h = plan
        .footprints
        .iter()
        .map(|samples| {
            // Mean vertical velocity of the footprint, per newton, at (n + 1/2) dt.
            let v: Vec<f64> = (0..t.steps)
                .map(|n| {
                    samples
                        .iter()
                        .map(|&(p, w)| w * f64::from(t.data[n * np + p as usize][2]))
                        .sum()
                })
                .collect();
            freq_hz
                .iter()
                .map(|&f| {
                    let omega = 2.0 * std::f64::consts::PI * f;
                    let mobility: Complex64 = v
                        .iter()
                        .enumerate()
                        .map(|(n, &vn)| {
                            vn * Complex64::from_polar(1.0, -omega * (n as f64 + 0.5) * t.dt)
                        })
                        .sum();
                    // Upward velocity per downward newton: the downward displacement is
                    // -V / (i w); twice that per rail.
                    -2.0 * mobility / Complex64::new(0.0, omega)
                })
                .collect()
        })
        .collect();
    FootprintReceptance { freq_hz, h }
}
