//! MSH 4.1: a hand-built mesh survives writer -> reader unchanged; Gmsh's own ASCII and
//! binary files of one mesh read alike; broken meshes give errors naming the element or group.

use railvib::io::gmsh::{MshError, parse_msh, read_msh, write_msh};
use railvib::soil::mesh::check::{CheckSpec, RegionMaterial, check_mesh};
use railvib::soil::mesh::{BoundaryFace, FaceKind, HEX8_FACES, HEX8_REFERENCE, Mesh};
use std::path::Path;

/// A box of nx x ny x nz cells of size (dx, dy, dz) with non-round coordinates, regions in a
/// checkerboard (so they interleave in element order) and every exterior face tagged by side,
/// loaded and free faces alternating on top: what a generator might produce.
fn hand_mesh(n: [usize; 3]) -> Mesh {
    let d = [0.7, 1.0 / 3.0, 0.45];
    let origin = [-1.1, 0.0, -(n[2] as f64) * d[2]];
    let node = |i: usize, j: usize, k: usize| (i + (n[0] + 1) * (j + (n[1] + 1) * k)) as u32;
    let mut mesh = Mesh {
        regions: vec!["clay".into(), "sand".into()],
        ..Mesh::default()
    };
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                let c = [i, j, k];
                mesh.nodes
                    .push(std::array::from_fn(|a| origin[a] + c[a] as f64 * d[a]));
            }
        }
    }
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let e = mesh.elements.len() as u32;
                mesh.elements.push(HEX8_REFERENCE.map(|r| {
                    let o = r.map(|c| usize::from(c > 0.0));
                    node(i + o[0], j + o[1], k + o[2])
                }));
                mesh.element_region.push(((i + j + k) % 2) as u16);
                let at_edge = [
                    i == 0,
                    i + 1 == n[0],
                    j == 0,
                    j + 1 == n[1],
                    k == 0,
                    k + 1 == n[2],
                ];
                for (face, _) in at_edge.iter().enumerate().filter(|(_, on)| **on) {
                    let kind = match face {
                        0 | 2 => FaceKind::Symmetry,
                        5 if (i + j) % 2 == 0 => FaceKind::Loaded("footing".into()),
                        5 => FaceKind::FreeSurface,
                        _ => FaceKind::Absorbing,
                    };
                    mesh.boundary.push(BoundaryFace {
                        element: e,
                        face: face as u8,
                        kind,
                    });
                }
            }
        }
    }
    mesh
}

/// The two regions of small_box.msh with their materials.
fn box_materials() -> [RegionMaterial<'static>; 2] {
    [
        RegionMaterial {
            name: "lower",
            shear_speed: 200.0,
        },
        RegionMaterial {
            name: "upper",
            shear_speed: 150.0,
        },
    ]
}

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("meshes/fixtures")
        .join(name)
}

fn fixture_text(name: &str) -> String {
    std::fs::read_to_string(fixture(name)).expect("fixture")
}

#[test]
fn gmsh_round_trip_reproduces_the_mesh() {
    let mesh = hand_mesh([3, 2, 2]);
    let mut bytes = Vec::new();
    write_msh(&mesh, &mut bytes).unwrap();
    let read = parse_msh(&bytes).unwrap();
    // Exact: coordinates are written in shortest round-trip form.
    assert_eq!(read.mesh, mesh);
    assert_eq!(read.tags.elements, (1..=12).collect::<Vec<u64>>());
    assert_eq!(read.tags.nodes, (1..=36).collect::<Vec<u64>>());
    // A second pass writes the same bytes.
    let mut again = Vec::new();
    write_msh(&read.mesh, &mut again).unwrap();
    assert_eq!(again, bytes);
}

