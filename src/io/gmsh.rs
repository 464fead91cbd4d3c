//! Gmsh MSH 4.1 meshes: reader (ASCII and binary) and ASCII writer for hex8 meshes.
//!
//! Conventions (see the README, "Meshes from Gmsh"): every physical volume is a region named
//! after its material; physical surfaces named `free_surface`, `symmetry` or `absorbing` tag
//! those boundary faces, any other surface name marks a loaded footprint. Volume elements must
//! be 8-node hexahedra (Gmsh type 5, whose node order is [`HEX8_REFERENCE`]), boundary faces
//! 4-node quadrangles (type 3) matching a face of one hexahedron. Points and curves are ignored.
//!
//! [`HEX8_REFERENCE`]: crate::soil::mesh::HEX8_REFERENCE

pub use crate::soil::mesh::GmshTags;
use crate::soil::mesh::{BoundaryFace, FaceKind, HEX8_FACES, Mesh};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Gmsh element type of the 8-node hexahedron.
const GMSH_HEX8: i32 = 5;
/// Gmsh element type of the 4-node quadrangle.
const GMSH_QUAD4: i32 = 3;

/// Physical surface names with a fixed meaning; any other name is a loaded footprint.
pub const RESERVED_SURFACE_NAMES: [&str; 3] = ["free_surface", "symmetry", "absorbing"];

/// A mesh read from an MSH file, with the Gmsh tags of its nodes and elements so messages
/// about it can name what the user sees in Gmsh.
#[derive(Debug, Clone, PartialEq)]
pub struct MshMesh {
    pub mesh: Mesh,
    /// Gmsh tags of `mesh.nodes` and `mesh.elements`, index for index.
    pub tags: GmshTags,
}

/// What can go wrong reading or writing an MSH file.
#[derive(Debug, thiserror::Error)]
pub enum MshError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: io::Error },
    #[error("MSH {at}: {what}")]
    Syntax { at: String, what: String },
    #[error(
        "MSH format version {found}: railvib reads MSH 4.1; in Gmsh set `Mesh.MshFileVersion = 4.1;` (or run `gmsh -3 -format msh41`)"
    )]
    Version { found: String },
    #[error(
        "partitioned MSH files are not supported: mesh without `Mesh.PartitionSplitMeshFiles` or partitioning"
    )]
    Partitioned,
    #[error(
        "element {tag} is a {} (type {kind}) in {group}: railvib needs 8-node hexahedra (type 5); recombine the mesh in Gmsh (transfinite volumes with `Recombine`, first order)",
        element_name(*kind)
    )]
    NonHexElement { tag: u64, kind: i32, group: String },
    #[error(
        "element {tag} is a {} (type {kind}) on {group}: boundary faces must be 4-node quadrangles (type 3); recombine the surface mesh in Gmsh",
        element_name(*kind)
    )]
    NonQuadFace { tag: u64, kind: i32, group: String },
    #[error("physical {} {tag} has no name: name every physical group ({})", dim_name(*dim), naming_rule(*dim))]
    UnnamedGroup { dim: i32, tag: i32 },
    #[error(
        "physical surface '{name}': did you mean '{suggestion}'? The reserved names are free_surface, symmetry and absorbing; any other name marks a loaded footprint"
    )]
    MisspelledReserved {
        name: String,
        suggestion: &'static str,
    },
    #[error(
        "volume {entity} holds elements but belongs to no physical volume: put every volume in a physical volume named after its material"
    )]
    VolumeWithoutGroup { entity: i32 },
    #[error("volume {entity} is in physical volumes {names}: a volume has exactly one material")]
    VolumeInManyGroups { entity: i32, names: String },
    #[error("element {element} refers to node {node}, which is not in $Nodes")]
    UnknownNode { element: u64, node: u64 },
    #[error("element {element} refers to entity {dim}D {entity}, which is not in $Entities")]
    UnknownEntity { element: u64, dim: i32, entity: i32 },
    #[error("{what} tag {tag} appears twice")]
    DuplicateTag { what: &'static str, tag: u64 },
    #[error(
        "quadrangle {tag} of physical surface '{group}' is not a face of any hexahedron: boundary faces must lie on the volume mesh (mesh surfaces and volumes together, conforming)"
    )]
    FaceNotOnHex { tag: u64, group: String },
    #[error(
        "quadrangle {tag} of physical surface '{group}' lies inside the mesh (shared by elements {first} and {second}): boundary faces must be on the outside"
    )]
    InteriorFace {
        tag: u64,
        group: String,
        first: u64,
        second: u64,
    },
    #[error("the mesh has no 8-node hexahedra in a physical volume")]
    NoHexahedra,
}

