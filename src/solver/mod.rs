//! The explicit soil time stepping and its backends.

pub mod backend;
pub mod gpu;
