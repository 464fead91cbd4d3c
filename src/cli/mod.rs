pub mod adapters;
pub mod bench;
