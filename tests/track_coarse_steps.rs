//! Coarse steps away from the rail defects: with the automatic step, the vehicle/track
//! stage takes the contact's fine step only while a wheel is near a rail defect, and a step
//! of about 5e-4 s elsewhere. Its passage is the fine-throughout one's (the same records,
//! loads and contact forces to a fraction of a per cent) at a fraction of the steps; a
//! wheel flat, a roughness and a given `track.time_step` keep one step throughout.

mod track_support;

use railvib::track::roughness::{RoughnessConfig, RoughnessSpectrum};
use railvib::track::{DefectConfig, DefectSpec, StageOutput, TrackConfig};
use track_support::{difference, run, run_of, train};

/// A 5 mm step-up, a 10 mm gap and a 50 mm wheel flat at x = 0.
const STEP_UP: DefectSpec = DefectSpec::StepUp {
    x: 0.0,
    height: 0.005,
};
const GAP: DefectSpec = DefectSpec::Gap {
    x: 0.0,
    length: 0.01,
};
const FLAT: DefectSpec = DefectSpec::WheelFlat {
    x: 0.0,
    length: 0.05,
    wheelset: 0,
};

/// The default track exporting +/-30 m, the step automatic or `time_step`.
fn track(time_step: Option<f64>) -> TrackConfig {
    TrackConfig {
        export_from: -30.0,
        export_to: 30.0,
        lead_in: 2.0,
        time_step,
        ..Default::default()
    }
}

/// A step-up, a 10 mm bump, a 10 mm gap and a 15 mm ramp (its wheels fly off the rail and
/// land beyond it): the automatic run takes coarse steps between the wheels' passages over
/// the defect and gives the passage of the same fine step taken throughout, the records
/// inside a coarse step (the default output interval is the fine step here) included.
/// Measured (differences of the peak): sleeper loads 4.7e-4 / 5.1e-4 / 1.4e-3 / 9.6e-5,
/// contact forces 1.8e-4 / 1.6e-4 / 2.0e-3 / 2.5e-4; the largest contact force the same to
/// 3e-5, the Hertz energy error to 1 %; 0.51 / 0.52 / 0.34 / 0.61 of the steps. (Fine
/// steps to 0.05 s past each wheel instead of `RING_TIME`'s 0.1 s left 8 % of the peak in
/// the step-up's sleeper loads.)
#[test]
fn coarse_steps_keep_the_fine_steps_passage() {
    let defects = [
        STEP_UP,
        DefectSpec::Pulse {
            x: 0.0,
            height: 0.005,
            length: 0.01,
        },
        GAP,
        DefectSpec::Ramp {
            x: 0.0,
            height: 0.015,
            length: 0.2,
        },
    ];
    for defect in defects {
        let coarse = run(&track(None), vec![defect.clone()]);
        let s = &coarse.summary;
        let fine = run(&track(Some(s.time_step)), vec![defect.clone()]);
        let f = &fine.summary;
        let loads = difference(&fine.sleeper_loads.force, &coarse.sleeper_loads.force);
        let contact = difference(&fine.contact.force, &coarse.contact.force);
        let largest = |o: &StageOutput| o.contact.max.iter().fold(0.0f64, |a, &b| a.max(b));
        let peak_change = largest(&coarse) / largest(&fine) - 1.0;
        eprintln!(
            "{defect}: fine {:.3e} s, {} steps; automatic {} steps, {} of them of {:.3e} s ({:.2} of the steps); differences of the peak: sleeper loads {loads:.2e}, contact {contact:.2e}; largest contact force {peak_change:+.1e}; energy error {:.2e} against {:.2e}",
            f.time_step,
            f.steps,
            s.steps,
            s.coarse_steps,
            s.coarse_time_step.unwrap_or(f64::NAN),
            s.steps as f64 / f.steps as f64,
            s.contact_energy_error,
            f.contact_energy_error,
        );
        assert!(f.coarse_time_step.is_none() && f.coarse_steps == 0);
        let coarse_step = s
            .coarse_time_step
            .expect("coarse steps away from the defect");
        assert!(coarse_step > 4.0 * s.time_step && coarse_step <= 5.5e-4);
        assert!(s.coarse_steps > 0 && s.steps * 10 < f.steps * 7);
        // The records fall on the same times: the coarse step divides the output stride.
        assert_eq!(
            fine.sleeper_loads.times.len(),
            coarse.sleeper_loads.times.len()
        );
        for (a, b) in fine
            .sleeper_loads
            .times
            .iter()
            .zip(&coarse.sleeper_loads.times)
        {
            assert!((a - b).abs() < 1e-9, "record at {a} s against {b} s");
        }
        assert!(
            loads < 5e-3,
            "sleeper loads differ by {loads:e} of the peak"
        );
        assert!(
            contact < 5e-3,
            "contact forces differ by {contact:e} of the peak"
        );
        assert!(
            peak_change.abs() < 1e-3,
            "largest contact force {peak_change:+e}"
        );
        // No contact dynamics fall in the coarse steps: the trapezoidal rule misses as much
        // of the Hertz energy as with the fine step throughout.
        let (e, ef) = (s.contact_energy_error, f.contact_energy_error);
        assert!(
            (e - ef).abs() <= 0.1 * ef.max(1e-4),
            "energy error {e:e} against {ef:e}"
        );
    }
}

