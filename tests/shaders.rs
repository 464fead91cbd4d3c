//! Every WGSL pass parses and validates with naga (no GPU needed), has its entry point, and
//! uses no atomics (the design forbids float atomics; colouring makes them unnecessary).

use naga::valid::{Capabilities, ValidationFlags, Validator};
use railvib::solver::gpu::shaders::Pass;

fn parse(pass: Pass) -> naga::Module {
    let source = pass.source();
    naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| {
        panic!(
            "{}.wgsl does not parse:\n{}",
            pass.name(),
            e.emit_to_string(&source)
        )
    })
}

#[test]
fn every_pass_parses_and_validates() {
    for pass in Pass::ALL {
        let module = parse(pass);
        // Capabilities::empty(): the passes must run on any WebGPU adapter, lavapipe included.
        Validator::new(ValidationFlags::all(), Capabilities::empty())
            .validate(&module)
            .unwrap_or_else(|e| {
                panic!(
                    "{}.wgsl does not validate:\n{}",
                    pass.name(),
                    e.emit_to_string(&pass.source())
                )
            });
    }
}

#[test]
fn every_pass_has_its_compute_entry_point() {
    for pass in Pass::ALL {
        let module = parse(pass);
        let entry = module
            .entry_points
            .iter()
            .find(|e| e.name == pass.name())
            .unwrap_or_else(|| panic!("{}.wgsl has no entry point `{}`", pass.name(), pass.name()));
        assert_eq!(entry.stage, naga::ShaderStage::Compute, "{}", pass.name());
        let size = entry.workgroup_size[0] * entry.workgroup_size[1] * entry.workgroup_size[2];
        assert!(
            (64..=256).contains(&size),
            "{}: workgroup size {size}",
            pass.name()
        );
    }
}

#[test]
fn no_pass_uses_atomics() {
    for pass in Pass::ALL {
        let module = parse(pass);
        for (_, ty) in module.types.iter() {
            assert!(
                !matches!(ty.inner, naga::TypeInner::Atomic(_)),
                "{}.wgsl declares an atomic type",
                pass.name()
            );
        }
    }
}

#[test]
fn every_shader_file_belongs_to_a_pass() {
    // A .wgsl file that no pass includes would be dead code that naga never checks.
    let sources: Vec<String> = Pass::ALL.iter().map(|p| p.source()).collect();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(
                sources.iter().any(|s| s.contains(&text)),
                "{} is not part of any pass",
                path.display()
            );
        }
    }
}
