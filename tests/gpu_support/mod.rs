//! Shared by the GPU tests: the software adapter, or a loud skip (a failure under CI=true).

use railvib::solver::gpu::{AdapterRequest, GpuDevice};

/// The software adapter (Mesa lavapipe). Without one the calling test fails when `CI=true`
/// and otherwise prints a visible SKIPPED message and returns `None`.
pub fn software_device(test: &str) -> Option<GpuDevice> {
    match GpuDevice::request(&AdapterRequest::Software) {
        Ok(device) => {
            eprintln!("{test}: running on {}", device.adapter());
            Some(device)
        }
        Err(e) if std::env::var("CI").is_ok_and(|v| v == "true") => {
            panic!("{test}: CI=true and no software GPU adapter: {e}")
        }
        Err(e) => {
            skipped(test, &format!("no software GPU adapter ({e})"));
            None
        }
    }
}

/// Prints a SKIPPED banner straight to the stderr handle: libtest captures `eprintln!` of
/// passing tests, and a skip must be visible.
pub fn skipped(test: &str, why: &str) {
    use std::io::Write;
    let banner = format!("\n**********\nSKIPPED {test}: {why}\n**********\n");
    let _ = std::io::stderr().write_all(banner.as_bytes());
}
