//! Seen profiles of the six defects against their geometry (wheel radius R = 0.46 m, corner
//! rounding rho = 0.01 R). Tables are built on a 0.05 mm grid: lengths agree to a few grid
//! steps (0.2 mm) and heights to the grid step times the local slope (a few micrometres).

use std::f64::consts::PI;

use railvib::track::DefectSpec;
use railvib::track::defects::SeenProfile;

const R: f64 = 0.46;
const RHO: f64 = 0.01 * R;

/// First x (scanning right from `from`) where the profile departs from `level` by `tol`.
fn departure(p: &SeenProfile, from: f64, to: f64, level: f64, tol: f64) -> f64 {
    let n = ((to - from) / 1e-5) as usize;
    (0..n)
        .map(|i| from + i as f64 * 1e-5)
        .find(|&x| (p.rail_seen(x) - level).abs() > tol)
        .unwrap()
}

#[test]
fn step_up_arc_length_matches_wheel_geometry() {
    for h in [0.0025, 0.005, 0.0075] {
        let p = SeenProfile::new(&[DefectSpec::StepUp { x: 0.0, height: h }], R);
        // The centre runs on an arc of radius R + rho about the eroded corner (xc, h - rho),
        // xc = rho (or sqrt(2 rho h - h^2) when the step is lower than rho): the rise starts
        // at xc - sqrt(2 (R + rho) h - h^2).
        let xc = if h < RHO {
            (2.0 * RHO * h - h * h).sqrt()
        } else {
            RHO
        };
        let start = departure(&p, -0.2, 0.1, 0.0, 1e-7);
        let exact = xc - (2.0 * (R + RHO) * h - h * h).sqrt();
        assert!(
            (start - exact).abs() < 2e-4,
            "h {h}: rise starts at {start} vs {exact}"
        );
        // The sharp-corner arc length sqrt(2 R h - h^2): rounding lengthens it by < 1 %.
        let sharp = (2.0 * R * h - h * h).sqrt();
        assert!(((xc - start) - sharp).abs() < 0.01 * sharp);
        // On the arc: c = h - rho + sqrt((R + rho)^2 - (x - xc)^2) - R.
        let x = 0.5 * (start + xc);
        let c = h - RHO + ((R + RHO).powi(2) - (x - xc).powi(2)).sqrt() - R;
        assert!(
            (p.rail_seen(x) - c).abs() < 5e-6,
            "h {h}: {} vs {c}",
            p.rail_seen(x)
        );
        assert!((p.rail_seen(0.05) - h).abs() < 1e-9);
    }
}

#[test]
fn step_down_wheel_rolls_round_the_corner() {
    let h = 0.005;
    let p = SeenProfile::new(&[DefectSpec::StepDown { x: 0.0, height: h }], R);
    // Eroded corner at (-rho, -rho): c = -rho + sqrt((R + rho)^2 - (x + rho)^2) - R until -h.
    for x in [0.0, 0.02, 0.04] {
        let c = (-RHO + ((R + RHO).powi(2) - (x + RHO).powi(2)).sqrt() - R).max(-h);
        assert!(
            (p.rail_seen(x) - c).abs() < 5e-6,
            "x {x}: {} vs {c}",
            p.rail_seen(x)
        );
    }
    let end = RHO + ((R + RHO).powi(2) - (R + RHO - h).powi(2)).sqrt() - RHO;
    assert!((p.rail_seen(end + 1e-3) + h).abs() < 1e-9);
    assert!(p.rail_seen(-RHO - 1e-3).abs() < 1e-9);
}

#[test]
fn pulse_keeps_its_height_and_widens_by_the_wheel_arcs() {
    let (h, l) = (0.005, 0.010);
    let p = SeenProfile::new(
        &[DefectSpec::Pulse {
            x: 0.0,
            height: h,
            length: l,
        }],
        R,
    );
    assert!(
        (p.rail_seen(0.5 * l) - h).abs() < 1e-6,
        "top {}",
        p.rail_seen(0.5 * l)
    );
    let start = departure(&p, -0.2, 0.1, 0.0, 1e-7);
    let exact = RHO - (2.0 * (R + RHO) * h - h * h).sqrt();
    assert!((start - exact).abs() < 2e-4);
    // Symmetric about the bump's centre.
    for d in [0.01, 0.03, 0.05] {
        assert!((p.rail_seen(0.5 * l - d) - p.rail_seen(0.5 * l + d)).abs() < 1e-6);
    }
}