#[test]
fn gmsh_round_trip_through_a_file() {
    let mesh = hand_mesh([2, 2, 1]);
    let path = std::env::temp_dir().join(format!("railvib_roundtrip_{}.msh", std::process::id()));
    railvib::io::gmsh::save_msh(&mesh, &path).unwrap();
    let read = read_msh(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(read.mesh, mesh);
}

#[test]
fn gmsh_ascii_and_binary_files_read_alike() {
    let ascii = read_msh(&fixture("small_box.msh")).unwrap();
    let binary = read_msh(&fixture("small_box_binary.msh")).unwrap();
    assert_eq!(ascii, binary);
    let m = &ascii.mesh;
    assert_eq!((m.nodes.len(), m.elements.len()), (27, 8));
    assert_eq!(m.regions, ["lower", "upper"]);
    let count = |k: FaceKind| m.boundary.iter().filter(|f| f.kind == k).count();
    assert_eq!(count(FaceKind::FreeSurface), 2);
    assert_eq!(count(FaceKind::Loaded("footing".into())), 2);
    assert_eq!(count(FaceKind::Symmetry), 4);
    assert_eq!(count(FaceKind::Absorbing), 8);
    // Faces are matched to the right local face: the outward normal of each tagged face
    // (right-hand rule on HEX8_FACES) points away from its element's centre.
    for f in &m.boundary {
        let x = |n: u32| m.nodes[n as usize];
        let e = m.elements[f.element as usize];
        let q = HEX8_FACES[f.face as usize].map(|l| x(e[l]));
        let (a, b) = (sub(q[2], q[0]), sub(q[3], q[1]));
        let normal = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        let centre = e.iter().fold([0.0; 3], |c, &n| {
            std::array::from_fn(|k| c[k] + x(n)[k] / 8.0)
        });
        let out = sub(q[0], centre);
        assert!(dot(normal, out) > 0.0, "face {f:?} points inward");
        if f.kind == FaceKind::FreeSurface {
            assert!(normal[2] > 0.0 && normal[0] == 0.0 && normal[1] == 0.0);
        }
    }
    // Gmsh's hexahedra are positive in railvib's node order: the checks find no error.
    let materials = box_materials();
    let report = check_mesh(m, &CheckSpec::new(&materials));
    assert_eq!(report.errors().count(), 0, "{:?}", report.findings);
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|k| a[k] - b[k])
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| a[k] * b[k]).sum()
}

#[test]
fn gmsh_tetrahedra_are_refused_naming_element_and_group() {
    let err = read_msh(&fixture("small_box_tets.msh")).unwrap_err();
    let MshError::NonHexElement {
        tag,
        kind: 4,
        ref group,
    } = err
    else {
        panic!("expected a tetrahedron error, got {err}");
    };
    assert_eq!(group, "physical volume 'lower'");
    let text = err.to_string();
    assert!(
        text.starts_with(&format!("element {tag} is a 4-node tetrahedron (type 4) in physical volume 'lower': railvib needs 8-node hexahedra (type 5); recombine")),
        "{text}"
    );
    // The tag is a tetrahedron's own, as in the file: find its block's element type.
    let text = fixture_text("small_box_tets.msh");
    let section = text.split("$Elements\n").nth(1).unwrap();
    let mut lines = section.lines().skip(1);
    let mut block_type = None;
    while let Some(header) = lines.next() {
        let h: Vec<usize> = header
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        for line in lines.by_ref().take(h[3]) {
            if line.split(' ').next() == Some(&tag.to_string()) {
                block_type = Some(h[2]);
            }
        }
        if block_type.is_some() || section.starts_with("$End") {
            break;
        }
    }
    assert_eq!(block_type, Some(4));
}

