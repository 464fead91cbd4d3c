//! The time loop's step lengths: the contact's fine step while some wheel is near a rail
//! defect, and a coarse one elsewhere (`Simulation::coarse`), each with its factorised
//! effective matrix; the Newmark predictor of a step; and the state inside a coarse step
//! for the records that fall there.

use super::contacts::LocalResponse;
use super::{Csr, Simulation};
use crate::track::TrackError;
use crate::track::band::Cholesky;
use crate::track::track::Triplets;

/// Time before a wheel reaches a rail defect's stretch from which the steps are fine (s):
/// a few coarse steps, so that the contact meets the defect already resolved.
const LEAD_TIME: f64 = 0.005;

/// Time after a wheel leaves a rail defect's stretch until which the steps stay fine (s):
/// the impact's contact resonance (about 1 kHz) dies out within milliseconds, the wheel's
/// bounce on the track (its P2 resonance) within about this. Measured on a 5 mm step-up
/// (docs/method/vehicle-track.md): fine steps to 0.05 s after each wheel left 4-8 % of the
/// peak in the sleeper loads at the next wheel's impact, to 0.1 s 2-3e-4, at 80 and
/// 120 km/h alike.
const RING_TIME: f64 = 0.1;

/// A step length of the time loop with its factorised effective matrix
/// K + 2/dt C + 4/dt^2 M and that matrix's local responses to the contact forces.
pub(super) struct Rate {
    pub(super) dt: f64,
    pub(super) factor: Cholesky,
    pub(super) local: LocalResponse,
}

impl Rate {
    fn new(p: &Simulation, dt: f64, [m, c, k]: [&Triplets; 3]) -> Result<Self, TrackError> {
        let (a0, a1) = (4.0 / (dt * dt), 2.0 / dt);
        let mut keff = k.clone();
        keff.extend(c.iter().map(|&(i, j, x)| (i, j, a1 * x)));
        keff.extend(m.iter().map(|&(i, j, x)| (i, j, a0 * x)));
        let factor = Cholesky::new(p.n(), &keff)?;
        let local = LocalResponse::new(p, &factor);
        Ok(Self { dt, factor, local })
    }
}

/// The time loop's step lengths: the fine one, and the coarse one (`Simulation::coarse`
/// steps) with the times that must take the fine one.
pub(super) struct Rates {
    fine: Rate,
    coarse: Option<(usize, Rate)>,
    spans: FineSpans,
    /// No coarse step before this time (s): [`RING_TIME`] after a wheel was last out of
    /// contact (a wheel thrown off the rail by a defect lands, and bounces, beyond the
    /// defect's fine span).
    settled: f64,
}

impl Rates {
    pub(super) fn new(p: &Simulation, matrices: [&Triplets; 3]) -> Result<Self, TrackError> {
        let coarse = match p.coarse {
            Some(q) => Some((q, Rate::new(p, q as f64 * p.dt, matrices)?)),
            None => None,
        };
        let spans = FineSpans::new(match coarse {
            Some(_) => p.fine_spans(),
            None => Vec::new(),
        });
        Ok(Self {
            fine: Rate::new(p, p.dt, matrices)?,
            coarse,
            spans,
            settled: f64::NEG_INFINITY,
        })
    }

    /// Some wheel is out of contact at `t` (s): fine steps until it has been back on the
    /// rail for [`RING_TIME`].
    pub(super) fn lost_contact(&mut self, t: f64) {
        self.settled = t + RING_TIME;
    }

    /// The step to take from fine step `step` of `steps` (each `dt`), and how many fine
    /// steps it spans: a coarse one where it starts on a whole coarse step, fits the run,
    /// meets no fine span and every wheel has settled on the rail.
    pub(super) fn next(&mut self, step: usize, steps: usize, dt: f64) -> (&Rate, usize) {
        let t0 = step as f64 * dt;
        match &self.coarse {
            Some((q, rate))
                if step.is_multiple_of(*q)
                    && step + q <= steps
                    && t0 >= self.settled
                    && !self.spans.meets(t0, t0 + *q as f64 * dt) =>
            {
                (rate, *q)
            }
            _ => (&self.fine, 1),
        }
    }
}

/// Sorted, disjoint time intervals that take the fine step, asked in increasing time.
struct FineSpans {
    spans: Vec<(f64, f64)>,
    next: usize,
}

impl FineSpans {
    fn new(spans: Vec<(f64, f64)>) -> Self {
        Self { spans, next: 0 }
    }

    /// Whether [t0, t1] meets a span; later questions must not start before `t0`.
    fn meets(&mut self, t0: f64, t1: f64) -> bool {
        while self.spans.get(self.next).is_some_and(|s| s.1 < t0) {
            self.next += 1;
        }
        self.spans.get(self.next).is_some_and(|s| s.0 <= t1)
    }
}

/// Newmark predictor: u1 = K_eff^-1 (F + M (a0 u + a2 v + a) + C (a1 u + v)), `u1`
/// holding F on entry; `work` is scratch.
pub(super) fn predictor(
    rate: &Rate,
    mc: &Csr,
    [u, v, a]: [&[f64]; 3],
    work: &mut [Vec<f64>; 2],
    u1: &mut [f64],
) {
    let dt = rate.dt;
    let (a0, a1) = (4.0 / (dt * dt), 2.0 / dt);
    let [wm, wc] = work;
    for ((((wm, wc), ui), vi), ai) in wm.iter_mut().zip(wc.iter_mut()).zip(u).zip(v).zip(a) {
        *wm = a0 * ui + 2.0 * a1 * vi + ai;
        *wc = a1 * ui + vi;
    }
    mc.mul_add(wm, wc, u1);
    rate.factor.solve(u1);
}