/// On level rail every step is coarse but the last few (which do not fill one).
#[test]
fn a_smooth_track_takes_coarse_steps_throughout() {
    let out = run(&track(None), Vec::new());
    let s = &out.summary;
    let q = (s.coarse_time_step.unwrap() / s.time_step).round() as usize;
    assert!(
        s.steps - s.coarse_steps < q,
        "{} of {} steps fine",
        s.steps - s.coarse_steps,
        s.steps
    );
}

/// The plan (`track::plan`, nothing run: what the run's budget counts) finds the coarse and
/// fine steps a passage takes from where each wheel of the consist starts: one and two
/// units over a step-up and a gap (two units: the second's wheels one unit length behind),
/// two on level rail, and a flat (fine throughout). Both
/// span the passage; the coarse steps agree to 1 % where the wheels stay on the rail
/// (measured: the gap 5 996 planned, 5 989 taken; level rail 12 811 both). Where a wheel
/// leaves it (the step-up) the run stays fine for 0.1 s after each landing, so the plan
/// has more coarse steps (5 846 against 4 899 for one unit).
#[test]
fn the_plan_counts_the_steps_a_passage_takes() {
    let cases = [
        (1, vec![STEP_UP]),
        (2, vec![STEP_UP]),
        (1, vec![GAP]),
        (2, vec![GAP]),
        (2, Vec::new()),
        (1, vec![FLAT]),
    ];
    for (units, list) in cases {
        let t = track(None);
        let plan =
            railvib::track::plan(&train(units), &t, &DefectConfig { list: list.clone() }).unwrap();
        let out = run_of(&train(units), &t, list.clone());
        let s = &out.summary;
        let (coarse, fine) = (s.coarse_steps as f64, (s.steps - s.coarse_steps) as f64);
        let case = format!("{units} units over {list:?}");
        let q = s
            .coarse_time_step
            .map_or(1.0, |c| (c / s.time_step).round());
        assert!(
            (plan.fine_steps + q * plan.coarse_steps - (fine + q * coarse)).abs() <= q,
            "{case}: the plan spans {} steps of dt, the run {}",
            plan.fine_steps + q * plan.coarse_steps,
            fine + q * coarse
        );
        let airborne: f64 = out.contact.time_without_contact.iter().sum();
        if airborne > 0.0 {
            // The steps stay fine for 0.1 s after each landing, which the plan cannot see.
            assert!(plan.coarse_steps >= coarse, "{case}: {}", plan.coarse_steps);
        } else {
            assert!(
                (plan.coarse_steps - coarse).abs() <= 0.01 * coarse + 2.0,
                "{case}: {} coarse steps planned, {coarse} taken",
                plan.coarse_steps
            );
        }
    }
}

/// A wheel flat strikes once a revolution anywhere along the track, a roughness covers the
/// rail, and a given `track.time_step` is the step asked for: one step throughout.
#[test]
fn flats_roughness_and_a_given_step_keep_one_step() {
    let rough = TrackConfig {
        roughness: Some(RoughnessConfig {
            wavelengths: Some([0.5, 5.0]),
            ..RoughnessConfig::of(RoughnessSpectrum::GermanLow)
        }),
        ..track(None)
    };
    for (t, list) in [
        (track(None), vec![FLAT]),
        (rough, vec![STEP_UP]),
        (track(Some(1e-4)), vec![STEP_UP]),
    ] {
        let s = run(&t, list).summary;
        assert!(s.coarse_time_step.is_none() && s.coarse_steps == 0);
    }
}
