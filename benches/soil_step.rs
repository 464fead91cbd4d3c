//! CPU backend throughput: one full time step (all five passes) on uniform structured
//! meshes of about 100k and 1M hex8 elements, reported as element-steps per second.
//! `cargo bench --bench soil_step -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use railvib::soil::loads::{LoadSet, TimeFunction};
use railvib::soil::material::Material;
use railvib::soil::mesh::structured::{Layer, MeshSpec, generate};
use railvib::soil::model::{ModelOptions, SoilModel};
use railvib::soil::receivers::Receiver;
use railvib::solver::cpu::CpuSolver;

fn model(n: usize) -> SoilModel {
    let h = 0.5;
    let spec = MeshSpec {
        half_model: true,
        x_symmetry: false,
        length: n as f64 * h,
        width: n as f64 * h,
        depth: n as f64 * h,
        element_size: h,
        max_element_size: None,
        grading: 1.0,
        roi_length: None,
        roi_width: None,
        roi_depth: None,
        elements_per_wavelength: 10.0,
        frequency_max: None,
    };
    let mesh = generate(&spec, &[Layer::homogeneous("soil")], None).unwrap();
    let mat = Material {
        beta: 4e-4,
        ..Material::from_wave_speed("soil", 171.0, 0.3, 1600.0)
    };
    SoilModel::assemble(&mesh, &[mat], &ModelOptions::default()).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("soil_step");
    g.sample_size(10);
    for n in std::env::var("SOIL_BENCH_N")
        .map(|v| vec![v.parse().unwrap()])
        .unwrap_or(vec![46usize, 100])
    {
        let m = model(n);
        let steps = 2_000;
        let mut loads = LoadSet::default();
        loads
            .add_point(
                &m,
                [0.0, 0.0, 0.0],
                [0.0, 0.0, -1e5],
                TimeFunction::Ricker {
                    f0: 20.0,
                    t0: 0.06,
                    amplitude: 1.0,
                },
                "p",
            )
            .unwrap();
        loads.resample(m.dt, steps);
        let receivers = vec![Receiver::on_surface(&m, "r", 3.3, 2.1).unwrap()];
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
