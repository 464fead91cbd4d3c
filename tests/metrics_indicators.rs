//! Indicators against closed forms: running rms (step, impulse), KB_F of long sines, VdB,
//! PPV and its frequency, DIN 4150-2/-3 and FTA verdicts, spectra and bands, decay fit.

use railvib::metrics::decay::{DecayError, fit_decay};
use railvib::metrics::din4150::{
    self, AreaType, Din4150_2Verdict, GuidelineValues, KB_TAU_S, Period,
};
use railvib::metrics::filters::Weighting;
use railvib::metrics::iso2631::{self, AccelerationMethod};
use railvib::metrics::ppv::{self, BuildingClass};
use railvib::metrics::spectrum::{TrainPassage, amplitude_spectrum, third_octave_bands};
use railvib::metrics::time_weighting::{exponential_rms, rms, sliding_rms};
use railvib::metrics::vdb::{self, EventFrequency, V_REF_FTA, V_REF_PAPER};
use std::f64::consts::{PI, SQRT_2};

fn sine(f: f64, amplitude: f64, dt: f64, duration: f64) -> Vec<f64> {
    let n = (duration / dt).round() as usize;
    (0..n)
        .map(|i| amplitude * (2.0 * PI * f * i as f64 * dt).sin())
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn exponential_rms_of_a_step_is_the_closed_form() {
    // x = A from t = 0: r(t) = A sqrt(1 - exp(-t/tau)). Sample n holds x over
    // [n dt, (n+1) dt), which the recursion integrates exactly, so r_n = r((n+1) dt).
    let (a, dt, tau) = (3.0, 1e-3, KB_TAU_S);
    let r = exponential_rms(&vec![a; 2000], dt, tau);
    for n in [0, 10, 124, 500, 1999] {
        let t = (n + 1) as f64 * dt;
        let exact = a * (1.0 - (-t / tau).exp()).sqrt();
        assert!(rel(r[n], exact) < 1e-12, "n = {n}: {} vs {exact}", r[n]);
    }
}

#[test]
fn exponential_rms_of_an_impulse_is_the_closed_form() {
    // One sample of height A carries int x^2 = A^2 dt: r(t) = A sqrt(dt/tau) exp(-t/(2 tau)).
    // The discrete weight 1 - exp(-dt/tau) differs from dt/tau by dt/(2 tau): 4e-4 relative
    // on r at dt = 1e-4 s, tau = 0.125 s; tolerance 1e-3.
    let (a, dt, tau) = (2.0, 1e-4, KB_TAU_S);
    let mut x = vec![0.0; 10_000];
    x[0] = a;
    let r = exponential_rms(&x, dt, tau);
    for n in [0, 100, 1250, 5000, 9999] {
        let t = n as f64 * dt;
        let exact = a * (dt / tau).sqrt() * (-t / (2.0 * tau)).exp();
        assert!(rel(r[n], exact) < 1e-3, "n = {n}: {} vs {exact}", r[n]);
    }
}

#[test]
fn sliding_rms_of_a_step_and_an_impulse() {
    // Window of w = 1 s / 1 ms = 1000 samples: step -> A sqrt(min(n+1, w)/w); an impulse
    // stays A / sqrt(w) for exactly w samples, then 0.
    let (a, dt) = (2.0, 1e-3);
    let r = sliding_rms(&vec![a; 3000], dt, 1.0);
    for n in [0, 499, 999, 2999] {
        assert!(rel(r[n], a * (((n + 1).min(1000)) as f64 / 1000.0).sqrt()) < 1e-12);
    }
    let mut x = vec![0.0; 3000];
    x[5] = a;
    let r = sliding_rms(&x, dt, 1.0);
    assert!(rel(r[5], a / 1000f64.sqrt()) < 1e-12 && rel(r[1004], a / 1000f64.sqrt()) < 1e-12);
    assert!(r[4] == 0.0 && r[1005].abs() < 1e-9);
}

/// KB_F of a sine of KB-weighted amplitude B (mm/s) in steady state: the exponential average
/// of B^2 sin^2 is B^2/2 (1 - cos(2wt - phi)/sqrt(1 + (2 w tau)^2)).
fn kb_f_sine_max(b: f64, f: f64) -> f64 {
    let ripple = 1.0 / (1.0 + (4.0 * PI * f * KB_TAU_S).powi(2)).sqrt();
    b / SQRT_2 * (1.0 + ripple).sqrt()
}

#[test]
fn kb_f_of_long_sines_is_amplitude_over_root_two_times_the_weighting_gain() {
    // 20 s at 1 kHz; steady state after 10 s (80 tau). The mean square of KB_F over whole
    // periods gives (A G / sqrt 2)^2 exactly in the limit; the max carries the closed-form
    // ripple. Tolerances: 1 % (digital gain within 0.3 %, see metrics_filters; ripple phase
    // sampled at 1 ms).
    let (dt, a) = (1e-3, 1.0e-3);
    for f in [4.0, 10.0, 31.5, 63.0] {
        let v = sine(f, a, dt, 20.0);
        let kb = din4150::kb_f(&v, dt);
        let g = Weighting::kb().gain(f);
        let expected = a * 1e3 * g / SQRT_2;
        let steady = &kb[10_000..20_000];
        let rms_of_kb = (steady.iter().map(|k| k * k).sum::<f64>() / steady.len() as f64).sqrt();
        assert!(
            rel(rms_of_kb, expected) < 0.01,
            "{f} Hz: {rms_of_kb} vs {expected}"
        );
        let summary = din4150::summarise(&kb, dt);
        let max_expected = kb_f_sine_max(a * 1e3 * g, f);
        assert!(
            rel(summary.kb_f_max, max_expected) < 0.01,
            "{f} Hz: {} vs {max_expected}",
            summary.kb_f_max
        );
    }
}

#[test]
fn din4150_2_guideline_values_and_verdicts() {
    let g = GuidelineValues::of(AreaType::Residential, Period::Day);
    assert_eq!((g.a_u, g.a_o, g.a_r), (0.15, 3.0, 0.07));
    let n = GuidelineValues::of(AreaType::Residential, Period::Night);
    assert_eq!((n.a_u, n.a_o, n.a_r), (0.1, 0.2, 0.05));
    assert_eq!(din4150::verdict(0.1, None, g), Din4150_2Verdict::Complies);
    assert_eq!(din4150::verdict(3.5, None, g), Din4150_2Verdict::Exceeds);
    assert_eq!(
        din4150::verdict(0.5, None, g),
        Din4150_2Verdict::RatingNeeded
    );
    assert_eq!(
        din4150::verdict(0.5, Some(0.05), g),
        Din4150_2Verdict::CompliesByRating
    );
    assert_eq!(
        din4150::verdict(0.5, Some(0.08), g),
        Din4150_2Verdict::ExceedsRating
    );
    // KB_FTr = KB_FTm sqrt(T_e/T_r): 96 passages of 15 s in 16 h -> factor sqrt(1440/57600).
    let exposure = din4150::Exposure {
        passages: 96,
        passage_duration_s: 15.0,
    };
    assert!(
        rel(
            din4150::rating(0.4, exposure, Period::Day),
            0.4 * (0.025f64).sqrt()
        ) < 1e-12
    );
}

#[test]
fn kb_ftm_takes_30_s_cycle_maxima_with_the_0_1_floor() {
    // 90 s record, cycles of 30 s with KB_F maxima 0.5, 0.05 (set to 0), 0.3.
    let dt = 0.01;
    let mut kb = vec![0.0; 9000];
    kb[100] = 0.5;
    kb[4000] = 0.05;
    kb[8000] = 0.3;
    let s = din4150::summarise(&kb, dt);
    assert_eq!(s.kb_f_max, 0.5);
    assert!((s.kb_f_max_time_s - 1.0).abs() < 1e-12);
    assert!(rel(s.kb_ftm, ((0.25 + 0.09) / 3.0f64).sqrt()) < 1e-12);
}

#[test]
fn weighted_acceleration_rms_and_mtvv_of_a_sine_burst() {
    // A 16 Hz velocity burst of 2 s (whole periods) in a 10 s record at 2 kHz. Weighted
    // acceleration amplitude B = A w |Wm|; <a_w> = B/sqrt2 sqrt(2/10); MTVV (tau = 1 s) is
    // the step closed form B/sqrt2 sqrt(1 - exp(-2)) (the ripple 1/sqrt(1+(2 w tau)^2) is
    // 0.5 %). Tolerance 2 %: start/stop transients of the filter.
    let (dt, a, f) = (5e-4, 1e-3, 16.0);
    let mut v = vec![0.0; 20_000];
    for (i, x) in v.iter_mut().enumerate().skip(2000).take(4000) {
        *x = a * (2.0 * PI * f * (i - 2000) as f64 * dt).sin();
    }
    let b = a * 2.0 * PI * f * Weighting::wm().gain(f);
    let aw = iso2631::weighted_acceleration(&v, dt, AccelerationMethod::InFilter);
    let s = iso2631::summarise(&aw, dt, 1.0);
    assert!(
        rel(s.a_w_rms, b / SQRT_2 * 0.2f64.sqrt()) < 0.02,
        "a_w {}",
        s.a_w_rms
    );
    assert!(
        rel(s.mtvv, b / SQRT_2 * (1.0 - (-2.0f64).exp()).sqrt()) < 0.02,
        "mtvv {}",
        s.mtvv
    );
    assert!(
        (s.mtvv_time_s - 3.0).abs() < 0.05,
        "mtvv at {}",
        s.mtvv_time_s
    );
}

#[test]
fn vdb_of_a_known_rms_with_both_references() {
    // 10 Hz sine of 1 mm/s over whole periods: v_rms = A/sqrt2 exactly, also in every full
    // 1 s window.
    let (dt, a) = (1e-3, 1e-3);
    let v = sine(10.0, a, dt, 5.0);
    let l = vdb::velocity_levels(&v, dt);
    let v_rms = a / SQRT_2;
    assert!(rel(l.v_rms, v_rms) < 1e-9 && rel(l.v_rms_max_1s, v_rms) < 1e-3);
    assert!((l.overall_vdb_re_5e8_m_s - 20.0 * (v_rms / 5e-8).log10()).abs() < 1e-6);
    assert!((l.overall_vdb_re_5e8_m_s - 83.0103).abs() < 1e-3); // 20 log10(7.0711e-4 / 5e-8)
    let shift = l.overall_vdb_re_1uin_s - l.overall_vdb_re_5e8_m_s;
    assert!(
        (shift - 20.0 * (V_REF_PAPER / V_REF_FTA).log10()).abs() < 1e-9
            && (shift - 5.883).abs() < 1e-3
    );
    assert!((vdb::vdb(V_REF_FTA, V_REF_FTA)).abs() < 1e-12);
}

#[test]
fn fta_criteria() {
    let v = vdb::fta_verdicts(73.0, EventFrequency::Frequent);
    let limits: Vec<f64> = v.iter().map(|x| x.limit_vdb).collect();
    assert_eq!(limits, vec![65.0, 72.0, 75.0]);
    assert_eq!(
        v.iter().map(|x| x.complies).collect::<Vec<_>>(),
        vec![false, false, true]
    );
    let v = vdb::fta_verdicts(79.0, EventFrequency::Infrequent);
    assert_eq!(
        v.iter().map(|x| x.limit_vdb).collect::<Vec<_>>(),
        vec![65.0, 80.0, 83.0]
    );
}

#[test]
fn ppv_per_component_with_zero_crossing_frequency_and_vector_form() {
    // vx = A cos, vy = A sin: each component peaks at A; the vector |v| = A at every sample.
    // A slower vz halves its amplitude. Frequencies from zero crossings within 0.1 %.
    let (dt, a, f) = (1e-3, 2e-3, 12.5);
    let n = 2000;
    let vx: Vec<f64> = (0..n)
        .map(|i| a * (2.0 * PI * f * i as f64 * dt).cos())
        .collect();
    let vy: Vec<f64> = (0..n)
        .map(|i| a * (2.0 * PI * f * i as f64 * dt).sin())
        .collect();
    let vz = sine(3.7, 0.5 * a, dt, 2.0);
    let px = ppv::component_peak(&vy, dt);
    assert!(rel(px.value, a) < 1e-12);
    assert!(
        rel(px.frequency_hz.unwrap(), f) < 1e-3,
        "{:?}",
        px.frequency_hz
    );
    let pz = ppv::component_peak(&vz, dt);
    assert!(
        rel(pz.frequency_hz.unwrap(), 3.7) < 1e-3,
        "{:?}",
        pz.frequency_hz
    );
    let vec = ppv::vector_peak(&[&vx, &vy], dt);
    assert!(rel(vec.value, a) < 1e-12);
    let vec3 = ppv::vector_peak(&[&vx, &vy, &vz], dt);
    assert!(vec3.value > a && vec3.value <= a * 1.25f64.sqrt() + 1e-12);
}

#[test]
fn din4150_3_limits_and_verdict() {
    let mm = |b: BuildingClass, f: f64| b.foundation_limit(f) * 1e3;
    let d = BuildingClass::Dwelling;
    for (f, l) in [
        (5.0, 5.0),
        (10.0, 5.0),
        (30.0, 10.0),
        (50.0, 15.0),
        (75.0, 17.5),
        (100.0, 20.0),
        (150.0, 20.0),
    ] {
        assert!((mm(d, f) - l).abs() < 1e-9, "{f} Hz");
    }
    assert!((mm(BuildingClass::Commercial, 30.0) - 30.0).abs() < 1e-9);
    assert!((mm(BuildingClass::Sensitive, 75.0) - 9.0).abs() < 1e-9);
    let peak = ppv::Peak {
        value: 9e-3,
        time_s: 0.0,
        frequency_hz: Some(30.0),
    };
    let check = ppv::din4150_3(&peak, d);
    assert!(check.complies && rel(check.ratio, 0.9) < 1e-12);
    // Unknown frequency: the most severe (below 10 Hz) value is used.
    let check = ppv::din4150_3(
        &ppv::Peak {
            frequency_hz: None,
            ..peak
        },
        d,
    );
    assert!(!check.complies && (check.limit_m_s - 5e-3).abs() < 1e-15);
}

#[test]
fn amplitude_spectrum_and_third_octave_bands_of_sines() {
    // Sines on bin frequencies (T = 4 s): exact amplitudes, all power in their bands.
    let (dt, t) = (1e-3, 4.0);
    let (a1, a2) = (1e-3, 0.4e-3);
    let v: Vec<f64> = sine(10.0, a1, dt, t)
        .iter()
        .zip(sine(31.5, a2, dt, t))
        .map(|(x, y)| x + y)
        .collect();
    let s = amplitude_spectrum(&v, dt, 100.0);
    assert_eq!(s.frequency_hz.len(), 401);
    assert!((s.dominant_frequency_hz - 10.0).abs() < 1e-12);
    assert!(rel(s.amplitude[40], a1) < 1e-9 && rel(s.amplitude[126], a2) < 1e-9);
    assert!((s.normalised[40] - 1.0).abs() < 1e-12 && rel(s.normalised[126], 0.4) < 1e-9);
    let bands = third_octave_bands(&v, dt, 1.0, 80.0);
    let nominal: Vec<f64> = bands.iter().map(|b| b.nominal_hz).collect();
    assert_eq!(
        nominal,
        vec![
            1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5,
            40.0, 50.0, 63.0, 80.0
        ]
    );
    let band = |hz: f64| bands.iter().find(|b| b.nominal_hz == hz).unwrap();
    assert!(rel(band(10.0).rms, a1 / SQRT_2) < 1e-9 && rel(band(31.5).rms, a2 / SQRT_2) < 1e-9);
    assert!(band(12.5).rms < 1e-12 * a1);
    // Parseval: the bands hold all the power of the record.
    let total: f64 = bands.iter().map(|b| b.rms * b.rms).sum();
    assert!(rel(total.sqrt(), rms(&v)) < 1e-9);
    assert!((band(10.0).level_db_re_5e8_m_s - 20.0 * (a1 / SQRT_2 / 5e-8).log10()).abs() < 1e-6);
}

#[test]
fn decay_fit_recovers_a_power_law() {
    // Exact power law: A and q to 1e-10.
    let pts: Vec<(f64, f64)> = [5.0f64, 8.0, 10.0, 14.0, 20.0, 25.0]
        .iter()
        .map(|&d| (d, 3e-3 * d.powf(-1.3)))
        .collect();
    let fit = fit_decay(&pts).unwrap();
    assert!(
        (fit.q - 1.3).abs() < 1e-10
            && rel(fit.a, 3e-3) < 1e-10
            && (fit.r_squared - 1.0).abs() < 1e-12
    );
    assert!(rel(fit.predict(12.0), 3e-3 * 12f64.powf(-1.3)) < 1e-10);
    // A symmetric +-5 % scatter (factors 1.05, 1/1.05 alternating on a geometric distance grid)
    // leaves q within 0.05 and lowers r^2 below 1.
    let noisy: Vec<(f64, f64)> = (0..8)
        .map(|i| {
            let d = 5.0 * 1.25f64.powi(i);
            (
                d,
                3e-3 * d.powf(-1.3) * if i % 2 == 0 { 1.05 } else { 1.0 / 1.05 },
            )
        })
        .collect();
    let fit = fit_decay(&noisy).unwrap();
    assert!(
        (fit.q - 1.3).abs() < 0.05 && fit.r_squared < 1.0 && fit.r_squared > 0.9,
        "{fit:?}"
    );
    assert_eq!(fit_decay(&[(5.0, 1.0)]), Err(DecayError::TooFewPoints(1)));
    assert!(matches!(
        fit_decay(&[(5.0, 1.0), (0.0, 1.0)]),
        Err(DecayError::NonPositive { index: 1, .. })
    ));
    assert_eq!(
        fit_decay(&[(5.0, 1.0), (5.0, 2.0)]),
        Err(DecayError::SingleDistance)
    );
}

#[test]
fn passage_frequencies_of_the_am96_at_120_km_h() {
    // v0 = 33.33 m/s: fc = v0/26.4 = 1.263 Hz, fb = v0/16.14 = 2.065 Hz, fa = v0/2.56 = 13.02 Hz.
    let train = TrainPassage {
        speed_m_s: 120.0 / 3.6,
        carriage_length_m: 26.4,
        bogie_spacing_m: 16.14,
        axle_spacing_m: 2.56,
    };
    let f = train.frequencies();
    assert!(
        (f.carriage_hz - 1.2626).abs() < 1e-4
            && (f.bogie_hz - 2.0653).abs() < 1e-4
            && (f.axle_hz - 13.0208).abs() < 1e-4
    );
    let marks = f.marks(14.0);
    assert_eq!(marks.iter().filter(|m| m.kind == "carriage").count(), 11); // 11 fc = 13.9 Hz
    assert_eq!(marks.iter().filter(|m| m.kind == "bogie").count(), 6);
    assert_eq!(marks.iter().filter(|m| m.kind == "axle").count(), 1);
    assert!(marks.windows(2).all(|w| w[0].hz <= w[1].hz));
    assert!(
        TrainPassage {
            speed_m_s: 0.0,
            ..train
        }
        .validate()
        .unwrap_err()
        .contains("assessment.train.speed_m_s")
    );
}
