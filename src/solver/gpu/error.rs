//! What can go wrong when choosing an adapter or running the soil stage on it.

/// What to do on a machine where wgpu finds no adapter at all.
const NO_ADAPTER: &str = "wgpu found no GPU adapter (Vulkan, Metal or DX12). For the software \
     adapter used by the tests and CI, install Mesa's lavapipe: `apt-get install \
     mesa-vulkan-drivers libvulkan1`; otherwise use --backend cpu";

/// Errors of the GPU backend; each message says what to change.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error("{NO_ADAPTER}")]
    NoAdapter,
    #[error("--adapter \"{wanted}\": no adapter name contains it; wgpu found: {found}")]
    AdapterNotFound { wanted: String, found: String },
    /// A named adapter on a machine without any: an error, never a silent CPU run.
    #[error("--adapter \"{wanted}\": {NO_ADAPTER}")]
    NamedButNone { wanted: String },
    #[error(
        "--adapter \"{wanted}\" names a GPU adapter but --backend cpu was given: drop one of them"
    )]
    AdapterWithCpu { wanted: String },
    #[error(
        "--backend gpu: no hardware GPU found, only the software adapter(s) {found}, which are \
         20-35x slower than --backend cpu; pass --adapter <name substring> to use one anyway"
    )]
    OnlySoftware { found: String },
    #[error("could not open a device on adapter \"{adapter}\": {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    #[error(
        "the soil model does not fit adapter \"{adapter}\": {what} needs {needed}, the adapter \
         allows {allowed} ({limit}); use a coarser mesh or --backend cpu"
    )]
    ExceedsLimit {
        adapter: String,
        what: String,
        needed: u64,
        allowed: u64,
        limit: &'static str,
    },
    #[error("reading {what} back from the GPU failed: {detail}")]
    Readback { what: &'static str, detail: String },
    #[error("wgpu reported an error while {during}: {detail}")]
    Device {
        during: &'static str,
        detail: String,
    },
    #[error(transparent)]
    Solver(#[from] crate::solver::SolverError),
}
