//! `summary.md` of a prediction: the scenario and the model in a few facts, the stages'
//! wall times, the indicators of every receiver, the PPV decay, the guidelines' distances
//! and verdicts, the files written, and the warnings.

use crate::metrics::ReceiverIndicators;
use crate::metrics::compliance::{self, Compliance, SurfacePoint};
use crate::report::summary::{
    Cell, Column, DecayFit, IndicatorRow, Summary, Table, verdict_tables,
};
use crate::soil::model::ModelStats;

use super::super::soil_only::SoilOnlyRun;
use super::super::{PassageKind, PassageResult, Prediction, measured_vector_ppv, vector_ppv};

pub(super) fn summary(
    p: &Prediction,
    files: Vec<(String, String)>,
    compliance: &[Vec<Compliance>],
) -> Summary {
    let s = &p.built.resolved;
    let (columns, receivers) = indicator_table(p);
    let decay = p
        .passages
        .iter()
        .filter_map(|r| {
            r.decay.as_ref().map(|d| DecayFit {
                label: r.kind.label().to_string(),
                a: d.a * 1e3,
                q: d.q,
                unit: "mm/s".to_string(),
            })
        })
        .collect();
    let mut scenario = scenario_facts(s);
    scenario.push((
        "critical speed".to_string(),
        match &p.critical_speed {
            Ok(c) => c.describe(),
            Err(e) => format!("not computed: {e}"),
        },
    ));
    scenario.push((
        "source and propagation terms".to_string(),
        super::mobility::describe(p),
    ));
    Summary {
        title: title_or(s, "railvib prediction"),
        scenario,
        mesh: model_facts(p),
        stage_times_s: p.stage_times.clone(),
        columns,
        receivers,
        decay,
        verdicts: verdict_tables(&verdict_rows(p))
            .into_iter()
            .chain(
                p.passages
                    .iter()
                    .filter(|r| !r.buildings.is_empty())
                    .map(|r| {
                        crate::building::files::buildings_table(
                            &format!(
                                "Buildings, {} passage: indoor beside the free field",
                                r.kind.label()
                            ),
                            &r.buildings,
                            &r.indicators,
                        )
                    }),
            )
            .collect(),
        compliance: compliance_tables(p, compliance),
        files,
        notes: p.built.warnings.clone(),
    }
}

