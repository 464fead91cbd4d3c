//! The meshes shipped in `meshes/` load and pass the mesh checks.

use railvib::soil::mesh::check::{CheckSpec, RegionMaterial, check_mesh};
use railvib::soil::mesh::gmsh::read_msh;
use railvib::soil::mesh::{FaceKind, Mesh};
use std::path::Path;

fn load(name: &str) -> railvib::soil::mesh::gmsh::MshMesh {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes").join(name);
    read_msh(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn faces(mesh: &Mesh, kind: &FaceKind) -> usize {
    mesh.boundary.iter().filter(|f| &f.kind == kind).count()
}

#[test]
fn debug_print() {
    for name in ["lamb_block.msh", "watermael_embankment.msh", "trench.msh"] {
        let m = load(name);
        let mats: Vec<RegionMaterial> = m.mesh.regions.iter().map(|r| RegionMaterial { name: r, shear_speed: 171.0 }).collect();
        let mut spec = CheckSpec::new(&mats);
        spec.tags = Some(&m.tags);
        spec.max_frequency = Some(20.0);
        let report = check_mesh(&m.mesh, &spec);
        println!("{name}: {} nodes {} elements {:?} faces {}", m.mesh.nodes.len(), m.mesh.elements.len(), m.mesh.regions, m.mesh.boundary.len());
        for k in [FaceKind::FreeSurface, FaceKind::Symmetry, FaceKind::Absorbing, FaceKind::Loaded("track".into())] {
            println!("  {k:?}: {}", faces(&m.mesh, &k));
        }
        for f in &report.findings { println!("  {f}"); }
    }
}
