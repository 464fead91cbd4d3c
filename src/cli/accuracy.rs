//! `railvib bench --dispersion` and `--lamb`: the accuracy of the stiffness rules, by the
//! Bloch analysis of the lumped hex8 lattice and by Lamb's problem against Pekeris.

use crate::soil::element::StiffnessRule;
use crate::soil::element::dispersion::{
    DIRECTIONS, Lattice, best_point, rayleigh_ratio, wedge_directions,
};
use crate::soil::material::Material;
use crate::solver::backend::Backend;
use crate::solver::lamb;

/// Safety factor of the default step (`solver.safety`).
const SAFETY: f64 = 0.9;
/// Resolutions reported and optimised for (elements per S wavelength).
const PER_WAVELENGTH: [f64; 2] = [8.0, 10.0];

/// Prints the worst phase error of each rule (nu = 0.25) at the step it runs with and at
/// fixed Courant numbers, and the point position that minimises it.
pub fn dispersion() {
    let material = Material::from_wave_speed("soil", 100.0, 0.25, 2000.0);
    let wedge = wedge_directions(24);
    println!(
        "Bloch analysis, lumped hex8 lattice, nu = 0.25, central difference; worst |c_h/c - 1| over \
         P and both S branches (P at the S wavelength's frequency), {} directions \
         (axis, face and body diagonal, (2,1,0), (3,2,1)) and over {} directions of the wedge",
        DIRECTIONS.len(),
        wedge.len()
    );
    println!(
        "{:<20} {:>6} {:>16} {:>5} {:>10} {:>10}",
        "rule", "a", "Courant", "N", "5 dirs %", "wedge %"
    );
    for rule in StiffnessRule::ALL {
        let lattice = Lattice::new(&material, 1.0, rule);
        let own = lattice.element_courant(SAFETY);
        let courants = [
            (format!("{own:.3} (run)"), own),
            ("0.5".into(), 0.5),
            ("0.7".into(), 0.7),
            ("0.9".into(), 0.9),
            ("0 (semi-discr.)".into(), 0.0),
        ];
        for (label, c) in &courants {
            for n in PER_WAVELENGTH {
                println!(
                    "{:<20} {:>6.4} {:>16} {:>5} {:>10.3} {:>10.3}",
                    rule.name(),
                    rule.point(),
                    label,
                    n,
                    100.0 * lattice.worst_error(&DIRECTIONS, n, *c),
                    100.0 * lattice.worst_error(&wedge, n, *c)
                );
            }
        }
    }
    let gauss = Lattice::new(&material, 1.0, StiffnessRule::Gauss).element_courant(SAFETY);
    let reduced =
        Lattice::new(&material, 1.0, StiffnessRule::DispersionReduced).element_courant(SAFETY);
    println!(
        "steps per simulated second, dispersion-reduced / gauss (element-bound step at safety {SAFETY}): {:.4}",
        gauss / reduced
    );
    println!(
        "\nsurface (Rayleigh) wave, c_R = {:.4} c_s, phase error % at azimuths 0, 20, 45 deg:",
        rayleigh_ratio(&material)
    );
    for rule in StiffnessRule::ALL {
        let lattice = Lattice::new(&material, 1.0, rule);
        let c = lattice.element_courant(SAFETY);
        for n in PER_WAVELENGTH {
            let e = [0.0f64, 20.0, 45.0].map(|phi| {
                let p = phi.to_radians();
                lattice
                    .rayleigh_error([p.cos(), p.sin()], n, c)
                    .map_or(f64::NAN, |e| 100.0 * e)
            });
            println!("  {:<20} Courant {c:.3} N {n:>4}: {:.3?}", rule.name(), e);
        }
    }
    println!(
        "\nsmallest a in [0.58, 0.95] (step 0.005) reaching the least worst bulk-wave error for N = {PER_WAVELENGTH:?} over the wedge:"
    );
    let range = (0.58, 0.95);
    let (a, worst) = best_point(
        &material,
        &wedge,
        &PER_WAVELENGTH,
        |l| l.element_courant(SAFETY),
        range,
        0.005,
    );
    println!(
        "  at each a's own step (safety {SAFETY}): a = {a:.3}, worst {:.3} %",
        100.0 * worst
    );
    for c in [0.5, 0.6, 0.7, 0.8, 0.9] {
        let (a, worst) = best_point(&material, &wedge, &PER_WAVELENGTH, |_| c, range, 0.005);
        println!("  at Courant {c}: a = {a:.3}, worst {:.3} %", 100.0 * worst);
    }
}

/// The header of the Lamb tables.
fn lamb_header() {
    println!(
        "Lamb's problem vs Pekeris (f0 = 8 Hz, shortest S wavelength {} m), worst normalised L2 \
         error of v_z at {:?} m; the CPU on {} threads (Mpt-st/s per core), a GPU in all",
        lamb::SHORTEST_WAVELENGTH,
        lamb::DISTANCES,
        rayon::current_num_threads()
    );
    println!(
        "{:<20} {:>6} {:>6} {:>9} {:>9} {:>6} {:>9} {:>9} {:>9} {:>10} {:>28}  backend",
        "family",
        "h m",
        "N",
        "elements",
        "points",
        "steps",
        "worst %",
        "setup s",
        "loop s",
        "Mpt-st/s",
        "errors % at 4, 6, 8 m"
    );
}

/// One row of the Lamb tables: point-steps per second (per core on the CPU) beside the
/// errors.
fn lamb_row(family: &str, r: &lamb::LambRun, backend: &Backend) {
    let cores = match backend {
        Backend::Cpu => rayon::current_num_threads(),
        Backend::Gpu(_) => 1,
    };
    let rate = (r.points * r.steps) as f64 / r.seconds / cores as f64;
    println!(
        "{:<20} {:>6.3} {:>6.1} {:>9} {:>9} {:>6} {:>9.3} {:>9.2} {:>9.2} {:>10.2} {:>28}  {}",
        family,
        r.h,
        lamb::SHORTEST_WAVELENGTH / r.h,
        r.elements,
        r.points,
        r.steps,
        100.0 * r.worst(),
        r.setup_seconds,
        r.seconds,
        rate / 1e6,
        format!("{:.3?}", r.errors.map(|e| 100.0 * e)),
        backend.record()
    );
}

/// Runs Lamb's problem at each element size with each rule and prints the table.
pub fn lamb_table(sizes: &[f64]) -> anyhow::Result<()> {
    lamb_header();
    for &h in sizes {
        for rule in StiffnessRule::ALL {
            let r = lamb::run(h, rule).map_err(|e| anyhow::anyhow!(e))?;
            lamb_row(rule.name(), &r, &Backend::Cpu);
        }
    }
    Ok(())
}

/// Runs Lamb's problem on spectral elements of each order at each element size on each
/// backend and prints the table (N in the table is elements, not points, per shortest S
/// wavelength).
pub fn lamb_spectral_table(
    sizes: &[f64],
    orders: &[usize],
    margin: Option<f64>,
    backends: &[Backend],
) -> anyhow::Result<()> {
    let margin = margin.unwrap_or(lamb::MARGIN);
    lamb_header();
    println!("margin between the region of interest and the dashpots: {margin} m");
    for &h in sizes {
        for &order in orders {
            for backend in backends {
                let r = lamb::run_spectral_with_margin(h, order, margin, backend)
                    .map_err(|e| anyhow::anyhow!(e))?;
                lamb_row(&format!("spectral N = {order}"), &r, backend);
            }
        }
    }
    Ok(())
}
