//! A soil run on the GPU: the model uploaded once, the five passes recorded step after step
//! into one compute pass per chunk of steps, loads streamed and receivers read chunk by
//! chunk, the PPV map accumulated on the device.

use indicatif::ProgressBar;
use wgpu::util::DeviceExt;

use super::layout::{self, DeviceLimits};
use super::shaders::Pass;
use super::{GpuDevice, GpuError};
use crate::soil::loads::LoadSet;
use crate::soil::model::SoilModel;
use crate::soil::receivers::Receiver;
use crate::solver::{PpvMap, RunOutput, SolverError, Traces};

/// Displacement magnitude (m) taken as a blow-up, as in the CPU backend.
const BLOW_UP: f32 = 1.0e3;

/// Tuning of a GPU run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GpuOptions {
    /// Steps per chunk: loads are uploaded and receivers read back once per chunk.
    pub chunk_steps: usize,
    /// Cap the elements per dispatch below what the binding limit allows (tests use it to
    /// split every colour into several batches on a small mesh).
    pub max_batch_elements: Option<u32>,
}

impl Default for GpuOptions {
    fn default() -> Self {
        Self {
            chunk_steps: 256,
            max_batch_elements: None,
        }
    }
}

/// How a buffer is bound.
#[derive(Clone, Copy)]
enum Slot {
    Uniform,
    /// The per-step uniform, bound with a dynamic offset.
    StepUniform,
    Read,
    ReadWrite,
}

/// One element batch: its bind group and element count.
struct Batch {
    group: wgpu::BindGroup,
    elements: u32,
}

/// The state and passes of a GPU run.
pub struct GpuSolver<'a> {
    gpu: &'a GpuDevice,
    model: &'a SoilModel,
    loads: &'a LoadSet,
    receivers: &'a [Receiver],
    limits: DeviceLimits,
    chunk_steps: usize,
    n_steps: usize,
    step: usize,
    pipelines: [wgpu::ComputePipeline; 5],
    batches: Vec<Batch>,
    /// internal_forces state per phase (u_n in buffer set `phase`).
    forces_state: [wgpu::BindGroup; 2],
    loads_group: wgpu::BindGroup,
    loaded_dofs: u32,
    update_params: [wgpu::BindGroup; 3],
    update_state: [[wgpu::BindGroup; 3]; 2],
    receivers_group: wgpu::BindGroup,
    velocity: [wgpu::BindGroup; 2],
    ppv_group: wgpu::BindGroup,
    step_group: wgpu::BindGroup,
    step_stride: u32,
    /// Two displacement sets of three components; u_n lives in set `step % 2`.
    state: [[wgpu::Buffer; 3]; 2],
    history: wgpu::Buffer,
    record: wgpu::Buffer,
    ppv: wgpu::Buffer,
    /// Two staging pairs (receiver record, PPV map): one per chunk in flight.
    staging: [[wgpu::Buffer; 2]; 2],
    /// Scratch for one chunk of load history, step-major.
    history_rows: Vec<f32>,
    /// Steps submitted to the device (ahead of `step`, the steps read back).
    submitted: usize,
    chunks_submitted: usize,
    traces: Vec<[f32; 3]>,
    ppv_values: Vec<f32>,
}

/// A submitted chunk whose results are not read yet.
struct InFlight {
    first: usize,
    len: usize,
    pair: usize,
    record_bytes: u64,
    ppv_bytes: u64,
    submission: wgpu::SubmissionIndex,
    mapped: std::sync::mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

fn words(w: [u32; 4]) -> [u8; 16] {
    bytemuck::cast(w)
}

impl<'a> GpuSolver<'a> {
    /// Uploads `model`, `loads` (resampled at `model.dt`) and `receivers` for a run of
    /// `n_steps` steps from rest.
    pub fn new(
        gpu: &'a GpuDevice,
        model: &'a SoilModel,
        loads: &'a LoadSet,
        receivers: &'a [Receiver],
        n_steps: usize,
        options: &GpuOptions,
    ) -> Result<Self, GpuError> {
        if let Some(h) = loads.histories.iter().find(|h| h.len() < n_steps) {
            return Err(SolverError::Histories {
                have: h.len(),
                need: n_steps,
            }
            .into());
        }
        if loads.histories.len() < loads.len() {
            return Err(SolverError::Histories {
                have: 0,
                need: n_steps,
            }
            .into());
        }
        let limits = DeviceLimits::of(&gpu.limits);
        let plan = layout::plan(
            model,
            loads.len(),
            loads.entries.len(),
            receivers.len(),
            options.chunk_steps,
            options.max_batch_elements,
            &limits,
            &gpu.adapter().name,
        )?;
        let memory = gpu.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let solver = Self::upload(gpu, model, loads, receivers, n_steps, limits, plan);
        for scope in [validation, memory] {
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(GpuError::Device {
                    during: "uploading the soil model",
                    detail: e.to_string(),
                });
            }
        }
        Ok(solver)
    }

