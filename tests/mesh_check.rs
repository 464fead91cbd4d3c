//! Mesh checks on single elements of known shape and on small hand-built meshes.

use railvib::soil::mesh::check::{CheckSpec, RegionMaterial, Severity, check_mesh, element_shape};
use railvib::soil::mesh::{BoundaryFace, FaceKind, HEX8_REFERENCE, Mesh};

/// One hex8 with node a at `place(HEX8_REFERENCE[a])`, all six faces absorbing.
fn one_element(place: impl Fn([f64; 3]) -> [f64; 3]) -> Mesh {
    Mesh {
        nodes: HEX8_REFERENCE.iter().map(|&r| place(r)).collect(),
        elements: vec![std::array::from_fn(|a| a as u32)],
        element_region: vec![0],
        regions: vec!["soil".into()],
        boundary: (0..6)
            .map(|face| BoundaryFace {
                element: 0,
                face,
                kind: FaceKind::Absorbing,
            })
            .collect(),
    }
}

const SOIL: [RegionMaterial; 1] = [RegionMaterial {
    name: "soil",
    shear_speed: 100.0,
}];

/// Exact in exact arithmetic; the Gauss-point sums leave a few ulp.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn mesh_check_box_measures() {
    // A 2 x 3 x 0.5 m box: J = diag(1, 1.5, 0.25) everywhere.
    let mesh = one_element(|r| [r[0] + 1.0, 1.5 * r[1], 0.25 * r[2] - 0.25]);
    let s = element_shape(&mesh, 0);
    assert!(
        close(s.min_det, 0.375) && close(s.jacobian_ratio, 1.0) && close(s.scaled_jacobian, 1.0),
        "{s:?}"
    );
    assert!(close(s.volume, 3.0) && close(s.longest_edge, 3.0), "{s:?}");
    assert!(
        check_mesh(&mesh, &CheckSpec::new(&SOIL))
            .findings
            .is_empty()
    );
}

#[test]
fn mesh_check_sheared_element_has_scaled_jacobian_cos_of_the_shear() {
    // x += z tan 60deg: a parallelepiped, det J constant (ratio 1) but the corner angle is
    // 30 degrees off square: scaled Jacobian = 1 / sqrt(1 + tan^2) = cos 60deg = 0.5.
    let k = 60f64.to_radians().tan();
    let mesh = one_element(|r| [r[0] + k * r[2], r[1], r[2]]);
    let s = element_shape(&mesh, 0);
    assert!(
        close(s.jacobian_ratio, 1.0) && close(s.scaled_jacobian, 0.5) && close(s.volume, 8.0),
        "{s:?}"
    );
    let mut spec = CheckSpec::new(&SOIL);
    spec.min_scaled_jacobian = 0.6;
    let report = check_mesh(&mesh, &spec);
    let warnings: Vec<_> = report.warnings().collect();
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0]
            .message
            .starts_with("1 elements have a scaled Jacobian below 0.6: worst element #0"),
        "{}",
        warnings[0]
    );
    assert_eq!(report.errors().count(), 0);
}

#[test]
fn mesh_check_frustum_jacobian_ratio_is_four() {
    // Square frustum, side 2 at the bottom and 1 at the top, height 1:
    // det J = w^2 / 8 with w = 1.5 - 0.5 zeta, so 0.5 at the bottom corners and 0.125 at the
    // top ones: ratio 4 (the Gauss points lie in between). Volume (h/3)(A1 + A2 + sqrt(A1 A2))
    // = (4 + 1 + 2) / 3.
    let mesh = one_element(|r| {
        let w = 1.5 - 0.5 * r[2];
        [0.5 * w * r[0], 0.5 * w * r[1], 0.5 * (r[2] + 1.0)]
    });
    let s = element_shape(&mesh, 0);
    assert!(
        close(s.jacobian_ratio, 4.0) && close(s.min_det, 0.125) && close(s.volume, 7.0 / 3.0),
        "{s:?}"
    );
    let mut spec = CheckSpec::new(&SOIL);
    spec.max_jacobian_ratio = 3.0;
    let report = check_mesh(&mesh, &spec);
    assert!(report.warnings().any(|w| w.message.starts_with("1 elements have a Jacobian ratio above 3: worst element #0 at (0.000, 0.000, 0.500) (4.0)")), "{report:?}");
    spec.max_jacobian_ratio = 4.5;
    assert!(check_mesh(&mesh, &spec).findings.is_empty());
}

