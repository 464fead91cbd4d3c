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
            eprintln!("\n**********\nSKIPPED {test}: no software GPU adapter ({e})\n**********\n");
            None
        }
    }
}
