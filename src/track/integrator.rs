//! Implicit time integration of the coupled vehicle/track system.
//!
//! Newmark average acceleration (beta = 1/4, gamma = 1/2: unconditionally stable, no
//! numerical damping). The linear part (track, vehicle, suspensions) has a constant effective
//! matrix K + 2/dt C + 4/dt^2 M, factorised once in its skyline (the dofs run along the
//! track, so it is a narrow band; the static equilibrium, whose contact springs tie each
//! wheel to the rail anywhere, takes faer's general sparse Cholesky); the Hertz
//! contacts enter as external forces on the wheel and, through the beam shape functions of the
//! element under the wheel, on the rail, so the matrix pattern never changes as wheels move.
//! Each step solves once for the free response (no contact forces), then finds the contact
//! forces by Newton on the Hertz equations with each contact's own compliance b^T K_eff^-1 b
//! as Jacobian, adding their response from precomputed local columns of K_eff^-1 (see
//! `LocalResponse`), until every force matches the Hertz law of its final compression to
//! 1e-7 of the static wheel load. No NaN is written: non-finite values stop the run.

use super::TrackError;
use super::ballast::{self, LiftOff, Tensionless};
use super::config::BallastLaw;
use super::contact::Hertz;
use super::defects::SeenProfile;
use super::factor::Factor;
use super::track::{RailPoint, Track, Triplets};
use super::vehicle::Vehicle;
use crate::observe::Progress;
use contacts::{StepContacts, WheelAccount};
pub(super) use steps::fine_spans;
use steps::{Inside, Rates, predictor};

mod contacts;
mod steps;

/// Newmark corrector (average acceleration, step `dt`): the step's velocity and
/// acceleration from its displacement `u1`, and `u1` as the new displacement.
fn newmark_corrector(dt: f64, [u, v, a]: [&mut Vec<f64>; 3], u1: &[f64]) {
    let (a0, a1) = (4.0 / (dt * dt), 2.0 / dt);
    for (((ui, vi), ai), u1i) in u.iter_mut().zip(v.iter_mut()).zip(a.iter_mut()).zip(u1) {
        let an = a0 * (u1i - *ui) - 2.0 * a1 * *vi - *ai;
        *vi += 0.5 * dt * (*ai + an);
        *ai = an;
        *ui = *u1i;
    }
}

