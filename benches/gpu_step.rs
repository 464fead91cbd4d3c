//! GPU element-steps per second of the soil time step (all five passes), on the first
//! hardware adapter, else the software adapter (lavapipe: correctness only, not speed).
//! `cargo bench --bench gpu_step -- --warm-up-time 1 --measurement-time 3`

use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use railvib::soil::loads::{LoadSet, TimeFunction};
use railvib::soil::material::Material;
use railvib::soil::mesh::structured::{Layer, MeshSpec, generate};
use railvib::soil::model::SoilModel;
use railvib::soil::receivers::Receiver;
use railvib::solver::gpu::{AdapterRequest, GpuDevice, GpuOptions, GpuSolver};

/// Steps per criterion iteration.
const STEPS: usize = 8;
/// Steps the uploaded run allows (load history length).
const BUDGET: usize = 200_000;

fn model(k: f64) -> SoilModel {
    let spec: MeshSpec = toml::from_str(&format!(
        "length = {}\nwidth = {k}\ndepth = {k}\nelement_size = 1.0",
        2.0 * k
    ))
    .unwrap();
    let layer = Layer::homogeneous("soil");
    let mesh = generate(&spec, &[layer], None).unwrap();
    let soil = Material::from_wave_speed("soil", 200.0, 0.3, 1900.0);
    SoilModel::assemble(&mesh, &[soil], &Default::default()).unwrap()
}

fn bench(c: &mut Criterion) {
    let device = GpuDevice::request(&AdapterRequest::Hardware)
        .or_else(|_| GpuDevice::request(&AdapterRequest::Software));
    let device = match device {
        Ok(d) => d,
        Err(e) => {
            eprintln!("\n**********\nSKIPPED gpu_step: no GPU adapter ({e})\n**********\n");
            return;
        }
    };
    let mut group = c.benchmark_group(format!("gpu_step on {}", device.adapter()));
    // About 16k elements on the software adapter, 1M on a hardware GPU.
    let sizes: &[f64] = if device.adapter().software {
        &[20.0]
    } else {
        &[20.0, 80.0]
    };
    for &k in sizes {
        let model = model(k);
        let mut loads = LoadSet::default();
        let ricker = TimeFunction::Ricker {
            f0: 20.0,
            t0: 0.06,
            amplitude: 1.0e4,
        };
        loads
            .add_point(&model, [0.0, 0.0, 0.0], [0.0, 0.0, -1.0], ricker, "load")
            .unwrap();
        loads.resample(model.dt, BUDGET);
        let receivers = vec![Receiver::on_surface(&model, "r", k / 2.0, k / 2.0).unwrap()];
        let options = GpuOptions::default();
        let mut solver =
            GpuSolver::new(&device, &model, &loads, &receivers, BUDGET, &options).unwrap();
        let elements = model.connectivity.len();
        group.throughput(Throughput::Elements((elements * STEPS) as u64));
        group.bench_function(format!("{elements} elements, element-steps"), |b| {
            b.iter_custom(|iters| {
                let steps = iters as usize * STEPS;
                assert!(solver.steps_done() + steps <= BUDGET, "raise BUDGET");
                let t = Instant::now();
                solver.advance(steps, None).unwrap();
                t.elapsed()
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots().sample_size(10).warm_up_time(Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
