mod gpu_support;
use railvib::soil::loads::{LoadSet, TimeFunction};
use railvib::soil::material::Material;
use railvib::soil::mesh::{BoundaryFace, FaceKind, Mesh};
use railvib::soil::model::{ModelOptions, SoilModel};
use railvib::soil::receivers::Receiver;
use railvib::solver::cpu;
use railvib::solver::gpu::{self, GpuOptions};

fn boxmesh(nx: usize, ny: usize, nz: usize, h: f64) -> Mesh {
    let id = |i: usize, j: usize, k: usize| (i + (nx + 1) * (j + (ny + 1) * k)) as u32;
    let mut m = Mesh::default();
    for k in 0..=nz { for j in 0..=ny { for i in 0..=nx {
        m.nodes.push([i as f64 * h, j as f64 * h, (k as f64 - nz as f64) * h]);
    }}}
    m.regions = vec!["soil".into()];
    for k in 0..nz { for j in 0..ny { for i in 0..nx {
        let e = m.elements.len() as u32;
        m.elements.push([id(i,j,k),id(i+1,j,k),id(i+1,j+1,k),id(i,j+1,k),id(i,j,k+1),id(i+1,j,k+1),id(i+1,j+1,k+1),id(i,j+1,k+1)]);
        m.element_region.push(0);
        let mut tag = |face: u8, kind: FaceKind| m.boundary.push(BoundaryFace { element: e, face, kind });
        if i == 0 { tag(0, FaceKind::Absorbing) }
        if i == nx - 1 { tag(1, FaceKind::Absorbing) }
        if j == 0 { tag(2, FaceKind::Symmetry) }
        if j == ny - 1 { tag(3, FaceKind::Absorbing) }
        if k == 0 { tag(4, FaceKind::Absorbing) }
        if k == nz - 1 { tag(5, FaceKind::FreeSurface) }
    }}}
    m
}

#[test]
fn smoke() {
    let Some(dev) = gpu_support::software_device("smoke") else { return };
    let mesh = boxmesh(12, 6, 6, 1.0);
    let mut mat = Material::from_wave_speed("soil", 200.0, 0.25, 1800.0);
    mat.beta = 1e-4;
    let model = SoilModel::assemble(&mesh, &[mat], &ModelOptions::default()).unwrap();
    let mut loads = LoadSet::default();
    loads.add_point(&model, [6.0, 0.0, 0.0], [0.0, 0.0, -1.0], TimeFunction::Ricker { f0: 20.0, t0: 0.06, amplitude: 1e4 }, "p").unwrap();
    let n = 300;
    loads.resample(model.dt, n);
    let recs = vec![Receiver::on_surface(&model, "r1", 9.3, 1.2).unwrap()];
    let c = cpu::run(&model, &loads, &recs, n, None).unwrap();
    let g = gpu::run(&dev, &model, &loads, &recs, n, &GpuOptions { chunk_steps: 64, max_binding_bytes: Some(4096) }, None).unwrap();
    let peak = c.traces.data.iter().flatten().fold(0f32, |a, b| a.max(b.abs()));
    let err = c.traces.data.iter().flatten().zip(g.traces.data.iter().flatten()).fold(0f32, |a, (x, y)| a.max((x - y).abs()));
    eprintln!("peak {peak} err {err} batches");
    let pp = c.ppv.ppv.iter().fold(0f32, |a, b| a.max(*b));
    let pe = c.ppv.ppv.iter().zip(&g.ppv.ppv).fold(0f32, |a, (x, y)| a.max((x - y).abs()));
    eprintln!("ppv peak {pp} err {pe}");
    assert!(err < 1e-4 * peak);
}
