//! The Markdown summary and the Markdown/CSV tables: layout, precision, and refusal of
//! non-finite numbers.

use railvib::report::summary::*;

#[test]
fn tables_render_as_markdown_and_csv() {
    let t = Table {
        title: "PPV by size".into(),
        headers: vec!["defect".into(), "PPV [mm/s]".into()],
        rows: vec![
            vec![
                Cell::from("ramp, 5 mm"),
                Cell::WithChange {
                    value: 0.75,
                    digits: 3,
                    change_pct: Some(-25.0),
                },
            ],
            vec![
                Cell::from("ramp, 10 mm"),
                Cell::WithChange {
                    value: 1.0,
                    digits: 3,
                    change_pct: None,
                },
            ],
        ],
    };
    let md = t.to_markdown().unwrap();
    assert_eq!(
        md,
        "**PPV by size**\n\n| defect | PPV [mm/s] |\n| --- | --- |\n| ramp, 5 mm | 0.750 (-25.0 %) |\n| ramp, 10 mm | 1.00 (ref.) |\n"
    );
    let csv = t.to_csv().unwrap();
    assert_eq!(
        csv,
        "defect,PPV [mm/s],PPV [mm/s] change %\n\"ramp, 5 mm\",7.5e-1,-25.000\n\"ramp, 10 mm\",1e0,\n"
    );
}

#[test]
fn significant_digits_switch_to_exponents_for_extreme_magnitudes() {
    assert_eq!(format_sig(1234.5678, 3), "1235");
    assert_eq!(format_sig(0.012345, 3), "0.0123");
    assert_eq!(format_sig(1.2e-5, 3), "1.20e-5");
    assert_eq!(format_sig(-2.5e7, 2), "-2.5e7");
    assert_eq!(format_sig(0.0, 3), "0");
}

#[test]
fn non_finite_numbers_and_ragged_rows_are_refused() {
    let mut t = Table {
        title: "t".into(),
        headers: vec!["a".into()],
        rows: vec![vec![Cell::num(f64::NAN, 3)]],
    };
    let e = t.to_markdown().unwrap_err();
    assert!(e.to_string().contains("row 0, column \"a\""), "{e}");
    t.rows = vec![vec![Cell::num(1.0, 3), Cell::num(2.0, 3)]];
    assert!(matches!(t.to_csv(), Err(SummaryError::RaggedRow { .. })));
}

#[test]
fn the_summary_lists_facts_timing_indicators_decay_and_files() {
    let s = Summary {
        title: "railvib run: Watermael, ramp 5 mm".into(),
        scenario: vec![("train".into(), "2 x AM96 at 120 km/h".into())],
        mesh: vec![("elements".into(), "182400".into())],
        stage_times_s: vec![("vehicle/track".into(), 2.5), ("soil".into(), 120.25)],
        columns: vec![
            Column {
                name: "PPV".into(),
                unit: "mm/s".into(),
            },
            Column {
                name: "VdB".into(),
                unit: "dB".into(),
            },
        ],
        receivers: vec![IndicatorRow {
            name: "R10".into(),
            distance_m: 10.0,
            values: vec![0.8123, 85.04],
        }],
        decay: vec![DecayFit {
            label: "ramp".into(),
            a: 9.1,
            q: 0.93,
            unit: "mm/s".into(),
        }],
        compliance: vec![],
        files: vec![("plots/ppv_decay.png".into(), "PPV against distance".into())],
        notes: vec![],
    };
    let md = s.to_markdown().unwrap();
    for needle in [
        "# railvib run: Watermael, ramp 5 mm",
        "- **train**: 2 x AM96 at 120 km/h",
        "| total | 123 |",
        "| receiver | distance [m] | PPV [mm/s] | VdB [dB] |",
        "| R10 | 10.0 | 0.812 | 85.0 |",
        "| ramp | 9.10 | mm/s | 0.930 |",
        "- `plots/ppv_decay.png`: PPV against distance",
    ] {
        assert!(md.contains(needle), "missing {needle:?} in\n{md}");
    }
    let mut bad = s.clone();
    bad.stage_times_s[0].1 = f64::INFINITY;
    assert!(bad.to_markdown().is_err());
}
