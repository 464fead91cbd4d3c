//! The indicators of a prediction: every passage's receivers assessed (ISO 2631-2, DIN
//! 4150, FTA, PPV, spectra) and the PPV decay with distance fitted.

use rayon::prelude::*;

use super::soil_method::SoilPassage;
use super::track_stage::Passage;
use super::{PassageResult, PredictionError, train_geometry};
use crate::building::indoor::assess_all;
use crate::metrics::assessment::{AssessmentConfig, ReceiverIndicators, assess_receiver};
use crate::metrics::decay::fit_decay;
use crate::metrics::record::ReceiverTrace;
use crate::scenario::{Built, Scenario};

/// The indicators of each of `passages` from its soil results `soil` (records of step
/// `dt`) at the receivers of `built`, and the receivers' distances from the track.
pub(super) fn passages(
    built: &Built,
    passages: Vec<Passage>,
    soil: Vec<SoilPassage>,
    dt: f64,
) -> Result<(Vec<PassageResult>, Vec<f64>), PredictionError> {
    let acfg = assessment_config(&built.resolved);
    let distances: Vec<f64> = built.resolved.receivers.iter().map(|r| r.y.abs()).collect();
    let mut results = Vec::new();
    for (p, out) in passages.into_iter().zip(soil) {
        let kind = p.kind;
        let traces = &out.traces;
        let dt = traces.time.get(1).map_or(dt, |t1| t1 - traces.time[0]);
        let components = |r: usize| [0, 1, 2].map(|c| traces.component(r, c));
        // Each receiver's indicators are a few filters and spectra of its own record.
        let indicators = (traces.names.par_iter().enumerate())
            .map(|(r, name)| {
                let [vx, vy, vz] = components(r);
                let trace = ReceiverTrace::xyz(name, &vx, &vy, &vz);
                assess_receiver(&trace, dt, &acfg).map_err(|source| PredictionError::Indicators {
                    receiver: name.clone(),
                    passage: kind,
                    source,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let records: Vec<_> = (traces.names.iter().enumerate())
            .filter(|(_, name)| {
                built
                    .resolved
                    .buildings
                    .iter()
                    .any(|b| &b.receiver == *name)
            })
            .map(|(r, name)| (name, components(r)))
            .collect();
        let receivers: Vec<ReceiverTrace> = records
            .iter()
            .map(|(name, [vx, vy, vz])| ReceiverTrace::xyz(name, vx, vy, vz))
            .collect();
        let buildings =
            assess_all(&built.resolved.buildings, &receivers, dt, &acfg).map_err(|source| {
                PredictionError::Building {
                    passage: kind,
                    source,
                }
            })?;
        let points: Vec<(f64, f64)> = distances
            .iter()
            .zip(&indicators)
            .filter(|(d, _)| **d > 0.0)
            .map(|(d, i)| (*d, vector_ppv(i)))
            .collect();
        let decay = if points.len() >= 2 {
            fit_decay(&points).ok()
        } else {
            None
        };
        results.push(PassageResult {
            kind,
            track: p.track,
            loads: p.loads,
            traces: out.traces,
            ppv_map: out.ppv_map,
            frames: out.frames,
            indicators,
            decay,
            buildings,
        });
    }
    Ok((results, distances))
}

/// The assessment settings of scenario `s`: its `[assessment]`, the train's geometry
/// filled in from `[train]` where not given.
pub fn assessment_config(s: &Scenario) -> AssessmentConfig {
    let mut acfg: AssessmentConfig = s.assessment.clone().unwrap_or_default();
    if acfg.train.is_none() {
        acfg.train = train_geometry(s);
    }
    acfg
}

/// PPV in vector form (Swiss standard), the PPV the prediction reports and maps.
pub fn vector_ppv(i: &ReceiverIndicators) -> f64 {
    i.ppv
        .vector
        .as_ref()
        .map_or(i.ppv.max_component.value, |p| p.value)
}

/// [`vector_ppv`] of the velocity as a DIN 45669-1 meter records it.
pub fn measured_vector_ppv(i: &ReceiverIndicators) -> f64 {
    let m = &i.ppv.measured;
    m.vector.as_ref().map_or(m.max_component.value, |p| p.value)
}