/// Compressed sparse rows over the union pattern of two matrices (M and C, or K alone), so
/// the Newmark right-hand side M x + C y is one pass.
#[derive(Debug, Clone)]
struct Csr {
    start: Vec<usize>,
    col: Vec<usize>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Csr {
    fn new(n: usize, a: Triplets, b: Triplets) -> Self {
        let mut t: Vec<(usize, usize, f64, f64)> =
            a.into_iter().map(|(r, c, v)| (r, c, v, 0.0)).collect();
        t.extend(b.into_iter().map(|(r, c, v)| (r, c, 0.0, v)));
        t.sort_by_key(|&(r, c, _, _)| (r, c));
        let mut m = Self {
            start: vec![0; n + 1],
            col: Vec::new(),
            a: Vec::new(),
            b: Vec::new(),
        };
        let mut last = None;
        for (r, c, va, vb) in t {
            if last == Some((r, c)) {
                *m.a.last_mut().unwrap() += va;
                *m.b.last_mut().unwrap() += vb;
            } else {
                m.col.push(c);
                m.a.push(va);
                m.b.push(vb);
                last = Some((r, c));
            }
            m.start[r + 1] = m.col.len();
        }
        for r in 0..n {
            m.start[r + 1] = m.start[r + 1].max(m.start[r]);
        }
        m
    }

    /// y += A x + B z
    fn mul_add(&self, x: &[f64], z: &[f64], y: &mut [f64]) {
        for (yr, w) in y.iter_mut().zip(self.start.windows(2)) {
            let (cols, a, b) = (
                &self.col[w[0]..w[1]],
                &self.a[w[0]..w[1]],
                &self.b[w[0]..w[1]],
            );
            let mut s = 0.0;
            for ((&c, va), vb) in cols.iter().zip(a).zip(b) {
                s += va * x[c] + vb * z[c];
            }
            *yr += s;
        }
    }
}

/// What the integrator simulates: the train (or none), constant moving loads, and the run
/// (for the stage, the train's passage over the track).
pub struct Simulation<'a> {
    /// Track mesh.
    pub track: &'a Track,
    /// Half-train on the modelled rail (may have no cars).
    pub vehicle: &'a Vehicle,
    /// Seen profiles.
    pub profile: &'a SeenProfile,
    /// Hertz law.
    pub hertz: Hertz,
    /// Speed in m/s (>= 0).
    pub speed: f64,
    /// x of the first axle at t = 0.
    pub first_axle: f64,
    /// Constant downward forces on the rail (N) moving with the train: x at t = 0.
    pub loads: Vec<(f64, f64)>,
    /// Time step and number of steps.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
    /// Record every `stride` steps.
    pub stride: usize,
    /// Sleepers whose ballast forces are recorded, numbered from the first sleeper of the
    /// track at t = 0 (with a moving window, also sleepers beyond it).
    pub sleepers: Vec<usize>,
    /// Moving track window: whenever the first axle comes within this distance (m) of the
    /// track model's front end, the model moves one sleeper bay forward (the track is
    /// periodic bay by bay, so the matrices stay as they are: the state shifts by one bay,
    /// the rear bay is dropped and an undisturbed one enters at the front). `None`: the
    /// track stays where it is. Linear ballast only (the tensionless one keeps its sleepers'
    /// contact states, which the window does not carry).
    pub window: Option<f64>,
    /// Coarse steps of this many steps `dt` while no wheel is near a
    /// rail defect (`steps::Rates`); `None`: `dt` throughout. Linear
    /// ballast only (the tensionless one's state is tied to its step).
    pub coarse: Option<usize>,
    /// Where the steps done are counted (None: nowhere).
    pub progress: Option<&'a dyn Progress>,
}

/// Steps between progress updates.
const PROGRESS_STEPS: usize = 2000;

/// Recorded histories of a simulation (per rail).
#[derive(Debug, Clone, Default)]
pub struct History {
    /// Output times in s.
    pub times: Vec<f64>,
    /// Ballast force per recorded sleeper per output time (per rail, N, positive down).
    pub ballast: Vec<Vec<f64>>,
    /// Contact force per wheel per output time (N).
    pub contact: Vec<Vec<f64>>,
    /// Vehicle dof displacements per output time.
    pub vehicle: Vec<Vec<f64>>,
    /// Vehicle dof accelerations per output time.
    pub vehicle_acceleration: Vec<Vec<f64>>,
    /// Largest and smallest contact force per wheel over all steps (N).
    pub contact_max: Vec<f64>,
    /// Smallest contact force per wheel over all steps (N).
    pub contact_min: Vec<f64>,
    /// Time each wheel spent out of contact (s).
    pub lost_time: Vec<f64>,
    /// Static contact force per wheel (N).
    pub static_contact: Vec<f64>,
    /// Static compression per wheel (m).
    pub static_compression: Vec<f64>,
    /// Static rail deflection at every node (m, up positive) and final one.
    pub static_rail: Vec<f64>,
    /// Rail deflection at every node at the end of the run.
    pub final_rail: Vec<f64>,
    /// Static ballast force per recorded sleeper (N, per rail).
    pub static_ballast: Vec<f64>,
    /// Where the total ballast force went tensile (linear law) or to zero (tensionless),
    /// over every sleeper of the track and every step.
    pub lift_off: LiftOff,
    /// Most contact iterations needed in a step.
    pub max_iterations: usize,
    /// Bays the track model moved forward (`Simulation::window`).
    pub moved_bays: usize,
    /// Steps taken, fine and coarse (`Simulation::coarse`).
    pub steps_taken: usize,
    /// Steps taken at the coarse step.
    pub coarse_steps: usize,
    /// Hertz energy not accounted for by the trapezoidal rule, relative to the contact work.
    pub contact_energy_error: f64,
}