#[test]
fn gmsh_misspelled_reserved_name_is_refused() {
    let text = fixture_text("small_box.msh").replace("\"absorbing\"", "\"Absorbing\"");
    let err = parse_msh(text.as_bytes()).unwrap_err();
    assert!(
        matches!(err, MshError::MisspelledReserved { ref name, suggestion: "absorbing" } if name == "Absorbing")
    );
    assert!(
        err.to_string()
            .contains("physical surface 'Absorbing': did you mean 'absorbing'?"),
        "{err}"
    );
    for (name, suggestion) in [
        ("Free Surface", "free_surface"),
        ("symmetry_x", "symmetry"),
        ("sym", "symmetry"),
        ("dashpots", "absorbing"),
    ] {
        let text = fixture_text("small_box.msh").replace("\"absorbing\"", &format!("\"{name}\""));
        let err = parse_msh(text.as_bytes()).unwrap_err();
        assert!(
            matches!(err, MshError::MisspelledReserved { suggestion: s, .. } if s == suggestion),
            "{name}: {err}"
        );
    }
    // Other names are loaded footprints, as `footing` in the fixture.
    let text = fixture_text("small_box.msh").replace("\"absorbing\"", "\"sleeper_12\"");
    let read = parse_msh(text.as_bytes()).unwrap();
    assert_eq!(
        read.mesh
            .boundary
            .iter()
            .filter(|f| f.kind == FaceKind::Loaded("sleeper_12".into()))
            .count(),
        8
    );
}

#[test]
fn gmsh_unnamed_physical_group_is_refused() {
    let text = fixture_text("small_box.msh");
    let named_lines: Vec<&str> = text.lines().filter(|l| l.contains("\"upper\"")).collect();
    let [line] = named_lines[..] else {
        panic!("fixture")
    };
    let tag: i32 = line.split(' ').nth(1).unwrap().parse().unwrap();
    let text = text.replace(&format!("{line}\n"), "").replacen(
        "$PhysicalNames\n6\n",
        "$PhysicalNames\n5\n",
        1,
    );
    let err = parse_msh(text.as_bytes()).unwrap_err();
    assert!(
        matches!(err, MshError::UnnamedGroup { dim: 3, tag: t } if t == tag),
        "{err}"
    );
    assert!(
        err.to_string()
            .starts_with(&format!("physical volume {tag} has no name"))
    );
}

#[test]
fn gmsh_unknown_material_name_is_reported_by_group() {
    let read = read_msh(&fixture("small_box.msh")).unwrap();
    let materials = [RegionMaterial {
        name: "upper",
        shear_speed: 150.0,
    }];
    let err = check_mesh(&read.mesh, &CheckSpec::new(&materials))
        .into_result()
        .unwrap_err();
    assert_eq!(err.errors.len(), 1);
    assert_eq!(
        err.errors[0].message,
        "region 'lower' (4 elements) has no material: the scenario defines upper; rename the physical volume or add the material"
    );
}

#[test]
fn gmsh_inverted_element_is_named_by_its_tag() {
    // Swap the bottom and top faces of the first hexahedron: a mirror image, det J < 0.
    let text = fixture_text("small_box.msh");
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let section = lines.iter().position(|l| l == "$Elements").unwrap();
    let header = section
        + lines[section..]
            .iter()
            .position(|l| {
                l.starts_with("3 ")
                    && l.split_whitespace().count() == 4
                    && l.split(' ').nth(2) == Some("5")
            })
            .unwrap();
    let fields: Vec<&str> = lines[header + 1].split_whitespace().collect();
    let tag = fields[0].to_string();
    let swapped = [
        fields[0], fields[5], fields[6], fields[7], fields[8], fields[1], fields[2], fields[3],
        fields[4],
    ]
    .join(" ");
    lines[header + 1] = swapped;
    let read = parse_msh((lines.join("\n") + "\n").as_bytes()).unwrap();
    let materials = box_materials();
    let mut spec = CheckSpec::new(&materials);
    spec.tags = Some(&read.tags);
    let err = check_mesh(&read.mesh, &spec).into_result().unwrap_err();
    assert_eq!(err.errors.len(), 1, "{err}");
    assert!(
        err.errors[0]
            .message
            .starts_with(&format!("element {tag} at (")),
        "{err}"
    );
    assert!(err.errors[0].message.contains("is inverted"), "{err}");
}