/// The train and the defects in a few words.
fn scenario_facts(s: &crate::scenario::Scenario) -> Vec<(String, String)> {
    let mut facts = vec![];
    if let Some(t) = &s.train {
        facts.push(("train".to_string(), t.describe()));
    }
    if let Some(d) = &s.defects {
        let what = if d.list.is_empty() {
            "smooth track".to_string()
        } else {
            d.list
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        facts.push(("defects".to_string(), what));
    }
    facts
}

/// The scenario's title, or `untitled` when it has none.
fn title_or(s: &crate::scenario::Scenario, untitled: &str) -> String {
    if s.title.is_empty() {
        untitled.to_string()
    } else {
        s.title.clone()
    }
}

/// The mesh's size: elements, nodes, element sizes.
fn mesh_facts(stats: &ModelStats) -> Vec<(String, String)> {
    vec![
        ("elements".to_string(), stats.elements.to_string()),
        ("nodes".to_string(), stats.nodes.to_string()),
        (
            "element sizes".to_string(),
            format!("{:.3} m .. {:.3} m", stats.min_edge, stats.max_edge),
        ),
    ]
}

/// The model that ran, its band and step, the method and the loads' conditioning.
fn model_facts(p: &Prediction) -> Vec<(String, String)> {
    let s = &p.built.resolved;
    let mut mesh = mesh_facts(&p.built.model.stats);
    mesh.extend([
        (
            "highest frequency resolved".to_string(),
            format!(
                "{} ({:.1} Hz over the whole mesh, its graded margins included)",
                p.built.describe_resolution(),
                p.built.model.resolved_frequency(
                    p.built.resolved.mesh.elements_per_wavelength()
                        / p.built.resolved.solver.spacings_per_element()
                )
            ),
        ),
        (
            "time step".to_string(),
            match (&p.transfer, &p.engine) {
                (Some(t), Some(_)) => format!(
                    "{:.4e} s, {} steps (the impulse run's {})",
                    p.dt, p.n_steps, t.engine
                ),
                (None, Some(engine)) => format!("{engine} (the hex8 model's above)"),
                _ => format!(
                    "{:.4e} s, {} steps (stability limit {})",
                    p.dt, p.n_steps, p.built.model.dt_limit
                ),
            },
        ),
        (
            "stiffness damping".to_string(),
            format!(
                "{} (solver.damping = \"{}\")",
                p.built.model.beta_form.describe(),
                p.built.resolved.solver.damping.name()
            ),
        ),
        (
            "soil-stage method".to_string(),
            format!("{} ({})", p.method.method.name(), p.method.reason),
        ),
    ]);
    if let Some(t) = &p.transfer {
        mesh[0].0 = "elements (impulse run's quarter model)".to_string();
        mesh.push(("transfer functions".to_string(), t.describe()));
    }
    if let (Some(t), Some(band)) = (&p.far_transfer, p.far_low_pass_hz) {
        let far = s.transfer.as_ref().map_or(0.0, |c| c.far_length);
        mesh.push((
            "far stretch".to_string(),
            format!(
                "sleepers to {far} m from the defect's section beyond track.export_from..export_to load the far model, their loads low-passed at {band:.1} Hz (what it resolves); its transfer functions: {}",
                t.describe()
            ),
        ));
    }
    if let Some(f) = &p.foundation {
        mesh.push(("track foundation".to_string(), f.describe()));
    }
    if let Some(steps) = track_steps(p) {
        mesh.push(("vehicle/track step".to_string(), steps));
    }
    let taper = s.coupling.as_ref().map_or(0.0, |c| c.taper_length);
    mesh.push((
        "sleeper loads on the soil".to_string(),
        format!(
            "faded in and out over {taper} m at the ends of the loaded stretch (handed over to the far model there when it has one), low-passed at {:.1} Hz (what the mesh resolves unless coupling.low_pass is set)",
            p.low_pass_hz
        ),
    ));
    mesh
}

/// The vehicle/track stage's step and, where it took them, its coarse steps away from the
/// rail defects, per passage; None when the loads were given.
fn track_steps(p: &Prediction) -> Option<String> {
    let runs: Vec<_> = p
        .passages
        .iter()
        .filter_map(|r| r.track.as_ref().map(|t| (r.kind.label(), &t.summary)))
        .collect();
    let (_, first) = runs.first()?;
    let how = if first.time_step_automatic {
        "automatic: the contact's"
    } else {
        "track.time_step"
    };
    let mut out = format!("{:.4e} s ({how})", first.time_step);
    if let Some(coarse) = first.coarse_time_step {
        let taken: Vec<String> = runs
            .iter()
            .map(|(label, s)| format!("{label} passage {} of {}", s.coarse_steps, s.steps))
            .collect();
        out += &format!(
            "; {coarse:.4e} s away from the rail defects: {} steps coarse",
            taken.join(", ")
        );
    }
    Some(out)
}

/// The indicators' columns and one row per receiver and passage (mm/s, mm/s^2, dB).
fn indicator_table(p: &Prediction) -> (Vec<Column>, Vec<IndicatorRow>) {
    let columns = [
        "PPV vector",
        "PPV max component",
        "PPV vector, 1-80 Hz meter",
        "a_w",
        "a rms unweighted",
        "KB_F,max",
        "VdB re 5e-8 m/s",
    ]
    .iter()
    .zip(["mm/s", "mm/s", "mm/s", "mm/s^2", "mm/s^2", "-", "dB"])
    .map(|(n, u)| Column {
        name: n.to_string(),
        unit: u.to_string(),
    })
    .collect();
    let mut receivers = Vec::new();
    for r in &p.passages {
        for (i, ind) in r.indicators.iter().enumerate() {
            receivers.push(IndicatorRow {
                name: row_name(r, ind),
                distance_m: p.distances[i],
                values: vec![
                    vector_ppv(ind) * 1e3,
                    ind.ppv.max_component.value * 1e3,
                    measured_vector_ppv(ind) * 1e3,
                    ind.iso2631.a_w_rms * 1e3,
                    ind.iso2631.a_rms * 1e3,
                    ind.din4150_2.kb_f_max,
                    ind.fta.levels.overall_vdb_re_5e8_m_s,
                ],
            });
        }
    }
    (columns, receivers)
}

/// A receiver of a passage in the summary's tables: `R10 (defect)`.
fn row_name(r: &PassageResult, ind: &ReceiverIndicators) -> String {
    format!("{} ({})", ind.receiver, r.kind.label())
}

/// Each receiver of each passage with its distance, as the indicator table lists them.
fn verdict_rows(p: &Prediction) -> Vec<(String, f64, &ReceiverIndicators)> {
    p.passages
        .iter()
        .flat_map(|r| {
            r.indicators
                .iter()
                .zip(&p.distances)
                .map(|(ind, &d)| (row_name(r, ind), d, ind))
        })
        .collect()
}

/// The surface PPV map of a passage as plain (x, y, value) points.
fn surface_points(p: &Prediction, r: &PassageResult) -> Vec<SurfacePoint> {
    p.surface
        .points
        .iter()
        .zip(&r.ppv_map)
        .map(|(c, &v)| SurfacePoint {
            x: c[0],
            y: c[1],
            value: f64::from(v),
        })
        .collect()
}

/// Per passage, the compliance of every indicator that has a guideline.
pub(super) fn passage_compliance(p: &Prediction) -> Vec<Vec<Compliance>> {
    let x_section = p.built.resolved.defect_section();
    p.passages
        .iter()
        .map(|r| {
            let points = surface_points(p, r);
            let surface = (!points.is_empty()).then_some((&points[..], x_section));
            compliance::guideline_series(&r.indicators)
                .iter()
                .map(|g| compliance::compliance(g, &p.distances, surface))
                .collect()
        })
        .collect()
}

/// A compliance value in the unit people read: mm/s for velocities, VdB for FTA levels.
fn shown(c: &Compliance, v: f64) -> String {
    if c.limit_text.ends_with("VdB") {
        format!(
            "{:.1}",
            crate::metrics::vdb::vdb(v, crate::metrics::vdb::V_REF_FTA)
        )
    } else if c.unit == "m/s" {
        crate::report::summary::format_sig(v * 1e3, 3)
    } else {
        crate::report::summary::format_sig(v, 3)
    }
}

/// The summary's compliance tables: where each guideline is met per passage, and the
/// distance repairing the defect gains.
fn compliance_tables(p: &Prediction, all: &[Vec<Compliance>]) -> Vec<Table> {
    let reach = |r: Option<compliance::Reach>| r.map_or("-".to_string(), |r| r.text());
    let mut rows = Vec::new();
    for (r, cs) in p.passages.iter().zip(all) {
        for c in cs {
            let values = c
                .receivers
                .iter()
                .map(|(d, v)| format!("{d:.0} m: {}", shown(c, *v)))
                .collect::<Vec<_>>()
                .join(", ");
            let (near, far) = c
                .receivers
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), r| {
                    (a.min(r.0), b.max(r.0))
                });
            let fit = c
                .fit
                .and_then(|f| f.distance_m)
                .map_or("-".to_string(), |d| {
                    let outside = if (near..=far).contains(&d) {
                        ""
                    } else {
                        " (extrapolated)"
                    };
                    format!("{d:.1} m{outside}")
                });
            rows.push(vec![
                Cell::from(c.guideline.as_str()),
                Cell::from(format!("{} <= {}", c.indicator, c.limit_text)),
                Cell::from(r.kind.label()),
                Cell::from(reach(c.from_receivers)),
                Cell::from(fit),
                Cell::from(reach(c.surface_section)),
                Cell::from(reach(c.surface_along_track)),
                Cell::from(values),
            ]);
        }
    }
    let mut tables = vec![Table {
        title: "Distance from the track centre beyond which each guideline is met (< d: met at \
                every receiver or point from d; > d: still exceeded at d; the surface map is \
                the PPV vector form, a safe bound for DIN 4150-3's largest component)"
            .to_string(),
        headers: [
            "guideline",
            "indicator",
            "passage",
            "receivers",
            "fitted A d^-q",
            "surface, defect section",
            "surface, along the track",
            "values at the receivers (mm/s, -, or VdB re 1 uin/s)",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    }];
    let passage = |k| p.passages.iter().position(|r| r.kind == k);
    if let (Some(d), Some(s)) = (
        passage(PassageKind::Defect),
        passage(PassageKind::Reference),
    ) {
        let (defect, smooth) = (&all[d], &all[s]);
        let gain = |a: Option<compliance::Reach>, b: Option<compliance::Reach>| {
            compliance::gained(a, b).map_or("-".to_string(), |g| g.text())
        };
        let fit = |c: &Compliance| {
            c.fit
                .and_then(|f| f.distance_m)
                .map(|distance_m| compliance::Reach::Beyond { distance_m })
        };
        let rows = defect
            .iter()
            .zip(smooth)
            .map(|(d, s)| {
                vec![
                    Cell::from(d.guideline.as_str()),
                    Cell::from(gain(d.from_receivers, s.from_receivers)),
                    Cell::from(gain(fit(d), fit(s))),
                    Cell::from(gain(d.surface_section, s.surface_section)),
                    Cell::from(gain(d.surface_along_track, s.surface_along_track)),
                ]
            })
            .collect();
        tables.push(Table {
            title: "Distance gained by repairing the defect (defect minus smooth track; > x: at \
                    least x, where one of the two shows no crossing within the model)"
                .to_string(),
            headers: [
                "guideline",
                "receivers",
                "fitted A d^-q",
                "surface, defect section",
                "surface, along the track",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        });
    }
    tables
}

/// `summary.md` of a soil-only run: the loads, the model and its run, the stages' wall
/// times, each receiver's PPV, the files and the warnings.
pub(super) fn soil_only_summary(run: &SoilOnlyRun, files: Vec<(String, String)>) -> Summary {
    let s = &run.built.resolved;
    let scenario = vec![
        (
            "loads".to_string(),
            format!(
                "{} (the scenario's [[loads]]), no vehicle/track stage",
                s.loads.len()
            ),
        ),
        (
            "record".to_string(),
            format!(
                "{:.4} s: {} steps of {:.4e} s",
                run.output.steps as f64 * run.output.dt,
                run.output.steps,
                run.output.dt
            ),
        ),
    ];
    let mut mesh = mesh_facts(&run.built.model.stats);
    mesh.extend([
        (
            "highest frequency resolved".to_string(),
            run.built.describe_resolution(),
        ),
        ("model and run".to_string(), run.about.replace('\n', "; ")),
    ]);
    let receivers = s
        .receivers
        .iter()
        .zip(&run.ppv)
        .map(|(r, &ppv)| IndicatorRow {
            name: r.name.clone(),
            distance_m: r.y.abs(),
            values: vec![ppv * 1e3],
        })
        .collect();
    Summary {
        title: title_or(s, "railvib soil run"),
        scenario,
        mesh,
        stage_times_s: run.stage_times.clone(),
        columns: vec![Column {
            name: "PPV vector".to_string(),
            unit: "mm/s".to_string(),
        }],
        receivers,
        decay: Vec::new(),
        verdicts: Vec::new(),
        compliance: Vec::new(),
        files,
        notes: run.built.warnings.clone(),
    }
}