/// Gmsh's name of an element type, for messages.
fn element_name(kind: i32) -> &'static str {
    element_type(kind).map_or("element of unknown type", |t| t.1)
}

fn dim_name(dim: i32) -> &'static str {
    ["point", "curve", "surface", "volume"][dim.clamp(0, 3) as usize]
}

fn naming_rule(dim: i32) -> &'static str {
    match dim {
        3 => "a volume's name is its material",
        2 => "free_surface, symmetry, absorbing or a loaded footprint's name",
        _ => "or delete the group",
    }
}

/// (number of nodes, name) of the first-order and common second-order Gmsh element types.
fn element_type(kind: i32) -> Option<(usize, &'static str)> {
    Some(match kind {
        1 => (2, "2-node line"),
        2 => (3, "3-node triangle"),
        3 => (4, "4-node quadrangle"),
        4 => (4, "4-node tetrahedron"),
        5 => (8, "8-node hexahedron"),
        6 => (6, "6-node prism"),
        7 => (5, "5-node pyramid"),
        8 => (3, "3-node line"),
        9 => (6, "6-node triangle"),
        10 => (9, "9-node quadrangle"),
        11 => (10, "10-node tetrahedron"),
        12 => (27, "27-node hexahedron"),
        13 => (18, "18-node prism"),
        14 => (14, "14-node pyramid"),
        15 => (1, "1-node point"),
        16 => (8, "8-node quadrangle"),
        17 => (20, "20-node hexahedron"),
        18 => (15, "15-node prism"),
        19 => (13, "13-node pyramid"),
        _ => return None,
    })
}

/// The face kind a physical surface name stands for.
fn face_kind(name: &str) -> Result<FaceKind, MshError> {
    match name {
        "free_surface" => return Ok(FaceKind::FreeSurface),
        "symmetry" => return Ok(FaceKind::Symmetry),
        "absorbing" => return Ok(FaceKind::Absorbing),
        _ => {}
    }
    // A reserved name written another way ("Free Surface", "absorbing-") is a mistake, not a
    // footprint: the faces would silently get no dashpots or no symmetry condition.
    let normal: String = name
        .chars()
        .filter(|c| !matches!(c, ' ' | '_' | '-'))
        .flat_map(char::to_lowercase)
        .collect();
    // Starting with a reserved word ("absorbing_bottom", "symmetry_x"), or a common short form.
    let reserved = RESERVED_SURFACE_NAMES
        .into_iter()
        .find(|r| normal.starts_with(&r.replace('_', "")))
        .or(match normal.as_str() {
            "free" | "freesurf" | "surface" | "ground" => Some("free_surface"),
            "sym" | "symm" => Some("symmetry"),
            "absorb" | "absorbent" | "dashpot" | "dashpots" | "abc" => Some("absorbing"),
            _ => None,
        });
    match reserved {
        Some(suggestion) => Err(MshError::MisspelledReserved {
            name: name.to_string(),
            suggestion,
        }),
        None => Ok(FaceKind::Loaded(name.to_string())),
    }
}

/// The physical surface name of a face kind.
fn kind_name(kind: &FaceKind) -> &str {
    match kind {
        FaceKind::FreeSurface => "free_surface",
        FaceKind::Symmetry => "symmetry",
        FaceKind::Absorbing => "absorbing",
        FaceKind::Loaded(name) => name,
    }
}

