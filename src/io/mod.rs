//! File formats shared with other programs: Gmsh meshes (read and written), VTU fields
//! for ParaView, and CSV records formatted in parallel.

pub mod csv;
pub mod gmsh;
pub mod vtu;
