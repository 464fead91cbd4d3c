//! The model a run's soil stage steps longest, built as the run builds it and not run: what
//! `railvib bench --scenario` times, so that the kernels' speed on a user's own site (graded,
//! layered, its element matrices by the thousand) can be told from their speed on the
//! bench's uniform block.

use super::ground::Ground;
use super::impulse_run::near_impulse_model;
use super::soil_stage::choose_method;
use super::{PredictionError, resolve};
use crate::scenario::{Budget, Scenario, SoilMethod};
use crate::soil::loads::LoadSet;
use crate::solver::backend::{Backend, BackendError, Stepper};

/// A soil model of a scenario's run, ready to step.
pub struct SteppedModel {
    /// Its part in the run, in words.
    pub role: String,
    /// The ground it steps, on the scenario's element family.
    pub ground: Ground,
    /// How many times the run steps it (the passages of a direct run).
    pub runs: usize,
    /// The content key of its responses (the near impulse run's; hex SHA-256): the name of
    /// their transfer-function cache entry.
    pub key: Option<String>,
    /// Its loads: the impulse, the `[[loads]]`, or none for a direct run's model (each
    /// passage brings its sleeper loads; their pass is a small part of a step).
    loads: LoadSet,
    /// Whether the run records the PPV map at its surface points.
    map: bool,
}

impl SteppedModel {
    /// The model of `scenario`'s soil stage that takes the most steps: the near impulse
    /// run's quarter model when the soil stage takes transfer functions (the foundation's
    /// fit strikes the same one), each passage's model when it runs direct (`method`
    /// overrides `transfer.method`, as `--method` does), the model of the `[[loads]]` of a
    /// scenario without a train. A direct run's record is `budget`'s estimate of the
    /// passage (`scenario`'s budget: the vehicle/track stage, not run here, sets it in a
    /// prediction).
    pub fn of(
        scenario: &Scenario,
        method: Option<SoilMethod>,
        budget: &Budget,
    ) -> Result<Self, PredictionError> {
        if scenario.train.is_none() {
            let ground = Ground::of(scenario.build()?)?;
            return Ok(SteppedModel {
                role: "the soil run of the scenario's [[loads]]".to_string(),
                loads: ground.loads().clone(),
                ground,
                runs: 1,
                key: None,
                map: true,
            });
        }
        let (mut s, coupling, _) = resolve(scenario)?;
        let (Some(train), Some(track), Some(defects)) = (&s.train, &s.track, &s.defects) else {
            return Err(PredictionError::NoTrain);
        };
        let sleepers = crate::track::exported_sleepers(train, track, defects)?;
        let cfg = s.transfer.clone().unwrap_or_default();
        let (choice, invariant) = choose_method(&s, &cfg, method, &sleepers, &coupling)?;
        if let Some(mesh) = invariant {
            let impulse = near_impulse_model(&s, &mesh, &coupling, &sleepers)?;
            return Ok(SteppedModel {
                role: format!(
                    "the near impulse run of the transfer method, on the quarter model ({})",
                    choice.reason
                ),
                ground: impulse.ground,
                runs: 1,
                key: Some(impulse.key),
                loads: impulse.loads,
                map: false,
            });
        }
        s.solver.duration.get_or_insert(budget.dt * budget.steps);
        Ok(SteppedModel {
            role: format!("each passage's direct run ({})", choice.reason),
            ground: Ground::of(s.build()?)?,
            runs: budget.passages,
            key: None,
            loads: LoadSet::default(),
            map: true,
        })
    }

    /// Starts its run from rest on `backend`.
    pub fn stepper<'a>(
        &'a self,
        backend: &'a Backend,
    ) -> Result<Box<dyn Stepper + 'a>, BackendError> {
        self.ground.stepper(backend, &self.loads, self.map)
    }
}