/// Reads an MSH 4.1 file (ASCII or binary).
pub fn read_msh(path: &Path) -> Result<MshMesh, MshError> {
    let bytes = std::fs::read(path).map_err(|source| MshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_msh(&bytes)
}

/// Writes `mesh` as an MSH 4.1 ASCII file.
pub fn save_msh(mesh: &Mesh, path: &Path) -> Result<(), MshError> {
    let io_err = |source| MshError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = io::BufWriter::new(std::fs::File::create(path).map_err(io_err)?);
    write_msh(mesh, &mut file)
        .and_then(|()| file.flush())
        .map_err(io_err)
}

/// Writes `mesh` as MSH 4.1 ASCII: one volume entity and physical volume per region, one
/// surface entity and physical surface per face kind. Node tag = index + 1, hexahedron tag =
/// index + 1, boundary face tags follow in `mesh.boundary` order, so [`parse_msh`] returns
/// the same mesh. Coordinates are written in shortest round-trip form (exact).
pub fn write_msh(mesh: &Mesh, out: &mut impl Write) -> io::Result<()> {
    let kinds: Vec<&FaceKind> = {
        let mut kinds: Vec<&FaceKind> = Vec::new();
        for face in &mesh.boundary {
            if !kinds.contains(&&face.kind) {
                kinds.push(&face.kind);
            }
        }
        kinds
    };
    let quad_nodes: Vec<[u32; 4]> = mesh.boundary.iter().map(|f| mesh.face_nodes(f)).collect();
    let bbox = |nodes: &mut dyn Iterator<Item = u32>| {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY,
            -f64::INFINITY,
            -f64::INFINITY,
            -f64::INFINITY,
        ];
        for n in nodes {
            let p = mesh.nodes[n as usize];
            for k in 0..3 {
                b[k] = b[k].min(p[k]);
                b[k + 3] = b[k + 3].max(p[k]);
            }
        }
        if b[0] > b[3] {
            b = [0.0; 6];
        }
        b.map(|v| v.to_string()).join(" ")
    };

    let mut s = String::new();
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n");
    let _ = writeln!(s, "{}", mesh.regions.len() + kinds.len());
    for (i, name) in mesh.regions.iter().enumerate() {
        let _ = writeln!(s, "3 {} \"{}\"", i + 1, name);
    }
    for (i, kind) in kinds.iter().enumerate() {
        let _ = writeln!(s, "2 {} \"{}\"", i + 1, kind_name(kind));
    }
    s.push_str("$EndPhysicalNames\n$Entities\n");
    let _ = writeln!(s, "0 0 {} {}", kinds.len(), mesh.regions.len());
    for (i, kind) in kinds.iter().enumerate() {
        let mut nodes = mesh
            .boundary
            .iter()
            .zip(&quad_nodes)
            .filter(|(f, _)| &f.kind == *kind)
            .flat_map(|(_, q)| *q);
        let _ = writeln!(s, "{} {} 1 {} 0", i + 1, bbox(&mut nodes), i + 1);
    }
    for r in 0..mesh.regions.len() {
        let mut nodes = mesh
            .elements
            .iter()
            .zip(&mesh.element_region)
            .filter(|(_, reg)| **reg as usize == r)
            .flat_map(|(e, _)| *e);
        let _ = writeln!(s, "{} {} 1 {} 0", r + 1, bbox(&mut nodes), r + 1);
    }
    s.push_str("$EndEntities\n$Nodes\n");
    // All nodes are classified on the first volume: the file carries no CAD topology.
    let n = mesh.nodes.len();
    let _ = writeln!(s, "{} {n} {} {n}", usize::from(n > 0), usize::from(n > 0));
    if n > 0 {
        let _ = writeln!(s, "3 1 0 {n}");
        for i in 1..=n {
            let _ = writeln!(s, "{i}");
        }
        for p in &mesh.nodes {
            let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
        }
    }
    s.push_str("$EndNodes\n$Elements\n");
    out.write_all(s.as_bytes())?;
    s.clear();

    let region_counts = (0..mesh.regions.len()).map(|r| {
        mesh.element_region
            .iter()
            .filter(|&&x| x as usize == r)
            .count()
    });
    let kind_counts = kinds
        .iter()
        .map(|k| mesh.boundary.iter().filter(|f| &&f.kind == k).count());
    let blocks = region_counts.chain(kind_counts).filter(|&c| c > 0).count();
    let total = mesh.elements.len() + mesh.boundary.len();
    let _ = writeln!(s, "{blocks} {total} {} {total}", usize::from(total > 0));
    for r in 0..mesh.regions.len() {
        let members: Vec<usize> = (0..mesh.elements.len())
            .filter(|&e| mesh.element_region[e] as usize == r)
            .collect();
        if members.is_empty() {
            continue;
        }
        let _ = writeln!(s, "3 {} {GMSH_HEX8} {}", r + 1, members.len());
        for e in members {
            let _ = write!(s, "{}", e + 1);
            for node in mesh.elements[e] {
                let _ = write!(s, " {}", node + 1);
            }
            s.push('\n');
        }
        out.write_all(s.as_bytes())?;
        s.clear();
    }
    let first_face_tag = mesh.elements.len() + 1;
    for (k, kind) in kinds.iter().enumerate() {
        let members: Vec<usize> = (0..mesh.boundary.len())
            .filter(|&f| &&mesh.boundary[f].kind == kind)
            .collect();
        let _ = writeln!(s, "2 {} {GMSH_QUAD4} {}", k + 1, members.len());
        for f in members {
            let q = quad_nodes[f];
            let _ = writeln!(
                s,
                "{} {} {} {} {}",
                first_face_tag + f,
                q[0] + 1,
                q[1] + 1,
                q[2] + 1,
                q[3] + 1
            );
        }
        out.write_all(s.as_bytes())?;
        s.clear();
    }
    out.write_all(b"$EndElements\n")
}

