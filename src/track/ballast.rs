//! The tensionless ballast inside the implicit step.
//!
//! The ballast of sleeper k is a Kelvin-Voigt spring k_b and damper c_b between the sleeper
//! and its foundation mass. Its total compression is delta = delta0 + u_g - u_s, with
//! delta0 = P0 / k_b the compression of the track's self-weight P0 (left out of the
//! matrices) and u up positive. The linear law transmits F = k_b delta + c_b delta' whatever
//! its sign; the tensionless law lets the sleeper leave the ballast's surface, a massless
//! point on the same spring and damper whose compression z relaxes with k_b z + c_b z' = 0
//! while the sleeper is off it. Contact and separation are complementary, with the gap
//! z - delta >= 0 and the force F >= 0, and F (z - delta) = 0.
//!
//! Newmark's trapezoidal velocity makes the force at the end of a step linear in the end
//! displacement: F = beta delta_1 + h, beta = k_b + 2 c_b / dt, h = -c_b (2 z_0 / dt + z'_0)
//! from the surface's state at the start of the step (the sleeper's own while it sits on
//! the surface: then h = h_s). The effective matrix keeps the linear ballast and stays
//! factorised; the law enters as a correction force q on the sleeper (up) and its
//! foundation mass (down), q = F_actual - F_linear, with the sleeper's pair compliance
//! g = (e_s - e_g)^T K_eff^-1 (e_s - e_g) (a column solved once per sleeper, when it first
//! needs one). Given the rest of the system, one sleeper's complementarity problem has one
//! solution: with the free compression delta_f (no correction of this sleeper) and
//! N = beta delta_f + h + beta g (h_s - h), the sleeper is on the ballast when N >= 0
//! (q = h - h_s: zero unless it lands in this step) and off it when N < 0
//! (q = h - h_s - N / (1 - beta g), the force is zero and the surface ends at z = -h / beta).
//! 0 < beta g < 1 always (Woodbury: 1 - beta g = 1 / (1 + beta b^T K_rest^-1 b)). The
//! sleepers and the Hertz contacts are solved together by Gauss-Seidel sweeps in the
//! integrator's contact loop; the step has converged when a sweep changes no sleeper's q by
//! more than the contacts' tolerance.

use super::band::Cholesky;
use super::track::Track;

/// Where the ballast surface under a sleeper is.
#[derive(Debug, Clone, Copy)]
enum Surface {
    /// Under the sleeper, moving with it.
    Attached,
    /// Left behind by the sleeper: compression z (m) and its rate (m/s).
    Free { z: f64, rate: f64 },
}

/// K_eff^-1 (e_s - e_g) of one sleeper, truncated at 1e-14 of its peak.
#[derive(Debug, Clone)]
struct Column {
    from: usize,
    values: Vec<f64>,
    compliance: f64,
}

/// Lift-off bookkeeping for the run summary: per sleeper, whether and how long its ballast
/// force was below zero (linear law) or zero (tensionless, lifted off).
#[derive(Debug, Clone, Default)]
pub struct LiftOff {
    running: Vec<f64>,
    /// Longest continuous time of such steps on any sleeper (s).
    pub longest: f64,
    /// Sleepers that had at least one such step.
    pub sleepers: usize,
    seen: Vec<bool>,
    /// Smallest total ballast force of any sleeper at any step (N per rail, incl. the
    /// self-weight; negative: tension).
    pub min_force: f64,
}

impl LiftOff {
    /// No lift-off yet over `sleepers` sleepers.
    pub fn new(sleepers: usize) -> Self {
        Self {
            running: vec![0.0; sleepers],
            seen: vec![false; sleepers],
            min_force: f64::INFINITY,
            ..Default::default()
        }
    }

    /// One step of `dt`: `unloaded` says whether sleeper k is in tension or off the
    /// ballast, `force` its total ballast force.
    pub fn step(&mut self, k: usize, unloaded: bool, force: f64, dt: f64) {
        self.min_force = self.min_force.min(force);
        if unloaded {
            self.running[k] += dt;
            self.longest = self.longest.max(self.running[k]);
            if !self.seen[k] {
                self.seen[k] = true;
                self.sleepers += 1;
            }
        } else {
            self.running[k] = 0.0;
        }
    }
}

