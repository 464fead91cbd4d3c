//! The transfer method's share of a run's budget: the impulse runs' quarter models (near
//! and far), the responses they record, the sleeper-point taps, and the convolution's
//! loads, spectra and surface frames, counted from the scenario the way
//! `prediction::transfer::plan` lays them out (the points of every sleeper-receiver pair and
//! of the surface map on the sleeper grid).

use super::{Part, SoilSize, Stage, count, min_edge, step_rate};
use crate::scenario::{
    DEFAULT_COARSENING, MeshSpec, Scenario, ScenarioError, SoilMethod, far_mesh, impulse_quarter,
    invariant_mesh,
};

/// Bytes of one sleeper-point tap (a point index and two mirror flags) and of a map
/// point's list of them.
const BYTES_PER_TAP: f64 = 8.0;
const BYTES_PER_TAP_LIST: f64 = 24.0;
/// Points sampled over the footprints whose receptance the foundation is fitted to.
const FOOTPRINT_POINTS: f64 = 7.0 * 45.0;
/// Spectrum bins per second of one thread in the convolution's sum over sleepers: three
/// complex multiply-adds a bin, with the transforms around them (the default's 4 s).
const CONVOLUTION_BINS_PER_THREAD_S: f64 = 2.0e8;
/// The fields that size the surface map, as the budget's lines name them.
const MAP_FIELDS: &str = "transfer.map_length, transfer.map_width";

/// The record the convolution gives: its step (the near model's) and length, per passage.
pub(super) struct Record {
    pub dt: f64,
    pub duration: f64,
    /// The fields that set `duration`.
    pub duration_field: &'static str,
    pub passages: usize,
    /// Surface frames per passage.
    pub frames: f64,
}

/// What the transfer method adds.
pub(super) struct TransferSize {
    pub parts: Vec<Part>,
    pub stages: Vec<Stage>,
    /// Points of the surface map the fields are given on.
    pub map_points: f64,
}

/// One impulse model, the near or the far: its quarter model, steps and recorded points.
struct Impulse {
    far: bool,
    quarter: SoilSize,
    dt: f64,
    steps: f64,
    points: f64,
    sleepers: f64,
}

/// The surface map on the sleeper grid over transfer.map_length (within the mesh) and
/// transfer.map_width from the track: its points along and across it, its extent (m).
struct SurfaceMap {
    nx: f64,
    ny: f64,
    length: f64,
    width: f64,
}

impl SurfaceMap {
    fn points(&self) -> f64 {
        self.nx * self.ny
    }
}

/// What the convolution serves, which each impulse model's share is counted for.
struct Served<'a> {
    record: &'a Record,
    receivers: f64,
    map_points: f64,
    /// Whether the surface map's fields are given (a PPV map, snapshots or VTU frames).
    wants_map: bool,
}

impl Scenario {
    /// The generated mesh the transfer method will run on: a train scenario whose method is
    /// not direct on a mesh the same seen from every loaded sleeper; None for a direct run.
    pub(super) fn transfer_mesh(&self) -> Option<&MeshSpec> {
        let cfg = self.transfer.clone().unwrap_or_default();
        if self.train.is_none() || cfg.method == SoilMethod::Direct {
            return None;
        }
        let track = self.track.clone().unwrap_or_default();
        let coupling = self.coupling.clone().unwrap_or_default();
        invariant_mesh(
            self,
            &[track.export_from, track.export_to],
            coupling.footprint_length,
        )
        .ok()
    }

    /// The transfer method's memory and time on the near mesh `near` for `record`.
    pub(super) fn transfer_budget(
        &self,
        near: &MeshSpec,
        record: &Record,
    ) -> Result<TransferSize, ScenarioError> {
        let map = self.surface_map(near);
        let map_points = map.points();
        let wants_map = self.output.ppv_map
            || self
                .fields
                .as_ref()
                .is_none_or(|f| f.snapshots || f.vtu_interval > 0.0);
        let served = Served {
            record,
            receivers: self.receivers.len() as f64,
            map_points,
            wants_map,
        };
        let mut parts = Vec::new();
        let mut stages = Vec::new();
        for i in self.impulses(near, record, &map)? {
            self.impulse_costs(i, &served, &mut parts, &mut stages);
        }
        if wants_map {
            parts.push(Part {
                what: "surface map frames",
                bytes: record.passages as f64 * (record.frames + 1.0) * map_points * 24.0,
                drivers: format!(
                    "{} map points ({MAP_FIELDS}, track.sleeper_spacing) x {} frames \
                     (fields.vtu_interval) x {} passage(s)",
                    count(map_points),
                    count(record.frames),
                    record.passages
                ),
            });
        }
        Ok(TransferSize {
            parts,
            stages,
            map_points: if wants_map { map_points } else { 0.0 },
        })
    }