/// Reads the values of an MSH file: whitespace-separated text, or binary after `4.1 1 N`.
struct Scanner<'a> {
    data: &'a [u8],
    pos: usize,
    binary: bool,
    swap: bool,
    size_t: usize,
}

impl<'a> Scanner<'a> {
    fn error(&self, what: impl Into<String>) -> MshError {
        MshError::Syntax {
            at: self.position(),
            what: what.into(),
        }
    }

    /// "line N" (text) or "byte N" (binary) of the scanner's position.
    fn position(&self) -> String {
        if self.binary {
            format!("byte {}", self.pos)
        } else {
            let line = 1 + self.data[..self.pos.min(self.data.len())]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            format!("line {line}")
        }
    }

    fn skip_space(&mut self) {
        while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    /// The next text line, trimmed (section headers, which are text in binary files too).
    fn line(&mut self) -> Option<&'a str> {
        self.skip_space();
        if self.pos >= self.data.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < self.data.len() && self.data[self.pos] != b'\n' {
            self.pos += 1;
        }
        let line = std::str::from_utf8(&self.data[start..self.pos]).map_or("?", str::trim);
        // Past the newline: binary data may start with a byte that looks like white space.
        self.pos += 1;
        Some(line)
    }

    /// Whether the next token closes a section (text files; binary data cannot be peeked).
    fn at_section_end(&mut self) -> bool {
        if self.binary {
            return false;
        }
        self.skip_space();
        self.data[self.pos.min(self.data.len())..].starts_with(b"$End")
    }

