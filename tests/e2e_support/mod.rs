//! Shared pieces of the end-to-end tests: scratch folders and running the built binary.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh, empty scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railvib-e2e-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs railvib with `args`; returns (success, stderr).
pub fn railvib(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_railvib"))
        .args(args)
        .output()
        .expect("railvib runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs railvib with `args`, which must succeed (else its stderr is the panic); returns
/// what it printed, read as JSON.
#[allow(dead_code)] // not every test file that shares this module uses it
pub fn railvib_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_railvib"))
        .args(args)
        .output()
        .expect("railvib runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("railvib printed JSON")
}

/// Runs `scenario` on the CPU, quietly and without the cache, into `dir/name`.
#[allow(dead_code)] // not every test file that shares this module uses it
pub fn run_cpu(scenario: &Path, dir: &Path, name: &str) -> PathBuf {
    run_cpu_with(scenario, dir, name, &[])
}

/// [`run_cpu`] with more options of `railvib run` (`--method transfer`).
#[allow(dead_code)] // not every test file that shares this module uses it
pub fn run_cpu_with(scenario: &Path, dir: &Path, name: &str, options: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut args = vec![
        "run",
        scenario.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
        "--no-cache",
        "--backend",
        "cpu",
    ];
    args.extend_from_slice(options);
    let (ok, err) = railvib(&args);
    assert!(ok, "{err}");
    out
}

/// The rows of a CSV file as header -> value maps (no field of railvib's CSV files holds a
/// comma).
#[allow(dead_code)] // not every test file that shares this module uses it
pub fn csv_rows(path: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// The number in `column` of a [`csv_rows`] row; None for an empty cell.
#[allow(dead_code)] // not every test file that shares this module uses it
pub fn csv_number(row: &HashMap<String, String>, column: &str) -> Option<f64> {
    row[column].parse().ok()
}

/// The tiny train scenario of the end-to-end tests.
pub const TINY: &str = "tests/fixtures/tiny_train.toml";

/// The tiny scenario with one text replacement, written to a scratch file.
#[allow(dead_code)] // not every test file that shares this module uses it
pub fn variant(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(TINY).unwrap();
    assert!(text.contains(from), "fixture lacks {from:?}");
    let p = dir.join("variant.toml");
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    p
}