    /// The surface map the transfer method gives the fields on, over the near mesh `near`.
    fn surface_map(&self, near: &MeshSpec) -> SurfaceMap {
        let cfg = self.transfer.clone().unwrap_or_default();
        let spacing = self.track.clone().unwrap_or_default().sleeper_spacing;
        let roi_width = near.roi_width.unwrap_or(near.width);
        let width = cfg.map_width.unwrap_or(roi_width).min(near.width);
        let length = cfg.map_length.min(near.length);
        let (nx, ny) = if cfg.map_length > 0.0 {
            (
                (length / spacing).floor() + 1.0,
                (width / spacing).floor() + 1.0,
            )
        } else {
            (0.0, 0.0)
        };
        SurfaceMap {
            nx,
            ny,
            length,
            width,
        }
    }

    /// The impulse models: the near one on `near` at the record's step, and the far one
    /// (its own mesh and stable step) where `transfer.far_length` asks for it.
    fn impulses(
        &self,
        near: &MeshSpec,
        record: &Record,
        map: &SurfaceMap,
    ) -> Result<Vec<Impulse>, ScenarioError> {
        let cfg = self.transfer.clone().unwrap_or_default();
        let track = self.track.clone().unwrap_or_default();
        let coupling = self.coupling.clone().unwrap_or_default();
        let spacing = track.sleeper_spacing;
        let receivers = self.receivers.len() as f64;
        let section = self.defect_section();
        let sleepers_near = ((track.export_to - track.export_from) / spacing).floor() + 1.0;
        // Farthest recorded point along and across the track.
        let x_reach = |from: f64, to: f64| {
            self.receivers
                .iter()
                .map(|r| (r.x - from).abs().max((r.x - to).abs()))
                .fold(map.length / 2.0 + (to - from) / 2.0, f64::max)
        };
        let y_reach = self
            .receivers
            .iter()
            .map(|r| r.y.abs())
            .fold(map.width, f64::max);
        let cs = self.soil.cs_min();
        let points_of = |sleepers: f64| receivers * sleepers + (map.nx + sleepers) * map.ny;

        let near_reach = x_reach(track.export_from, track.export_to);
        let near_impulse = {
            let quarter = self.structured_size(&impulse_quarter(near))?;
            let length = cfg
                .duration
                .unwrap_or(near_reach.hypot(y_reach) / (0.9 * cs) + cfg.ring);
            Impulse {
                far: false,
                dt: record.dt,
                steps: (length / record.dt).ceil(),
                points: points_of(sleepers_near) + FOOTPRINT_POINTS,
                sleepers: sleepers_near,
                quarter,
            }
        };
        let mut impulses = vec![near_impulse];
        if cfg.far_length > 0.0 {
            let far_sleepers = (2.0 * cfg.far_length / spacing).floor() + 1.0;
            let h = cfg
                .far_element_size
                .unwrap_or(DEFAULT_COARSENING * near.element_size);
            let reach = x_reach(section - cfg.far_length, section + cfg.far_length)
                + coupling.footprint_length;
            let mesh = far_mesh(near, h, reach);
            let mut q = self.clone();
            q.mesh = crate::scenario::MeshConfig::Structured(mesh.clone());
            let quarter = q.structured_size(&impulse_quarter(&mesh))?;
            // The far model takes its own stable step.
            let (dt, _) = q.budget_step(&quarter, None);
            let length = reach.hypot(y_reach) / (0.9 * cs) + cfg.ring;
            impulses.push(Impulse {
                far: true,
                dt,
                steps: (length / dt).ceil(),
                points: points_of(far_sleepers),
                sleepers: far_sleepers,
                quarter,
            });
        }
        Ok(impulses)
    }

