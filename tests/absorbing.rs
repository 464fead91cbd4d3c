//! Absorbing boundaries: a receiver near the truncated boundary of a small domain against
//! the same mesh in a domain large enough that no reflection returns within the window.
//! The reflection is measured with dashpots alone and with dashpots plus absorbing layers.

use railvib::soil::loads::{LoadSet, TimeFunction};
use railvib::soil::material::Material;
use railvib::soil::mesh::structured::{Layer, MeshSpec, generate};
use railvib::soil::model::{AbsorbingLayers, ModelOptions, SoilModel};
use railvib::soil::receivers::Receiver;
use railvib::solver::cpu;

const H: f64 = 0.5;
const F0: f64 = 8.0;
/// Receiver 6 m from the source, 2 m from the edge of the 8 m region of interest.
const R: [f64; 2] = [5.0, 3.3];
const T_END: f64 = 0.40;

/// Vertical velocity at R in a quarter model of half-width `size` (uniform h, so the
/// region shared with the reference is meshed identically).
fn run(size: f64, layers: Option<AbsorbingLayers>) -> Vec<f64> {
    let spec = MeshSpec {
        half_model: true,
        x_symmetry: true,
        length: size,
        width: size,
        depth: size,
        element_size: H,
        max_element_size: None,
        grading: 1.0,
        roi_length: None,
        roi_width: None,
        roi_depth: None,
        elements_per_wavelength: 10.0,
        frequency_max: None,
    };
    let mesh = generate(&spec, &[Layer::homogeneous("soil")], None).unwrap();
    let mat = Material::from_wave_speed("soil", 100.0, 0.25, 2000.0);
    let opts = ModelOptions {
        dashpots: true,
        absorbing: layers,
        dt: Some(0.002),
        safety: 0.9,
        ..Default::default()
    };
    let model = SoilModel::assemble(&mesh, &[mat], &opts).unwrap();
    let rec = vec![Receiver::on_surface(&model, "r", R[0], R[1]).unwrap()];
    let mut loads = LoadSet::default();
    loads
        .add_point(
            &model,
            [0.0; 3],
            [0.0, 0.0, -2.5e5],
            TimeFunction::Ricker {
                f0: F0,
                t0: 1.5 / F0,
                amplitude: 1.0,
            },
            "p",
        )
        .unwrap();
    let n = (T_END / model.dt).ceil() as usize;
    loads.resample(model.dt, n);
    cpu::run(&model, &loads, &rec, n, None)
        .unwrap()
        .traces
        .component(0, 2)
}

fn errors(v: &[f64], reference: &[f64]) -> (f64, f64) {
    let peak = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let max_dev = v
        .iter()
        .zip(reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let l2 = (v
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / reference.iter().map(|b| b * b).sum::<f64>())
    .sqrt();
    (max_dev / peak, l2)
}

/// Reference: 34 m, so the earliest reflection (P, leaving at ~0.05 s) is back at the
/// receiver after 0.05 + (2*34 - 6)/173 = 0.41 s > the 0.40 s window. Small domains: the
/// 8 m region plus a margin of 6 m or 12 m (about half and one Rayleigh wavelength at f0),
/// dashpots on the outer faces, optionally absorbing layers filling the margin.
/// Bound (issue): deviation within 5 % of the reference's peak, with the 12 m margin.
#[test]
fn small_domain_matches_large_domain() {
    let reference = run(34.0, None);
    for margin in [6.0, 12.0] {
        let dashpots = errors(&run(8.0 + margin, None), &reference);
        // alpha_max = pi c_s / thickness: the scenario default.
        let layers = AbsorbingLayers {
            thickness: margin,
            alpha_max: std::f64::consts::PI * 100.0 / margin,
        };
        let both = errors(&run(8.0 + margin, Some(layers)), &reference);
        println!(
            "margin {margin} m: dashpots only: max deviation {:.2} % of peak (L2 {:.2} %); dashpots + layers (alpha_max {:.1} 1/s): {:.2} % (L2 {:.2} %)",
            100.0 * dashpots.0,
            100.0 * dashpots.1,
            layers.alpha_max,
            100.0 * both.0,
            100.0 * both.1
        );
        if margin == 12.0 {
            assert!(
                dashpots.0 <= 0.05 && both.0 <= 0.05,
                "{dashpots:?} {both:?}"
            );
        }
    }
}
