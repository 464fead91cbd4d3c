//! Assembly step 2: the stable time step of the centred central difference with lagged
//! stiffness-proportional damping, from each stiffness's highest element frequency.

use super::stiffness::combine;
use super::{ElementStiffness, ModelError, ModelOptions};
use crate::soil::element::{self, Coords, Element, Soil};
use crate::soil::material::Material;

/// The step (the user's, refused above the limit, or `safety` times the limit) and the limit.
pub(super) fn choose(
    stiffnesses: &[ElementStiffness],
    opts: &ModelOptions,
) -> Result<(f64, f64), ModelError> {
    let dt_limit = stiffnesses
        .iter()
        .map(|k| stable_step(k.omega_max, k.beta as f64))
        .fold(f64::INFINITY, f64::min);
    let dt = match opts.dt {
        Some(dt) if dt > dt_limit => {
            return Err(ModelError::StepAboveLimit {
                dt,
                limit: dt_limit,
            });
        }
        Some(dt) => dt,
        None => opts.safety * dt_limit,
    };
    Ok((dt, dt_limit))
}

/// Stable step with lagged stiffness damping `beta` for an element whose highest angular
/// frequency is `omega_max`.
fn stable_step(omega_max: f64, beta: f64) -> f64 {
    let xi = beta * omega_max / 2.0;
    2.0 / omega_max * ((1.0 + xi * xi).sqrt() - xi)
}

/// The stable step of one box element of `material` with edges `size` (m): the run's step
/// estimated before a mesh exists (the smallest element and the fastest material).
pub fn box_step(material: &Material, size: [f64; 3]) -> f64 {
    let x: Coords = std::array::from_fn(|n| {
        std::array::from_fn(|i| 0.5 * (Soil::REFERENCE[n][i] + 1.0) * size[i])
    });
    let Ok(ints) = element::integrate(&x) else {
        return 0.0;
    };
    let k = combine(material, &ints.k_lambda, &ints.k_mu);
    let masses = ints.volume_share.map(|v| v * material.density);
    let dt = stable_step(element::max_frequency(&k, &masses), material.beta);
    // A stiffness past f32's range has no frequency: its step is none, not unknown (a NaN
    // would drop out of the callers' minimum and hide the material).
    if dt > 0.0 { dt } else { 0.0 }
}
