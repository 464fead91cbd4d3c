//! The tensionless ballast (`track.ballast = "tensionless"`): the linear law's result where
//! nothing would pull, compression only where the linear ballast pulls, and the train's
//! weight still carried by the sleepers when some of them hang off the ballast.

use railvib::scenario::Scenario;
use railvib::track::{
    self, BallastLaw, DefectConfig, DefectSpec, Speed, StageOutput, TrackConfig, TrainConfig,
};

fn one_car() -> TrainConfig {
    TrainConfig {
        speed_kmh: Speed::from_kmh(120.0),
        units: Some(1),
        cars: vec![railvib::track::TrainPreset::Am96.entry().cars[1].clone()],
        ..Default::default()
    }
}

/// The same track model and steps for both laws: the whole travel and the contact's step
/// throughout (the tensionless ballast always has them; the linear one would otherwise take
/// the moving window, and coarse steps away from the defects).
fn track(ballast: BallastLaw) -> TrackConfig {
    TrackConfig {
        ballast,
        moving_window: false,
        time_step: Some(1e-4),
        export_from: -3.0,
        export_to: 3.0,
        lead_in: 1.0,
        end_margin: 10.0,
        ..Default::default()
    }
}

fn run(t: &TrackConfig, defects: Vec<DefectSpec>) -> StageOutput {
    track::run(
        &one_car(),
        t,
        &DefectConfig { list: defects },
        &railvib::observe::Silent,
        "vehicle/track",
    )
    .unwrap()
}

/// Self-weight per rail on an interior sleeper's ballast (N).
fn preload(t: &TrackConfig) -> f64 {
    9.81 * (t.rail_mass * t.sleeper_spacing + t.sleeper_mass())
}

fn smallest(o: &StageOutput) -> f64 {
    o.sleeper_loads
        .force
        .iter()
        .flatten()
        .fold(f64::INFINITY, |a, &b| a.min(b))
}

#[test]
fn without_lift_off_the_tensionless_ballast_is_the_linear_one_bit_for_bit() {
    let linear = run(&track(BallastLaw::Linear), vec![]);
    let tl = run(&track(BallastLaw::Tensionless), vec![]);
    // Smooth track: the linear ballast never pulls (the least total force of any sleeper is
    // 650 N of compression), so the tensionless one never lifts and nothing differs.
    assert!(linear.summary.ballast_min_total_force_n > 0.0);
    assert_eq!(linear.summary.ballast_unloaded_sleepers, 0);
    assert_eq!(tl.summary.ballast_unloaded_sleepers, 0);
    assert_eq!(tl.summary.ballast, BallastLaw::Tensionless);
    assert_eq!(linear.sleeper_loads, tl.sleeper_loads);
    assert_eq!(linear.contact.force, tl.contact.force);
    assert_eq!(linear.vehicle.displacement, tl.vehicle.displacement);
}

#[test]
fn a_step_up_makes_the_linear_ballast_pull_and_lifts_sleepers_off_the_tensionless_one() {
    let step = || {
        vec![DefectSpec::StepUp {
            x: 0.0,
            height: 0.005,
        }]
    };
    let (lt, tt) = (track(BallastLaw::Linear), track(BallastLaw::Tensionless));
    let (linear, tl) = (run(&lt, step()), run(&tt, step()));
    let (l, s) = (&linear.summary, &tl.summary);
    eprintln!(
        "linear: least total {:.0} N, {} sleepers in tension, longest {:.4} s, least load {:.0} N; tensionless: least total {:.0} N, {} lifted, longest {:.4} s, least load {:.0} N, {} iterations",
        l.ballast_min_total_force_n,
        l.ballast_unloaded_sleepers,
        l.ballast_longest_unloaded_s,
        smallest(&linear),
        s.ballast_min_total_force_n,
        s.ballast_unloaded_sleepers,
        s.ballast_longest_unloaded_s,
        smallest(&tl),
        s.max_contact_iterations
    );
    let p0 = preload(&lt);
    // The linear ballast pulls hundreds of kN (measured -344 kN per rail).
    assert!(l.ballast_min_total_force_n < -100.0 * p0);
    assert!(smallest(&linear) < -100.0 * p0);
    // The tensionless one never: its force is exactly zero off the ballast, so the
    // tolerance is round-off of the preload.
    assert!(s.ballast_min_total_force_n >= -1e-9 * p0);
    // The exported loads (both rails, beyond the self-weight) follow: at least -2 P0, and
    // reaching it (off the ballast) on exported sleepers for several milliseconds.
    assert!(smallest(&tl) >= -2.0 * p0 * (1.0 + 1e-9));
    let off_ms = tl
        .sleeper_loads
        .force
        .iter()
        .map(|f| {
            let n = f.iter().filter(|&&v| v <= -2.0 * p0 * (1.0 - 1e-9)).count();
            1e3 * n as f64 * tl.sleeper_loads.time_step()
        })
        .fold(0.0f64, f64::max);
    eprintln!("longest total time off the ballast of an exported sleeper: {off_ms:.1} ms");
    assert!(off_ms > 5.0);
    assert!(s.ballast_unloaded_sleepers > 0 && s.ballast_longest_unloaded_s > 1e-3);
    // The lift-off is resolved within the contact loop's few iterations.
    assert!(
        s.max_contact_iterations <= 10,
        "{}",
        s.max_contact_iterations
    );
}