#[test]
fn mesh_check_inverted_and_degenerate_elements_are_errors() {
    let mirrored = one_element(|r| [-r[0], r[1], r[2]]);
    let err = check_mesh(&mirrored, &CheckSpec::new(&SOIL))
        .into_result()
        .unwrap_err();
    assert_eq!(err.errors.len(), 1);
    assert!(err.errors[0].message.starts_with("element #0 at (0.000, 0.000, 0.000) is inverted or degenerate (Jacobian determinant -1.000e0 <= 0)"), "{err}");
    // Top face collapsed to a point: zero determinant at the top corners.
    let pyramid = one_element(|r| if r[2] > 0.0 { [0.0, 0.0, 1.0] } else { r });
    let report = check_mesh(&pyramid, &CheckSpec::new(&SOIL));
    assert_eq!(report.errors().count(), 1, "{report:?}");
}

#[test]
fn mesh_check_unreferenced_nodes_missing_material_and_absorbing() {
    let mut mesh = one_element(|r| r);
    mesh.nodes.push([5.0, 0.0, 0.0]);
    mesh.boundary.clear();
    mesh.boundary.push(BoundaryFace {
        element: 0,
        face: 5,
        kind: FaceKind::FreeSurface,
    });
    let clay = [RegionMaterial {
        name: "clay",
        shear_speed: 150.0,
    }];
    let report = check_mesh(&mesh, &CheckSpec::new(&clay));
    let messages: Vec<(Severity, &str)> = report
        .findings
        .iter()
        .map(|f| (f.severity, f.message.as_str()))
        .collect();
    assert_eq!(
        messages,
        [
            (
                Severity::Error,
                "1 nodes are used by no element (first: node #8 at (5.000, 0.000, 0.000)): remove them (in Gmsh, do not save with Mesh.SaveAll)"
            ),
            (
                Severity::Error,
                "region 'soil' (1 elements) has no material: the scenario defines clay; rename the physical volume or add the material"
            ),
            (
                Severity::Error,
                "the mesh has no absorbing faces: tag the outer faces of the truncated domain with the physical surface 'absorbing'"
            ),
            (
                Severity::Warning,
                "5 outer element faces are in no physical surface and will be traction-free (first: face 0 of element #0 at (0.000, 0.000, 0.000)); tag them free_surface, symmetry or absorbing"
            ),
        ]
    );
}

#[test]
fn mesh_check_element_size_against_frequency() {
    // A 1 m cube in c_S = 100 m/s: 10 elements per wavelength reach 10 Hz exactly.
    let mesh = one_element(|r| r.map(|c| 0.5 * c));
    let mut spec = CheckSpec::new(&SOIL);
    spec.max_frequency = Some(10.0);
    assert!(check_mesh(&mesh, &spec).findings.is_empty());
    spec.max_frequency = Some(12.5);
    let warnings = check_mesh(&mesh, &spec).into_result().unwrap();
    assert_eq!(
        warnings[0].message,
        "region 'soil': 1 elements are longer than lambda_S / 10 = 0.800 m at 12.5 Hz (c_S = 100 m/s); largest element #0 at (0.000, 0.000, 0.000), 1.000 m, resolves up to 10.0 Hz"
    );
}

#[test]
fn mesh_check_broken_indices_are_reported_not_panicking() {
    let mut mesh = one_element(|r| r);
    mesh.elements[0][3] = 99;
    mesh.boundary[0].element = 4;
    let err = check_mesh(&mesh, &CheckSpec::new(&SOIL))
        .into_result()
        .unwrap_err();
    assert_eq!(err.errors.len(), 2, "{err}");
    assert!(
        err.to_string()
            .contains("element #0 refers to node #99, beyond the 8 nodes"),
        "{err}"
    );
}

#[test]
fn mesh_check_unmerged_volumes_are_an_error() {
    // Two cubes side by side, each with its own nodes on the shared face x = 1: a crack.
    let mut mesh = one_element(|r| r.map(|c| 0.5 * (c + 1.0)));
    let shifted: Vec<[f64; 3]> = mesh
        .nodes
        .iter()
        .map(|p| [p[0] + 1.0, p[1], p[2]])
        .collect();
    mesh.nodes.extend(shifted);
    mesh.elements.push(std::array::from_fn(|a| 8 + a as u32));
    mesh.element_region.push(0);
    let err = check_mesh(&mesh, &CheckSpec::new(&SOIL))
        .into_result()
        .unwrap_err();
    assert_eq!(err.errors.len(), 1, "{err}");
    assert!(
        err.errors[0].message.starts_with("4 pairs of distinct nodes coincide (first: node #1 and node #8 at (1.000, 0.000, 0.000))"),
        "{err}"
    );
}
