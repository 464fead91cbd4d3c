//! The memory and time a run will take, estimated from the scenario before anything large
//! is built: elements and nodes from the mesh table, steps from the duration and the
//! stability limit of the smallest element in the fastest material, load and record buffers,
//! the vehicle/track model. A run past the memory limit is refused with the fields that drive
//! it, instead of aborting in the middle of an allocation; [`transfer`] adds the transfer
//! method's impulse runs and convolution. The estimated wall time and the field output's
//! files and bytes let the CLI ask before a run that would take long or fill a disk.

mod memory;
mod soil_size;
mod transfer;

use std::fmt;

pub use memory::{MemoryLimit, MemorySizeError, available_memory, in_units, parse_memory};
use soil_size::{SoilSize, min_edge};

use super::{MeshConfig, Scenario, ScenarioError};
use crate::soil::damping::Band;
use crate::soil::model::box_step;
use crate::soil::spectral::spectral_box_step;
use crate::solver::cpu::apply_spectral_stiffness;
use crate::track::SleeperLoads;

/// Bytes per element of the soil stage: the connectivity (mesh, model, the solver's sorted
/// copy), kind, region and colour indices and the boundary tags (about 3 x 32 + 24 B).
const BYTES_PER_ELEMENT: f64 = 120.0;
/// Bytes per node: coordinates (mesh and model), lumped mass, damping and update
/// coefficients, displacement, previous displacement and internal force.
const BYTES_PER_NODE: f64 = 130.0;
/// Bytes per distinct element shape: a 24 x 24 f32 stiffness matrix and its lookup key.
const BYTES_PER_SHAPE: f64 = 2600.0;
/// Bytes per vehicle/track degree of freedom: the banded factorisation and the state vectors.
const BYTES_PER_TRACK_DOF: f64 = 800.0;
/// The program itself: libraries, runtime, the wgpu instance (21 MB resident measured on
/// the tiny end-to-end scenario, whose model is a few hundred kB).
const BYTES_BASE: f64 = 24e6;
/// Element-steps per second of one CPU thread: the default's near impulse model (750 000
/// hex8, 3 920 steps) took 62-103 s on 2 threads of the 2-core EPYC, 1.4-2.4e7 a thread as
/// the machine swung (BENCHMARKS.md); the estimate takes the slow end's side.
const ELEMENT_STEPS_PER_THREAD_S: f64 = 1.6e7;
/// GLL point-steps per second of one CPU thread on spectral elements: 27-32 M on 2 threads
/// at N = 2-3 (the default site, the Gmsh trench and embankment), 57 M at N = 4.
const GLL_POINT_STEPS_PER_THREAD_S: f64 = 1.4e7;
/// Track degree-of-freedom steps per second of one thread in the vehicle/track stage: the
/// default's passages (2 616 dofs, 226 116 steps each) side by side on the 2-core EPYC,
/// 3.0-3.9e7 a thread (the track_passage bench alone and beside a second copy).
const TRACK_DOF_STEPS_PER_THREAD_S: f64 = 3.4e7;
/// A coarse vehicle/track step's cost in fine ones: its contact's local responses are
/// longer and it takes more contact iterations (164 against 68 us a step on the default's
/// smooth passage, docs/method/vehicle-track.md "Coarse steps away from the defects").
const COARSE_STEP_COST: f64 = 2.4;
/// Bytes of a VTU surface frame per point (base64 coordinates, velocity, the quads) and
/// per file (header, the .pvd's line).
const VTU_BYTES_PER_POINT: f64 = 64.0;
const VTU_BYTES_PER_FILE: f64 = 2048.0;
/// Above these the CLI asks for `--yes` (an estimate past them is a likely mistake: a
/// speed, duration or interval off by orders of magnitude): the wall time, the share of
/// the memory limit, the field output's files and bytes.
pub const LONG_RUN_S: f64 = 15.0 * 60.0;
/// The share of the memory limit past which the CLI asks (see [`LONG_RUN_S`]).
pub const LARGE_MEMORY_SHARE: f64 = 0.5;
/// The field files past which the CLI asks (see [`LONG_RUN_S`]).
pub const MANY_FILES: f64 = 2000.0;
/// The field output's bytes past which the CLI asks (see [`LONG_RUN_S`]): 4 GiB.
pub const MANY_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// One part of the memory, with the fields that set its size.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// What takes the memory, in words ("impulse responses").
    pub what: &'static str,
    /// Its estimated size (bytes).
    pub bytes: f64,
    /// What it is made of and the scenario fields that drive it.
    pub drivers: String,
}