    fn token(&mut self) -> Result<&'a str, MshError> {
        self.skip_space();
        let start = self.pos;
        while self.pos < self.data.len() && !self.data[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(self.error("unexpected end of file"));
        }
        std::str::from_utf8(&self.data[start..self.pos]).map_err(|_| self.error("not text"))
    }

    fn parse<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, MshError> {
        let token = self.token()?;
        token
            .parse()
            .map_err(|_| self.error(format!("expected {what}, found '{token}'")))
    }

    fn bytes<const N: usize>(&mut self) -> Result<[u8; N], MshError> {
        let chunk = self
            .data
            .get(self.pos..self.pos + N)
            .ok_or_else(|| self.error("unexpected end of file"))?;
        let mut b: [u8; N] = chunk.try_into().expect("slice of length N");
        if self.swap {
            b.reverse();
        }
        self.pos += N;
        Ok(b)
    }

    /// A C `int`.
    fn int(&mut self) -> Result<i32, MshError> {
        if self.binary {
            Ok(i32::from_le_bytes(self.bytes()?))
        } else {
            self.parse("an integer")
        }
    }

    /// A `size_t` (count or tag).
    fn size(&mut self) -> Result<u64, MshError> {
        if !self.binary {
            return self.parse("a non-negative integer");
        }
        Ok(match self.size_t {
            4 => u32::from_le_bytes(self.bytes()?) as u64,
            _ => u64::from_le_bytes(self.bytes()?),
        })
    }

    fn count(&mut self) -> Result<usize, MshError> {
        let n = self.size()?;
        // A count can never exceed the bytes left: guards allocations against corrupt files.
        if n as usize > self.data.len() {
            return Err(self.error(format!("count {n} exceeds the file size")));
        }
        Ok(n as usize)
    }

    fn float(&mut self) -> Result<f64, MshError> {
        if self.binary {
            Ok(f64::from_le_bytes(self.bytes()?))
        } else {
            self.parse("a number")
        }
    }

    /// Expects the line `$End<section>`.
    fn end(&mut self, section: &str) -> Result<(), MshError> {
        match self.line() {
            Some(line) if line.strip_prefix("$End") == Some(section) => Ok(()),
            other => Err(self.error(format!(
                "expected $End{section}, found '{}'",
                other.unwrap_or("end of file")
            ))),
        }
    }

    /// Skips an unknown section up to its end marker.
    fn skip_section(&mut self, section: &str) -> Result<(), MshError> {
        let marker = format!("$End{section}");
        let rest = &self.data[self.pos..];
        let at = rest
            .windows(marker.len())
            .position(|w| w == marker.as_bytes())
            .ok_or_else(|| self.error(format!("no {marker}")))?;
        self.pos += at + marker.len();
        Ok(())
    }
}

/// An entity of $Entities: its physical tags.
type Entities = HashMap<(i32, i32), Vec<i32>>;

