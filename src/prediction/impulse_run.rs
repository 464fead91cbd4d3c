//! The impulse runs of the transfer method: the site's quarter model (and the far model, for
//! the far stretch) struck at every loaded sleeper, its responses taken from a given
//! folder, the cache, or a run. Made once per prediction, for the foundation fit and the
//! transfer method's convolution alike.

use std::path::PathBuf;
use std::time::Instant;

use super::soil_method::note_model;
use super::transfer::impulse::ImpulseModel;
use super::transfer::{self, TransferFunctions, TransferOrigin, TransferPlan};
use super::{PredictionError, RunContext};
use crate::scenario::{
    CouplingConfig, DEFAULT_COARSENING, MeshSpec, Scenario, TransferConfig, far_mesh,
};

/// The impulse run's plan, quarter model and responses: made once per prediction, for the
/// foundation fit and the transfer method alike.
pub struct PreparedTransfer {
    /// The generated mesh the ground is the same on from every loaded sleeper.
    pub mesh: MeshSpec,
    /// The recorded points: the receivers', the surface map's and the footprints'.
    pub plan: TransferPlan,
    /// The quarter model struck by the impulse.
    pub impulse: ImpulseModel,
    /// Its impulse responses at the recorded points.
    pub functions: TransferFunctions,
    /// Where the responses came from: a given folder, the cache, or this run.
    pub origin: TransferOrigin,
    /// The impulse responses' length (s): the resolved `transfer.duration`.
    pub impulse_length: f64,
    /// Wall times of its parts (s), named without a stage: the stage reporting them
    /// prefixes its own name.
    pub times: Vec<(String, f64)>,
}

/// Plans the impulse run of `sleepers` on the invariant mesh `mesh` and takes its
/// responses from `opts.transfer_dir`, the cache, or a run on `backend`.
pub fn prepare_transfer(
    s: &Scenario,
    mesh: &MeshSpec,
    coupling: &CouplingConfig,
    sleepers: &[f64],
    ctx: RunContext,
) -> Result<PreparedTransfer, PredictionError> {
    let (plan, impulse_length) = near_plan(s, mesh, coupling, sleepers);
    let given = ctx.opts.transfer_dir.clone();
    impulse_run(s, mesh, plan, coupling, impulse_length, given, false, ctx)
}

/// The near impulse run's plan of `sleepers` on the invariant mesh `mesh`, and the length
/// of its responses (s).
fn near_plan(
    s: &Scenario,
    mesh: &MeshSpec,
    coupling: &CouplingConfig,
    sleepers: &[f64],
) -> (TransferPlan, f64) {
    let cfg = s.transfer.clone().unwrap_or_default();
    // The surface grid is recorded whether or not this run writes surface fields, so that
    // the impulse model (and its cache key) does not depend on the outputs asked for.
    let with_map = cfg.map_length > 0.0;
    let footprint = [coupling.footprint_length, coupling.footprint_width];
    let plan = TransferPlan::new(
        s,
        mesh,
        sleepers,
        footprint,
        &cfg,
        s.defect_section(),
        with_map,
    );
    let length = transfer::impulse::duration(s, &plan, &cfg);
    (plan, length)
}

/// The near impulse model of `sleepers` on the invariant mesh `mesh`, built as
/// [`prepare_transfer`] builds it, not run.
pub(super) fn near_impulse_model(
    s: &Scenario,
    mesh: &MeshSpec,
    coupling: &CouplingConfig,
    sleepers: &[f64],
) -> Result<ImpulseModel, PredictionError> {
    let (plan, length) = near_plan(s, mesh, coupling, sleepers);
    build_impulse(s, mesh, &plan, coupling, length)
}

/// The impulse model of `plan` on `mesh`, a receiver outside it named as the user gave it.
fn build_impulse(
    s: &Scenario,
    mesh: &MeshSpec,
    plan: &TransferPlan,
    coupling: &CouplingConfig,
    length: f64,
) -> Result<ImpulseModel, PredictionError> {
    ImpulseModel::build(s, mesh, plan, coupling, length)
        .map_err(|e| plan.name_receiver(e, &s.receivers).into())
}