    fn upload(
        gpu: &'a GpuDevice,
        model: &'a SoilModel,
        loads: &'a LoadSet,
        receivers: &'a [Receiver],
        n_steps: usize,
        limits: DeviceLimits,
        plan: layout::Layout,
    ) -> Self {
        let device = &gpu.device;
        let n = model.n_nodes;
        let storage = wgpu::BufferUsages::STORAGE;
        let init = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            // Bindings may not be empty: pad empty arrays to one 16-byte element.
            let padded;
            let contents = if bytes.is_empty() {
                padded = [0u8; 16];
                &padded[..]
            } else {
                bytes
            };
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let zeros = |label: &str, bytes: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(16),
                usage,
                mapped_at_creation: false,
            })
        };
        let node_vec = |label: &str| {
            std::array::from_fn::<_, 3, _>(|c| {
                zeros(
                    &format!("{label}[{c}]"),
                    4 * n as u64,
                    storage | wgpu::BufferUsages::COPY_SRC,
                )
            })
        };
        let component = |label: &str, v: &[f32]| {
            std::array::from_fn::<_, 3, _>(|c| {
                init(
                    &format!("{label}[{c}]"),
                    bytemuck::cast_slice(&v[c * n..(c + 1) * n]),
                    storage,
                )
            })
        };
        let state = [node_vec("u set 0"), node_vec("u set 1")];
        let f_int = node_vec("f_int");
        let f_ext = node_vec("f_ext");
        let coef = [
            component("update_a", &model.update_a),
            component("update_b", &model.update_b),
            component("update_c", &model.update_c),
        ];

        // Kinds: 6x6 blocks of column-major mat4x4, block (I, J) column c row r = K[4I+r][4J+c].
        let mut blocks = Vec::with_capacity(model.stiffnesses.len() * 576);
        for kind in &model.stiffnesses {
            for bi in 0..6 {
                for bj in 0..6 {
                    for c in 0..4 {
                        for r in 0..4 {
                            blocks.push(kind.matrix[(4 * bi + r) * 24 + 4 * bj + c]);
                        }
                    }
                }
            }
        }
        let inv_dt = (1.0 / model.dt) as f32;
        let beta_dt: Vec<f32> = model.stiffnesses.iter().map(|k| k.beta * inv_dt).collect();
        let kind_blocks = init("kind blocks", bytemuck::cast_slice(&blocks), storage);
        let kind_beta_dt = init("kind beta/dt", bytemuck::cast_slice(&beta_dt), storage);

        let layout = |label: &str, slots: &[Slot]| {
            let entries: Vec<_> = slots
                .iter()
                .enumerate()
                .map(|(i, s)| wgpu::BindGroupLayoutEntry {
                    binding: i as u32,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: match s {
                            Slot::Uniform | Slot::StepUniform => wgpu::BufferBindingType::Uniform,
                            Slot::Read => wgpu::BufferBindingType::Storage { read_only: true },
                            Slot::ReadWrite => {
                                wgpu::BufferBindingType::Storage { read_only: false }
                            }
                        },
                        has_dynamic_offset: matches!(s, Slot::StepUniform),
                        min_binding_size: None,
                    },
                    count: None,
                })
                .collect();
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries: &entries,
            })
        };
        let group = |label: &str, layout: &wgpu::BindGroupLayout, buffers: &[&wgpu::Buffer]| {
            let entries: Vec<_> = buffers
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout,
                entries: &entries,
            })
        };
        use Slot::{Read as R, ReadWrite as W, Uniform as U};
        let step_layout = layout("step", &[Slot::StepUniform]);
        let velocity_layout = layout("velocity state", &[R, R, R, R, R, R]);
        let forces_batch_layout = layout("internal_forces batch", &[U, R, R, R, R]);
        let forces_state_layout = layout("internal_forces state", &[R, R, R, R, R, R, W, W, W]);
        let loads_layout = layout("apply_loads", &[U, R, R, R, R, R, W, W, W]);
        let update_params_layout = layout("update coefficients", &[U, R, R, R, R]);
        let update_state_layout = layout("update state", &[R, W, W]);
        let receivers_layout = layout("record_receivers", &[U, R, R, W]);
        let ppv_layout = layout("accumulate_ppv", &[U, R, W]);

        let pipeline = |pass: Pass, groups: &[&wgpu::BindGroupLayout]| {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(pass.name()),
                source: wgpu::ShaderSource::Wgsl(pass.source().into()),
            });
            let groups: Vec<Option<&wgpu::BindGroupLayout>> =
                groups.iter().map(|g| Some(*g)).collect();
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(pass.name()),
                bind_group_layouts: &groups,
                immediate_size: 0,
            });
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(pass.name()),
                layout: Some(&layout),
                module: &module,
                entry_point: Some(pass.name()),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let pipelines = [
            pipeline(
                Pass::InternalForces,
                &[&forces_batch_layout, &forces_state_layout],
            ),
            pipeline(Pass::ApplyLoads, &[&loads_layout, &step_layout]),
            pipeline(Pass::Update, &[&update_params_layout, &update_state_layout]),
            pipeline(
                Pass::RecordReceivers,
                &[&receivers_layout, &velocity_layout, &step_layout],
            ),
            pipeline(Pass::AccumulatePpv, &[&ppv_layout, &velocity_layout]),
        ];

        // Element batches: each its own buffers, so no array exceeds the binding limit.
        let batches = plan
            .batches
            .iter()
            .map(|r| {
                let range = r.start as usize..r.end as usize;
                let conn = init(
                    "connectivity",
                    bytemuck::cast_slice(&model.connectivity[range.clone()]),
                    storage,
                );
                let kind = init(
                    "element kind",
                    bytemuck::cast_slice(&model.element_stiffness[range]),
                    storage,
                );
                let params = init(
                    "batch",
                    &words([r.len() as u32, 0, 0, 0]),
                    wgpu::BufferUsages::UNIFORM,
                );
                Batch {
                    group: group(
                        "internal_forces batch",
                        &forces_batch_layout,
                        &[&params, &conn, &kind, &kind_blocks, &kind_beta_dt],
                    ),
                    elements: r.len() as u32,
                }
            })
            .collect();
        let forces_state = std::array::from_fn(|p| {
            let (cur, prev) = (&state[p], &state[1 - p]);
            group(
                "internal_forces state",
                &forces_state_layout,
                &[
                    &cur[0], &cur[1], &cur[2], &prev[0], &prev[1], &prev[2], &f_int[0], &f_int[1],
                    &f_int[2],
                ],
            )
        });

        // Loads as CSR by dof, entries of a dof in their original order (the CPU's sum order).
        let mut order: Vec<usize> = (0..loads.entries.len()).collect();
        order.sort_by_key(|&i| loads.entries[i].dof);
        let (mut loaded_dof, mut entry_start, mut entry_load, mut entry_weight) =
            (vec![], vec![], vec![], vec![]);
        for &i in &order {
            let e = loads.entries[i];
            if loaded_dof.last() != Some(&e.dof) {
                loaded_dof.push(e.dof);
                entry_start.push(entry_load.len() as u32);
            }
            entry_load.push(e.load);
            entry_weight.push(e.weight);
        }
        entry_start.push(entry_load.len() as u32);
        let history = zeros(
            "load history chunk",
            4 * (plan.chunk_steps * loads.len()) as u64,
            storage | wgpu::BufferUsages::COPY_DST,
        );
        let loads_params = init(
            "loads",
            &words([loaded_dof.len() as u32, loads.len() as u32, n as u32, 0]),
            wgpu::BufferUsages::UNIFORM,
        );
        let loads_group = group(
            "apply_loads",
            &loads_layout,
            &[
                &loads_params,
                &init("loaded dof", bytemuck::cast_slice(&loaded_dof), storage),
                &init("entry start", bytemuck::cast_slice(&entry_start), storage),
                &init("entry load", bytemuck::cast_slice(&entry_load), storage),
                &init("entry weight", bytemuck::cast_slice(&entry_weight), storage),
                &history,
                &f_ext[0],
                &f_ext[1],
                &f_ext[2],
            ],
        );

        let update_uniform = init(
            "update",
            &words([n as u32, 0, 0, 0]),
            wgpu::BufferUsages::UNIFORM,
        );
        let update_params = std::array::from_fn(|c| {
            group(
                "update coefficients",
                &update_params_layout,
                &[
                    &update_uniform,
                    &coef[0][c],
                    &coef[1][c],
                    &coef[2][c],
                    &f_ext[c],
                ],
            )
        });
        let update_state = std::array::from_fn(|p| {
            std::array::from_fn(|c| {
                group(
                    "update state",
                    &update_state_layout,
                    &[&state[p][c], &state[1 - p][c], &f_int[c]],
                )
            })
        });
        // After the update of phase p, u_{n+1} is in set 1 - p and u_n in set p.
        let velocity = std::array::from_fn(|p| {
            let (new, old) = (&state[1 - p], &state[p]);
            group(
                "velocity state",
                &velocity_layout,
                &[&new[0], &new[1], &new[2], &old[0], &old[1], &old[2]],
            )
        });

        let mut rec_nodes: Vec<u32> = Vec::with_capacity(8 * receivers.len());
        let mut rec_weights: Vec<f32> = Vec::with_capacity(8 * receivers.len());
        for r in receivers {
            rec_nodes.extend_from_slice(&model.connectivity[r.element as usize]);
            rec_weights.extend_from_slice(&r.weights);
        }
        let record = zeros(
            "receiver record chunk",
            12 * (plan.chunk_steps * receivers.len()) as u64,
            storage | wgpu::BufferUsages::COPY_SRC,
        );
        let receivers_group = group(
            "record_receivers",
            &receivers_layout,
            &[
                &init(
                    "receivers",
                    &words([receivers.len() as u32, inv_dt.to_bits(), 0, 0]),
                    wgpu::BufferUsages::UNIFORM,
                ),
                &init("receiver nodes", bytemuck::cast_slice(&rec_nodes), storage),
                &init(
                    "receiver weights",
                    bytemuck::cast_slice(&rec_weights),
                    storage,
                ),
                &record,
            ],
        );
        let ppv = zeros(
            "ppv",
            4 * model.surface_nodes.len() as u64,
            storage | wgpu::BufferUsages::COPY_SRC,
        );
        let ppv_group = group(
            "accumulate_ppv",
            &ppv_layout,
            &[
                &init(
                    "ppv",
                    &words([model.surface_nodes.len() as u32, inv_dt.to_bits(), 0, 0]),
                    wgpu::BufferUsages::UNIFORM,
                ),
                &init(
                    "ppv nodes",
                    bytemuck::cast_slice(&model.surface_nodes),
                    storage,
                ),
                &ppv,
            ],
        );

        // Step slots: slot s holds step_in_chunk = s, one uniform alignment apart.
        let step_stride = limits.uniform_align.max(16);
        let mut slots = vec![0u8; plan.chunk_steps * step_stride as usize];
        for s in 0..plan.chunk_steps {
            let o = s * step_stride as usize;
            slots[o..o + 16].copy_from_slice(&words([s as u32, 0, 0, 0]));
        }
        let step_buffer = init("step slots", &slots, wgpu::BufferUsages::UNIFORM);
        let step_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("step"),
            layout: &step_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &step_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(16),
                }),
            }],
        });

        Self {
            gpu,
            model,
            loads,
            receivers,
            limits,
            chunk_steps: plan.chunk_steps,
            n_steps,
            step: 0,
            pipelines,
            batches,
            forces_state,
            loads_group,
            loaded_dofs: loaded_dof.len() as u32,
            update_params,
            update_state,
            receivers_group,
            velocity,
            ppv_group,
            step_group,
            step_stride,
            state,
            history,
            record,
            ppv,
            staging: std::array::from_fn(|_| {
                let read = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
                [
                    zeros(
                        "record staging",
                        12 * (plan.chunk_steps * receivers.len()) as u64,
                        read,
                    ),
                    zeros("ppv staging", 4 * model.surface_nodes.len() as u64, read),
                ]
            }),
            history_rows: vec![0.0; plan.chunk_steps * loads.len()],
            submitted: 0,
            chunks_submitted: 0,
            traces: Vec::with_capacity(n_steps * receivers.len()),
            ppv_values: vec![0.0; model.surface_nodes.len()],
        }
    }

    /// Element batches dispatched per step (one or more per colour).
    pub fn batch_count(&self) -> usize {
        self.batches.len()
    }

    /// Steps done so far.
    pub fn steps_done(&self) -> usize {
        self.step
    }

    /// Records the five passes of steps `first..first + len` (all inside one chunk).
    fn encode_steps(&self, pass: &mut wgpu::ComputePass<'_>, first: usize, len: usize) {
        let max = self.limits.max_groups_per_dim;
        let dispatch = |pass: &mut wgpu::ComputePass<'_>, n: u32, wg: u32| {
            let (x, y) = layout::grid(n, wg, max);
            pass.dispatch_workgroups(x, y, 1);
        };
        let [forces, loads, update, record, ppv] = &self.pipelines;
        let n = self.model.n_nodes as u32;
        for s in 0..len {
            let p = (first + s) % 2;
            let offset = [(s as u32) * self.step_stride];
            pass.set_pipeline(forces);
            pass.set_bind_group(1, &self.forces_state[p], &[]);
            for b in &self.batches {
                pass.set_bind_group(0, &b.group, &[]);
                dispatch(pass, b.elements, 64);
            }
            if self.loaded_dofs > 0 {
                pass.set_pipeline(loads);
                pass.set_bind_group(0, &self.loads_group, &[]);
                pass.set_bind_group(1, &self.step_group, &offset);
                dispatch(pass, self.loaded_dofs, 64);
            }
            pass.set_pipeline(update);
            for c in 0..3 {
                pass.set_bind_group(0, &self.update_params[c], &[]);
                pass.set_bind_group(1, &self.update_state[p][c], &[]);
                dispatch(pass, n, 256);
            }
            if !self.receivers.is_empty() {
                pass.set_pipeline(record);
                pass.set_bind_group(0, &self.receivers_group, &[]);
                pass.set_bind_group(1, &self.velocity[p], &[]);
                pass.set_bind_group(2, &self.step_group, &offset);
                dispatch(pass, self.receivers.len() as u32, 64);
            }
            if !self.ppv_values.is_empty() {
                pass.set_pipeline(ppv);
                pass.set_bind_group(0, &self.ppv_group, &[]);
                pass.set_bind_group(1, &self.velocity[p], &[]);
                dispatch(pass, self.ppv_values.len() as u32, 256);
            }
        }
    }

    /// Submits up to `max_steps` further steps as one chunk: uploads its load history,
    /// records the steps and copies the receiver record and the PPV map into this chunk's
    /// staging pair, whose mapping is requested at once (read by [`Self::collect`]).
    fn submit_chunk(&mut self, max_steps: usize) -> Result<InFlight, GpuError> {
        let first = self.submitted;
        let len = self.chunk_steps.min(self.n_steps - first).min(max_steps);
        let gpu = self.gpu;
        if !self.loads.is_empty() {
            let nl = self.loads.len();
            let rows = &mut self.history_rows[..len * nl];
            for (l, h) in self.loads.histories.iter().take(nl).enumerate() {
                for s in 0..len {
                    rows[s * nl + l] = h[first + s];
                }
            }
            gpu.queue
                .write_buffer(&self.history, 0, bytemuck::cast_slice(rows));
        }
        // Consecutive chunks alternate staging pairs: at most two are in flight.
        let pair = self.chunks_submitted % 2;
        let record_bytes = 12 * (len * self.receivers.len()) as u64;
        let ppv_bytes = 4 * self.ppv_values.len() as u64;
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("soil steps"),
                timestamp_writes: None,
            });
            self.encode_steps(&mut pass, first, len);
        }
        let [record_staging, ppv_staging] = &self.staging[pair];
        for (src, dst, bytes) in [
            (&self.record, record_staging, record_bytes),
            (&self.ppv, ppv_staging, ppv_bytes),
        ] {
            if bytes > 0 {
                encoder.copy_buffer_to_buffer(src, 0, dst, 0, bytes);
            }
        }
        let submission = gpu.queue.submit([encoder.finish()]);
        let (tx, mapped) = std::sync::mpsc::channel();
        for (buffer, bytes) in [(record_staging, record_bytes), (ppv_staging, ppv_bytes)] {
            if bytes > 0 {
                let tx = tx.clone();
                buffer.map_async(wgpu::MapMode::Read, ..bytes, move |r| drop(tx.send(r)));
            }
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device {
                during: "running the soil steps",
                detail: e.to_string(),
            });
        }
        self.submitted += len;
        self.chunks_submitted += 1;
        Ok(InFlight {
            first,
            len,
            pair,
            record_bytes,
            ppv_bytes,
            submission,
            mapped,
        })
    }

    /// Waits for a submitted chunk, appends its receiver record, takes the PPV map and
    /// stops on a non-finite value.
    fn collect(&mut self, chunk: InFlight) -> Result<(), GpuError> {
        let failed = |e: String| GpuError::Readback {
            what: "the receiver record",
            detail: e,
        };
        self.gpu
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(chunk.submission),
                timeout: None,
            })
            .map_err(|e| failed(e.to_string()))?;
        for r in chunk.mapped.try_iter() {
            r.map_err(|e| failed(e.to_string()))?;
        }
        let [record_staging, ppv_staging] = &self.staging[chunk.pair];
        let start = self.traces.len();
        if chunk.record_bytes > 0 {
            let view = record_staging
                .get_mapped_range(..chunk.record_bytes)
                .map_err(|e| failed(e.to_string()))?;
            self.traces.extend_from_slice(bytemuck::cast_slice(&view));
            drop(view);
            record_staging.unmap();
        }
        if chunk.ppv_bytes > 0 {
            let view = ppv_staging
                .get_mapped_range(..chunk.ppv_bytes)
                .map_err(|e| failed(e.to_string()))?;
            self.ppv_values.copy_from_slice(bytemuck::cast_slice(&view));
            drop(view);
            ppv_staging.unmap();
        }
        self.step = chunk.first + chunk.len;
        let record = &self.traces[start..];
        let bad_trace = record.iter().position(|v| v.iter().any(|x| !x.is_finite()));
        if bad_trace.is_some() || self.ppv_values.iter().any(|x| !x.is_finite()) {
            let step =
                chunk.first + bad_trace.map_or(chunk.len, |i| i / self.receivers.len().max(1));
            return Err(SolverError::Unstable {
                step,
                time: step as f64 * self.model.dt,
            }
            .into());
        }
        Ok(())
    }

    /// Runs `steps` more steps (fewer if the run ends first), chunk by chunk, with the next
    /// chunk recorded and submitted while the device runs the previous one.
    pub fn advance(
        &mut self,
        steps: usize,
        progress: Option<&ProgressBar>,
    ) -> Result<(), GpuError> {
        let end = (self.step + steps).min(self.n_steps);
        let mut in_flight: Option<InFlight> = None;
        while self.submitted < end {
            let next = self.submit_chunk(end - self.submitted)?;
            if let Some(done) = in_flight.replace(next) {
                self.collect(done)?;
                if let Some(pb) = progress {
                    pb.set_position(self.step as u64);
                }
            }
        }
        if let Some(done) = in_flight {
            self.collect(done)?;
            if let Some(pb) = progress {
                pb.set_position(self.step as u64);
            }
        }
        Ok(())
    }

    /// Runs the remaining steps, then checks the whole displacement field for a blow-up.
    pub fn run(&mut self, progress: Option<&ProgressBar>) -> Result<(), GpuError> {
        self.advance(self.n_steps - self.step, progress)?;
        let u = self.displacement()?;
        if u.iter().any(|x| !x.is_finite() || x.abs() > BLOW_UP) {
            return Err(SolverError::Unstable {
                step: self.step,
                time: self.step as f64 * self.model.dt,
            }
            .into());
        }
        Ok(())
    }

    /// u_n, component-major (`c * n_nodes + node`), read back from the device.
    pub fn displacement(&self) -> Result<Vec<f32>, GpuError> {
        let set = &self.state[self.step % 2];
        let bytes = 4 * self.model.n_nodes as u64;
        let parts = self
            .gpu
            .read(&[(&set[0], bytes), (&set[1], bytes), (&set[2], bytes)])?;
        Ok(parts
            .iter()
            .flat_map(|p| bytemuck::cast_slice::<u8, f32>(p).iter().copied())
            .collect())
    }

    /// The recorded traces and PPV map, in the CPU backend's form.
    pub fn finish(self) -> RunOutput {
        let dt = self.model.dt;
        RunOutput {
            traces: Traces {
                names: self.receivers.iter().map(|r| r.name.clone()).collect(),
                time: (0..self.step).map(|s| (s as f64 + 0.5) * dt).collect(),
                data: self.traces,
            },
            ppv: PpvMap {
                nodes: self.model.surface_nodes.clone(),
                ppv: self.ppv_values,
            },
            dt,
            steps: self.step,
        }
    }
}

/// Runs `n_steps` steps from rest on `gpu` and returns traces and PPV map.
pub fn run(
    gpu: &GpuDevice,
    model: &SoilModel,
    loads: &LoadSet,
    receivers: &[Receiver],
    n_steps: usize,
    options: &GpuOptions,
    progress: Option<&ProgressBar>,
) -> Result<RunOutput, GpuError> {
    let mut s = GpuSolver::new(gpu, model, loads, receivers, n_steps, options)?;
    s.run(progress)?;
    Ok(s.finish())
}
