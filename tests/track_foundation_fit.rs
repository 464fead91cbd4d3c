//! The coupled lumped-mass foundation fit: it recovers known values from the receptance
//! they produce, and refuses data it cannot fit.

use railvib::track::foundation_fit::{
    FitError, FootprintReceptance, chain_receptance, fit_foundation, relative_errors,
};
use railvib::track::{Foundation, FoundationConfig};
use rustfft::num_complex::Complex64;

fn synthetic(f: &Foundation, neighbours: usize) -> FootprintReceptance {
    let freq_hz: Vec<f64> = (2..=80).map(f64::from).collect();
    let h = (0..=neighbours)
        .map(|n| {
            freq_hz
                .iter()
                .map(|fr| chain_receptance(f, 2.0 * std::f64::consts::PI * fr, n))
                .collect()
        })
        .collect();
    FootprintReceptance { freq_hz, h }
}

#[test]
fn the_fit_recovers_known_foundation_values_from_their_receptance() {
    // Known values unlike the start (Lysmer's analog of the default soil): the stiffness
    // 2.4x, the coupling 0.3x, a heavier mass. Exact data, so the fit must reproduce each
    // value to 1e-4 (the least-squares optimum is the truth; the tolerance covers the
    // finite-difference Jacobian's stopping point).
    let start = Foundation::from_config(&FoundationConfig::default());
    let truth = Foundation {
        mass: 2.5 * start.mass,
        stiffness: 2.4 * start.stiffness,
        damping: 0.6 * start.damping,
        coupling_stiffness: 0.3 * start.coupling_stiffness,
        coupling_damping: 1.8 * start.coupling_damping,
    };
    let fit = fit_foundation(&synthetic(&truth, 3), &start).unwrap();
    let got = fit.foundation;
    for (name, a, b) in [
        ("mass", got.mass, truth.mass),
        ("stiffness", got.stiffness, truth.stiffness),
        ("damping", got.damping, truth.damping),
        (
            "coupling_stiffness",
            got.coupling_stiffness,
            truth.coupling_stiffness,
        ),
        (
            "coupling_damping",
            got.coupling_damping,
            truth.coupling_damping,
        ),
    ] {
        assert!((a - b).abs() < 1e-4 * b, "{name}: fitted {a}, true {b}");
    }
    assert!(
        fit.relative_error.iter().all(|e| *e < 1e-5),
        "{:?}",
        fit.relative_error
    );
    assert_eq!(fit.band_hz, [2.0, 80.0]);
}

#[test]
fn the_reported_error_is_the_relative_rms_distance() {
    // A foundation 10 % stiffer in every value but mass and damping: its driving-point
    // receptance is about 10 % off at low frequency; the reported error must say so.
    let truth = Foundation::from_config(&FoundationConfig::default());
    let data = synthetic(&truth, 1);
    assert!(relative_errors(&truth, &data).iter().all(|e| *e < 1e-12));
    let stiffer = Foundation {
        stiffness: 1.1 * truth.stiffness,
        coupling_stiffness: 1.1 * truth.coupling_stiffness,
        ..truth
    };
    let e = relative_errors(&stiffer, &data);
    assert!(e[0] > 0.02 && e[0] < 0.15, "{e:?}");
}

#[test]
fn too_little_or_non_finite_data_is_refused() {
    let truth = Foundation::from_config(&FoundationConfig::default());
    let only_driving_point = synthetic(&truth, 0);
    assert!(matches!(
        fit_foundation(&only_driving_point, &truth),
        Err(FitError::TooLittleData { neighbours: 1, .. })
    ));
    let mut bad = synthetic(&truth, 2);
    bad.h[1][5] = Complex64::new(f64::NAN, 0.0);
    assert_eq!(
        fit_foundation(&bad, &truth),
        Err(FitError::NonFinite { n: 1, freq_hz: 7.0 })
    );
}
