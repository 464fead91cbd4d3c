//! Inputs that used to abort, hang or silently change the model: each is refused with the
//! field named, before anything large is allocated (the run's memory budget), or up front.

mod e2e_support;

use std::time::Instant;

use e2e_support::{TINY, railvib, scratch, variant};
use railvib::scenario::{MemoryLimit, Scenario};

/// Text replacements in the tiny scenario.
type Edits<'a> = &'a [(&'a str, &'a str)];

/// The tiny scenario with text replacements (each must occur once).
fn tiny(replacements: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(TINY).unwrap();
    for (from, to) in replacements {
        assert!(text.contains(from), "fixture lacks {from:?}");
        text = text.replacen(from, to, 1);
    }
    text
}

/// The budget refusal of a scenario that parses, under a 4 GiB limit.
fn over_budget(replacements: &[(&str, &str)]) -> String {
    let s = Scenario::from_toml_str(&tiny(replacements)).unwrap();
    let limit = MemoryLimit::Given(4.0 * 1024f64.powi(3));
    s.budget(None)
        .unwrap()
        .check(limit)
        .unwrap_err()
        .to_string()
}

#[test]
fn the_budget_counts_the_mesh_the_build_makes() {
    let s = Scenario::load(std::path::Path::new(TINY)).unwrap();
    let b = s.budget(None).unwrap();
    let built = s.build().unwrap();
    assert_eq!(b.elements, built.model.connectivity.len() as f64);
    assert_eq!(b.nodes, built.model.n_nodes as f64);
    // The step is estimated from the smallest element's bound, never above the model's. The
    // model takes the assembled limit, up to 1.36^2 = 1.86 x that bound where damping sets
    // the step (the lattice's 2 c_p / h against the element's frequency, squared): within a
    // factor 2.
    assert!(
        b.dt <= built.model.dt && b.dt > built.model.dt / 2.0,
        "{} {}",
        b.dt,
        built.model.dt
    );
    assert_eq!(b.passages, 2);
    assert!(b.bytes() < 64e6, "{}", b.bytes());
    b.check(MemoryLimit::Given(1e9)).unwrap();
}

/// With spectral elements the budget counts the nodes and N^3 - 1 GLL points more per
/// element and takes the step of the smallest element as one spectral element: against the
/// spectral model the build makes, the points within 15 % (measured -9 % at N = 2, -6 % at
/// 4: the faces' points are under-counted) and the step 0.6-1.3 x the model's (the element's
/// bound is below the assembled limit; measured 0.66 and 0.71 x; a hex8 box of the GLL
/// spacing, the earlier estimate, gave 2.3 x on the Gmsh embankment with beta).
#[test]
fn the_budget_counts_spectral_points_and_their_step() {
    let mut s = Scenario::load(std::path::Path::new(TINY)).unwrap();
    s.absorbing.thickness = 0.0;
    for order in [2, 4] {
        s.solver.spectral_order = Some(order);
        let b = s.budget(None).unwrap();
        let built = s.build().unwrap();
        let model = built.resolved.build_spectral(order).unwrap();
        let points = model.n_points as f64;
        println!(
            "N = {order}: budget {} points, dt {:.3e} s; model {points} points, dt {:.3e} s",
            b.nodes, b.dt, model.dt
        );
        assert_eq!(b.spectral_order, Some(order));
        assert!(
            (b.nodes / points - 1.0).abs() < 0.15,
            "{} {points}",
            b.nodes
        );
        assert!(
            b.dt > 0.6 * model.dt && b.dt < 1.3 * model.dt,
            "{} {}",
            b.dt,
            model.dt
        );
    }
}

#[test]
fn absurd_values_are_refused_by_the_budget_naming_what_drives_it() {
    // Values past a field's own bounds are refused when the file is read, naming it and
    // the range (tests/hostile_fields.rs walks every field), before any estimate.
    for (from, to, field) in [
        (
            "young = 120e6",
            "young = 1e36",
            "soil.materials[0].young = 1e36: must be",
        ),
        (
            "density = 1600.0",
            "density = 1e-10",
            "soil.materials[0].density = 1e-10: must be",
        ),
        (
            "[solver]",
            "[solver]\ndt = 1e-15",
            "solver.dt = 1e-15: must be",
        ),
        (
            "[solver]",
            "[solver]\nduration = 1e9",
            "solver.duration = 1e9: must be",
        ),
        (
            "units = 1",
            "units = 100000",
            "train.units = 100000: need 1 to 1000",
        ),
    ] {
        let e = Scenario::from_toml_str(&tiny(&[(from, to)]))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(field), "{to}: {e}");
    }
    let cases: [(Edits, &[&str]); 1] = [(
        &[
            ("length = 14.0", "length = 1000.0"),
            ("width = 12.0", "width = 500.0"),
            ("depth = 8.0", "depth = 100.0"),
        ],
        &[
            "soil model",
            "50.0",
            "mesh.length, mesh.width, mesh.depth, mesh.element_size",
        ],
    )];
    for (replacements, expected) in cases {
        let e = over_budget(replacements);
        assert!(
            e.starts_with("the run needs about ") && e.contains(" but --max-memory is 4.000 GiB: "),
            "{replacements:?}: {e}"
        );
        for x in expected {
            assert!(e.contains(x), "{replacements:?}: {x:?} not in\n{e}");
        }
    }
}

