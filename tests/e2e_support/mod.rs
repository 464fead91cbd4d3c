//! Shared pieces of the end-to-end tests: scratch folders and running the built binary.

use std::path::PathBuf;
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
