//! The impulse run on spectral elements (`solver.spectral_order`): the quarter model's hex8
//! mesh (the same `Built` that describes it) as spectral elements of order N, the impulse
//! footprint integrated against the GLL points' Lagrange basis on the surface faces it
//! covers, and the plan's points interpolated inside the elements that hold them. The
//! responses are the hex8 run's kind, so the convolution, the receptance and the foundation
//! fit take them unchanged.

use super::impulse::KeyHasher;
use crate::scenario::{BuildError, Built};
use crate::soil::face::{face_coords, face_to_reference};
use crate::soil::loads::{Footprint, LoadError, LoadSet, TimeFunction, covered_points};
use crate::soil::spectral::SpectralModel;
use crate::solver::Traces;
use crate::solver::backend::{Backend, BackendError};
use crate::solver::spectral::{self, SpectralReceiver};
use indicatif::ProgressBar;

/// A spectral impulse model, ready to run.
pub struct SpectralImpulse {
    pub model: SpectralModel,
    pub loads: LoadSet,
    pub receivers: Vec<SpectralReceiver>,
    pub n_steps: usize,
}

impl SpectralImpulse {
    /// The impulse of `amplitude` (N, over the first step, downwards) on footprint `fp` of
    /// the quarter model `built` for `duration` seconds, on spectral elements of `order`.
    pub fn build(
        built: &Built,
        order: usize,
        fp: Footprint,
        amplitude: f64,
        duration: f64,
    ) -> Result<Self, BuildError> {
        let model = built.resolved.build_spectral(order)?;
        let hex8 = &built.model;
        // The footprint's traction against the Lagrange basis: P x P Gauss points on the
        // covered part of each face integrate it exactly for straight-sided faces.
        let mut weight = vec![0.0f64; model.n_points];
        for sf in &hex8.surface_faces {
            let xf = face_coords(&hex8.element_coords(sf.element as usize), sf.face as usize);
            let e = hex8.mesh_element[sf.element as usize] as usize;
            let points = model.mesh.element(e);
            for q in covered_points(&xf, &fp, order + 1) {
                let r = face_to_reference(sf.face as usize, q.st[0], q.st[1]);
                for (w, &p) in model.mesh.gll.tensor_weights(r).iter().zip(points) {
                    weight[p as usize] += q.area * w;
                }
            }
        }
        let weights: Vec<(u32, f64)> = weight
            .iter()
            .enumerate()
            .filter(|(_, w)| **w != 0.0)
            .map(|(p, &w)| (p as u32, w))
            .collect();
        let n_steps = (duration / model.dt).ceil() as usize;
        let mut loads = LoadSet::default();
        let impulse = TimeFunction::Table {
            time: vec![0.0, model.dt],
            value: vec![amplitude, 0.0],
        };
        loads
            .add_resultant(model.n_points, weights, [0.0, 0.0, -1.0], impulse)
            .ok_or(LoadError::FootprintOutside {
                field: "the impulse footprint".into(),
                x: fp.x,
                y: fp.y,
            })?;
        loads.resample(model.dt, n_steps);
        let receivers = built
            .receivers
            .iter()
            .map(|r| {
                let e = hex8.mesh_element[r.element as usize] as usize;
                SpectralReceiver::in_element(&model, &r.name, e, r.position)
                    .ok_or_else(|| BuildError::SpectralReceiver(r.name.clone()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(SpectralImpulse {
            model,
            loads,
            receivers,
            n_steps,
        })
    }

    /// Runs it on `backend`.
    pub fn run(&self, backend: &Backend, pb: Option<&ProgressBar>) -> Result<Traces, BackendError> {
        spectral::run_on(
            backend,
            &self.model,
            &self.loads,
            &self.receivers,
            self.n_steps,
            pb,
        )
    }

    /// SHA-256 over everything the run reads.
    pub fn content_key(&self) -> String {
        let m = &self.model;
        let mut h = KeyHasher::new();
        h.put(b"spectral");
        h.put(&(m.order() as u64).to_le_bytes());
        h.put(bytemuck::cast_slice(&m.mesh.points));
        h.put(bytemuck::cast_slice(&m.mesh.conn));
        h.put(bytemuck::cast_slice(&m.element_shape));
        for s in &m.shapes {
            h.put(bytemuck::cast_slice(&s.geometry));
            h.put(bytemuck::cast_slice(&[s.lambda, s.mu, s.beta]));
        }
        for a in [&m.mass, &m.damping, &m.boundary_stiffness] {
            h.put(bytemuck::cast_slice(a));
        }
        for a in [&m.update_a, &m.update_b, &m.update_c] {
            h.put(bytemuck::cast_slice(a));
        }
        h.put(&m.dt.to_le_bytes());
        h.put(&(self.n_steps as u64).to_le_bytes());
        h.put_loads(&self.loads);
        for r in &self.receivers {
            h.put(&r.element.to_le_bytes());
            h.put(bytemuck::cast_slice(&r.weights));
        }
        h.hex()
    }
}
