//! The discretised ground a soil run steps: the hex8 model of the built soil stage, or
//! spectral elements of `solver.spectral_order` on the same mesh (the hex8 model staying
//! the geometry that locates points and holds the surface faces). The element family is
//! chosen here, once ([`Ground::of`]); the soil runs, the fields and the command line ask
//! this type for what they need and never branch on the family.

use super::fields::{SurfaceSamples, VolumeCells};
use super::transfer::key::KeyHasher;
use crate::scenario::{BuildError, Built, SpectralBuilt};
use crate::soil::loads::{LoadSet, Placement};
use crate::solver::backend::{Backend, BackendError, Stepper};
use crate::solver::work::{StepWork, family};

/// A built soil stage on its element family.
pub enum Ground {
    /// The hex8 model itself.
    Hex8(Box<Built>),
    /// Spectral elements built on the hex8 model's mesh.
    Spectral(Box<Built>, Box<SpectralBuilt>),
}

impl Ground {
    /// `built` on the family its scenario asks for: spectral elements of
    /// `solver.spectral_order`, else hex8.
    pub fn of(built: Built) -> Result<Self, BuildError> {
        Ok(match built.resolved.solver.spectral_order {
            Some(order) => {
                let spectral = Box::new(built.spectral(order)?);
                Ground::Spectral(Box::new(built), spectral)
            }
            None => Ground::Hex8(Box::new(built)),
        })
    }

    /// The hex8 soil stage it is built on.
    pub fn built(&self) -> &Built {
        match self {
            Ground::Hex8(b) | Ground::Spectral(b, _) => b,
        }
    }

    /// The hex8 soil stage, the run done.
    pub fn into_built(self) -> Built {
        match self {
            Ground::Hex8(b) | Ground::Spectral(b, _) => *b,
        }
    }

    /// Elements it steps (hex8 or spectral).
    pub fn elements(&self) -> usize {
        match self {
            Ground::Hex8(b) => b.model.connectivity.len(),
            Ground::Spectral(_, sp) => sp.model.corners.len(),
        }
    }

    /// Its element family in the bench's words ([`family`]).
    pub fn family(&self) -> String {
        family(match self {
            Ground::Hex8(_) => None,
            Ground::Spectral(_, sp) => Some(sp.model.order()),
        })
    }

    /// The work of one of its steps, for the bench's rates.
    pub fn work(&self) -> StepWork {
        match self {
            Ground::Hex8(b) => StepWork::hex8(&b.model),
            Ground::Spectral(_, sp) => StepWork::spectral(&sp.model),
        }
    }