#[test]
fn gap_is_bridged_with_the_rounded_edges_dip() {
    for l in [0.010, 0.020, 0.030] {
        let p = SeenProfile::new(&[DefectSpec::Gap { x: 0.0, length: l }], R);
        // Wheel resting on the two eroded corners (-rho, -rho) and (l + rho, -rho).
        let dip = R + RHO - ((R + RHO).powi(2) - (0.5 * l + RHO).powi(2)).sqrt();
        let c = p.rail_seen(0.5 * l);
        assert!((c + dip).abs() < 1e-6, "l {l}: {c} vs {}", -dip);
        // Far shallower than the gap: the wheel bridges it.
        assert!(dip < 0.05 * l);
    }
}

#[test]
fn ramp_rises_with_the_slope_and_reaches_its_height() {
    let (h, l) = (0.010, 0.200);
    let p = SeenProfile::new(
        &[DefectSpec::Ramp {
            x: 0.0,
            height: h,
            length: l,
        }],
        R,
    );
    let slope = (p.rail_seen(0.12) - p.rail_seen(0.08)) / 0.04;
    assert!((slope - h / l).abs() < 1e-3 * h / l, "slope {slope}");
    assert!((p.rail_seen(0.3) - h).abs() < 1e-9);
    assert!(p.rail_seen(-0.1).abs() < 1e-9);
}

#[test]
fn wheel_flat_repeats_once_per_revolution_with_its_depth() {
    for r in [0.020, 0.030, 0.040, 0.050] {
        let p = SeenProfile::new(
            &[DefectSpec::WheelFlat {
                x: 1.0,
                length: r,
                wheelset: 2,
            }],
            R,
        );
        let depth = R - (R * R - 0.25 * r * r).sqrt();
        let circumference = 2.0 * PI * R;
        for k in 0..3 {
            let x = 1.0 + k as f64 * circumference;
            assert!(
                (p.flat_seen(2, x) + depth).abs() < 1e-12,
                "r {r}: {} vs {}",
                p.flat_seen(2, x),
                -depth
            );
            assert_eq!(p.seen(0, x), 0.0, "the flat is on wheelset 2 only");
        }
        // Length of the dip: 2 R phi0' with cos phi0' = (R cos phi0 - rho) / (R - rho); the
        // rounded corners lengthen the sharp flat's 2 R asin(r / 2R) (~ r) by under 1 %.
        let half = ((R - depth - RHO) / (R - RHO)).acos();
        let edge = 1.0 + half * R;
        assert!(p.flat_seen(2, edge - 1e-5) < 0.0 && p.flat_seen(2, edge + 1e-5) == 0.0);
        assert!((2.0 * half * R - r).abs() < 0.01 * r);
    }
}

#[test]
fn switch_combines_step_up_and_pulse() {
    let up = DefectSpec::StepUp {
        x: 0.0,
        height: 0.005,
    };
    let pulse = DefectSpec::Pulse {
        x: 1.0,
        height: 0.0025,
        length: 0.010,
    };
    let both = SeenProfile::new(&[up.clone(), pulse.clone()], R);
    let (a, b) = (SeenProfile::new(&[up], R), SeenProfile::new(&[pulse], R));
    // Far apart, the profiles add: the pulse sits on the raised rail.
    for x in [-0.05, -0.02, 0.3, 0.95, 1.0, 1.005, 1.04] {
        assert!(
            (both.rail_seen(x) - a.rail_seen(x) - b.rail_seen(x)).abs() < 1e-6,
            "x {x}"
        );
    }
    // A crossing: two gaps closer than the wheel can dip between; the wheel bridges both.
    let crossing = SeenProfile::new(
        &[
            DefectSpec::Gap {
                x: 0.0,
                length: 0.02,
            },
            DefectSpec::Gap {
                x: 0.05,
                length: 0.02,
            },
        ],
        R,
    );
    let single = SeenProfile::new(
        &[DefectSpec::Gap {
            x: 0.0,
            length: 0.02,
        }],
        R,
    );
    assert!((crossing.rail_seen(0.01) - single.rail_seen(0.01)).abs() < 1e-6);
    assert!(crossing.rail_seen(0.06) < -1e-4);
}
