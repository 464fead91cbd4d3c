//! End to end through the CLI on a tiny train scenario (tests/fixtures/tiny_train.toml: one
//! short car, a coarse soil mesh): every output file appears with consistent content, the
//! written sleeper loads and resolved scenario reproduce the run, bad input is refused.

mod e2e_support;

use std::path::Path;

use e2e_support::{TINY, railvib, railvib_json, run_cpu, scratch, variant};
use railvib::report::plots::png_size;

fn run_ok(args: &[&str]) {
    let (ok, err) = railvib(args);
    assert!(ok, "railvib {args:?} failed:\n{err}");
}

/// Receiver columns of a receivers.csv: (header, rows).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Largest |a - b| over two equally shaped tables, relative to the largest |a|.
fn relative_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let peak = a
        .iter()
        .flatten()
        .skip(1)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).skip(1).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max);
    diff / peak
}

#[test]
fn tiny_run_writes_every_output_consistently_and_reproduces() {
    let dir = scratch("run");
    let run = dir.join("run");
    run_ok(&[
        "run",
        TINY,
        "--output",
        run.to_str().unwrap(),
        "--quiet",
        "--backend",
        "cpu",
    ]);

    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["status"], "complete");
    let passage_files = [
        "sleeper_loads.csv",
        "contact_forces.csv",
        "vehicle.csv",
        "track_summary.json",
        "receivers.csv",
        "ppv_map.csv",
        "indicators.csv",
        "indicators.json",
        "bands.csv",
        "spectra.csv",
        "compliance.json",
    ];
    for passage in ["defect", "reference"] {
        for f in passage_files {
            assert!(run.join(passage).join(f).is_file(), "{passage}/{f} missing");
        }
        assert!(
            run.join("fields")
                .join(format!("{passage}_ppv_map.vtu"))
                .is_file()
        );
        assert!(
            run.join("fields")
                .join(format!("{passage}_surface.pvd"))
                .is_file()
        );
        assert!(
            run.join("fields")
                .join(format!("{passage}_volume.pvd"))
                .is_file()
        );
    }
    for f in ["scenario.resolved.toml", "summary.md", "backend.json"] {
        assert!(run.join(f).is_file(), "{f} missing");
    }
    for png in [
        "velocity_10m",
        "spectra_10m",
        "ppv_decay",
        "contact_forces",
        "sleeper_loads",
        "ppv_map",
        "ppv_map_reference",
        "snapshots",
        "bands_10m",
    ] {
        let (w, h) = png_size(&run.join("plots").join(format!("{png}.png")))
            .unwrap_or_else(|e| panic!("{png}.png: {e}"));
        assert!(w >= 600 && h >= 400, "{png}.png is {w}x{h}");
    }
    // Every file the manifest lists exists with its recorded size; nothing else is left.
    for f in manifest["files"].as_array().unwrap() {
        let p = run.join(f["path"].as_str().unwrap());
        assert_eq!(
            std::fs::metadata(&p).unwrap().len(),
            f["bytes"].as_u64().unwrap(),
            "{}",
            p.display()
        );
    }

    // Compliance: every guideline of the defect passage with its receivers' values; the
    // receivers' reach agrees with the values (exceeded at the farthest receiver <=> "nowhere").
    let compliance: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("defect/compliance.json")).unwrap())
            .unwrap();
    let rows = compliance.as_array().unwrap();
    assert!(
        rows.iter()
            .any(|c| c["guideline"].as_str().unwrap().starts_with("DIN 4150-3"))
    );
    for c in rows {
        let values = c["receivers"].as_array().unwrap();
        let farthest = values
            .iter()
            .max_by(|a, b| a[0].as_f64().unwrap().total_cmp(&b[0].as_f64().unwrap()))
            .unwrap();
        let exceeded = farthest[1].as_f64().unwrap() > c["limit"].as_f64().unwrap();
        assert_eq!(c["from_receivers"]["met"] == "nowhere", exceeded, "{c}");
    }
    let summary = std::fs::read_to_string(run.join("summary.md")).unwrap();
    assert!(summary.contains("## Compliance distances"), "{summary}");
    assert!(
        summary.contains("Distance gained by repairing the defect"),
        "{summary}"
    );

    // The indicators' PPV is the receivers' PPV: vector form from receivers.csv (written with
    // 7 significant digits, hence the 1e-5 tolerance).
    let (header, rows) = read_csv(&run.join("defect/receivers.csv"));
    let indicators: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("defect/indicators.json")).unwrap())
            .unwrap();
    for (r, ind) in indicators.as_array().unwrap().iter().enumerate() {
        assert_eq!(
            header[1 + 3 * r],
            format!("{}.vx", ind["receiver"].as_str().unwrap())
        );
        let ppv = rows
            .iter()
            .map(|row| {
                (row[1 + 3 * r].powi(2) + row[2 + 3 * r].powi(2) + row[3 + 3 * r].powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        let reported = ind["ppv"]["vector"]["value"].as_f64().unwrap();
        assert!(
            ppv > 0.0 && ((ppv - reported) / ppv).abs() < 1e-5,
            "receiver {r}: csv PPV {ppv} vs indicators {reported}"
        );
    }
    // The defect raises the PPV above the smooth reference at every receiver.
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run.join("reference/indicators.json")).unwrap(),
    )
    .unwrap();
    for (d, r) in indicators
        .as_array()
        .unwrap()
        .iter()
        .zip(reference.as_array().unwrap())
    {
        assert!(d["ppv"]["vector"]["value"].as_f64() > r["ppv"]["vector"]["value"].as_f64());
    }

    // The sleeper loads in the report are those the soil stage applied: feeding them back
    // (--from the run folder) gives the same receiver traces. Loads are written with 10
    // significant digits and resampled to f32, so traces agree to f32 round-off (1e-5 of peak).
    let again = dir.join("from");
    run_ok(&[
        "run",
        TINY,
        "--from",
        run.to_str().unwrap(),
        "--output",
        again.to_str().unwrap(),
        "--quiet",
        "--backend",
        "cpu",
    ]);
    for passage in ["defect", "reference"] {
        let (_, a) = read_csv(&run.join(passage).join("receivers.csv"));
        let (_, b) = read_csv(&again.join(passage).join("receivers.csv"));
        let d = relative_difference(&a, &b);
        assert!(
            d < 1e-5,
            "{passage}: traces from --from differ by {d:e} of peak"
        );
    }

    // The resolved scenario repeats the run exactly (same inputs, deterministic backend).
    let repeat = dir.join("repeat");
    let resolved = run.join("scenario.resolved.toml");
    run_ok(&[
        "run",
        resolved.to_str().unwrap(),
        "--output",
        repeat.to_str().unwrap(),
        "--quiet",
        "--backend",
        "cpu",
    ]);
    assert_eq!(
        std::fs::read(run.join("defect/receivers.csv")).unwrap(),
        std::fs::read(repeat.join("defect/receivers.csv")).unwrap()
    );
    assert_eq!(
        std::fs::read(&resolved).unwrap(),
        std::fs::read(repeat.join("scenario.resolved.toml")).unwrap()
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_existing_output_folder_is_refused_and_kept() {
    let dir = scratch("exists");
    let keep = dir.join("keep.txt");
    std::fs::write(&keep, "earlier results").unwrap();
    let (ok, err) = railvib(&[
        "run",
        TINY,
        "--output",
        dir.to_str().unwrap(),
        "--quiet",
        "--backend",
        "cpu",
    ]);
    assert!(!ok);
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "earlier results");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "nothing may be added to an existing folder"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_train_scenarios_are_refused_with_the_field_named() {
    let dir = scratch("bad");
    let cases = [
        (
            "name = \"r8\"\nx = 0.0\ny = 8.0",
            "name = \"r8\"\nx = 0.0\ny = 40.0",
            "receivers[1].y = 40: 'r8' lies off",
        ),
        (
            "kind = \"ramp\"\nx = 0.0",
            "kind = \"ramp\"\nx = 90.0",
            "defects.list[0].x",
        ),
        ("export_to = 4.0", "export_to = 9.0", "track.export_from"),
        ("speed_kmh = 120.0", "speed_kmh = 0.0", "train.speed_kmh"),
        // A speed in m/s typed as km/h would be a plane's.
        (
            "speed_kmh = 120.0",
            "speed_kmh = 900.0",
            "train.speed_kmh = 900",
        ),
        (
            "height = 0.005",
            "height = -0.005",
            "defects.list[0].height",
        ),
    ];
    for (from, to, field) in cases {
        let p = variant(&dir, from, to);
        let out = dir.join("out");
        let (ok, err) = railvib(&[
            "run",
            p.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--quiet",
            "--backend",
            "cpu",
        ]);
        assert!(!ok, "{to:?} was accepted");
        assert!(
            err.contains(field),
            "{to:?}: the message should name {field}:\n{err}"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_preset_parses_and_init_writes_it_once() {
    for p in railvib::scenario::presets::PRESETS {
        p.scenario()
            .unwrap_or_else(|e| panic!("preset {}: {e}", p.name));
    }
    let dir = scratch("init");
    let file = dir.join("mine.toml");
    let f = file.to_str().unwrap();
    let (ok, err) = railvib(&["init", f]);
    assert!(ok, "{err}");
    let written = std::fs::read_to_string(&file).unwrap();
    assert_eq!(written, railvib::scenario::presets::PRESETS[0].text);
    // Every key of the resolved default scenario is named in the commented file.
    let mut resolved = railvib::scenario::Scenario::from_toml_str(&written).unwrap();
    resolved.resolve_train_tables();
    let toml = resolved.to_toml();
    for line in toml.lines().filter(|l| l.contains(" = ")) {
        let key = line.split(" = ").next().unwrap().trim();
        assert!(
            written.contains(key),
            "key {key} is not in the commented default scenario"
        );
    }
    let (ok, err) = railvib(&["init", f]);
    assert!(!ok && err.contains("never overwrites"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_soil_record_shorter_than_the_loads_is_refused_before_the_soil_stage() {
    let dir = scratch("short-duration");
    let scenario = variant(&dir, "[solver]", "[solver]\nduration = 0.1");
    let out = dir.join("run");
    let (ok, err) = railvib(&[
        "run",
        scenario.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
        "--no-cache",
        "--backend",
        "cpu",
    ]);
    assert!(!ok);
    assert!(
        err.contains("solver.duration = 0.1 s") && err.contains("at least"),
        "{err}"
    );
}

#[test]
fn loads_read_back_with_from_find_the_runs_transfer_functions_in_the_cache() {
    // The CSV keeps sleeper positions to the millimetre; the impulse model must not depend
    // on their last digits, or every --from run would repeat the impulse run.
    let dir = scratch("from-cache");
    let cache = dir.join("cache");
    let first = dir.join("first");
    let fixture = "tests/fixtures/transfer_train.toml";
    let common = ["--cache", cache.to_str().unwrap(), "--backend", "cpu"];
    let mut args = vec!["run", fixture, "-o", first.to_str().unwrap()];
    args.extend(common);
    run_ok(&args);
    let second = dir.join("second");
    let mut args = vec![
        "run",
        fixture,
        "--from",
        first.to_str().unwrap(),
        "-o",
        second.to_str().unwrap(),
    ];
    args.extend(common);
    let (ok, err) = railvib(&args);
    assert!(ok, "{err}");
    assert!(err.contains("transfer functions: cache hit"), "{err}");
}

#[test]
fn from_loads_off_the_scenarios_sleeper_grid_are_refused_before_anything_runs() {
    // Sleepers 0.65 m apart (another track) under a scenario whose grid is 0.3 + k 0.6 m.
    let dir = scratch("from-off-grid");
    let loads = dir.join("sleeper_loads.csv");
    std::fs::write(
        &loads,
        "time_s,sleeper_x=0.300,sleeper_x=0.950\n0,1000,1000\n0.001,1000,1000\n",
    )
    .unwrap();
    let out = dir.join("run");
    let (ok, err) = railvib(&[
        "run",
        TINY,
        "--from",
        loads.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
        "--backend",
        "cpu",
    ]);
    assert!(!ok, "off-grid loads were accepted");
    assert!(
        err.contains("sleeper at x = 0.95 m is off this scenario's sleeper grid")
            && err.contains("track.sleeper_spacing"),
        "{err}"
    );
    assert!(!out.exists(), "a refused run must leave no folder");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_train_passing_in_less_than_the_filters_need_gets_a_long_enough_record() {
    // At 500 km/h the tiny train's loads end after about 0.15 s, 0.75 s with its 0.6 s
    // tail: the soil record is lengthened to the indicators' 1 s instead of failing at the
    // metrics.
    let dir = scratch("fast-train");
    let scenario = variant(&dir, "speed_kmh = 120.0", "speed_kmh = 500.0");
    let out = run_cpu(&scenario, &dir, "run");
    let (_, rows) = read_csv(&out.join("defect/receivers.csv"));
    let end = rows.last().unwrap()[0];
    assert!(
        end >= railvib::metrics::MIN_DURATION_S - 1e-3,
        "record ends at {end} s"
    );
    assert!(out.join("defect/indicators.csv").is_file());
    std::fs::remove_dir_all(&dir).ok();
}

/// Loads on the tiny scenario's 14 exported sleepers (x = -3.9 + 0.6 k m): a 100 kN
/// half-sine passing each in turn, times `sign`; `sleepers` of them, `spike` replacing
/// sleeper 7's force at row 100.
fn tiny_loads(path: &Path, sleepers: usize, sign: f64, spike: Option<f64>) {
    let x: Vec<f64> = (0..sleepers).map(|k| -3.9 + 0.6 * k as f64).collect();
    let mut text = String::from("time_s");
    for xs in &x {
        text += &format!(",sleeper_x={xs:.3}");
    }
    text.push('\n');
    for n in 0..400 {
        let t = n as f64 * 1e-3;
        text += &format!("{t:e}");
        for (k, xs) in x.iter().enumerate() {
            let arg = (t * 33.0 - (xs + 3.9)) / 1.2;
            let f = if (0.0..1.0).contains(&arg) {
                sign * 1e5 * (std::f64::consts::PI * arg).sin()
            } else {
                0.0
            };
            let f = match spike {
                Some(v) if k == 7 && n == 100 => v,
                _ => f,
            };
            text += &format!(",{f:e}");
        }
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn from_loads_of_other_sleepers_or_absurd_forces_are_refused_naming_the_file() {
    let dir = scratch("from-checks");
    let run = |loads: &Path, out: &Path| {
        railvib(&[
            "run",
            TINY,
            "--from",
            loads.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "-q",
            "--no-cache",
            "--backend",
            "cpu",
        ])
    };
    let (few, out) = (dir.join("few.csv"), dir.join("few-run"));
    tiny_loads(&few, 13, 1.0, None);
    let (ok, err) = run(&few, &out);
    assert!(!ok, "13 sleepers of 14 were accepted");
    assert!(
        err.contains(few.to_str().unwrap())
            && err.contains("loads 13 sleepers (x = -3.900 to 3.300 m)")
            && err.contains("exports 14 (x = -3.900 to 3.900 m"),
        "{err}"
    );
    assert!(!out.exists(), "a refused run must leave no folder");

    let (huge, out) = (dir.join("huge.csv"), dir.join("huge-run"));
    tiny_loads(&huge, 14, 1.0, Some(1e12));
    let (ok, err) = run(&huge, &out);
    assert!(!ok, "a 1e12 N sleeper load was accepted");
    assert!(
        err.contains(huge.to_str().unwrap())
            && err.contains("line 102")
            && err.contains("sleeper_x=0.3 at time_s = 0.1")
            && err.contains("force of 1e12 N"),
        "{err}"
    );
    assert!(!out.exists(), "a refused run must leave no folder");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn from_loads_that_pull_on_the_ground_are_warned_of_by_sleeper_and_time() {
    let dir = scratch("from-tension");
    let loads = dir.join("upward.csv");
    tiny_loads(&loads, 14, -1.0, None);
    let out = dir.join("run");
    let (ok, err) = railvib(&[
        "run",
        TINY,
        "--from",
        loads.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
        "--no-cache",
        "--backend",
        "cpu",
    ]);
    assert!(ok, "{err}");
    assert!(
        err.contains("warning: --from")
            && err.contains("pulls the ground up with")
            && err.contains("N at time_s = ")
            && err.contains("are the signs reversed?"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `railvib bench --scenario` times the very model the run steps: the near impulse run's
/// quarter model has the content key of the run's cached transfer functions; with
/// `--method direct` it is each passage's model.
#[test]
fn bench_of_a_scenario_times_the_model_its_run_steps() {
    let dir = scratch("bench-scenario");
    let cache = dir.join("cache");
    let fixture = "tests/fixtures/transfer_train.toml";
    let run = dir.join("run");
    run_ok(&[
        "run",
        fixture,
        "-q",
        "-o",
        run.to_str().unwrap(),
        "--cache",
        cache.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    let bench = |extra: &[&str]| {
        let mut args = vec!["bench", "--scenario", fixture, "--cpu-only", "--steps", "3"];
        args.extend(extra);
        args.push("--json");
        railvib_json(&args)
    };
    let report = bench(&[]);
    let model = &report["scenario"];
    assert!(
        model["role"].as_str().unwrap().contains("near impulse run"),
        "{model}"
    );
    let key = model["key"].as_str().unwrap();
    assert!(
        cache.join("transfer").join(key).is_dir(),
        "no cache entry {key} after the run"
    );
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1, "{report}");
    let (row, steps) = (&rows[0], model["run_steps"].as_f64().unwrap());
    assert_eq!(row["steps"], 3);
    // The run's time is its steps at the timed rate.
    let per_step = row["seconds"].as_f64().unwrap() / 3.0;
    let run_seconds = row["run_seconds"].as_f64().unwrap();
    assert!(
        (run_seconds - steps * per_step).abs() <= 1e-9 * run_seconds,
        "{row}"
    );
    assert!(row["limits"]["fraction_of_fma_peak"].as_f64().unwrap() > 0.0);

    let direct = bench(&["--method", "direct"]);
    let model = &direct["scenario"];
    assert!(
        model["role"]
            .as_str()
            .unwrap()
            .starts_with("each passage's direct run"),
        "{model}"
    );
    assert_eq!(
        model["runs"], 1,
        "the defect passage (the fixture has no reference)"
    );
    assert!(model.get("key").is_none());
    // The direct run's model is the half model about the track's centre line, the
    // impulse run's the quarter of it on one side of x = 0.
    let elements = |r: &serde_json::Value| r["rows"][0]["elements"].as_u64().unwrap();
    let ratio = elements(&direct) as f64 / elements(&report) as f64;
    assert!((1.5..2.5).contains(&ratio), "{ratio}");
}
