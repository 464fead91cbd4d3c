//! File formats for fields and meshes read by other programs (ParaView).

pub mod vtu;