/// Worst and mean relative difference between the sum of the exported sleeper loads and
/// the train's weight, over the samples with every axle at least 4 m inside the exported
/// sleepers (the rail's deflection basin has vanished to 0.3 % there, as in track_dynamics).
fn load_balance(t: &TrackConfig, out: &StageOutput) -> (f64, f64, usize) {
    let (loads, weight, v, span) = (
        &out.sleeper_loads,
        out.summary.train_weight,
        120.0 / 3.6,
        18.70,
    );
    let (mut worst, mut mean, mut checked) = (0.0f64, 0.0, 0);
    for (n, &time) in loads.times.iter().enumerate() {
        let first = t.export_from - t.lead_in + v * time;
        if first - span < t.export_from + 4.0 || first > t.export_to - 4.0 {
            continue;
        }
        let sum: f64 = loads.force.iter().map(|f| f[n]).sum();
        worst = worst.max((sum - weight).abs() / weight);
        mean += (sum - weight) / weight;
        checked += 1;
    }
    (worst, mean / checked.max(1) as f64, checked)
}

/// A light sleeper (10 kg, preload 451 N per rail) lifts off in the rail's uplift ahead of
/// and behind the wheels on smooth track; the sleepers still carry the car's weight.
#[test]
fn the_weight_is_carried_while_light_sleepers_hang_in_the_uplift() {
    let light = |ballast| TrackConfig {
        sleeper_mass: Some(10.0),
        export_from: -15.0,
        export_to: 15.0,
        lead_in: 2.0,
        ..track(ballast)
    };
    let (lt, tt) = (light(BallastLaw::Linear), light(BallastLaw::Tensionless));
    let (linear, tl) = (run(&lt, vec![]), run(&tt, vec![]));
    let s = &tl.summary;
    let (lw, lm, _) = load_balance(&lt, &linear);
    let (tw, tm, checked) = load_balance(&tt, &tl);
    eprintln!(
        "light sleepers: {} lifted, longest {:.3} s (linear: {} in tension); load balance over {checked} samples, worst / mean {tw:.2e} / {tm:.2e} of the weight (linear {lw:.2e} / {lm:.2e})",
        s.ballast_unloaded_sleepers,
        s.ballast_longest_unloaded_s,
        linear.summary.ballast_unloaded_sleepers
    );
    assert!(s.ballast_unloaded_sleepers > 10);
    assert!(s.ballast_min_total_force_n >= -1e-9 * preload(&tt));
    assert!(checked > 500);
    // On average the weight to 0.1 %; sample by sample to 2 %: the sleepers that lift and
    // land again add their inertia (the linear track stays within 1 %).
    assert!(tm.abs() < 1e-3 && tw < 0.02, "{tm} {tw}");
    assert!(lw < 0.01, "{lw}");
}

#[test]
fn the_ballast_law_is_read_and_a_bad_one_is_refused_naming_the_values() {
    let text = std::fs::read_to_string("examples/watermael.toml").unwrap();
    assert!(text.contains("ballast = \"linear\""));
    let s = Scenario::from_toml_str(&text).unwrap();
    assert_eq!(s.track.unwrap().ballast, BallastLaw::Linear);
    let tl = text.replace("ballast = \"linear\"", "ballast = \"tensionless\"");
    let s = Scenario::from_toml_str(&tl).unwrap();
    assert_eq!(s.track.unwrap().ballast, BallastLaw::Tensionless);
    assert_eq!(TrackConfig::default().ballast, BallastLaw::Linear);
    let bad = text.replace("ballast = \"linear\"", "ballast = \"bilinear\"");
    let e = Scenario::from_toml_str(&bad).unwrap_err().to_string();
    assert!(
        e.contains("ballast")
            && e.contains("bilinear")
            && e.contains("`linear`")
            && e.contains("`tensionless`"),
        "{e}"
    );
}