/// The far model's impulse run for the sleepers at `sleepers` (the far stretch), serving
/// the receivers and surface grid of the near plan `near`: from `<--transfer>/far` when
/// that holds it, the cache, or a run on `backend`.
pub(super) fn prepare_far(
    s: &Scenario,
    near: &PreparedTransfer,
    coupling: &CouplingConfig,
    sleepers: &[f64],
    ctx: RunContext,
) -> Result<PreparedTransfer, PredictionError> {
    let cfg = s.transfer.clone().unwrap_or_default();
    let plan = TransferPlan::far(s, sleepers, &near.plan);
    let h = cfg
        .far_element_size
        .unwrap_or(DEFAULT_COARSENING * near.mesh.element_size);
    let mesh = far_mesh(&near.mesh, h, plan.reach() + coupling.footprint_length);
    let auto = TransferConfig {
        duration: None,
        ..cfg
    };
    let length = transfer::impulse::duration(s, &plan, &auto);
    // The far model takes its own stable step.
    let mut q = s.clone();
    q.solver.dt = None;
    let given = ctx
        .opts
        .transfer_dir
        .as_ref()
        .map(|d| d.join("far"))
        .filter(|d| d.join(transfer::store::META_FILE).exists());
    impulse_run(&q, &mesh, plan, coupling, length, given, true, ctx)
}

/// Builds the impulse model of `plan` on `mesh` (the far model's when `far`) and takes its
/// responses from `given` (key checked), the cache, or a run on `backend`.
#[allow(clippy::too_many_arguments)]
fn impulse_run(
    s: &Scenario,
    mesh: &MeshSpec,
    plan: TransferPlan,
    coupling: &CouplingConfig,
    length: f64,
    given: Option<PathBuf>,
    far: bool,
    ctx: RunContext,
) -> Result<PreparedTransfer, PredictionError> {
    let observer = ctx.observer;
    let (model, functions) = if far {
        ("far model", "far transfer functions")
    } else {
        ("impulse model", "transfer functions")
    };
    let start = Instant::now();
    let impulse = build_impulse(s, mesh, &plan, coupling, length)?;
    for w in &impulse.ground.built().warnings {
        observer.warn(w.clone());
    }
    note_model(
        observer,
        impulse.ground.built(),
        &format!("{model} (quarter)"),
    );
    if let Some(engine) = impulse.ground.engine() {
        observer.note(format!("{model} (quarter): the impulse runs on {engine}"));
    }
    let mut times = vec![(model.to_string(), start.elapsed().as_secs_f64())];
    let start = Instant::now();
    let (t, origin) = transfer_functions(&impulse, given.as_deref(), ctx)?;
    times.push((functions.to_string(), start.elapsed().as_secs_f64()));
    Ok(PreparedTransfer {
        mesh: mesh.clone(),
        plan,
        impulse,
        functions: t,
        origin,
        impulse_length: length,
        times,
    })
}

/// The impulse responses of `impulse`: from `given` (key checked), the cache, or a run on
/// `backend` (then cached).
fn transfer_functions(
    impulse: &ImpulseModel,
    given: Option<&std::path::Path>,
    ctx: RunContext,
) -> Result<(TransferFunctions, TransferOrigin), PredictionError> {
    let RunContext {
        backend,
        opts,
        observer,
    } = ctx;
    if let Some(dir) = given {
        let t = transfer::store::load(dir)?;
        transfer::impulse::check_key(&t, &impulse.key, &dir.display().to_string())?;
        return Ok((t, TransferOrigin::Given(dir.to_path_buf())));
    }
    if let Some(cache) = &opts.cache {
        match transfer::store::lookup(cache, &impulse.key) {
            transfer::store::Lookup::Hit(t) => {
                observer.note(format!(
                    "transfer functions: cache hit {}",
                    &impulse.key[..16]
                ));
                return Ok((
                    t,
                    TransferOrigin::Cache(transfer::store::cache_entry(cache, &impulse.key)),
                ));
            }
            transfer::store::Lookup::Damaged(e) => observer.warn(format!(
                "cache entry not used: {e}; the transfer functions are computed again and replace it"
            )),
            transfer::store::Lookup::Miss => {}
        }
    }
    let steps = impulse.steps().1;
    let pb = observer.progress("soil (impulse)", steps as u64);
    let (t, wall) = impulse
        .run(backend, Some(&*pb))
        .map_err(PredictionError::Impulse)?;
    drop(pb);
    let element_steps = (impulse.ground.elements() * steps) as f64;
    let cached = match &opts.cache {
        Some(cache) => match transfer::store::save_to_cache(cache, &t) {
            Ok(p) => Some(p),
            Err(e) => {
                observer.warn(format!("transfer functions not cached: {e}"));
                None
            }
        },
        None => None,
    };
    Ok((
        t,
        TransferOrigin::Computed {
            wall_s: wall,
            element_steps_per_s: element_steps / wall.max(1e-9),
            backend: backend.record().to_string(),
            cached,
        },
    ))
}
