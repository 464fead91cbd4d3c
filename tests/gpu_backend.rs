//! Backend and adapter selection: `auto` never takes the software adapter, a named adapter
//! that is missing is an error naming it, `gpu` without a hardware GPU explains the choice.

use railvib::solver::backend::{Backend, BackendKind, BackendSelection};
use railvib::solver::gpu::list_adapters;

fn selection(backend: BackendKind, adapter: Option<&str>) -> BackendSelection {
    BackendSelection {
        backend,
        adapter: adapter.map(String::from),
    }
}

#[test]
fn auto_takes_hardware_or_the_cpu_never_the_software_adapter() {
    let hardware = list_adapters().iter().any(|a| !a.software);
    match selection(BackendKind::Auto, None).resolve().unwrap() {
        Backend::Cpu => assert!(
            !hardware,
            "auto chose the CPU although a hardware GPU exists"
        ),
        Backend::Gpu(device) => assert!(!device.adapter().software && hardware),
    }
}

#[test]
fn cpu_is_always_available() {
    assert!(matches!(
        selection(BackendKind::Cpu, None).resolve().unwrap(),
        Backend::Cpu
    ));
}

#[test]
fn a_missing_named_adapter_is_an_error_that_names_it() {
    for kind in [BackendKind::Auto, BackendKind::Gpu] {
        let err = selection(kind, Some("no-such-adapter-42"))
            .resolve()
            .err()
            .expect("must fail");
        let msg = err.to_string();
        if list_adapters().is_empty() {
            assert!(
                msg.contains("apt-get install mesa-vulkan-drivers libvulkan1"),
                "{msg}"
            );
        } else {
            assert!(
                msg.contains("no-such-adapter-42") && msg.contains("wgpu found"),
                "{msg}"
            );
        }
    }
}

#[test]
fn gpu_without_hardware_says_how_to_proceed() {
    let adapters = list_adapters();
    if adapters.iter().any(|a| !a.software) {
        eprintln!(
            "SKIPPED gpu_without_hardware_says_how_to_proceed: this machine has a hardware GPU"
        );
        return;
    }
    let msg = selection(BackendKind::Gpu, None)
        .resolve()
        .err()
        .expect("must fail")
        .to_string();
    if adapters.is_empty() {
        assert!(
            msg.contains("apt-get install mesa-vulkan-drivers libvulkan1"),
            "{msg}"
        );
    } else {
        assert!(
            msg.contains("--adapter") && msg.contains(&adapters[0].name),
            "{msg}"
        );
    }
}

#[test]
fn the_software_adapter_is_used_when_named() {
    let Some(software) = list_adapters().into_iter().find(|a| a.software) else {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!(
                "CI=true and no software GPU adapter (apt-get install mesa-vulkan-drivers libvulkan1)"
            );
        }
        eprintln!(
            "\n**********\nSKIPPED the_software_adapter_is_used_when_named: no software adapter\n**********\n"
        );
        return;
    };
    let word = software
        .name
        .split_whitespace()
        .next()
        .unwrap()
        .to_uppercase();
    match selection(BackendKind::Gpu, Some(&word)).resolve().unwrap() {
        Backend::Gpu(device) => assert_eq!(device.adapter().name, software.name),
        Backend::Cpu => panic!("--backend gpu --adapter {word} gave the CPU"),
    }
}