/// A run's estimated size.
#[derive(Debug, Clone, PartialEq)]
pub struct Budget {
    /// Soil elements of the model.
    pub elements: f64,
    /// Nodes, or GLL points with spectral elements (`spectral_order`).
    pub nodes: f64,
    /// `solver.spectral_order`.
    pub spectral_order: Option<usize>,
    /// Estimated soil time step (s) and steps per passage.
    pub dt: f64,
    /// Soil steps per passage.
    pub steps: f64,
    /// Passages run (the defect's and the smooth reference's).
    pub passages: usize,
    /// The memory, part by part.
    pub parts: Vec<Part>,
    /// The stages' work, for the wall time.
    pub stages: Vec<Stage>,
    /// What the field output writes.
    pub output: Output,
    /// The fields that set the step count, for the messages.
    steps_drivers: String,
}

/// One stage's estimated wall time on one CPU thread, with the fields that set it.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    /// The stage in words ("impulse run").
    pub what: &'static str,
    /// Its estimated wall time on one CPU thread (s).
    pub thread_seconds: f64,
    /// What it is made of and the scenario fields that drive it.
    pub drivers: String,
}

/// The field output's files and bytes (the VTU series), with the fields that set them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Output {
    /// Files written.
    pub files: f64,
    /// Their size (bytes).
    pub bytes: f64,
    /// The scenario fields that set them.
    pub drivers: String,
}

/// What the loads make of the record.
struct Loading {
    /// The record's length (s) and the fields that set it.
    duration: f64,
    duration_field: &'static str,
    /// The loads (sleepers or `[[loads]]`) whose histories the soil stage holds.
    n_loads: f64,
    passages: usize,
}

/// A run that does not fit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the run needs about {} but {limit}: {parts}. Nothing was built or written", in_units(*.needed))]
pub struct BudgetError {
    /// The memory the run needs (bytes).
    pub needed: f64,
    /// The limit it is past.
    pub limit: MemoryLimit,
    /// The largest parts, with the fields that drive them.
    pub parts: String,
}

/// Seconds as "0.35 s", "4.2 s", "42 s", "12.5 min", "3.2 h" or "4.1 days".
pub fn duration(s: f64) -> String {
    match s {
        s if !s.is_finite() => "unbounded time".to_string(),
        s if s >= 2.0 * 86400.0 => format!("{:.1} days", s / 86400.0),
        s if s >= 2.0 * 3600.0 => format!("{:.1} h", s / 3600.0),
        s if s >= 120.0 => format!("{:.1} min", s / 60.0),
        s if s >= 10.0 => format!("{s:.0} s"),
        s if s >= 1.0 => format!("{s:.1} s"),
        s => format!("{s:.2} s"),
    }
}

/// 1234567 -> "1.23 M".
fn count(n: f64) -> String {
    match n {
        n if !n.is_finite() => "unbounded".to_string(),
        n if n >= 1e9 => format!("{:.3} G", n / 1e9),
        n if n >= 1e6 => format!("{:.3} M", n / 1e6),
        n if n >= 1e4 => format!("{:.1} k", n / 1e3),
        n => format!("{n:.0}"),
    }
}

impl Budget {
    /// Total estimated memory (bytes).
    pub fn bytes(&self) -> f64 {
        self.parts.iter().map(|p| p.bytes).sum()
    }

    /// Estimated wall time of the run on `threads` CPU threads (s), with a cold transfer
    /// cache (an upper bound where the impulse responses are cached).
    pub fn seconds(&self, threads: usize) -> f64 {
        self.stages.iter().map(|s| s.thread_seconds).sum::<f64>() / threads.max(1) as f64
    }

    /// Estimated wall time (s) of `steps` steps of the whole soil model (hex8 elements or
    /// GLL points, at the calibrated rates) on `threads` CPU threads.
    pub fn soil_seconds(&self, steps: f64, threads: usize) -> f64 {
        let (work, rate) = step_rate(self.spectral_order, self.elements, self.nodes);
        work * steps / (rate * threads.max(1) as f64)
    }

