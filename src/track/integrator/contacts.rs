//! The wheel/rail contacts of a step: each wheel's contact point on the rail, the local
//! response of the effective matrix to a contact force, and the Gauss-Seidel solve of the
//! step's contact forces (with the tensionless ballast in the same loop), then each wheel's
//! energy account.

use super::{History, Simulation};
use crate::track::TrackError;
use crate::track::ballast::Tensionless;
use crate::track::band::Cholesky;
use crate::track::track::{RailPoint, Triplets};

/// A contact force vector b: +1 on the wheel, -N on the rail dofs under it; the compression
/// is delta = -b.u + profile.
#[derive(Debug, Clone, Copy)]
pub(super) struct ContactPoint {
    pub(super) wheel: usize,
    pub(super) rail: RailPoint,
}

impl ContactPoint {
    pub(super) fn compression(&self, u: &[f64], profile: f64) -> f64 {
        let w: f64 = (0..4)
            .map(|i| self.rail.shape[i] * u[self.rail.dofs[i]])
            .sum();
        w - u[self.wheel] + profile
    }

    pub(super) fn add_force(&self, f: f64, r: &mut [f64]) {
        r[self.wheel] += f;
        for i in 0..4 {
            r[self.rail.dofs[i]] -= f * self.rail.shape[i];
        }
    }

    pub(super) fn add_stiffness(&self, k: f64, t: &mut Triplets) {
        let mut terms = vec![(self.wheel, 1.0)];
        terms.extend((0..4).map(|i| (self.rail.dofs[i], -self.rail.shape[i])));
        for &(a, ca) in &terms {
            for &(b, cb) in &terms {
                t.push((a, b, k * ca * cb));
            }
        }
    }
}

/// Largest number of contact correction solves per step.
const MAX_ITERATIONS: usize = 25;

impl Simulation<'_> {
    pub(super) fn contact_points(&self, t: f64, bays: usize) -> Vec<(ContactPoint, f64)> {
        let off = self.track.dofs;
        (0..self.vehicle.wheels.len())
            .map(|j| {
                let x = self.wheel_x(j, t);
                let point = ContactPoint {
                    wheel: off + self.vehicle.wheels[j].dof,
                    rail: self.locate(x, bays),
                };
                (point, self.profile.seen(j, x))
            })
            .collect()
    }

    /// Gravity on the vehicle plus the moving loads at time t.
    /// The step's wheel/rail contact forces by Gauss-Seidel over the wheels (with the
    /// tensionless ballast in the same loop): `u1` goes from the predictor without contact
    /// forces to the step's displacement. Returns the iterations taken.
    pub(super) fn solve_contacts(
        &self,
        t: f64,
        contacts: &mut StepContacts,
        u1: &mut [f64],
        local: &LocalResponse,
        mut tensionless: Option<&mut Tensionless>,
        factor: &Cholesky,
    ) -> Result<usize, TrackError> {
        let StepContacts {
            points,
            comp,
            free,
            applied,
        } = contacts;
        let nw = points.len();
        let weight_scale = (0.5 * self.vehicle.weight / nw.max(1) as f64).max(1.0);
        let mut iterations = 0;
        loop {
            iterations += 1;
            for j in 0..nw {
                let f = self.hertz.solve(free[j], comp[j]);
                local.add(j, &points[j].0, f - applied[j], u1);
                applied[j] = f;
            }
            // Converged when a sweep moves no sleeper's correction force by more than the
            // contacts' tolerance.
            let ballast_change = match tensionless.as_deref_mut() {
                Some(b) => b.sweep(u1, factor),
                None => 0.0,
            };
            let mut worst: f64 = 0.0;
            for j in 0..nw {
                let delta = points[j].0.compression(u1, points[j].1);
                worst = worst.max((applied[j] - self.hertz.force(delta)).abs());
                free[j] = delta + comp[j] * applied[j];
            }
            if !(worst.is_finite() && ballast_change.is_finite()) {
                return Err(TrackError::Unstable { time: t });
            }
            if worst <= 1e-7 * weight_scale && ballast_change <= 1e-7 * weight_scale {
                return Ok(iterations);
            }
            if iterations >= MAX_ITERATIONS {
                return Err(TrackError::NoConvergence {
                    time: t,
                    what: format!(
                        "wheel/rail contact (force residual {worst:.3e} N, tensionless ballast change {ballast_change:.3e} N); reduce track.time_step"
                    ),
                });
            }
        }
    }

    /// Closes the step's contacts at the corrected `u`: each wheel's Hertz energy against
    /// the trapezoidal work, its extreme forces and its time out of contact (steps of `dt`).
    pub(super) fn account_wheels(
        &self,
        h: &mut History,
        wheels: &mut WheelAccount,
        contacts: &StepContacts,
        u: &[f64],
        dt: f64,
    ) {
        for (j, &(pt, p)) in contacts.points.iter().enumerate() {
            let delta = pt.compression(u, p);
            let (f0, f1) = (wheels.forces[j], contacts.applied[j]);
            let stored = 0.4
                * self.hertz.constant
                * (delta.max(0.0).powf(2.5) - wheels.compressions[j].max(0.0).powf(2.5));
            let trapezoid = 0.5 * (f0 + f1) * (delta - wheels.compressions[j]);
            wheels.energy_error += (stored - trapezoid).abs();
            wheels.energy_flow += trapezoid.abs();
            wheels.compressions[j] = delta;
            wheels.forces[j] = f1;
            h.contact_max[j] = h.contact_max[j].max(f1);
            h.contact_min[j] = h.contact_min[j].min(f1);
            if f1 == 0.0 {
                h.lost_time[j] += dt;
            }
        }
    }
}