/// Parses the bytes of an MSH 4.1 file (ASCII or binary).
pub fn parse_msh(data: &[u8]) -> Result<MshMesh, MshError> {
    let mut sc = Scanner {
        data,
        pos: 0,
        binary: false,
        swap: false,
        size_t: 8,
    };
    let mut names: BTreeMap<(i32, i32), String> = BTreeMap::new();
    let mut entities: Entities = HashMap::new();
    let mut node_tags: Vec<u64> = Vec::new();
    let mut nodes: Vec<[f64; 3]> = Vec::new();
    // (tag, entity tag, nodes) of hexahedra and quadrangles.
    let mut hexes: Vec<(u64, i32, [u64; 8])> = Vec::new();
    let mut quads: Vec<(u64, i32, [u64; 4])> = Vec::new();
    let mut seen_format = false;
    let (mut non_hex, mut non_quad) = (None, None);

    while let Some(header) = sc.line() {
        let Some(section) = header.strip_prefix('$') else {
            return Err(sc.error(format!("expected a $Section, found '{header}'")));
        };
        match section {
            "MeshFormat" => {
                let version = sc.token()?;
                if version != "4.1" {
                    return Err(MshError::Version {
                        found: version.to_string(),
                    });
                }
                let file_type: i32 = sc.parse("the file type (0 or 1)")?;
                sc.size_t = sc.parse("the data size")?;
                if !matches!(sc.size_t, 4 | 8) {
                    return Err(sc.error(format!("data size {} (expected 4 or 8)", sc.size_t)));
                }
                if file_type == 1 {
                    // One int 1 in the writer's byte order follows the line.
                    while sc.pos < data.len() && data[sc.pos] != b'\n' {
                        sc.pos += 1;
                    }
                    sc.pos += 1;
                    sc.binary = true;
                    let one: [u8; 4] = sc.bytes()?;
                    sc.swap = i32::from_le_bytes(one) != 1;
                }
                seen_format = true;
            }
            _ if !seen_format => return Err(sc.error("the file must start with $MeshFormat")),
            "PhysicalNames" => {
                // Text even in binary files.
                let binary = sc.binary;
                sc.binary = false;
                let n: usize = sc.parse("the number of physical names")?;
                for _ in 0..n {
                    let dim: i32 = sc.parse("a dimension")?;
                    let tag: i32 = sc.parse("a physical tag")?;
                    sc.skip_space();
                    let start = sc.pos;
                    let line = sc.line().unwrap_or_default();
                    let name = line
                        .strip_prefix('"')
                        .and_then(|l| l.strip_suffix('"'))
                        .ok_or_else(|| {
                            sc.pos = start;
                            sc.error(format!("expected a quoted name, found '{line}'"))
                        })?;
                    names.insert((dim, tag), name.to_string());
                }
                sc.binary = binary;
            }
            "Entities" => {
                let counts = [sc.count()?, sc.count()?, sc.count()?, sc.count()?];
                for (dim, &count) in counts.iter().enumerate() {
                    for _ in 0..count {
                        let tag = sc.int()?;
                        for _ in 0..if dim == 0 { 3 } else { 6 } {
                            sc.float()?;
                        }
                        let n = sc.count()?;
                        let physicals = (0..n).map(|_| sc.int()).collect::<Result<Vec<_>, _>>()?;
                        if dim > 0 {
                            for _ in 0..sc.count()? {
                                sc.int()?;
                            }
                        }
                        entities.insert((dim as i32, tag), physicals);
                    }
                }
            }
            "PartitionedEntities" => return Err(MshError::Partitioned),
            "Nodes" => {
                let blocks = sc.count()?;
                let total = sc.count()?;
                sc.size()?;
                sc.size()?;
                node_tags.reserve(total);
                nodes.reserve(total);
                for _ in 0..blocks {
                    let dim = sc.int()?;
                    sc.int()?;
                    let parametric = sc.int()? != 0;
                    let n = sc.count()?;
                    for _ in 0..n {
                        node_tags.push(sc.size()?);
                    }
                    for _ in 0..n {
                        nodes.push([sc.float()?, sc.float()?, sc.float()?]);
                        if parametric {
                            for _ in 0..dim {
                                sc.float()?;
                            }
                        }
                    }
                }
            }
            "Elements" => {
                let blocks = sc.count()?;
                let declared = sc.size()?;
                for _ in 0..2 {
                    sc.size()?;
                }
                // A block whose count disagrees with its lines shifts every later token:
                // catch it at the next header, or where the section ends early.
                let miscounted = |b: usize| {
                    if b == 0 {
                        String::new()
                    } else {
                        format!(
                            " (block {b}'s element count does not match the element lines under it)"
                        )
                    }
                };
                let mut read = 0u64;
                for b in 0..blocks {
                    if sc.at_section_end() {
                        return Err(sc.error(format!(
                            "the $Elements section ends after {b} of its {blocks} blocks{}",
                            miscounted(b)
                        )));
                    }
                    let at = sc.position();
                    let dim = sc.int()?;
                    let entity = sc.int()?;
                    let kind = sc.int()?;
                    let n = sc.count()?;
                    let Some((count, _)) = element_type(kind).filter(|_| (0..=3).contains(&dim))
                    else {
                        return Err(MshError::Syntax {
                            at,
                            what: format!(
                                "element block {} of {blocks} has dimension {dim} and element \
                                 type {kind}: not a Gmsh element block railvib knows{}",
                                b + 1,
                                miscounted(b)
                            ),
                        });
                    };
                    let mut connectivity = [0u64; 27];
                    for i in 0..n {
                        if sc.at_section_end() {
                            return Err(sc.error(format!(
                                "element block {} of {blocks} declares {n} elements, but the \
                                 $Elements section ends after {i} of them",
                                b + 1
                            )));
                        }
                        let tag = sc.size()?;
                        for slot in &mut connectivity[..count] {
                            *slot = sc.size()?;
                        }
                        match (dim, kind) {
                            (3, GMSH_HEX8) => {
                                hexes.push((tag, entity, connectivity[..8].try_into().expect("8")))
                            }
                            (3, _) => {
                                let group = group_label(&names, &entities, 3, entity);
                                non_hex.get_or_insert(MshError::NonHexElement { tag, kind, group });
                            }
                            (2, GMSH_QUAD4) => {
                                quads.push((tag, entity, connectivity[..4].try_into().expect("4")))
                            }
                            (2, _) if !entities.get(&(2, entity)).is_none_or(Vec::is_empty) => {
                                let group = group_label(&names, &entities, 2, entity);
                                non_quad.get_or_insert(MshError::NonQuadFace { tag, kind, group });
                            }
                            _ => {}
                        }
                    }
                    read += n as u64;
                }
                if read != declared {
                    return Err(sc.error(format!(
                        "the $Elements header declares {declared} elements, its blocks hold {read}"
                    )));
                }
            }
            other => {
                let other = other.to_string();
                sc.skip_section(&other)?;
                continue;
            }
        }
        sc.end(section)?;
    }
    if !seen_format {
        return Err(sc.error("not an MSH file: no $MeshFormat"));
    }
    // A volume of tetrahedra also has triangles on its surfaces: name the volume's first.
    if let Some(error) = non_hex.or(non_quad) {
        return Err(error);
    }
    assemble(names, &entities, node_tags, nodes, hexes, quads)
}