    /// Why the run is past what a user would ask for by mistake (see [`LONG_RUN_S`] and the
    /// limits beside it) on `threads` threads under `limit`, naming what makes it so; None
    /// when it is not.
    pub fn runaway(&self, threads: usize, limit: Option<MemoryLimit>) -> Option<String> {
        let mut why = Vec::new();
        let seconds = self.seconds(threads);
        if seconds > LONG_RUN_S {
            let longest = self
                .stages
                .iter()
                .max_by(|a, b| a.thread_seconds.total_cmp(&b.thread_seconds))
                .expect("a budget has stages");
            why.push(format!(
                "it would take about {} on {threads} CPU thread(s) (more than {:.0} min), most of it the {} ({})",
                duration(seconds),
                LONG_RUN_S / 60.0,
                longest.what,
                longest.drivers
            ));
        }
        if let Some(limit) = limit
            && self.bytes() > LARGE_MEMORY_SHARE * limit.bytes()
        {
            why.push(format!(
                "it would take about {}, more than half of the {} limit ({})",
                in_units(self.bytes()),
                in_units(limit.bytes()),
                self.largest_parts()
            ));
        }
        let o = &self.output;
        if o.files > MANY_FILES || o.bytes > MANY_BYTES {
            why.push(format!(
                "it would write {} field files, about {} ({})",
                count(o.files),
                in_units(o.bytes),
                o.drivers
            ));
        }
        (!why.is_empty()).then(|| why.join("; "))
    }

    /// The parts that take most of the memory, with their fields.
    fn largest_parts(&self) -> String {
        let needed = self.bytes();
        let mut parts: Vec<&Part> = self.parts.iter().collect();
        parts.sort_by(|a, b| b.bytes.total_cmp(&a.bytes));
        parts
            .iter()
            .filter(|p| p.bytes >= 0.1 * needed)
            .map(|p| format!("{} {} ({})", p.what, in_units(p.bytes), p.drivers))
            .collect::<Vec<_>>()
            .join("; ")
    }

    /// Refuses a run past `limit`, naming the parts that take most of it and their fields.
    pub fn check(&self, limit: MemoryLimit) -> Result<(), BudgetError> {
        let needed = self.bytes();
        if needed <= limit.bytes() {
            return Ok(());
        }
        Err(BudgetError {
            needed,
            limit,
            parts: format!("{}; steps: {}", self.largest_parts(), self.steps_drivers),
        })
    }
}

impl fmt::Display for Budget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self
            .parts
            .iter()
            .map(|p| format!("{} {}", p.what, in_units(p.bytes)))
            .collect();
        write!(
            f,
            "budget (estimated before building): {} elements, {} {}, {} steps of {:.3e} s x {} \
             passage(s); memory about {} ({}); about {} on {} CPU thread(s) ({}; with a cold \
             transfer cache); {} field files, about {}",
            count(self.elements),
            count(self.nodes),
            match self.spectral_order {
                None => "nodes".to_string(),
                Some(n) => format!("GLL points (spectral elements of order {n})"),
            },
            count(self.steps),
            self.dt,
            self.passages,
            in_units(self.bytes()),
            parts.join(", "),
            duration(self.seconds(rayon::current_num_threads())),
            rayon::current_num_threads(),
            self.stages
                .iter()
                .map(|s| format!(
                    "{} {}",
                    s.what,
                    duration(s.thread_seconds / rayon::current_num_threads() as f64)
                ))
                .collect::<Vec<_>>()
                .join(", "),
            count(self.output.files),
            in_units(self.output.bytes),
        )
    }
}

/// Memory of a hex8 soil model's elements and nodes (bytes), its element shapes aside.
pub fn hex8_model_bytes(elements: f64, nodes: f64) -> f64 {
    elements * BYTES_PER_ELEMENT + nodes * BYTES_PER_NODE
}

/// The work of one step of a soil model of `elements` elements and `nodes` nodes (GLL
/// points with spectral elements of `spectral_order`): element-steps (hex8) or GLL
/// point-steps (spectral), and their rate per second of one thread.
fn step_rate(spectral_order: Option<usize>, elements: f64, nodes: f64) -> (f64, f64) {
    match spectral_order {
        None => (elements, ELEMENT_STEPS_PER_THREAD_S),
        Some(_) => (nodes, GLL_POINT_STEPS_PER_THREAD_S),
    }
}

