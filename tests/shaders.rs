//! Every WGSL module railvib builds (the hex8 step's passes, and the spectral passes for
//! each order N = 2..6) parses and validates with naga (no GPU needed), has its entry
//! point, and uses no atomics (the design forbids float atomics; colouring makes them
//! unnecessary); every shader file is part of one.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use railvib::soil::spectral::{MAX_ORDER, MIN_ORDER};
use railvib::solver::gpu::shaders::{Pass, SpectralPass};

/// (label, entry point, source) of every module.
fn modules() -> Vec<(String, &'static str, String)> {
    let mut out: Vec<_> = Pass::ALL
        .iter()
        .map(|p| (p.name().to_string(), p.name(), p.source()))
        .collect();
    for pass in SpectralPass::ALL {
        for order in MIN_ORDER..=MAX_ORDER {
            out.push((
                format!("{} (N = {order})", pass.name()),
                pass.name(),
                pass.source(order),
            ));
        }
    }
    out
}

fn parse(label: &str, source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{label} does not parse:\n{}", e.emit_to_string(source)))
}

#[test]
fn every_pass_parses_and_validates() {
    for (label, _, source) in modules() {
        let module = parse(&label, &source);
        // Capabilities::empty(): the passes must run on any WebGPU adapter, lavapipe included.
        Validator::new(ValidationFlags::all(), Capabilities::empty())
            .validate(&module)
            .unwrap_or_else(|e| {
                panic!("{label} does not validate:\n{}", e.emit_to_string(&source))
            });
    }
}

#[test]
fn every_pass_has_its_compute_entry_point() {
    for (label, entry, source) in modules() {
        let module = parse(&label, &source);
        let e = module
            .entry_points
            .iter()
            .find(|e| e.name == entry)
            .unwrap_or_else(|| panic!("{label} has no entry point `{entry}`"));
        assert_eq!(e.stage, naga::ShaderStage::Compute, "{label}");
        let size = e.workgroup_size[0] * e.workgroup_size[1] * e.workgroup_size[2];
        assert!((64..=256).contains(&size), "{label}: workgroup size {size}");
    }
}

#[test]
fn no_pass_uses_atomics() {
    for (label, _, source) in modules() {
        let module = parse(&label, &source);
        for (_, ty) in module.types.iter() {
            assert!(
                !matches!(ty.inner, naga::TypeInner::Atomic(_)),
                "{label} declares an atomic type"
            );
        }
    }
}

/// The spectral forces' workgroup memory fits WebGPU's default 16 KiB for every order.
#[test]
fn spectral_workgroup_memory_fits_the_default_limit() {
    for order in MIN_ORDER..=MAX_ORDER {
        let source = SpectralPass::Forces.source(order);
        let module = parse("spectral_forces", &source);
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).unwrap();
        let bytes: u32 = module
            .global_variables
            .iter()
            .filter(|(_, g)| g.space == naga::AddressSpace::WorkGroup)
            .map(|(_, g)| layouter[g.ty].size)
            .sum();
        assert!(
            bytes <= 16384,
            "N = {order}: {bytes} bytes of workgroup memory"
        );
    }
}

#[test]
fn every_shader_file_belongs_to_a_pass() {
    // A .wgsl file that no pass includes would be dead code that naga never checks.
    let sources: Vec<String> = modules().into_iter().map(|m| m.2).collect();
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
