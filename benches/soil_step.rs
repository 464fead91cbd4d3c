//! CPU backend throughput: one full time step (all five passes) on the benchmark case
//! (`solver::benchmark`) at about 100k and 1M hex8 elements, reported as element-steps per
//! second (`SOIL_BENCH_ELEMENTS=N` for one other size).
//! `cargo bench --bench soil_step -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use railvib::solver::benchmark::BenchCase;
use railvib::solver::cpu::CpuSolver;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("soil_step");
    g.sample_size(10);
    for elements in std::env::var("SOIL_BENCH_ELEMENTS")
        .map(|v| vec![v.parse().unwrap()])
        .unwrap_or(vec![100_000usize, 1_000_000])
    {
        let steps = 2_000;
        let BenchCase {
            model: m,
            loads,
            receivers,
        } = BenchCase::new(elements, steps).unwrap();
        let mut s = CpuSolver::new(&m, &loads, &receivers, steps).unwrap();
        let ne = m.connectivity.len();
        println!(
            "{ne} elements, {} nodes, {} stiffness matrices, {:.0} bytes/element",
            m.n_nodes,
            m.stiffnesses.len(),
            s.bytes_per_element()
        );
        g.throughput(Throughput::Elements(ne as u64));
        g.bench_function(format!("{}k_elements", ne / 1000), |b| {
            b.iter(|| {
                if s.steps_done() + 1 >= steps {
                    s = CpuSolver::new(&m, &loads, &receivers, steps).unwrap();
                }
                s.step()
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