/// "physical volume 'soil'" or "volume 3" for messages.
fn group_label(
    names: &BTreeMap<(i32, i32), String>,
    entities: &Entities,
    dim: i32,
    entity: i32,
) -> String {
    let physicals = entities
        .get(&(dim, entity))
        .map(Vec::as_slice)
        .unwrap_or_default();
    match physicals.first().and_then(|p| names.get(&(dim, *p))) {
        Some(name) => format!("physical {} '{name}'", dim_name(dim)),
        None => format!("{} {entity}", dim_name(dim)),
    }
}

/// Builds the mesh from what the sections held: regions from physical volumes, boundary faces
/// by matching each tagged quadrangle to the exterior face of a hexahedron.
fn assemble(
    names: BTreeMap<(i32, i32), String>,
    entities: &Entities,
    node_tags: Vec<u64>,
    nodes: Vec<[f64; 3]>,
    mut hexes: Vec<(u64, i32, [u64; 8])>,
    mut quads: Vec<(u64, i32, [u64; 4])>,
) -> Result<MshMesh, MshError> {
    for (&(dim, tag), name) in &names {
        if name.trim().is_empty() && dim >= 2 {
            return Err(MshError::UnnamedGroup { dim, tag });
        }
    }
    let named = |dim: i32, tag: i32| -> Result<&String, MshError> {
        names
            .get(&(dim, tag))
            .ok_or(MshError::UnnamedGroup { dim, tag })
    };
    // Regions: the physical volumes in tag order.
    let volume_groups: Vec<i32> = names.keys().filter(|k| k.0 == 3).map(|k| k.1).collect();
    let regions: Vec<String> = volume_groups
        .iter()
        .map(|&t| names[&(3, t)].clone())
        .collect();

    // Nodes and elements in tag order (the writer's tags follow the mesh's own order).
    let mut order: Vec<usize> = (0..nodes.len()).collect();
    order.sort_by_key(|&i| node_tags[i]);
    let mut node_index: HashMap<u64, u32> = HashMap::with_capacity(nodes.len());
    for (index, &i) in order.iter().enumerate() {
        if node_index.insert(node_tags[i], index as u32).is_some() {
            return Err(MshError::DuplicateTag {
                what: "node",
                tag: node_tags[i],
            });
        }
    }
    let sorted_nodes: Vec<[f64; 3]> = order.iter().map(|&i| nodes[i]).collect();
    let sorted_tags: Vec<u64> = order.iter().map(|&i| node_tags[i]).collect();
    let lookup = |element: u64, node: u64| {
        node_index
            .get(&node)
            .copied()
            .ok_or(MshError::UnknownNode { element, node })
    };

    hexes.sort_by_key(|h| h.0);
    if hexes.is_empty() {
        return Err(MshError::NoHexahedra);
    }
    let mut elements = Vec::with_capacity(hexes.len());
    let mut element_region = Vec::with_capacity(hexes.len());
    let mut element_tags = Vec::with_capacity(hexes.len());
    let mut region_of_entity: HashMap<i32, u16> = HashMap::new();
    for (i, &(tag, entity, conn)) in hexes.iter().enumerate() {
        if i > 0 && hexes[i - 1].0 == tag {
            return Err(MshError::DuplicateTag {
                what: "element",
                tag,
            });
        }
        let region = match region_of_entity.get(&entity) {
            Some(&r) => r,
            None => {
                let physicals = entities.get(&(3, entity)).ok_or(MshError::UnknownEntity {
                    element: tag,
                    dim: 3,
                    entity,
                })?;
                let r = match physicals.as_slice() {
                    [] => return Err(MshError::VolumeWithoutGroup { entity }),
                    [p] => {
                        named(3, *p)?;
                        volume_groups
                            .iter()
                            .position(|g| g == p)
                            .expect("named group") as u16
                    }
                    many => {
                        let names = many
                            .iter()
                            .map(|p| named(3, *p).map(|n| format!("'{n}'")))
                            .collect::<Result<Vec<_>, _>>()?;
                        return Err(MshError::VolumeInManyGroups {
                            entity,
                            names: names.join(", "),
                        });
                    }
                };
                region_of_entity.insert(entity, r);
                r
            }
        };
        let mut element = [0u32; 8];
        for (slot, &node) in element.iter_mut().zip(&conn) {
            *slot = lookup(tag, node)?;
        }
        elements.push(element);
        element_region.push(region);
        element_tags.push(tag);
    }

    // Exterior faces by their sorted nodes; a face met twice is interior.
    let mut faces: HashMap<[u32; 4], (u32, u8, Option<u32>)> =
        HashMap::with_capacity(elements.len() * 3);
    for (e, element) in elements.iter().enumerate() {
        for (f, local) in HEX8_FACES.iter().enumerate() {
            let mut key = local.map(|l| element[l]);
            key.sort_unstable();
            faces
                .entry(key)
                .and_modify(|entry| entry.2 = Some(e as u32))
                .or_insert((e as u32, f as u8, None));
        }
    }
    quads.sort_by_key(|q| q.0);
    let mut boundary = Vec::with_capacity(quads.len());
    for &(tag, entity, conn) in &quads {
        let physicals = entities.get(&(2, entity)).ok_or(MshError::UnknownEntity {
            element: tag,
            dim: 2,
            entity,
        })?;
        for &p in physicals {
            let group = named(2, p)?;
            let kind = face_kind(group)?;
            let mut key = [0u32; 4];
            for (slot, &node) in key.iter_mut().zip(&conn) {
                *slot = lookup(tag, node)?;
            }
            key.sort_unstable();
            let &(element, face, other) =
                faces.get(&key).ok_or_else(|| MshError::FaceNotOnHex {
                    tag,
                    group: group.clone(),
                })?;
            if let Some(other) = other {
                return Err(MshError::InteriorFace {
                    tag,
                    group: group.clone(),
                    first: element_tags[element as usize],
                    second: element_tags[other as usize],
                });
            }
            boundary.push(BoundaryFace {
                element,
                face,
                kind,
            });
        }
    }
    Ok(MshMesh {
        mesh: Mesh {
            nodes: sorted_nodes,
            elements,
            element_region,
            regions,
            boundary,
        },
        tags: GmshTags {
            nodes: sorted_tags,
            elements: element_tags,
        },
    })
}
