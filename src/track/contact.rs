//! Wheel/rail Hertz contact: F = K_H delta^(3/2) for a compression delta > 0, else 0.

use super::config::ContactConfig;

/// Hertz constant K_H (N/m^1.5) of a wheel of rolling radius `wheel_radius` on a rail of
/// crown radius `rail_crown_radius`: K_H = (4/3) E* sqrt(R_e) with E* = E / (2 (1 - nu^2))
/// (same steel on both bodies) and the equivalent radius R_e = sqrt(R_wheel R_crown) of the
/// elliptical contact (Johnson, Contact Mechanics, eq. 4.30, ellipticity factor taken as 1).
pub fn hertz_constant(config: &ContactConfig, wheel_radius: f64) -> f64 {
    if let Some(k) = config.hertz_constant {
        return k;
    }
    let e_star = config.young / (2.0 * (1.0 - config.poisson * config.poisson));
    let r_e = (wheel_radius * config.rail_crown_radius).sqrt();
    4.0 / 3.0 * e_star * r_e.sqrt()
}

/// Hertz law for one wheel.
#[derive(Debug, Clone, Copy)]
pub struct Hertz {
    /// K_H in N/m^1.5.
    pub constant: f64,
}

impl Hertz {
    /// Contact force for compression `delta` (0 when the wheel has left the rail).
    pub fn force(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            self.constant * delta * delta.sqrt()
        } else {
            0.0
        }
    }

    /// Compression under a force `force` >= 0.
    pub fn compression(&self, force: f64) -> f64 {
        (force.max(0.0) / self.constant).powf(2.0 / 3.0)
    }

    /// Tangent stiffness dF/d delta.
    pub fn tangent(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            1.5 * self.constant * delta.sqrt()
        } else {
            0.0
        }
    }

    /// Solves f = K_H (free - compliance f)^(3/2) for f >= 0: the contact force when the
    /// compression would be `free` without contact force and drops by `compliance` per
    /// newton of it. The right side decreases in f, so the root is unique; Newton from the
    /// linear estimate is safeguarded by bisection.
    pub fn solve(&self, free: f64, compliance: f64) -> f64 {
        if free <= 0.0 {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0, free / compliance);
        let mut f = self.force(free).min(hi);
        for _ in 0..60 {
            let delta = free - compliance * f;
            let g = f - self.force(delta);
            if g > 0.0 {
                hi = f
            } else {
                lo = f
            }
            let dg = 1.0 + compliance * self.tangent(delta);
            let mut next = f - g / dg;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - f).abs() <= 1e-13 * next.abs().max(1.0) {
                return next;
            }
            f = next;
        }
        f
    }
}
