//! File formats shared with other programs: Gmsh meshes (read and written) and VTU fields
//! for ParaView.

pub mod gmsh;
pub mod vtu;