/// The tensionless ballast's state over a passage.
pub struct Tensionless {
    k: f64,
    c: f64,
    beta: f64,
    dt: f64,
    sleeper: Vec<usize>,
    foundation: Vec<usize>,
    delta0: Vec<f64>,
    surface: Vec<Surface>,
    /// h of the sleeper's own history and of the surface's, this step.
    h_sleeper: Vec<f64>,
    h_surface: Vec<f64>,
    /// Correction force applied this step (N, up on the sleeper).
    q: Vec<f64>,
    off: Vec<bool>,
    columns: Vec<Option<Column>>,
}

/// Static correction of the tensionless ballast at displacement `u` for Newton's method:
/// where the total force P0 + k_b (u_g - u_s) would be tensile, adds the force that cancels
/// it to `r` and takes the ballast's stiffness out of the tangent `kt`.
pub fn static_terms(track: &Track, u: &[f64], r: &mut [f64], kt: &mut super::track::Triplets) {
    let kb = track.ballast.0;
    for (k, (&s, &g)) in track.sleeper.iter().zip(&track.foundation).enumerate() {
        let f = track.preload[k] + kb * (u[g] - u[s]);
        if f < 0.0 {
            r[s] -= f;
            r[g] += f;
            kt.extend([(s, s, -kb), (g, g, -kb), (s, g, kb), (g, s, kb)]);
        }
    }
}

impl Tensionless {
    /// From the static equilibrium `u` (at rest): sleepers whose ballast carries no load sit
    /// above a relaxed surface.
    pub fn new(track: &Track, dt: f64, u: &[f64]) -> Self {
        let (k, c) = track.ballast;
        let n = track.sleeper.len();
        let mut b = Self {
            k,
            c,
            beta: k + 2.0 * c / dt,
            dt,
            sleeper: track.sleeper.clone(),
            foundation: track.foundation.clone(),
            delta0: track.preload.iter().map(|p| p / k).collect(),
            surface: vec![Surface::Attached; n],
            h_sleeper: vec![0.0; n],
            h_surface: vec![0.0; n],
            q: vec![0.0; n],
            off: vec![false; n],
            columns: vec![None; n],
        };
        for i in 0..n {
            let delta = b.compression(i, u);
            if delta <= 0.0 {
                b.surface[i] = Surface::Free { z: 0.0, rate: 0.0 };
                b.off[i] = true;
                b.q[i] = -k * delta;
            }
        }
        b
    }

    fn compression(&self, i: usize, u: &[f64]) -> f64 {
        self.delta0[i] + u[self.foundation[i]] - u[self.sleeper[i]]
    }

    /// Starts a step from the state (u, v) at its beginning: no corrections applied yet.
    pub fn begin_step(&mut self, u: &[f64], v: &[f64]) {
        for i in 0..self.sleeper.len() {
            let rate = v[self.foundation[i]] - v[self.sleeper[i]];
            let hs = -self.c * (2.0 / self.dt * self.compression(i, u) + rate);
            self.h_sleeper[i] = hs;
            self.h_surface[i] = match self.surface[i] {
                Surface::Attached => hs,
                Surface::Free { z, rate } => -self.c * (2.0 / self.dt * z + rate),
            };
            self.q[i] = 0.0;
        }
    }

