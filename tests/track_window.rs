//! The moving track window (`track.moving_window`, the default): a model of the rail around
//! the train that moves with it bay by bay gives the loads, contact forces and vehicle
//! motion of one model of the whole travel, with far fewer dofs.

mod track_support;

use railvib::track::{BallastLaw, DefectSpec, TrackConfig};
use track_support::{difference, run};

fn track(ballast: BallastLaw, moving_window: bool) -> TrackConfig {
    TrackConfig {
        ballast,
        moving_window,
        time_step: Some(1e-4),
        export_from: -30.0,
        export_to: 30.0,
        lead_in: 2.0,
        ..Default::default()
    }
}

/// Runs the whole-track and the moving-window model of one passage and compares them.
fn compare(ballast: BallastLaw, defect: DefectSpec, bound: f64) {
    let whole = run(&track(ballast, false), vec![defect.clone()]);
    let window = run(&track(ballast, true), vec![defect]);
    let (w, m) = (&whole.summary, &window.summary);
    let loads = difference(&whole.sleeper_loads.force, &window.sleeper_loads.force);
    let contact = difference(&whole.contact.force, &window.contact.force);
    let vehicle = difference(&whole.vehicle.displacement, &window.vehicle.displacement);
    eprintln!(
        "{ballast:?}: dofs {} whole, {} window ({:.1} of {:.1} m modelled); differences of the peak: sleeper loads {loads:.2e}, contact {contact:.2e}, vehicle {vehicle:.2e}; unloaded sleepers {} / {}",
        w.dofs,
        m.dofs,
        m.track_model_length,
        w.track_model_length,
        w.ballast_unloaded_sleepers,
        m.ballast_unloaded_sleepers,
    );
    assert_eq!(whole.sleeper_loads.x, window.sleeper_loads.x);
    assert_eq!(whole.sleeper_loads.times, window.sleeper_loads.times);
    assert!((w.track_from - m.track_from).abs() < 1e-9);
    assert!(
        (w.track_to - m.track_to).abs() < 1e-9,
        "{} {}",
        w.track_to,
        m.track_to
    );
    assert!(
        m.dofs * 2 < w.dofs,
        "the window should model well under half the travel"
    );
    for (what, d) in [
        ("sleeper loads", loads),
        ("contact", contact),
        ("vehicle", vehicle),
    ] {
        assert!(d < bound, "{what}: {d:e} of the peak (bound {bound:e})");
    }
}

/// Linear ballast, 5 mm step joints (impacts, rebound in tension behind the train): what
/// leaves the window is the rail 20 m behind the last axle, whose motion has died out by
/// then, and what enters at the front is rail at rest, as in the whole model. What differs
/// is where the rail's waves meet a model end: 20 m from the outermost axles all the time
/// with the window, up to the whole travel away in the whole model (measured at the 1e-4 s
/// step 3.8e-5 of the peak in the sleeper loads and 9.9e-5 in the contact forces for the
/// step-down, 2.0e-4 and 3.5e-4 for the step-up; measured before at a finer automatic step:
/// 6e-5 / 7e-5 and 1.1e-4 / 2.8e-4, and 4.5e-5 and 1.1e-4 with 30 m margins).
#[test]
fn the_moving_window_gives_the_whole_tracks_passage() {
    for defect in [
        DefectSpec::StepDown {
            x: 0.0,
            height: 0.005,
        },
        DefectSpec::StepUp {
            x: 0.0,
            height: 0.005,
        },
    ] {
        compare(BallastLaw::Linear, defect, 5e-4);
    }
}

/// The tensionless ballast is always modelled over the whole travel: after an impact its
/// sleepers lift off far ahead of and behind the train (a 5 mm step-up lifts sleepers all
/// along the model), which a window 20 m past the axles would cut (it changes the loads by
/// a third of their peak there).
#[test]
fn the_tensionless_ballast_keeps_the_whole_track() {
    let step = DefectSpec::StepUp {
        x: 0.0,
        height: 0.005,
    };
    let whole = run(&track(BallastLaw::Tensionless, false), vec![step.clone()]);
    let asked = run(&track(BallastLaw::Tensionless, true), vec![step]);
    assert!(
        whole.summary.ballast_unloaded_sleepers > 0,
        "no sleeper lifted off"
    );
    assert_eq!(whole.summary.dofs, asked.summary.dofs);
    assert_eq!(whole.sleeper_loads, asked.sleeper_loads);
}
