//! A run killed with SIGKILL cannot mark its folder: the manifest stays "running" with the
//! run's pid, and the next run beside it recognises the dead process and marks it failed.

mod e2e_support;

use std::time::{Duration, Instant};

use e2e_support::{TINY, railvib, scratch, variant};
use railvib::report::run_folder::{RunStatus, read_manifest};

#[test]
fn a_killed_run_is_marked_failed_by_the_next_run() {
    let dir = scratch("killed");
    // Long enough (60 s simulated) never to finish before the kill.
    let long = variant(&dir, "[solver]", "[solver]\nduration = 60.0");
    let first = dir.join("first");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_railvib"))
        .args(["run", long.to_str().unwrap(), "--quiet", "--backend", "cpu"])
        .arg("--output")
        .arg(&first)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !first.join("backend.json").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let m = read_manifest(&first).unwrap().unwrap();
    assert_eq!(
        m.status,
        RunStatus::Running,
        "a killed run cannot mark itself"
    );
    assert_eq!(m.process.unwrap().pid, child.id());

    let second = dir.join("second");
    let (ok, err) = railvib(&[
        "run",
        TINY,
        "--quiet",
        "--backend",
        "cpu",
        "--output",
        second.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let why = format!(
        "the process that ran it (pid {}) ended without finishing it: killed or crashed",
        child.id()
    );
    assert!(
        err.contains(&format!(
            "warning: {} was left \"running\": {why}; marked failed",
            first.display()
        )),
        "{err}"
    );
    let m = read_manifest(&first).unwrap().unwrap();
    assert_eq!(m.status, RunStatus::Failed);
    assert_eq!(m.error.as_deref(), Some(why.as_str()));
    assert!(m.finished_s.is_some());
    let m = read_manifest(&second).unwrap().unwrap();
    assert_eq!(m.status, RunStatus::Complete, "a live run is not touched");
    std::fs::remove_dir_all(&dir).ok();
}
