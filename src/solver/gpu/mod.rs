//! GPU backend of the soil stage: the time step as WGSL compute passes driven by wgpu.
//!
//! Design: internal forces are accumulated element by element, one dispatch per colour
//! batch (no two elements of a colour share a node), so f_int needs no atomics and every
//! node sums its contributions in colour order whatever the scheduling. Colouring was
//! preferred over a node-centred gather because the gather would need a node-to-element
//! table (8 entries per node) and would recompute or store each element's 24 forces,
//! doubling the work or the memory traffic; the colour sweep does each K*w exactly once.

mod adapter;
mod error;
mod layout;
pub mod shaders;
mod solver;

pub use adapter::{AdapterDescription, AdapterRequest, GpuDevice, list_adapters};
pub use error::GpuError;
pub use solver::{GpuOptions, GpuSolver, run};
