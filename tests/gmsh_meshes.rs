//! The example meshes shipped in `meshes/` load, have the geometry their `.geo` scripts
//! describe (volumes and tagged areas against hand-computed values), and pass the checks.

use railvib::io::gmsh::{MshMesh, read_msh};
use railvib::soil::mesh::check::{CheckSpec, RegionMaterial, check_mesh, element_shape};
use railvib::soil::mesh::{FaceKind, HEX8_FACES, Mesh};
use std::path::Path;

fn load(name: &str) -> MshMesh {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("meshes")
        .join(name);
    read_msh(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Volume of each region, from the elements.
fn region_volumes(mesh: &Mesh) -> Vec<f64> {
    let mut v = vec![0.0; mesh.regions.len()];
    for e in 0..mesh.elements.len() {
        v[mesh.element_region[e] as usize] += element_shape(mesh, e).volume;
    }
    v
}

/// Total area of the faces of one kind (planar quadrangles: two triangles are exact).
fn area(mesh: &Mesh, kind: &FaceKind) -> f64 {
    let x = |n: u32| mesh.nodes[n as usize];
    let tri = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        let (u, v) = (sub(b, a), sub(c, a));
        0.5 * norm([
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ])
    };
    mesh.boundary
        .iter()
        .filter(|f| &f.kind == kind)
        .map(|f| {
            let e = mesh.elements[f.element as usize];
            let q = HEX8_FACES[f.face as usize].map(|l| x(e[l]));
            tri(q[0], q[1], q[2]) + tri(q[0], q[2], q[3])
        })
        .sum()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|k| a[k] - b[k])
}

fn norm(a: [f64; 3]) -> f64 {
    a.iter().map(|c| c * c).sum::<f64>().sqrt()
}

/// Relative agreement; the meshes' nodes are Gmsh's f64 coordinates, written with 16
/// significant digits, so sums of a few thousand terms agree to ~1e-12.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// The checks with every region's material defined and no frequency: no finding at all.
fn assert_clean(m: &MshMesh, speeds: &[(&str, f64)]) {
    let materials: Vec<RegionMaterial> = speeds
        .iter()
        .map(|&(name, shear_speed)| RegionMaterial { name, shear_speed })
        .collect();
    let mut spec = CheckSpec::new(&materials);
    spec.tags = Some(&m.tags);
    let report = check_mesh(&m.mesh, &spec);
    assert!(report.findings.is_empty(), "{:#?}", report.findings);
}

#[test]
fn gmsh_lamb_block_is_a_uniform_grid_of_unit_cubes() {
    let m = load("lamb_block.msh");
    let mesh = &m.mesh;
    assert_eq!(mesh.regions, ["halfspace"]);
    assert_eq!(mesh.elements.len(), 12 * 12 * 8);
    assert_eq!(mesh.nodes.len(), 13 * 13 * 9);
    // Node for node the structured grid 0..12 x 0..12 x -8..0 at 1 m: every coordinate is
    // an integer (exactly, Gmsh wrote them so) and every grid point is present once.
    let mut grid: Vec<[i64; 3]> = mesh.nodes.iter().map(|p| p.map(|c| c as i64)).collect();
    for (p, g) in mesh.nodes.iter().zip(&grid) {
        assert_eq!(*p, g.map(|c| c as f64));
    }
    grid.sort_unstable();
    grid.dedup();
    assert_eq!(grid.len(), 13 * 13 * 9);
    assert!(
        grid.iter().all(|g| (0..=12).contains(&g[0])
            && (0..=12).contains(&g[1])
            && (-8..=0).contains(&g[2]))
    );
    for e in 0..mesh.elements.len() {
        let s = element_shape(mesh, e);
        // Unit cubes up to the round-off of the Gauss-point sums (a few ulp).
        assert!(
            close(s.volume, 1.0) && close(s.jacobian_ratio, 1.0) && s.longest_edge == 1.0,
            "{s:?}"
        );
    }
    assert!(close(area(mesh, &FaceKind::FreeSurface), 144.0));
    assert!(close(area(mesh, &FaceKind::Symmetry), 2.0 * 96.0));
    assert!(close(area(mesh, &FaceKind::Absorbing), 2.0 * 96.0 + 144.0));
    assert_clean(&m, &[("halfspace", 171.0)]);
}