    /// Where loads go on it: the hex8 geometry, with the spectral basis when it is one.
    pub fn placement(&self) -> Placement<'_> {
        Placement {
            geometry: &self.built().model,
            spectral: match self {
                Ground::Hex8(_) => None,
                Ground::Spectral(_, sp) => Some(&sp.model),
            },
        }
    }

    /// Its time step (s).
    pub fn dt(&self) -> f64 {
        match self {
            Ground::Hex8(b) => b.model.dt,
            Ground::Spectral(_, sp) => sp.model.dt,
        }
    }

    /// Steps over `solver.duration`.
    pub fn n_steps(&self) -> usize {
        match self {
            Ground::Hex8(b) => b.n_steps,
            Ground::Spectral(_, sp) => sp.n_steps,
        }
    }

    /// Points carrying degrees of freedom (nodes or GLL points).
    pub fn n_points(&self) -> usize {
        match self {
            Ground::Hex8(b) => b.model.n_nodes,
            Ground::Spectral(_, sp) => sp.model.n_points,
        }
    }

    /// Where point `i` is (m).
    pub fn point(&self, i: usize) -> [f64; 3] {
        match self {
            Ground::Hex8(b) => b.model.coords[i],
            Ground::Spectral(_, sp) => sp.model.mesh.points[i],
        }
    }

    /// The scenario's `[[loads]]` on it, resampled at its step.
    pub fn loads(&self) -> &LoadSet {
        match self {
            Ground::Hex8(b) => &b.loads,
            Ground::Spectral(_, sp) => &sp.loads,
        }
    }

    /// The points of the top surface where the PPV map and the surface frames are read.
    pub fn surface_points(&self) -> &[u32] {
        match self {
            Ground::Hex8(b) => &b.model.surface_nodes,
            Ground::Spectral(_, sp) => &sp.surface.points,
        }
    }

    /// Those points on the ground and the quads between them.
    pub fn surface(&self) -> SurfaceSamples {
        match self {
            Ground::Hex8(b) => SurfaceSamples::of_model(&b.model),
            Ground::Spectral(_, sp) => SurfaceSamples::of_spectral(&sp.model, &sp.surface),
        }
    }

    /// Every point and the linear hexahedra between them, for volume frames.
    pub fn volume(&self) -> VolumeCells {
        match self {
            Ground::Hex8(b) => VolumeCells::of_model(&b.model),
            Ground::Spectral(_, sp) => VolumeCells::of_spectral(&sp.model),
        }
    }

    /// The spectral elements it runs on, in words (None on hex8, which the soil model's
    /// statistics describe).
    pub fn engine(&self) -> Option<String> {
        match self {
            Ground::Hex8(_) => None,
            Ground::Spectral(_, sp) => Some(sp.model.describe(sp.n_steps)),
        }
    }

    /// What runs, in one line: the hex8 model's elements, nodes and steps, or the spectral
    /// elements'.
    pub fn in_words(&self) -> String {
        match self {
            Ground::Hex8(b) => format!(
                "hex8: {} elements, {} nodes, {} steps of {:.4e} s",
                self.elements(),
                b.model.n_nodes,
                b.n_steps,
                b.model.dt
            ),
            Ground::Spectral(_, sp) => sp.model.describe(sp.n_steps),
        }
    }

    /// The model and its run in words: the hex8 model's statistics and step, or the
    /// spectral elements'.
    pub fn describe(&self) -> String {
        match self {
            Ground::Hex8(b) => format!(
                "{}\ndt = {:e} s (stability limit {}), {} steps",
                b.model.stats, b.model.dt, b.model.dt_limit, b.n_steps
            ),
            Ground::Spectral(_, sp) => sp.model.describe(sp.n_steps),
        }
    }

    /// The throughput of `steps` steps in `wall` seconds, in the family's unit: element
    /// steps for hex8, GLL point-steps for spectral elements (whose cost grows with the
    /// points, N^3 an element).
    pub fn throughput(&self, steps: usize, wall: f64) -> String {
        match self {
            Ground::Hex8(_) => format!(
                "{:.1} M element-steps/s",
                (self.elements() * steps) as f64 / wall / 1e6
            ),
            Ground::Spectral(_, sp) => format!(
                "{:.1} M GLL point-steps/s",
                (sp.model.n_points * steps) as f64 / wall / 1e6
            ),
        }
    }

    /// Starts a run from rest of its `n_steps` steps with `loads` (resampled at its step) on
    /// `backend`, recording the scenario's receivers and, with `map`, the PPV map at its
    /// surface points (the hex8 runs record it always: it is their surface nodes').
    pub fn stepper<'a>(
        &'a self,
        backend: &'a Backend,
        loads: &'a LoadSet,
        map: bool,
    ) -> Result<Box<dyn Stepper + 'a>, BackendError> {
        Ok(match self {
            Ground::Hex8(b) => backend.stepper(&b.model, loads, &b.receivers, b.n_steps)?,
            Ground::Spectral(_, sp) => backend.spectral_stepper(
                &sp.model,
                loads,
                &sp.receivers,
                if map { &sp.surface.points } else { &[] },
                sp.n_steps,
            )?,
        })
    }

    /// SHA-256 over everything a run of `loads` on it reads (the transfer functions' cache
    /// key): the family's arrays, then its step and steps, the loads and the receivers'
    /// weights.
    pub fn content_key(&self, loads: &LoadSet) -> String {
        let mut h = KeyHasher::new();
        let (dt, damping, n_steps, receivers): (_, _, _, Vec<(u32, &[f32])>) = match self {
            Ground::Hex8(b) => {
                let m = &b.model;
                h.put(&(m.n_nodes as u64).to_le_bytes());
                h.put(bytemuck::cast_slice(&m.coords));
                h.put(bytemuck::cast_slice(&m.connectivity));
                h.put(bytemuck::cast_slice(&m.element_stiffness));
                for k in &m.stiffnesses {
                    h.put(bytemuck::cast_slice(&k.matrix));
                    h.put(&k.beta.to_le_bytes());
                }
                for a in [&m.mass, &m.damping, &m.update_a, &m.update_b, &m.update_c] {
                    h.put(bytemuck::cast_slice(a));
                }
                let r = b.receivers.iter().map(|r| (r.element, &r.weights[..]));
                (m.dt, &m.beta_form, b.n_steps, r.collect())
            }
            Ground::Spectral(_, sp) => {
                let m = &sp.model;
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
                let r = sp.receivers.iter().map(|r| (r.element, &r.weights[..]));
                (m.dt, &m.beta_form, sp.n_steps, r.collect())
            }
        };
        h.put(&dt.to_le_bytes());
        h.put_damping(damping);
        h.put(&(n_steps as u64).to_le_bytes());
        h.put_loads(loads);
        for (element, weights) in receivers {
            h.put(&element.to_le_bytes());
            h.put(bytemuck::cast_slice(weights));
        }
        h.hex()
    }
}