/// A coarse step's start, for the records that fall inside it, and the state there.
pub(super) struct Inside {
    start: [Vec<f64>; 3],
    forces: Vec<f64>,
    state: [Vec<f64>; 3],
    forces_at: Vec<f64>,
}

impl Inside {
    pub(super) fn new(n: usize) -> Self {
        Self {
            start: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            forces: Vec::new(),
            state: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            forces_at: Vec::new(),
        }
    }

    /// Keeps the state `[u, v, a]` and contact forces a step starts from.
    pub(super) fn keep(&mut self, state: [&[f64]; 3], forces: &[f64]) {
        for (kept, x) in self.start.iter_mut().zip(state) {
            kept.copy_from_slice(x);
        }
        self.forces.clear();
        self.forces.extend_from_slice(forces);
    }

    /// The state `tau` into the step of `dt` kept, which ended with the acceleration `a1`
    /// and the contact forces `forces1`: by the rule's own constant average acceleration
    /// (a linear one for the recorded acceleration, and linear contact forces), so that it
    /// reaches the step's end exactly and the records inside join those at its ends.
    pub(super) fn at(
        &mut self,
        [tau, dt]: [f64; 2],
        a1: &[f64],
        forces1: &[f64],
    ) -> ([&[f64]; 3], &[f64]) {
        let s = tau / dt;
        let [u, v, a] = &self.start;
        let [ui, vi, ai] = &mut self.state;
        for i in 0..u.len() {
            let mean = 0.5 * (a[i] + a1[i]);
            ui[i] = u[i] + tau * v[i] + 0.5 * tau * tau * mean;
            vi[i] = v[i] + tau * mean;
            ai[i] = a[i] + s * (a1[i] - a[i]);
        }
        self.forces_at.clear();
        let between = self.forces.iter().zip(forces1);
        self.forces_at
            .extend(between.map(|(f0, f1)| f0 + (f1 - f0) * s));
        let [ui, vi, ai] = &self.state;
        ([ui, vi, ai], &self.forces_at)
    }
}

impl Simulation<'_> {
    /// The times (s) at which some wheel is within reach of a rail defect's stretch
    /// ([`fine_spans`]); all time when a feature acts anywhere (a flat, a roughness) or the
    /// train stands (`Setup::coarse` asks for no coarse step then).
    pub(super) fn fine_spans(&self) -> Vec<(f64, f64)> {
        match self.profile.rail_spans().filter(|_| self.speed > 0.0) {
            Some(stretches) => fine_spans(
                &stretches,
                (0..self.vehicle.wheels.len()).map(|j| self.wheel_x(j, 0.0)),
                self.speed,
            ),
            None => vec![(f64::NEG_INFINITY, f64::INFINITY)],
        }
    }
}

/// The times (s) at which a wheel starting at one of `starts` (m, at t = 0) and running at
/// `speed` (m/s, > 0) is within reach of one of the rail defects' `stretches`
/// (`SeenProfile::rail_spans`): from [`LEAD_TIME`] before it reaches the stretch until
/// [`RING_TIME`] after it leaves, merged, in increasing time; empty on level rail.
pub(in crate::track) fn fine_spans(
    stretches: &[(f64, f64)],
    starts: impl Iterator<Item = f64> + Clone,
    speed: f64,
) -> Vec<(f64, f64)> {
    let mut spans: Vec<(f64, f64)> = stretches
        .iter()
        .flat_map(|&(from, to)| {
            starts.clone().map(move |x0| {
                (
                    (from - x0) / speed - LEAD_TIME,
                    (to - x0) / speed + RING_TIME,
                )
            })
        })
        .collect();
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (a, b) in spans {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    merged
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::integrator::newmark_corrector;

    /// The state inside a step joins the step's ends: at its end it is the Newmark
    /// corrector's displacement and velocity, at its start the step's own.
    #[test]
    fn the_state_inside_a_step_joins_its_ends() {
        let (dt, u1) = (1e-3, vec![2e-3, -1e-3]);
        let (u0, v0, a0) = (vec![1e-3, 0.5e-3], vec![0.2, -0.4], vec![30.0, -5.0]);
        let (mut u, mut v, mut a) = (u0.clone(), v0.clone(), a0.clone());
        newmark_corrector(dt, [&mut u, &mut v, &mut a], &u1);
        let mut inside = Inside::new(2);
        inside.keep([&u0, &v0, &a0], &[10.0]);
        for (tau, end, force) in [(dt, [&u, &v, &a], 20.0), (0.0, [&u0, &v0, &a0], 10.0)] {
            let (state, forces) = inside.at([tau, dt], &a, &[20.0]);
            for (c, bound) in [1e-15, 1e-12, 1e-9].into_iter().enumerate() {
                for i in 0..2 {
                    assert!((state[c][i] - end[c][i]).abs() <= bound, "{c} at {tau}");
                }
            }
            assert!((forces[0] - force).abs() <= 1e-12);
        }
    }

    /// The fine spans are found in increasing time: an interval meets a span it touches.
    #[test]
    fn fine_spans_meet_the_intervals_that_touch_them() {
        let mut spans = FineSpans::new(vec![(1.0, 2.0), (3.0, 3.5)]);
        let asked = [
            (0.0, 0.9),
            (0.9, 1.0),
            (1.5, 1.6),
            (2.1, 2.9),
            (3.4, 4.0),
            (4.0, 5.0),
        ];
        let met: Vec<bool> = asked.iter().map(|&(a, b)| spans.meets(a, b)).collect();
        assert_eq!(met, [false, true, true, false, true, false]);
    }
}