impl Simulation<'_> {
    fn n(&self) -> usize {
        self.track.dofs + self.vehicle.dofs()
    }

    /// Assembled M, C, K of the linear system (track, then vehicle dofs).
    fn matrices(&self) -> (Triplets, Triplets, Triplets) {
        let (mut m, mut c, mut k) = self.track.matrices();
        let off = self.track.dofs;
        for (i, &mass) in self.vehicle.mass.iter().enumerate() {
            m.push((off + i, off + i, mass));
        }
        for link in &self.vehicle.links {
            for &(a, ca) in &link.terms {
                for &(b, cb) in &link.terms {
                    k.push((off + a, off + b, link.k * ca * cb));
                    c.push((off + a, off + b, link.c * ca * cb));
                }
            }
        }
        (m, c, k)
    }

    fn wheel_x(&self, j: usize, t: f64) -> f64 {
        self.first_axle + self.vehicle.wheels[j].offset + self.speed * t
    }

    /// The rail point at `x` when the track model has moved `bays` bays forward.
    fn locate(&self, x: f64, bays: usize) -> RailPoint {
        self.track.locate(x - bays as f64 * self.track.spacing())
    }

    fn external(&self, t: f64, bays: usize, out: &mut [f64]) {
        out.fill(0.0);
        let off = self.track.dofs;
        for (i, g) in self.vehicle.gravity.iter().enumerate() {
            out[off + i] = *g;
        }
        for &(x, p) in &self.loads {
            let pt = self.locate(x + self.speed * t, bays);
            for i in 0..4 {
                out[pt.dofs[i]] -= p * pt.shape[i];
            }
        }
    }

    /// Static equilibrium at t = 0 (Newton on the Hertz contacts).
    fn static_state(&self, k: &Triplets) -> Result<(Vec<f64>, Vec<f64>), TrackError> {
        let n = self.n();
        let points = self.contact_points(0.0, 0);
        let mut f_ext = vec![0.0; n];
        self.external(0.0, 0, &mut f_ext);
        let scale = self
            .vehicle
            .weight
            .max(self.loads.iter().map(|l| l.1.abs()).sum())
            .max(1.0);
        let wheel_load = 0.5 * self.vehicle.weight / points.len().max(1) as f64;
        let k0 = self.hertz.tangent(self.hertz.compression(wheel_load));
        // First pass: linear contact springs k0 (F = k0 delta); then Newton on Hertz.
        let mut u = vec![0.0; n];
        let kmat = Csr::new(n, k.clone(), Vec::new());
        let mut factor: Option<Factor> = None;
        for iter in 0..60 {
            let mut kt = k.clone();
            let mut r = f_ext.clone();
            let mut ku = vec![0.0; n];
            kmat.mul_add(&u, &u, &mut ku);
            for (ri, kui) in r.iter_mut().zip(&ku) {
                *ri -= kui;
            }
            for &(pt, p) in &points {
                let delta = pt.compression(&u, p);
                let (f, kc) = if iter == 0 {
                    (k0 * delta, k0)
                } else {
                    (self.hertz.force(delta), self.hertz.tangent(delta))
                };
                pt.add_force(f, &mut r);
                // A lifted wheel keeps a tiny spring so the matrix stays definite.
                pt.add_stiffness(kc.max(1e-6 * k0), &mut kt);
            }
            if self.track.ballast_law == BallastLaw::Tensionless {
                ballast::static_terms(self.track, &u, &mut r, &mut kt);
            }
            let res = r.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            if iter > 0 && res <= 1e-9 * scale {
                let forces = points
                    .iter()
                    .map(|&(pt, p)| self.hertz.force(pt.compression(&u, p)))
                    .collect();
                return Ok((u, forces));
            }
            match factor.as_mut() {
                Some(f) => f.refactor_with(n, &kt)?,
                None => factor = Some(Factor::new(n, &kt)?),
            }
            let f = factor.as_mut().unwrap();
            f.solve(&mut r);
            for (ui, di) in u.iter_mut().zip(&r) {
                *ui += di;
            }
        }
        Err(TrackError::NoConvergence {
            time: 0.0,
            what: "static equilibrium with the train's weight".into(),
        })
    }

    /// Runs the simulation from static equilibrium.
    pub fn run(&self) -> Result<History, TrackError> {
        let n = self.n();
        let (m, c, k) = self.matrices();
        let (mut u, static_forces) = self.static_state(&k)?;
        let mut v = vec![0.0; n];
        let mut a = vec![0.0; n];
        let mut rates = Rates::new(self, [&m, &c, &k])?;
        let mc = Csr::new(n, m, c);
        let mut tensionless = (self.track.ballast_law == BallastLaw::Tensionless)
            .then(|| Tensionless::new(self.track, self.dt, &u));
        assert!(
            tensionless.is_none() || (self.window.is_none() && self.coarse.is_none()),
            "the moving window and the coarse steps carry no tensionless ballast state"
        );

        // Bays the track model has moved forward, and at most will.
        let mut bays = 0;
        let moves = self.window.map_or(0, |_| {
            let travel = self.speed * self.steps as f64 * self.dt;
            (travel / self.track.spacing()).ceil() as usize + 1
        });
        let mut h = self.static_history(&u, &v, &static_forces, tensionless.as_ref(), moves);
        let mut wheels = WheelAccount {
            forces: static_forces,
            compressions: h.static_compression.clone(),
            energy_error: 0.0,
            energy_flow: 0.0,
        };
        self.record(
            &mut h,
            0.0,
            [&u, &v, &a],
            &wheels.forces,
            tensionless.as_ref(),
            0,
        );
        let mut work = [vec![0.0; n], vec![0.0; n]];
        let mut u1 = vec![0.0; n];
        let mut inside = Inside::new(n);
        // `step` counts fine steps (the records are every `stride` of them): a coarse step
        // advances it by its ratio.
        let mut step = 0;
        while step < self.steps {
            let (rate, advance) = rates.next(step, self.steps, self.dt);
            let inside_steps = step + 1..step + advance;
            if inside_steps.clone().any(|s| s % self.stride == 0) {
                inside.keep([&u, &v, &a], &wheels.forces);
            }
            step += advance;
            let (dt, t) = (rate.dt, step as f64 * self.dt);
            self.external(t, bays, &mut u1);
            predictor(rate, &mc, [&u, &v, &a], &mut work, &mut u1);
            let mut contacts = StepContacts::new(self.contact_points(t, bays), &rate.local, &u1);
            if let Some(b) = tensionless.as_mut() {
                b.begin_step(&u, &v);
            }
            let iterations = self.solve_contacts(
                t,
                &mut contacts,
                &mut u1,
                &rate.local,
                tensionless.as_mut(),
                &rate.factor,
            )?;
            h.max_iterations = h.max_iterations.max(iterations);
            newmark_corrector(dt, [&mut u, &mut v, &mut a], &u1);
            if let Some(b) = tensionless.as_mut() {
                b.end_step();
            }
            self.track_lift_off(&mut h.lift_off, [&u, &v], tensionless.as_ref(), bays, dt);
            self.account_wheels(&mut h, &mut wheels, &contacts, &u, dt);
            if wheels.forces.contains(&0.0) {
                rates.lost_contact(t);
            }
            if advance > 1 {
                h.coarse_steps += 1;
            }
            for s in inside_steps.filter(|s| s % self.stride == 0) {
                let tau = (s + advance - step) as f64 * self.dt;
                let (state, forces) = inside.at([tau, dt], &a, &wheels.forces);
                self.record(&mut h, s as f64 * self.dt, state, forces, None, bays);
            }
            if step % self.stride == 0 {
                if u.iter().any(|x| !x.is_finite()) {
                    return Err(TrackError::Unstable { time: t });
                }
                self.record(
                    &mut h,
                    t,
                    [&u, &v, &a],
                    &wheels.forces,
                    tensionless.as_ref(),
                    bays,
                );
            }
            if let Some(margin) = self.window {
                let front = self.first_axle + self.speed * t;
                while front + margin > self.front_end(bays) {
                    self.move_window([&mut u, &mut v, &mut a]);
                    bays += 1;
                }
            }
            if step / PROGRESS_STEPS > (step - advance) / PROGRESS_STEPS
                && let Some(p) = self.progress
            {
                p.set(step as u64);
            }
            h.steps_taken += 1;
        }
        h.moved_bays = bays;
        h.final_rail = self.rail_deflection(&u);
        h.contact_energy_error = if wheels.energy_flow > 0.0 {
            wheels.energy_error / wheels.energy_flow
        } else {
            0.0
        };
        Ok(h)
    }

    /// Each sleeper's total ballast force at the step's state `[u, v]`, and whether it is
    /// off the ballast, into `lift_off` (the track model has moved `bays` bays; the step took `dt`).
    fn track_lift_off(
        &self,
        lift_off: &mut LiftOff,
        [u, v]: [&[f64]; 2],
        tensionless: Option<&Tensionless>,
        bays: usize,
        dt: f64,
    ) {
        for k in 0..self.track.sleeper.len() {
            let total = self.track.preload[k] + self.ballast_force(k, u, v, tensionless);
            let unloaded = match tensionless {
                Some(b) => b.is_off(k),
                None => total < 0.0,
            };
            lift_off.step(bays + k, unloaded, total, dt);
        }
    }

    /// Rail deflection at every node of the track model (m, up positive).
    fn rail_deflection(&self, u: &[f64]) -> Vec<f64> {
        self.track.rail.iter().map(|&d| u[d]).collect()
    }

    /// A history holding the static equilibrium `u` (at rest: `v`) under the train's weight,
    /// with its contact forces; lift-off is tracked over the track's sleepers and the
    /// `moves` bays the window may add.
    fn static_history(
        &self,
        u: &[f64],
        v: &[f64],
        static_forces: &[f64],
        tensionless: Option<&Tensionless>,
        moves: usize,
    ) -> History {
        let nw = self.vehicle.wheels.len();
        History {
            ballast: vec![Vec::new(); self.sleepers.len()],
            contact: vec![Vec::new(); nw],
            vehicle: vec![Vec::new(); self.vehicle.dofs()],
            vehicle_acceleration: vec![Vec::new(); self.vehicle.dofs()],
            contact_max: static_forces.to_vec(),
            contact_min: static_forces.to_vec(),
            lost_time: vec![0.0; nw],
            static_compression: self
                .contact_points(0.0, 0)
                .iter()
                .map(|&(pt, p)| pt.compression(u, p))
                .collect(),
            static_contact: static_forces.to_vec(),
            static_rail: self.rail_deflection(u),
            static_ballast: self
                .sleepers
                .iter()
                .map(|&g| {
                    self.local_sleeper(g, 0)
                        .map_or(0.0, |k| self.ballast_force(k, u, v, tensionless))
                })
                .collect(),
            lift_off: LiftOff::new(self.track.sleeper.len() + moves),
            max_iterations: 0,
            ..Default::default()
        }
    }

    /// Force sleeper `k`'s ballast transmits beyond the self-weight (N per rail, down): the
    /// linear one, plus the tensionless law's correction where it applies.
    fn ballast_force(&self, k: usize, u: &[f64], v: &[f64], b: Option<&Tensionless>) -> f64 {
        let linear = self.track.ballast_force(k, u, v);
        match b {
            Some(b) => linear + b.correction(k),
            None => linear,
        }
    }

    /// Index in the track model of sleeper `g` (numbered from the first of the model at
    /// t = 0) when the model has moved `bays` bays forward; `None` outside it.
    fn local_sleeper(&self, g: usize, bays: usize) -> Option<usize> {
        g.checked_sub(bays)
            .filter(|&k| k < self.track.sleeper.len())
    }

    /// x of the track model's front end when it has moved `bays` bays forward.
    fn front_end(&self, bays: usize) -> f64 {
        self.track.end() + bays as f64 * self.track.spacing()
    }

    /// Moves the track model one bay forward: every track dof takes the value of the same
    /// dof one bay ahead; the new front bay is undisturbed (at rest, no load beyond its own
    /// weight), the rear bay leaves the model. The train's dofs stay.
    fn move_window(&self, state: [&mut Vec<f64>; 3]) {
        let (n, bay) = (self.track.dofs, self.track.bay_dofs());
        for x in state {
            x.copy_within(bay..n, 0);
            x[n - bay..n].fill(0.0);
        }
    }

    /// Appends one output sample; `state` = displacement, velocity, acceleration; the track
    /// model has moved `bays` bays (a recorded sleeper outside it transmits nothing: it is
    /// undisturbed ahead of it, and at rest long behind the train).
    fn record(
        &self,
        h: &mut History,
        t: f64,
        state: [&[f64]; 3],
        forces: &[f64],
        b: Option<&Tensionless>,
        bays: usize,
    ) {
        let [u, v, a] = state;
        h.times.push(t);
        for (series, &g) in h.ballast.iter_mut().zip(&self.sleepers) {
            let k = self.local_sleeper(g, bays);
            series.push(k.map_or(0.0, |k| self.ballast_force(k, u, v, b)));
        }
        for (series, f) in h.contact.iter_mut().zip(forces) {
            series.push(*f);
        }
        let off = self.track.dofs;
        for (i, series) in h.vehicle.iter_mut().enumerate() {
            series.push(u[off + i]);
        }
        for (i, series) in h.vehicle_acceleration.iter_mut().enumerate() {
            series.push(a[off + i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::contacts::{ContactPoint, LocalResponse};
    use super::*;
    use crate::track::band::Cholesky;
    use crate::track::config::{TrackConfig, TrainPreset};

    /// The local columns reproduce a full solve of K_eff^-1 b for a contact anywhere in an
    /// element (they are truncated at 1e-14 of their peak).
    #[test]
    fn local_response_matches_full_solve() {
        let config = TrackConfig::default();
        let track = Track::new(&config, -20.0, 20.0);
        let vehicle = Vehicle::new(&TrainPreset::Am96.entry().cars[..1]).unwrap();
        let profile = SeenProfile::new(&[], 0.46);
        let p = Simulation {
            track: &track,
            vehicle: &vehicle,
            profile: &profile,
            hertz: Hertz { constant: 1e11 },
            speed: 30.0,
            first_axle: 0.0,
            loads: Vec::new(),
            dt: 5e-5,
            steps: 0,
            stride: 1,
            sleepers: Vec::new(),
            window: None,
            coarse: None,
            progress: None,
        };
        let (m, c, k) = p.matrices();
        let (a0, a1) = (4.0 / (p.dt * p.dt), 2.0 / p.dt);
        let mut keff = k;
        keff.extend(c.iter().map(|&(i, j, x)| (i, j, a1 * x)));
        keff.extend(m.iter().map(|&(i, j, x)| (i, j, a0 * x)));
        let factor = Cholesky::new(p.n(), &keff).unwrap();
        let local = LocalResponse::new(&p, &factor);
        for (j, x) in [(0, -3.37), (2, 5.01), (3, 0.3)] {
            let pt = ContactPoint {
                wheel: track.dofs + vehicle.wheels[j].dof,
                rail: track.locate(x),
            };
            let mut full = vec![0.0; p.n()];
            pt.add_force(1.0, &mut full);
            factor.solve(&mut full);
            let mut sum = vec![0.0; p.n()];
            local.add(j, &pt, 1.0, &mut sum);
            let peak = full.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let err = full
                .iter()
                .zip(&sum)
                .fold(0.0f64, |a, (f, s)| a.max((f - s).abs()));
            assert!(err < 1e-12 * peak, "x {x}: {err:e} of {peak:e}");
            let direct = -pt.compression(&full, 0.0);
            assert!((local.compliance(j, &pt) - direct).abs() < 1e-12 * direct);
        }
    }
}