/// Estimated wall time (s) of `element_steps` hex8 element-steps on `threads` CPU threads.
pub fn hex8_seconds(element_steps: f64, threads: usize) -> f64 {
    element_steps / (ELEMENT_STEPS_PER_THREAD_S * threads.max(1) as f64)
}

impl Scenario {
    /// The band-limited damping's band as the build will choose it (`damping_band`), with
    /// what the region of interest resolves estimated from the smallest element edge `h`
    /// and the slowest material (a band no lower than the build's: a step no longer).
    fn budget_damping_band(&self, h: f64) -> Option<Band> {
        self.damping_band_over(self.resolved_hz(h))
    }

    /// The highest frequency a model whose smallest edge is `h` resolves in the slowest
    /// material (Hz), as the build reckons it.
    fn resolved_hz(&self, h: f64) -> f64 {
        let per_element = self.mesh.elements_per_wavelength() / self.solver.spacings_per_element();
        self.soil.cs_min() / (per_element * h)
    }

    /// The stable step of the model of `soil` (s), unless `solver.dt` is given, with the
    /// fields that set it.
    fn budget_step(&self, soil: &SoilSize, given: Option<f64>) -> (f64, String) {
        let spacing = soil.min_spacing;
        let h = min_edge(soil);
        let band = self.budget_damping_band(h);
        // The fastest material in the smallest element sets the stable step.
        let (limit, fastest) = soil
            .materials
            .iter()
            .map(|&i| {
                let m = &self.soil.materials[i];
                let step = match self.solver.spectral_order {
                    None => box_step(m, spacing, band),
                    Some(n) => spectral_box_step(m, spacing, n, band, apply_spectral_stiffness),
                };
                (step, i)
            })
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        let m = &self.soil.materials[fastest];
        match given {
            Some(dt) => (dt, "solver.dt".to_string()),
            None => (
                self.solver.safety * limit,
                format!(
                    "solver.safety x the stability limit of the smallest element ({h:.3} m: \
                     mesh.element_size{}) in soil.materials[{fastest}] '{}' (c_p = {:.4e} m/s: \
                     young, poisson, density)",
                    if self.solver.spectral_order.is_some() {
                        ", as a spectral element: solver.spectral_order"
                    } else {
                        ""
                    },
                    m.name,
                    m.cp()
                ),
            ),
        }
    }

    /// Memory of the soil model of `soil`: connectivity, nodes, element shapes.
    fn model_bytes(&self, soil: &SoilSize) -> f64 {
        // A spectral element adds its GLL connectivity (4 B per point) and a shape its
        // geometric factors (40 B per point).
        let per_point = self
            .solver
            .spectral_order
            .map_or(0.0, |n| (n + 1).pow(3) as f64);
        hex8_model_bytes(soil.elements, soil.nodes)
            + soil.elements * 4.0 * per_point
            + soil.shapes * (BYTES_PER_SHAPE + 40.0 * per_point)
    }