    /// One Gauss-Seidel sweep over the sleepers at the end-of-step displacement `u1`, which
    /// it updates; returns the largest change of a correction force (N).
    pub fn sweep(&mut self, u1: &mut [f64], factor: &Cholesky) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..self.sleeper.len() {
            let delta = self.compression(i, u1);
            let attached = matches!(self.surface[i], Surface::Attached);
            if attached && self.q[i] == 0.0 && self.beta * delta + self.h_sleeper[i] >= 0.0 {
                self.off[i] = false;
                continue;
            }
            self.ensure_column(i, factor, u1.len());
            let col = self.columns[i].as_ref().expect("column just computed");
            let g = col.compliance;
            let (h, hs) = (self.h_surface[i], self.h_sleeper[i]);
            let free = delta + g * self.q[i];
            let n = self.beta * free + h + self.beta * g * (hs - h);
            let q = h - hs + (-n).max(0.0) / (1.0 - self.beta * g);
            self.off[i] = n < 0.0;
            let dq = q - self.q[i];
            if dq != 0.0 {
                for (ui, x) in u1[col.from..].iter_mut().zip(&col.values) {
                    *ui += dq * x;
                }
                self.q[i] = q;
                worst = worst.max(dq.abs());
            }
        }
        worst
    }

    fn ensure_column(&mut self, i: usize, factor: &Cholesky, n: usize) {
        let (s, g) = (self.sleeper[i], self.foundation[i]);
        self.columns[i].get_or_insert_with(|| {
            let mut x = vec![0.0; n];
            x[s] = 1.0;
            x[g] = -1.0;
            factor.solve(&mut x);
            let compliance = x[s] - x[g];
            let peak = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let keep = |v: &f64| v.abs() > 1e-14 * peak;
            let from = x.iter().position(keep).unwrap_or(s);
            let to = x.iter().rposition(keep).unwrap_or(s);
            Column {
                from,
                values: x[from..=to].to_vec(),
                compliance,
            }
        });
    }

    /// Ends the step: a sleeper off the ballast leaves its surface where the zero force puts
    /// it (z = -h / beta, relaxing with k z + c z' = 0), one on it carries the surface along.
    pub fn end_step(&mut self) {
        for i in 0..self.sleeper.len() {
            self.surface[i] = if self.off[i] {
                let z = -self.h_surface[i] / self.beta;
                let rate = if self.c > 0.0 {
                    -self.k * z / self.c
                } else {
                    0.0
                };
                Surface::Free { z, rate }
            } else {
                Surface::Attached
            };
        }
    }

    /// Correction of sleeper k's ballast force this step (N per rail, down on the
    /// foundation): the force transmitted is the linear one plus this.
    pub fn correction(&self, k: usize) -> f64 {
        self.q[k]
    }

    /// Whether sleeper k is off the ballast after this step.
    pub fn is_off(&self, k: usize) -> bool {
        self.off[k]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::config::{FoundationConfig, TrackConfig};

    /// Free oscillation on the ballast from x = 0 with upward velocity `v0`, then free
    /// flight under the self-weight: the closed-form separation time, launch state and
    /// landing time on the relaxing surface.
    fn closed_form(k: f64, c: f64, m: f64, p0: f64, v0: f64) -> (f64, f64, f64) {
        let omega = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let x = |t: f64| v0 / wd * (-zeta * omega * t).exp() * (wd * t).sin();
        let xd = |t: f64| {
            v0 / wd
                * (-zeta * omega * t).exp()
                * (wd * (wd * t).cos() - zeta * omega * (wd * t).sin())
        };
        // The total force P0 - k x - c x' first reaches zero.
        let force = |t: f64| p0 - k * x(t) - c * xd(t);
        let root = |f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64| {
            for _ in 0..200 {
                let mid = 0.5 * (a + b);
                if (f(mid) > 0.0) == (f(a) > 0.0) {
                    a = mid
                } else {
                    b = mid
                }
            }
            0.5 * (a + b)
        };
        let scan = |f: &dyn Fn(f64) -> f64, from: f64| {
            let h = 1e-7;
            let mut t = from + h;
            while f(t) > 0.0 {
                t += h;
            }
            root(f, t - h, t)
        };
        let t1 = scan(&force, 0.0);
        let (x1, v1) = (x(t1), xd(t1));
        // Flight: the gap between the surface (compression z1 e^{-k tau / c}) and the
        // sleeper (compression delta0 - x) closes again.
        let (g, delta0) = (p0 / m, p0 / k);
        let z1 = delta0 - x1;
        let gap =
            |tau: f64| z1 * (-k * tau / c).exp() - delta0 + x1 + v1 * tau - 0.5 * g * tau * tau;
        let landing = t1 + scan(&gap, 1e-5);
        (t1, landing, x1 + v1 * v1 / (2.0 * g))
    }

    /// One sleeper on the ballast over a rigid foundation, free of its rail (a railpad of
    /// 1e-6 N/m, a rail of 1e-6 kg/m), thrown upward at 2 cm/s: it rides the ballast's spring
    /// and damper until their force P0 - k x - c x' reaches zero, flies under its own weight
    /// P0 and lands when it meets the ballast surface again; the Newmark steps with the
    /// tensionless sweep give the closed form's separation and landing times to two steps
    /// and the flight's height to 1 %.
    #[test]
    fn thrown_sleeper_separates_flies_and_lands_as_in_closed_form() {
        let config = TrackConfig {
            rail_mass: 1e-6,
            railpad_stiffness: Some(1e-6),
            railpad_damping: Some(0.0),
            foundation: FoundationConfig {
                mass: Some(1e9),
                stiffness: Some(1e18),
                damping: Some(0.0),
                coupling_stiffness: Some(0.0),
                coupling_damping: Some(0.0),
                ..Default::default()
            },
            ..Default::default()
        };
        let track = Track::new(&config, 0.0, 0.6);
        let (m_t, c_t, k_t) = track.matrices();
        let n = track.dofs;
        let dt = 1e-5;
        let (a0, a1) = (4.0 / (dt * dt), 2.0 / dt);
        let dense = |t: &super::super::track::Triplets| {
            let mut d = vec![vec![0.0; n]; n];
            for &(i, j, v) in t {
                d[i][j] += v;
            }
            d
        };
        let (m, c) = (dense(&m_t), dense(&c_t));
        let mut keff = k_t.clone();
        keff.extend(c_t.iter().map(|&(i, j, x)| (i, j, a1 * x)));
        keff.extend(m_t.iter().map(|&(i, j, x)| (i, j, a0 * x)));
        let factor = Cholesky::new(n, &keff).unwrap();
        let s = track.sleeper[0];
        let (kb, cb) = track.ballast;
        let (ms, p0) = (config.sleeper_mass(), track.preload[0]);
        let v0 = 0.02;
        let (mut u, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        v[s] = v0;
        a[s] = -cb * v0 / ms;
        let mut b = Tensionless::new(&track, dt, &u);
        let (mut lift, mut landing, mut top) = (None, None, 0.0f64);
        for step in 1..=2000 {
            let mut u1: Vec<f64> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            m[i][j] * (a0 * u[j] + 2.0 * a1 * v[j] + a[j])
                                + c[i][j] * (a1 * u[j] + v[j])
                        })
                        .sum()
                })
                .collect();
            factor.solve(&mut u1);
            b.begin_step(&u, &v);
            while b.sweep(&mut u1, &factor) > 1e-9 * p0 {}
            for i in 0..n {
                let an = a0 * (u1[i] - u[i]) - 2.0 * a1 * v[i] - a[i];
                v[i] += 0.5 * dt * (a[i] + an);
                a[i] = an;
                u[i] = u1[i];
            }
            b.end_step();
            let t = step as f64 * dt;
            match (b.is_off(0), lift, landing) {
                (true, None, _) => lift = Some(t),
                (false, Some(_), None) => landing = Some(t),
                _ => {}
            }
            if lift.is_some() && landing.is_none() {
                top = top.max(u[s]);
            }
        }
        let (t1, t2, height) = closed_form(kb, cb, ms, p0, v0);
        let (lift, landing) = (lift.unwrap(), landing.unwrap());
        eprintln!(
            "lift-off {lift:.5} s (closed form {t1:.5}), landing {landing:.5} ({t2:.5}), top {top:.4e} m ({height:.4e})"
        );
        assert!((lift - t1).abs() <= 2.0 * dt, "{lift} vs {t1}");
        assert!((landing - t2).abs() <= 2.0 * dt, "{landing} vs {t2}");
        assert!((top - height).abs() <= 0.01 * height, "{top} vs {height}");
    }
}
