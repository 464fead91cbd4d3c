//! Hexahedral soil meshes: the plain data type shared by the structured generator, the Gmsh
//! reader and the writers. Coordinates: x along the track, y across (away from the track),
//! z up, z = 0 at the free-field ground surface. SI units.

/// Local node order of a hex8, the same as Gmsh and VTK: nodes 0-3 on the bottom face
/// (zeta = -1) counter-clockwise seen from above, nodes 4-7 above them (zeta = +1).
pub const HEX8_REFERENCE: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// Local faces of a hex8, each as four local nodes ordered counter-clockwise seen from
/// outside the element (so the right-hand normal points outward).
/// Order: xi-, xi+, eta-, eta+, zeta-, zeta+.
pub const HEX8_FACES: [[usize; 4]; 6] = [
    [0, 4, 7, 3],
    [1, 2, 6, 5],
    [0, 1, 5, 4],
    [3, 7, 6, 2],
    [0, 3, 2, 1],
    [4, 5, 6, 7],
];

/// What a boundary face is, for the model assembly.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum FaceKind {
    /// Traction-free ground surface (nothing to assemble, kept for output and checks).
    FreeSurface,
    /// Symmetry plane: the normal displacement is held at zero.
    Symmetry,
    /// Outer face of the truncated domain: Lysmer-Kuhlemeyer dashpots.
    Absorbing,
    /// A named loaded surface (e.g. a sleeper footprint from a Gmsh physical group).
    Loaded(String),
}

/// One tagged boundary face: local face `face` (index into [`HEX8_FACES`]) of `element`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoundaryFace {
    pub element: u32,
    pub face: u8,
    pub kind: FaceKind,
}

/// A hex8 mesh with named volume regions (mapped to materials by name) and tagged faces.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub nodes: Vec<[f64; 3]>,
    /// Connectivity in [`HEX8_REFERENCE`] order.
    pub elements: Vec<[u32; 8]>,
    /// Region index (into `regions`) of each element.
    pub element_region: Vec<u16>,
    /// Region names: material names in the scenario.
    pub regions: Vec<String>,
    pub boundary: Vec<BoundaryFace>,
}

pub mod check;
pub mod gmsh;
pub mod structured;