#[test]
fn gmsh_other_versions_and_garbage_are_refused() {
    let err = parse_msh(b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n").unwrap_err();
    assert!(
        err.to_string()
            .starts_with("MSH format version 2.2: railvib reads MSH 4.1"),
        "{err}"
    );
    let err = parse_msh(b"hello").unwrap_err();
    assert!(matches!(err, MshError::Syntax { .. }), "{err}");
    // Truncated in the middle of $Nodes: a syntax error with its line, no panic.
    let text = fixture_text("small_box.msh");
    let cut = &text[..text.find("$EndNodes").unwrap() - 20];
    let err = parse_msh(cut.as_bytes()).unwrap_err();
    assert!(err.to_string().starts_with("MSH line "), "{err}");
    // And the binary file truncated anywhere: an error, never a panic.
    let binary = std::fs::read(fixture("small_box_binary.msh")).unwrap();
    for end in (0..binary.len()).step_by(97) {
        assert!(parse_msh(&binary[..end]).is_err(), "truncated at {end}");
    }
}

/// small_box.msh with one `$Elements` line replaced.
fn with_elements_line(from: &str, to: &str) -> String {
    let text = fixture_text("small_box.msh");
    let start = text.find("$Elements\n").unwrap();
    let at = start + text[start..].find(&format!("\n{from}\n")).unwrap() + 1;
    format!("{}{to}{}", &text[..at], &text[at + from.len()..])
}

#[test]
fn gmsh_element_counts_that_disagree_with_the_lines_are_named() {
    // The first block claims one element fewer: its second element is read as a header.
    let err = parse_msh(with_elements_line("2 5 3 2", "2 5 3 1").as_bytes()).unwrap_err();
    let e = err.to_string();
    assert!(
        e.starts_with("MSH line 191: element block 2 of 12 has dimension")
            && e.contains("block 1's element count does not match the element lines under it"),
        "{e}"
    );
    // The last block claims one more: the section ends inside it.
    let err = parse_msh(with_elements_line("3 4 5 2", "3 4 5 3").as_bytes()).unwrap_err();
    assert!(
        err.to_string()
            .ends_with("element block 12 of 12 declares 3 elements, but the $Elements section ends after 2 of them"),
        "{err}"
    );
    // The section header's element total must be the blocks' sum.
    let err = parse_msh(with_elements_line("12 24 1 24", "12 25 1 24").as_bytes()).unwrap_err();
    assert!(
        err.to_string()
            .ends_with("the $Elements header declares 25 elements, its blocks hold 24"),
        "{err}"
    );
}

#[test]
fn gmsh_node_findings_name_the_gmsh_tag() {
    // A non-finite coordinate is reported by the node's tag in the file, not its index.
    let text = fixture_text("small_box.msh");
    let nodes = text.find("$Nodes\n").unwrap();
    let end = text.find("$EndNodes").unwrap();
    let lines: Vec<&str> = text[nodes..end].lines().collect();
    // The first entity block: header, tags, then coordinates.
    let header: Vec<usize> = lines[2]
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let n = header[3];
    assert!(n > 0, "the first node block has nodes");
    let tag: u64 = lines[3].trim().parse().unwrap();
    let coords = lines[3 + n];
    let bad = format!("nan {}", coords.split_once(' ').unwrap().1);
    let text = text.replacen(&format!("\n{coords}\n"), &format!("\n{bad}\n"), 1);
    let read = parse_msh(text.as_bytes()).unwrap();
    let index = read.tags.nodes.iter().position(|&t| t == tag).unwrap();
    let materials = box_materials();
    let mut spec = CheckSpec::new(&materials);
    spec.tags = Some(&read.tags);
    let err = check_mesh(&read.mesh, &spec).into_result().unwrap_err();
    assert!(
        err.errors[0]
            .message
            .starts_with(&format!("node {tag} has a non-finite coordinate")),
        "node index {index}: {err}"
    );
}
