//! The tensionless ballast (`track.ballast = "tensionless"`): the same as the linear law
//! where nothing lifts, compression only where the linear one pulls, and the train's weight
//! still carried by the sleepers.

use railvib::track::{
    self, BallastLaw, CarConfig, DefectConfig, DefectSpec, StageOutput, TrackConfig, TrainConfig,
};

fn one_car() -> TrainConfig {
    TrainConfig {
        speed_kmh: 120.0,
        units: 1,
        cars: vec![CarConfig::am96_unit().remove(1)],
        ..Default::default()
    }
}

fn track(ballast: BallastLaw) -> TrackConfig {
    TrackConfig {
        ballast,
        export_from: -3.0,
        export_to: 3.0,
        lead_in: 1.0,
        end_margin: 10.0,
        ..Default::default()
    }
}

fn run(t: &TrackConfig, defects: Vec<DefectSpec>) -> StageOutput {
    track::run(&one_car(), t, &DefectConfig { list: defects }, true).unwrap()
}

/// Self-weight per rail and interior sleeper the ballast carries statically (N).
fn preload(t: &TrackConfig) -> f64 {
    9.81 * (t.rail_mass * t.sleeper_spacing + t.sleeper_mass)
}

#[test]
fn step_up_lifts_sleepers_off_a_tensionless_ballast() {
    let step = || {
        vec![DefectSpec::StepUp {
            x: 0.0,
            height: 0.005,
        }]
    };
    let linear = run(&track(BallastLaw::Linear), step());
    let tl = run(&track(BallastLaw::Tensionless), step());
    let (l, s) = (&linear.summary, &tl.summary);
    let min_load = |o: &StageOutput| {
        o.sleeper_loads
            .force
            .iter()
            .flatten()
            .fold(f64::INFINITY, |a, &b| a.min(b))
    };
    eprintln!(
        "linear: min total {:.0} N, {} sleepers in tension, longest {:.4} s, min load {:.0}, peak contact {:.0}",
        l.ballast_min_total_force_n,
        l.ballast_unloaded_sleepers,
        l.ballast_longest_unloaded_s,
        min_load(&linear),
        linear.contact.max[0]
    );
    eprintln!(
        "tensionless: min total {:.0} N, {} sleepers lifted, longest {:.4} s, min load {:.0}, peak contact {:.0}, iterations {}",
        s.ballast_min_total_force_n,
        s.ballast_unloaded_sleepers,
        s.ballast_longest_unloaded_s,
        min_load(&tl),
        tl.contact.max[0],
        s.max_contact_iterations
    );
    let p0 = preload(&track(BallastLaw::Linear));
    assert!(l.ballast_min_total_force_n < -10.0 * p0);
    assert!(s.ballast_min_total_force_n >= -1e-6 * p0);
    assert!(s.ballast_unloaded_sleepers > 0);
    assert!(min_load(&tl) >= -2.0 * p0 * (1.0 + 1e-9));
}

#[test]
fn debug_lift_off_intervals() {
    let t = track(BallastLaw::Tensionless);
    let out = run(
        &t,
        vec![DefectSpec::StepUp {
            x: 0.0,
            height: 0.005,
        }],
    );
    let p0 = preload(&t);
    let l = &out.sleeper_loads;
    for (k, f) in l.force.iter().enumerate() {
        let mut ivs = Vec::new();
        let mut start = None;
        for (n, &v) in f.iter().enumerate() {
            let off = v <= -2.0 * p0 * (1.0 - 1e-9);
            match (off, start) {
                (true, None) => start = Some(n),
                (false, Some(s)) => {
                    ivs.push((l.times[s], l.times[n]));
                    start = None
                }
                _ => {}
            }
        }
        eprintln!("x {:.2}: {:?}", l.x[k], ivs);
    }
    eprintln!("times {} .. {}", l.times[0], l.times.last().unwrap());
}

#[test]
fn debug_smooth() {
    for law in [BallastLaw::Linear, BallastLaw::Tensionless] {
        let mut t = track(law);
        t.export_from = -30.0;
        t.export_to = 30.0;
        let out = run(&t, vec![]);
        let s = &out.summary;
        eprintln!(
            "{law:?} smooth: min total {:.0}, unloaded {}, longest {}",
            s.ballast_min_total_force_n, s.ballast_unloaded_sleepers, s.ballast_longest_unloaded_s
        );
        let mut t = track(law);
        t.export_from = -30.0;
        t.export_to = 30.0;
        let out = run(
            &t,
            vec![DefectSpec::StepUp {
                x: 0.0,
                height: 0.005,
            }],
        );
        let p0 = preload(&t);
        let l = &out.sleeper_loads;
        let first: Vec<String> = l
            .force
            .iter()
            .enumerate()
            .filter_map(|(k, f)| {
                f.iter()
                    .position(|&v| v <= -2.0 * p0 * (1.0 - 1e-9))
                    .map(|n| format!("{:.1}@{:.3}", l.x[k], l.times[n]))
            })
            .collect();
        eprintln!("{law:?} step: first lift {first:?}");
    }
}

#[test]
fn debug_dt() {
    for div in [1.0, 2.0, 4.0] {
        let mut t = track(BallastLaw::Tensionless);
        t.export_from = -12.0;
        t.export_to = 12.0;
        let base = run(&t, vec![]).summary.time_step;
        t.time_step = Some(base / div);
        let out = run(
            &t,
            vec![DefectSpec::StepUp {
                x: 0.0,
                height: 0.005,
            }],
        );
        let p0 = preload(&t);
        let l = &out.sleeper_loads;
        let lifted: Vec<String> = l
            .force
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let n = f.iter().filter(|&&v| v <= -2.0 * p0 * (1.0 - 1e-9)).count();
                format!("{:.1}:{:.0}ms", l.x[k], n as f64 * l.time_step() * 1e3)
            })
            .collect();
        let s = &out.summary;
        eprintln!(
            "dt {:.2e}: lifted {} longest {:.4} peak {:.0} maxload {:.0} iters {} per-sleeper {lifted:?}",
            base / div,
            s.ballast_unloaded_sleepers,
            s.ballast_longest_unloaded_s,
            out.contact.max[0],
            l.force.iter().flatten().fold(0.0f64, |a, &b| a.max(b)),
            s.max_contact_iterations
        );
    }
}