#[test]
fn gmsh_watermael_embankment_has_its_geometry() {
    let m = load("watermael_embankment.msh");
    let mesh = &m.mesh;
    assert_eq!(mesh.regions, ["embankment", "top_layer", "bottom_layer"]);
    // 16 layers along x; cross-section: 16 columns x (4 + 5) layers plus 5 x 2 embankment.
    assert_eq!(mesh.elements.len(), 16 * (16 * 9 + 5 * 2));
    // Embankment trapezoid 1 m high, half-widths 2 m (crest) and 3.5 m (toe); top layer
    // between z = 0 and z = -2 - y tan 18deg over 0 <= y <= 20; bottom down to z = -12.
    let t = 18f64.to_radians().tan();
    let v = region_volumes(mesh);
    let top = 16.0 * (2.0 * 20.0 + t * 20.0 * 20.0 / 2.0);
    assert!(close(v[0], 16.0 * (2.0 + 3.5) / 2.0), "{v:?}");
    assert!(close(v[1], top), "{v:?}");
    assert!(close(v[2], 16.0 * 20.0 * 12.0 - top), "{v:?}");
    let slope = (1.5f64 * 1.5 + 1.0).sqrt();
    assert!(close(
        area(mesh, &FaceKind::Loaded("track".into())),
        16.0 * 1.25
    ));
    assert!(close(
        area(mesh, &FaceKind::FreeSurface),
        16.0 * (0.75 + slope + 16.5)
    ));
    assert!(close(area(mesh, &FaceKind::Symmetry), 16.0 * 13.0));
    let section = 20.0 * 12.0 + 2.75;
    assert!(close(
        area(mesh, &FaceKind::Absorbing),
        2.0 * section + 16.0 * 12.0 + 16.0 * 20.0
    ));
    assert_clean(
        &m,
        &[
            ("embankment", 171.0),
            ("top_layer", 171.0),
            ("bottom_layer", 278.0),
        ],
    );
}

#[test]
fn gmsh_trench_has_its_geometry() {
    let m = load("trench.msh");
    let mesh = &m.mesh;
    assert_eq!(mesh.regions, ["top_layer", "bottom_layer"]);
    // 16 x 17 x 8 elements of at most 1 m, less the trench's 10 x 1 x 4.
    assert_eq!(mesh.elements.len(), 16 * 17 * 8 - 40);
    let v = region_volumes(mesh);
    assert!(close(v[0], 16.0 * 16.0 * 3.0 - 30.0), "{v:?}");
    assert!(close(v[1], 16.0 * 16.0 * 5.0 - 10.0), "{v:?}");
    // Free: the ground less the track strip and the trench opening, plus the trench's two
    // long walls, two end walls (4 m deep) and floor.
    let free = 16.0 * 16.0 - 16.0 * 1.5 - 10.0 + 2.0 * 10.0 * 4.0 + 2.0 * 4.0 + 10.0;
    assert!(close(area(mesh, &FaceKind::FreeSurface), free));
    assert!(close(
        area(mesh, &FaceKind::Loaded("track".into())),
        16.0 * 1.5
    ));
    assert!(close(area(mesh, &FaceKind::Symmetry), 16.0 * 8.0));
    assert!(close(
        area(mesh, &FaceKind::Absorbing),
        2.0 * 16.0 * 8.0 + 16.0 * 8.0 + 16.0 * 16.0
    ));
    // No node inside the trench: it is open.
    assert!(
        !mesh
            .nodes
            .iter()
            .any(|p| p[0].abs() < 5.0 && p[1] > 6.0 && p[1] < 7.0 && p[2] > -4.0)
    );
    assert_clean(&m, &[("top_layer", 171.0), ("bottom_layer", 278.0)]);
}

#[test]
fn gmsh_frequency_check_on_the_shipped_meshes() {
    // At 80 Hz with c_S = 171 m/s, 10 elements per wavelength need 0.214 m: the 1 m Lamb
    // block resolves 171 / (1 m x 10) = 17.1 Hz and says so.
    let m = load("lamb_block.msh");
    let materials = [RegionMaterial {
        name: "halfspace",
        shear_speed: 171.0,
    }];
    let mut spec = CheckSpec::new(&materials);
    spec.max_frequency = Some(80.0);
    let findings = check_mesh(&m.mesh, &spec)
        .into_result()
        .expect("only warnings");
    assert_eq!(findings.len(), 1);
    assert!(
        findings[0]
            .message
            .contains("1152 elements are longer than lambda_S / 10 = 0.214 m at 80 Hz"),
        "{}",
        findings[0]
    );
    assert!(
        findings[0].message.ends_with("resolves up to 17.1 Hz"),
        "{}",
        findings[0]
    );
    spec.max_frequency = Some(17.0);
    assert!(check_mesh(&m.mesh, &spec).findings.is_empty());
}
