//! GPU element-steps per second of the soil time step (all five passes), on the first
//! hardware adapter, else the software adapter (lavapipe: correctness only, not speed).
//! `cargo bench --bench gpu_step -- --warm-up-time 1 --measurement-time 3`

use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use railvib::solver::benchmark::BenchCase;
use railvib::solver::gpu::{AdapterRequest, GpuDevice, GpuOptions, GpuSolver};

/// Steps per criterion iteration.
const STEPS: usize = 8;
/// Steps the uploaded run allows (load history length).
const BUDGET: usize = 200_000;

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
    let sizes: &[usize] = if device.adapter().software {
        &[16_000]
    } else {
        &[16_000, 1_024_000]
    };
    for &size in sizes {
        let BenchCase {
            model,
            loads,
            receivers,
        } = BenchCase::new(size, BUDGET).unwrap();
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