    /// One impulse model's parts (its model, responses, taps and convolution loads) and
    /// stages (its run and convolution).
    fn impulse_costs(
        &self,
        mut i: Impulse,
        served: &Served,
        parts: &mut Vec<Part>,
        stages: &mut Vec<Stage>,
    ) {
        let Served {
            record,
            receivers,
            map_points,
            wants_map,
        } = *served;
        let passages = record.passages as f64;
        let far = i.far;
        let (sleeper_fields, length_fields, model_fields) = if far {
            (
                "2 x transfer.far_length / track.sleeper_spacing",
                "the farthest point's travel time (transfer.far_length) + transfer.ring, at the far model's step (transfer.far_element_size)",
                "transfer.far_length, transfer.far_element_size and the mesh's site",
            )
        } else {
            (
                "track.export_from..export_to / track.sleeper_spacing",
                "transfer.duration, or the farthest point's travel time + transfer.ring",
                "the quarter of mesh.length, width, depth, element_size",
            )
        };
        let label =
            |near: &'static str, far_label: &'static str| if far { far_label } else { near };
        self.spectral_points(&mut i.quarter);
        parts.push(Part {
            what: label("impulse model", "far impulse model"),
            bytes: self.model_bytes(&i.quarter),
            drivers: format!("{} elements: {model_fields}", count(i.quarter.elements)),
        });
        // The solver's records and the responses scaled from them.
        parts.push(Part {
            what: label("impulse responses", "far impulse responses"),
            bytes: i.points * i.steps * 24.0,
            drivers: format!(
                "{} points ([[receivers]] and the {} sleepers of {sleeper_fields}; the \
                 surface map, {MAP_FIELDS}) x {} steps of {:.3e} s ({length_fields})",
                count(i.points),
                count(i.sleepers),
                count(i.steps),
                i.dt
            ),
        });
        parts.push(Part {
            what: label("sleeper-point taps", "far sleeper-point taps"),
            bytes: (receivers + map_points) * i.sleepers * BYTES_PER_TAP
                + map_points * BYTES_PER_TAP_LIST,
            drivers: format!(
                "{} receivers and map points x {} sleepers: {MAP_FIELDS}, {sleeper_fields}",
                count(receivers + map_points),
                count(i.sleepers)
            ),
        });
        let (work, rate) = step_rate(
            self.solver.spectral_order,
            i.quarter.elements,
            i.quarter.nodes,
        );
        stages.push(Stage {
            what: label("impulse run", "far impulse run"),
            thread_seconds: work * i.steps / rate,
            drivers: format!(
                "{} elements x {} steps ({length_fields}; {model_fields})",
                count(i.quarter.elements),
                count(i.steps)
            ),
        });
        // The loads sampled at the model's step and their band-limited spectra (up to
        // the resolved band, a small share of the bins), per sleeper and passage.
        let record_steps = (record.duration / i.dt).ceil();
        let bins = (record_steps + i.steps)
            * (2.5 * self.resolved_hz(min_edge(&i.quarter)) * i.dt).min(1.0);
        parts.push(Part {
            what: label("convolution loads", "far convolution loads"),
            bytes: passages * i.sleepers * (record_steps * 8.0 + bins * 16.0),
            drivers: format!(
                "{} sleepers ({sleeper_fields}) x {} steps x {} passage(s): the record's {:.1} s ({})",
                count(i.sleepers),
                count(record_steps),
                record.passages,
                record.duration,
                record.duration_field
            ),
        });
        let served = receivers + if wants_map { map_points } else { 0.0 };
        stages.push(Stage {
            what: label("convolution", "far convolution"),
            thread_seconds: passages * served * i.sleepers * bins / CONVOLUTION_BINS_PER_THREAD_S,
            drivers: format!(
                "{} receivers and map points ({MAP_FIELDS}) x {} sleepers ({sleeper_fields}) \
                 x {} spectrum bins (the record's {:.1} s: {}; the impulse length)",
                count(served),
                count(i.sleepers),
                count(bins),
                record.duration,
                record.duration_field
            ),
        });
    }
}