    /// Estimates the run's memory, wall time and field output before anything large is
    /// allocated. `given`: sleeper loads from `--from` (they set the duration and the load
    /// count of a train scenario instead of the vehicle/track stage).
    pub fn budget(&self, given: Option<&SleeperLoads>) -> Result<Budget, ScenarioError> {
        let soil = self.soil_size()?;
        let (dt, dt_drivers) = self.budget_step(&soil, self.solver.dt);
        let transfer_mesh = self.transfer_mesh();
        let far_length = match transfer_mesh {
            Some(_) => self.transfer.as_ref().map_or(0.0, |t| t.far_length),
            None => 0.0,
        };

        let mut parts = vec![Part {
            what: "program",
            bytes: BYTES_BASE,
            drivers: "libraries and runtime".to_string(),
        }];
        let mut stages = Vec::new();
        let loading = self.loading(given, far_length, &mut parts, &mut stages)?;
        let Loading {
            duration,
            duration_field,
            n_loads,
            passages,
        } = loading;
        let duration_field = if self.solver.duration.is_some() {
            "solver.duration"
        } else {
            duration_field
        };
        // A non-finite or zero step (an absurd material) is an unbounded run.
        let steps = if dt > 0.0 && dt.is_finite() {
            (duration / dt).ceil()
        } else {
            f64::INFINITY
        };
        let steps_drivers = format!(
            "{} = {duration:.4} s ({duration_field}) / {dt:.3e} s ({dt_drivers})",
            count(steps)
        );
        let fields = self.fields.clone().unwrap_or_default();
        let frames_per_passage = if self.train.is_some() && fields.vtu_interval > 0.0 {
            (duration / fields.vtu_interval).min(steps)
        } else {
            0.0
        };
        let frames_drivers = format!(
            "{} frames per passage x {passages} passage(s): the record's {duration:.4} s / \
             fields.vtu_interval = {:.3e} s",
            count(frames_per_passage),
            fields.vtu_interval
        );
        let record = transfer::Record {
            dt,
            duration,
            duration_field,
            passages,
            frames: frames_per_passage,
        };
        let output = match transfer_mesh {
            Some(mesh) => {
                let t = self.transfer_budget(mesh, &record)?;
                parts.extend(t.parts);
                stages.extend(t.stages);
                Output {
                    files: passages as f64 * frames_per_passage,
                    bytes: passages as f64
                        * frames_per_passage
                        * (t.map_points * VTU_BYTES_PER_POINT + VTU_BYTES_PER_FILE),
                    drivers: format!("{frames_drivers}, of {} map points", count(t.map_points)),
                }
            }
            // The transfer method builds the quarter models instead of the whole.
            None => {
                let (p, stage, o) = self.direct_budget(
                    &soil,
                    n_loads,
                    &record,
                    steps,
                    &steps_drivers,
                    &frames_drivers,
                );
                parts.extend(p);
                stages.push(stage);
                o
            }
        };
        let mut model = soil;
        self.spectral_points(&mut model);
        let receivers = self.receivers.len() as f64;
        parts.push(Part {
            what: "receiver records",
            // The solver's f32 samples and the times, kept for every passage.
            bytes: passages as f64 * steps * (receivers * 12.0 + 8.0),
            drivers: format!(
                "{} receivers x {} steps x {passages} passage(s): [[receivers]]",
                count(receivers),
                count(steps)
            ),
        });
        Ok(Budget {
            elements: model.elements,
            nodes: model.nodes,
            spectral_order: self.solver.spectral_order,
            dt,
            steps,
            passages,
            parts,
            stages,
            output,
            steps_drivers,
        })
    }

    /// The whole soil model the direct method runs (the transfer method builds its quarter
    /// models instead): its memory, the load histories' and the field frames', the soil
    /// stage's time and the field output; `steps` of the record, `n_loads` loads.
    fn direct_budget(
        &self,
        soil: &SoilSize,
        n_loads: f64,
        record: &transfer::Record,
        steps: f64,
        steps_drivers: &str,
        frames_drivers: &str,
    ) -> (Vec<Part>, Stage, Output) {
        let (passages, frames_per_passage) = (record.passages, record.frames);
        let fields = self.fields.clone().unwrap_or_default();
        let mut soil = soil.clone();
        self.spectral_points(&mut soil);
        let mut parts = vec![Part {
            what: "soil model",
            bytes: self.model_bytes(&soil),
            drivers: format!(
                "{} elements, {} nodes: {}",
                count(soil.elements),
                count(soil.nodes),
                match &self.mesh {
                    MeshConfig::Structured(_) =>
                        "mesh.length, mesh.width, mesh.depth, mesh.element_size, mesh.max_element_size",
                    MeshConfig::File(_) => "mesh.file",
                }
            ),
        }];
        parts.push(Part {
            what: "load histories",
            bytes: n_loads * steps * 4.0,
            drivers: format!("{} loads x {} steps", count(n_loads), count(steps)),
        });

        let (work, rate) = step_rate(self.solver.spectral_order, soil.elements, soil.nodes);
        let stage = Stage {
            what: "soil stage",
            thread_seconds: work * steps * passages as f64 / rate,
            drivers: format!(
                "{} elements x {} steps x {passages} passage(s); steps: {steps_drivers}",
                count(soil.elements),
                count(steps)
            ),
        };
        let mut output = Output::default();
        if frames_per_passage > 0.0 {
            let volume = if fields.volume_stride > 0 {
                frames_per_passage / fields.volume_stride as f64
            } else {
                0.0
            };
            parts.push(Part {
                what: "field frames",
                bytes: passages as f64
                    * (frames_per_passage * soil.surface_nodes + volume * soil.nodes)
                    * 12.0,
                drivers: format!("{frames_drivers}, fields.volume_stride"),
            });
            output = Output {
                files: passages as f64 * (frames_per_passage + volume),
                bytes: passages as f64
                    * ((frames_per_passage * soil.surface_nodes + volume * soil.nodes)
                        * VTU_BYTES_PER_POINT
                        + (frames_per_passage + volume) * VTU_BYTES_PER_FILE),
                drivers: format!("{frames_drivers}, fields.volume_stride"),
            };
        }
        (parts, stage, output)
    }