/// One step's contacts, per wheel: its rail point and profile, its compliance (the local
/// response's), its compression without its own force, and the force applied.
pub(super) struct StepContacts {
    points: Vec<(ContactPoint, f64)>,
    comp: Vec<f64>,
    free: Vec<f64>,
    applied: Vec<f64>,
}

impl StepContacts {
    /// The contacts at `points` on the predictor `u1`, no contact force applied yet.
    pub(super) fn new(points: Vec<(ContactPoint, f64)>, local: &LocalResponse, u1: &[f64]) -> Self {
        let comp = points
            .iter()
            .enumerate()
            .map(|(j, (pt, _))| local.compliance(j, pt))
            .collect();
        let free = points
            .iter()
            .map(|&(pt, p)| pt.compression(u1, p))
            .collect();
        let applied = vec![0.0; points.len()];
        Self {
            points,
            comp,
            free,
            applied,
        }
    }
}

/// Each wheel's contact force and compression at the last step, and the Hertz energy the
/// trapezoidal rule missed (`energy_error`) against the contact work (`energy_flow`).
pub(super) struct WheelAccount {
    pub(super) forces: Vec<f64>,
    pub(super) compressions: Vec<f64>,
    pub(super) energy_error: f64,
    pub(super) energy_flow: f64,
}

/// Response of K_eff^-1 to a unit contact force, kept where it matters: the effective matrix
/// is dominated by 4 M / dt^2, so a rail point load moves the rail over a few decimetres only
/// (decay length (EI dt^2 / 4 m)^(1/4), about 9 cm at dt = 5e-5 s). Each rail dof of one bay
/// in mid-track gets its column of K_eff^-1 down to 1e-14 of its peak; the track is periodic
/// bay by bay away from its ends, so the column of any element is a shifted copy. A wheel's
/// column lives in the vehicle block (cars are not coupled to each other).
pub(super) struct LocalResponse {
    /// Per element position within a bay, per element dof: (first dof, values).
    rail: Vec<[(usize, Vec<f64>); 4]>,
    /// Per wheel: its column over the vehicle dofs.
    wheel: Vec<Vec<f64>>,
    wheel_dof: Vec<usize>,
    mid: usize,
    per_bay: usize,
    bay_dofs: usize,
    vehicle_from: usize,
}

impl LocalResponse {
    pub(super) fn new(p: &Simulation, factor: &Cholesky) -> Self {
        let n = p.n();
        let off = p.track.dofs;
        let mut x = vec![0.0; n];
        let unit = |dof: usize, x: &mut Vec<f64>| {
            x.fill(0.0);
            x[dof] = 1.0;
            factor.solve(x);
        };
        let wheel_dof: Vec<usize> = p.vehicle.wheels.iter().map(|w| off + w.dof).collect();
        let wheel = wheel_dof
            .iter()
            .map(|&d| {
                unit(d, &mut x);
                x[off..].to_vec()
            })
            .collect();
        let per_bay = p.track.per_bay;
        let mid = (p.track.elements / (2 * per_bay)) * per_bay;
        let rail = (0..per_bay)
            .map(|t| {
                let e = mid + t;
                let (r0, r1) = (p.track.rail[e], p.track.rail[e + 1]);
                [r0, r0 + 1, r1, r1 + 1].map(|d| {
                    unit(d, &mut x);
                    let track = &x[..off];
                    let peak = track.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                    let keep = |v: &f64| v.abs() > 1e-14 * peak;
                    let lo = track.iter().position(keep).unwrap_or(d);
                    let hi = track.iter().rposition(keep).unwrap_or(d);
                    (lo, track[lo..=hi].to_vec())
                })
            })
            .collect();
        Self {
            rail,
            wheel,
            wheel_dof,
            mid,
            per_bay,
            bay_dofs: p.track.bay_dofs(),
            vehicle_from: off,
        }
    }

    /// Dof shift from the reference bay to the bay of `element`, and the element's type.
    pub(super) fn shift(&self, element: usize) -> (isize, usize) {
        let t = element % self.per_bay;
        let bays = (element as isize - (self.mid + t) as isize) / self.per_bay as isize;
        (bays * self.bay_dofs as isize, t)
    }

    /// Compliance b^T K_eff^-1 b of contact `j` at `pt`.
    pub(super) fn compliance(&self, j: usize, pt: &ContactPoint) -> f64 {
        let (shift, t) = self.shift(pt.rail.element);
        let mut c = self.wheel[j][self.wheel_dof[j] - self.vehicle_from];
        for (k, (start, col)) in self.rail[t].iter().enumerate() {
            for i in 0..4 {
                let at = pt.rail.dofs[i] as isize - shift - *start as isize;
                if at >= 0 && (at as usize) < col.len() {
                    c += pt.rail.shape[i] * pt.rail.shape[k] * col[at as usize];
                }
            }
        }
        c
    }

    /// u += force * K_eff^-1 b_j: the response to contact force `force` of wheel `j` at `pt`.
    pub(super) fn add(&self, j: usize, pt: &ContactPoint, force: f64, u: &mut [f64]) {
        for (ui, g) in u[self.vehicle_from..].iter_mut().zip(&self.wheel[j]) {
            *ui += force * g;
        }
        let (shift, t) = self.shift(pt.rail.element);
        for (k, (start, col)) in self.rail[t].iter().enumerate() {
            let coef = -force * pt.rail.shape[k];
            let from = (*start as isize + shift).max(0) as usize;
            let skip = from as isize - (*start as isize + shift);
            let end = (from + col.len() - skip as usize).min(self.vehicle_from);
            for (ui, g) in u[from..end].iter_mut().zip(&col[skip as usize..]) {
                *ui += coef * g;
            }
        }
    }
}