#[test]
fn a_50_million_element_mesh_is_refused_within_a_second_and_writes_nothing() {
    let dir = scratch("budget50m");
    let p = variant(
        &dir,
        "[mesh]\nlength = 14.0\nwidth = 12.0\ndepth = 8.0",
        "[mesh]\nlength = 1000.0\nwidth = 500.0\ndepth = 100.0",
    );
    let out = dir.join("out");
    let start = Instant::now();
    let (ok, err) = railvib(&[
        "run",
        p.to_str().unwrap(),
        "--max-memory",
        "4G",
        "--output",
        out.to_str().unwrap(),
    ]);
    let seconds = start.elapsed().as_secs_f64();
    assert!(!ok);
    assert!(seconds < 1.0, "took {seconds} s");
    assert!(
        err.contains("budget (estimated before building): 50.0"),
        "the estimate is printed:\n{err}"
    );
    assert!(err.contains("error: the run needs about "), "{err}");
    assert!(err.contains(" but --max-memory is 4.000 GiB: "), "{err}");
    assert!(!out.exists(), "nothing is written");
    let (ok, err) = railvib(&["run", TINY, "--max-memory", "lots"]);
    assert!(!ok);
    assert!(err.contains("\"lots\" is not a memory size"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn geometry_that_would_silently_change_the_model_is_refused() {
    let cases: [(Edits, &str); 7] = [
        (
            // The toe, not the crest, leaves the mesh: the message blames the height.
            &[("height = 1.0", "height = 50.0")],
            "embankment.height = 50: puts the embankment's toe crest_width / 2 + height x side_slope = 52 m from the track centre line, outside mesh.width = 12 m: lower embankment.height or side_slope, narrow embankment.crest_width, or widen the mesh",
        ),
        (
            &[(
                "layers = [{ material = \"top\", depth = 3.0, dip_deg = 18.0 }, { material = \"bottom\" }]",
                "layers = [{ material = \"top\", depth = 3.0 }, { material = \"bottom\", depth = 2.0 }, { material = \"top\" }]",
            )],
            "soil.layers[1].depth = 2: must lie at least 0.01 m below soil.layers[0].depth = 3 m (layers are listed top down): else soil.layers[1] gets no elements, or elements so thin that the stable time step vanishes",
        ),
        (
            &[("depth = 3.0, dip_deg", "depth = 9.0, dip_deg")],
            "soil.layers[0].depth = 9: must lie above the mesh bottom (mesh.depth = 8 m): the layers under it would have no elements",
        ),
        (
            &[("thickness = 2.0", "thickness = 9.0")],
            "absorbing.thickness: 9 m leaves no undamped interior: it must be smaller than 7 m (from mesh.length)",
        ),
        (
            &[("thickness = 2.0", "thickness = 5.0")],
            "receivers[1]: 'r8' at x = 0, y = 8 lies in the absorbing layer (absorbing.thickness = 5 m inside the outer faces: |x| <= 2, |y| <= 7 m are undamped); its response would be damped: move it or enlarge the mesh",
        ),
        (
            &[(
                "element_size = 1.0",
                "element_size = 1.0\nroi_length = 20.0",
            )],
            "mesh.roi_length = 20: must be at least mesh.element_size = 1 m and at most mesh.length = 14 m",
        ),
        (
            &[(
                "[solver]",
                "[[loads]]\nkind = \"point\"\nposition = [0.0, 0.0, 0.0]\ndirection = [0.0, 0.0, 0.0]\nhistory = { ricker = { f0 = 10.0, amplitude = 1.0 } }\n\n[solver]",
            )],
            "loads[0].direction: [0.0, 0.0, 0.0] must be a finite, non-zero vector (the force is direction x history)",
        ),
    ];
    for (replacements, expected) in cases {
        let text = tiny(replacements);
        let e = match Scenario::from_toml_str(&text) {
            // Mesh-generator checks run when the mesh is sized or built.
            Ok(s) => s.budget(None).map(|_| ()).unwrap_err().to_string(),
            Err(e) => e.to_string(),
        };
        assert_eq!(e, expected, "{replacements:?}");
    }
}

#[test]
fn threads_are_capped_at_a_few_per_core() {
    let (ok, err) = railvib(&["run", TINY, "--threads", "100000"]);
    assert!(!ok);
    let cores = std::thread::available_parallelism().unwrap().get();
    assert!(
        err.contains(&format!(
            "error: --threads 100000: give 1 to {} (4 x the {cores} cores of this machine)",
            4 * cores
        )),
        "{err}"
    );
}

/// The quick preset with text replacements (each must occur once).
fn quick(replacements: &[(&str, &str)]) -> Scenario {
    let mut text = railvib::scenario::presets::preset("quick")
        .unwrap()
        .text
        .to_string();
    for (from, to) in replacements {
        assert!(text.contains(from), "preset lacks {from:?}");
        text = text.replacen(from, to, 1);
    }
    Scenario::from_toml_str(&text).unwrap()
}

/// Issue 32, reliability item 1: the transfer method's impulse runs, taps and convolution
/// are in the budget, each refused naming its field (they used to abort on a 6-4000 GB
/// allocation while the budget said 25-460 MiB).
#[test]
fn the_transfer_path_is_in_the_budget_naming_the_field_that_drives_it() {
    let limit = MemoryLimit::Given(4.0 * 1024f64.powi(3));
    quick(&[]).budget(None).unwrap().check(limit).unwrap();
    let cases: [(Edits, &str, &str); 4] = [
        (
            &[("ring = 0.7 ", "ring = 900.0 ")],
            "impulse responses",
            "transfer.ring",
        ),
        (
            &[("[transfer]\n", "[transfer]\nduration = 9000.0\n")],
            "impulse responses",
            "transfer.duration",
        ),
        (
            &[("far_length = 104.0", "far_length = 40000.0")],
            "vehicle/track",
            "transfer.far_length",
        ),
        (
            &[(
                "far_taper_length = 20.0 ",
                "far_element_size = 0.001\nfar_taper_length = 20.0 ",
            )],
            "far impulse responses",
            "transfer.far_element_size",
        ),
    ];
    for (replacements, part, field) in cases {
        let start = Instant::now();
        let e = quick(replacements)
            .budget(None)
            .unwrap()
            .check(limit)
            .unwrap_err()
            .to_string();
        assert!(start.elapsed().as_secs_f64() < 1.0, "{replacements:?}");
        let named = e.split("; ").next().unwrap();
        assert!(
            e.contains(part) && e.contains(field),
            "{replacements:?}: {e}"
        );
        assert!(
            named.contains(field) || e.contains(&format!("{part} ")),
            "{e}"
        );
    }
}

/// Issue 32, reliability items 1 and 7: a run past 15 minutes, half the memory or
/// thousands of field files asks first; the presets and fixtures do not.
#[test]
fn runaways_are_named_and_the_presets_are_not_runaways() {
    let limit = Some(MemoryLimit::Given(16.0 * 1024f64.powi(3)));
    for p in railvib::scenario::presets::PRESETS {
        let s = p.scenario().unwrap();
        let why = s.budget(None).unwrap().runaway(2, limit);
        assert_eq!(why, None, "preset {}", p.name);
    }
    for f in [
        "tests/fixtures/transfer_train.toml",
        "tests/fixtures/railpad.toml",
        TINY,
    ] {
        let s = Scenario::load(std::path::Path::new(f)).unwrap();
        assert_eq!(s.budget(None).unwrap().runaway(2, limit), None, "{f}");
    }
    let cases: [(Edits, &[&str]); 3] = [
        (
            &[("vtu_interval = 0.1 ", "vtu_interval = 1e-4 ")],
            &["field files", "fields.vtu_interval = 1.000e-4 s"],
        ),
        (
            &[("[solver]", "[solver]\nduration = 10000.0")],
            &["more than 15 min", "solver.duration"],
        ),
        (
            &[("lead_in = 10.0 ", "lead_in = 100000.0 ")],
            &["more than 15 min", "track.lead_in"],
        ),
    ];
    for (replacements, expected) in cases {
        let why = quick(replacements)
            .budget(None)
            .unwrap()
            .runaway(2, Some(MemoryLimit::Given(1e15)))
            .expect("a runaway");
        for x in expected {
            assert!(why.contains(x), "{replacements:?}: {x:?} not in\n{why}");
        }
    }
}

/// Issue 32, reliability item 7: not at a terminal, a long run is refused before anything
/// is written, naming the field and `--yes`.
#[test]
fn a_long_run_is_refused_without_yes_and_writes_nothing() {
    let dir = scratch("runaway");
    let p = variant(&dir, "[solver]", "[solver]\nduration = 30000.0");
    let out = dir.join("out");
    let (ok, err) = railvib(&[
        "run",
        p.to_str().unwrap(),
        "--max-memory",
        "1T",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("more than 15 min") && err.contains("solver.duration"),
        "{err}"
    );
    assert!(err.contains("pass --yes to run it anyway"), "{err}");
    assert!(!out.exists(), "nothing is written");
    std::fs::remove_dir_all(&dir).ok();
}

/// The commands that run many predictions hold each to the same runaway limits, asked once
/// before the first is run: not at a terminal, a sensitivity study, a sweep and a timetable
/// with one long run are refused naming it and `--yes`, and write nothing.
#[test]
fn many_runs_with_a_long_one_are_refused_without_yes_before_any_runs() {
    let dir = scratch("runaways");
    let base = variant(&dir, "[solver]", "[solver]\nduration = 30000.0");
    let out = dir.join("out");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "[[parameters]]\nfield = \"track.railpad_stiffness\"\nvalues = [1.0e8]\n",
    )
    .unwrap();
    let sweep = dir.join("sweep.toml");
    std::fs::write(
        &sweep,
        "base_scenario = \"variant.toml\"\nspeeds_kmh = [120]\n[[defects]]\nkind = \"ramp\"\nsizes_mm = [5]\n[tables]\nindicator_distance_m = 8.0\ntype_distances_m = [5.0, 8.0]\nspeed_distances_m = [5.0, 8.0]\n",
    )
    .unwrap();
    let timetable = dir.join("day.toml");
    std::fs::write(
        &timetable,
        "site = \"variant.toml\"\n[[trains]]\ntrain = { preset = \"tram\", speed_kmh = 50.0 }\nday = 10\nnight = 1\n",
    )
    .unwrap();
    let out_s = out.to_str().unwrap();
    for (args, run) in [
        (
            vec![
                "sensitivity",
                study.to_str().unwrap(),
                base.to_str().unwrap(),
                "-o",
                out_s,
            ],
            "variant base",
        ),
        (
            vec!["sweep", sweep.to_str().unwrap(), "-o", out_s],
            "case ramp-5mm-120kmh",
        ),
        (
            vec![
                "timetable",
                timetable.to_str().unwrap(),
                "-o",
                out_s,
                "--runs",
                out_s,
            ],
            "tram-50kmh",
        ),
    ] {
        let (ok, err) = railvib(&args);
        assert!(!ok, "{args:?}");
        assert!(
            err.contains(&format!("{run}: it would take about"))
                && err.contains("more than 15 min"),
            "{args:?}: {err}"
        );
        assert!(
            err.contains("pass --yes to run it anyway"),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?}: nothing is written");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue 32, reliability item 1: `railvib bench` refuses a case past the memory or 15
/// minutes naming the option; `--scenario` (`--preset`) more steps than its run has, or
/// the block's own options beside it.
#[test]
fn an_absurd_benchmark_is_refused_naming_the_option() {
    for (args, expected) in [
        (
            &["--sizes", "1000000000"][..],
            "--sizes 1000000000: the benchmark's model would need about",
        ),
        (
            &["--steps", "1000000000000"][..],
            "with --steps 1000000000000: the benchmark would take about",
        ),
        (
            &["--lamb", "0.001"][..],
            "--lamb 0.001: the benchmark's model would need about",
        ),
        (
            &["--preset", "quick", "--steps", "1000000000000"][..],
            "--steps 1000000000000: 1000000000002 steps of the scenario's model would take about",
        ),
        (
            &["--preset", "quick", "--steps", "5000"][..],
            "--steps 5000: the scenario's run of this model has only 1020 steps; give at most 1018",
        ),
        (
            &["--preset", "quick", "--sizes", "1000"][..],
            "the argument '--preset <PRESET>' cannot be used with '--sizes <SIZES>'",
        ),
        (
            &["--method", "direct"][..],
            "--method: it chooses the model of --scenario or --preset; give one of them",
        ),
    ] {
        let mut all = vec!["bench", "--cpu-only"];
        all.extend(args);
        let (ok, err) = railvib(&all);
        assert!(!ok, "{args:?}");
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

/// Issue 32, reliability item 6: an absorbing layer over the loaded sleepers and a spring
/// source off the mesh are refused naming the fields.
#[test]
fn geometry_contradictions_are_refused_naming_the_fields() {
    let cases: [(Edits, &str); 2] = [
        (
            &[("export_from = -4.0", "export_from = -6.0")],
            "absorbing.thickness: 2 m covers loaded sleepers: track.export_from..export_to = -6..4 m",
        ),
        (
            &[(
                "thickness = 2.0",
                "thickness = 2.0\nspring_source_x = [-20.0, 0.0]",
            )],
            "absorbing.spring_source_x: [-20, 0] reaches outside the mesh (x in [-7, 7] m: mesh.length)",
        ),
    ];
    for (replacements, expected) in cases {
        let e = Scenario::from_toml_str(&tiny(replacements))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(expected), "{replacements:?}: {e}");
    }
}
