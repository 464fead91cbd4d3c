//! The ground: mesh, materials, elements and the assembled finite-element soil model.

pub mod mesh;