    /// What the loads make of the record: its length (and the fields that set it), the
    /// loads and the passages; a train's vehicle/track stage adds its memory to `parts`
    /// and its time to `stages`.
    fn loading(
        &self,
        given: Option<&SleeperLoads>,
        far_length: f64,
        parts: &mut Vec<Part>,
        stages: &mut Vec<Stage>,
    ) -> Result<Loading, ScenarioError> {
        Ok(match (&self.train, given) {
            (Some(_), Some(loads)) => {
                let coupling = self.coupling.clone().unwrap_or_default();
                Loading {
                    duration: self
                        .solver
                        .duration
                        .unwrap_or_else(|| coupling.duration(loads)),
                    duration_field: "the --from loads' duration + coupling.tail",
                    n_loads: loads.x.len() as f64,
                    passages: 1,
                }
            }
            (Some(train), None) => {
                let (loading, part, stage) = self.vehicle_track(train, far_length)?;
                parts.push(part);
                stages.push(stage);
                loading
            }
            (None, _) => Loading {
                duration: self.solver.duration.unwrap_or(0.0),
                duration_field: "solver.duration",
                n_loads: self.loads.len() as f64,
                passages: 1,
            },
        })
    }

    /// The vehicle/track stage of `train` (over the far stretch too, with `far_length`):
    /// the record it makes, its memory and its time.
    fn vehicle_track(
        &self,
        train: &crate::track::TrainConfig,
        far_length: f64,
    ) -> Result<(Loading, Part, Stage), ScenarioError> {
        // With a far stretch the vehicle/track stage exports its sleepers too.
        let track = match far_length > 0.0 {
            true => self.far_stretch_track(far_length),
            false => self.track.clone(),
        }
        .unwrap_or_default();
        let defects = self.defects.clone().unwrap_or_default();
        let coupling = self.coupling.clone().unwrap_or_default();
        let plan = crate::track::plan(train, &track, &defects)?;
        let passages = if coupling.reference && !defects.list.is_empty() {
            2
        } else {
            1
        };
        let columns = plan.exported_sleepers + plan.wheels + 2.0 * plan.train_dofs;
        let sizes = "train.units, train.cars, track.sleeper_spacing, \
                     track.export_from/export_to/lead_in/end_margin, transfer.far_length";
        let part = Part {
            what: "vehicle/track",
            bytes: passages as f64
                * (plan.track_dofs * BYTES_PER_TRACK_DOF + plan.rows * columns * 8.0),
            drivers: format!(
                "{} track dofs, {} output rows x {} columns per passage: {sizes}, \
                 track.output_interval",
                count(plan.track_dofs),
                count(plan.rows),
                count(columns)
            ),
        };
        let stage = Stage {
            what: "vehicle/track stage",
            thread_seconds: passages as f64
                * (plan.fine_steps + COARSE_STEP_COST * plan.coarse_steps)
                * plan.track_dofs
                / TRACK_DOF_STEPS_PER_THREAD_S,
            drivers: format!(
                "{} steps of {:.3e} s and {} coarse ones (away from the rail defects) over \
                 {:.1} s x {} track dofs: the train's travel (track.lead_in, \
                 export_from..export_to, the train's length) / train.speed_kmh; {sizes}",
                count(plan.fine_steps),
                plan.dt,
                count(plan.coarse_steps),
                plan.duration,
                count(plan.track_dofs)
            ),
        };
        let loading = Loading {
            duration: self
                .solver
                .duration
                .unwrap_or_else(|| coupling.record_length(plan.duration)),
            duration_field: "the passage (train length, track.export_from..export_to, track.lead_in, train.speed_kmh) + coupling.tail",
            n_loads: plan.exported_sleepers,
            passages,
        };
        Ok((loading, part, stage))
    }
}
