//! What one step of the soil run costs, counted from what its passes do, for `railvib
//! bench` to set against the machine's measured limits (`machine`): f32 arithmetic (an FMA
//! counts 2) and the bytes each pass streams to and from memory. The hex8 element matrices
//! are counted once a step (a few hundred on a uniform mesh stay in cache, but a graded,
//! layered site has thousands: 14 540 in the default's near model, 33 MB); the spectral
//! shapes' geometry on a regular mesh and the receivers and PPV map (a few thousand points)
//! are not counted.

use crate::soil::element::{DOFS, MATRIX_LEN};
use crate::soil::model::SoilModel;
use crate::soil::spectral::SpectralModel;

/// An element family as the bench's rows and the run's notes name it: "hex8", or
/// "spectral N = 4" for spectral elements of `order`.
pub fn family(order: Option<usize>) -> String {
    order.map_or_else(|| "hex8".to_string(), |n| format!("spectral N = {n}"))
}

/// The work of one time step of a model: what the benchmark's GFLOP/s and GB/s are
/// counted from.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StepWork {
    /// f32 floating-point operations (an FMA counts 2).
    pub flops: f64,
    /// Bytes moved to and from memory, at least.
    pub bytes: f64,
}

impl StepWork {
    /// A hex8 step: per element K w (24 x 24 FMAs) and w = u + r (u - q), and its
    /// connectivity; each distinct element matrix; the dof arrays (`StepWork::dofs`).
    pub fn hex8(model: &SoilModel) -> Self {
        let (elements, dofs) = (model.connectivity.len() as f64, DOFS as f64);
        let matrices = model.stiffnesses.len() * std::mem::size_of::<[f32; MATRIX_LEN]>();
        StepWork {
            flops: elements * (2.0 * dofs * dofs + 3.0 * dofs),
            bytes: elements * std::mem::size_of::<[u32; 8]>() as f64 + matrices as f64,
        }
        .plus(Self::dofs(3 * model.n_nodes, mechanisms(&model.beta_form)))
    }

    /// A spectral-element step: per element the gather of w = u + r (u - q) (9 P^3 flops,
    /// P = N + 1), the six derivative sweeps (3 components x 3 directions x P^4 FMAs
    /// forward, as many transposed: 36 P^4), the stress at each point (145 flops: the
    /// gradient, sigma, the weighted F) and the connectivity (4 P^3 bytes); the dof arrays.
    pub fn spectral(model: &SpectralModel) -> Self {
        let p = model.mesh.gll.len() as f64;
        let elements = model.corners.len() as f64;
        StepWork {
            flops: elements * (36.0 * p.powi(4) + 154.0 * p.powi(3)),
            bytes: elements * 4.0 * p.powi(3),
        }
        .plus(Self::dofs(3 * model.n_points, mechanisms(&model.beta_form)))
    }

    /// The per-dof part on `dofs` dofs, 4 bytes per array streamed by each pass that
    /// touches it: the element pass clears f (1), gathers u and q (2) and scatters f (2);
    /// the update reads u, u_prev, f, a, b, c (6) and writes u_prev (1); with `mechanisms`
    /// of band-limited damping it also reads and writes each memory state (2 L) and writes
    /// q (1).
    fn dofs(dofs: usize, mechanisms: Option<usize>) -> Self {
        // Per dof: the memory's flops (the increment, then a multiply-add and an add per
        // mechanism) and arrays.
        let (memory_flops, memory_arrays) = mechanisms.map_or((0.0, 0.0), |l| {
            let l = l as f64;
            (1.0 + 3.0 * l, 1.0 + 2.0 * l)
        });
        let dofs = dofs as f64;
        StepWork {
            flops: dofs * (5.0 + memory_flops),
            bytes: dofs * 4.0 * (12.0 + memory_arrays),
        }
    }

    fn plus(self, other: StepWork) -> StepWork {
        StepWork {
            flops: self.flops + other.flops,
            bytes: self.bytes + other.bytes,
        }
    }
}

/// The band-limited damping's mechanisms per dof, if any.
fn mechanisms(form: &crate::soil::damping::StepDamping) -> Option<usize> {
    form.mechanisms.as_ref().map(|m| m.rates.len())
}
