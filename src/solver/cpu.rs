//! The native CPU backend (rayon). Deterministic: within a colour no two elements share a
//! node, so the scatter of each colour has no conflicts and every node sums its element
//! contributions in the same order whatever the thread count. Nothing is allocated inside
//! the time loop.
//!
//! Schedule: the CPU does not sweep the model's fine colours (8 sweeps over all the nodes
//! per step would stream the state from memory 8 times on large meshes). It cuts the domain
//! into cells of about 2k elements (by element centroid; the cell is at least as wide as
//! any element along each axis) and colours the cells by the parity of their indices: cells
//! of one colour share no node, each cell runs on one thread in a fixed order, so the sum
//! at every node has the same order whatever the thread count, and a cell's nodes stay in
//! cache while its elements are processed.
//!
//! Hot loop: elements of one cell and one kind are taken `LANES` at a time; their inputs
//! are gathered into a [24][LANES] block so the 24x24 kind matrix is applied with the inner
//! loop over lanes (auto-vectorised; an AVX2+FMA copy is chosen at run time where present).

use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::soil::loads::LoadSet;
use crate::soil::model::{ElementStiffness, SoilModel};
use crate::soil::receivers::Receiver;
use crate::solver::{PpvMap, RunOutput, SolverError, Traces};

/// Elements processed together by the element kernel.
pub const LANES: usize = 16;
/// Target number of elements per cache cell of the CPU schedule.
const CELL_ELEMENTS: f64 = 2048.0;
/// Dofs per rayon task in the update pass.
const DOFS_PER_TASK: usize = 16 * 1024;
/// Steps between checks for a non-finite or exploding solution.
const CHECK_EVERY: usize = 64;
/// Displacements below this (m) are set to zero: ahead of a wave front the explicit scheme
/// leaves values decaying toward f32 subnormals, whose arithmetic is ~100x slower on x86.
const FLUSH: f32 = 1.0e-30;
/// Displacement magnitude (m) taken as a blow-up.
const BLOW_UP: f32 = 1.0e3;

/// Up to `LANES` consecutive elements of one kind within one colour.
#[derive(Debug, Clone, Copy)]
struct Batch {
    start: u32,
    len: u32,
    kind: u32,
}

/// Pointers shared by the element-kernel tasks of one colour.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    kinds: &'a [ElementStiffness],
    conn: &'a [[u32; 8]],
    u: *const f32,
    u_prev: *const f32,
    f: *mut f32,
    n_nodes: usize,
    /// 1/dt for the stiffness-proportional damping term; 0 for a plain K x product.
    inv_dt: f32,
}
// SAFETY: tasks of one colour write disjoint f entries (no shared nodes) and only read u.
unsafe impl Send for Ctx<'_> {}
unsafe impl Sync for Ctx<'_> {}

type ChunkKernel = unsafe fn(&Ctx, &[Batch]);
/// Element order, batches, and per cell colour the batch range of each cell.
type Schedule = (Vec<[u32; 8]>, Vec<Batch>, Vec<Vec<std::ops::Range<usize>>>);

/// The state and passes of a CPU run.
pub struct CpuSolver<'a> {
    model: &'a SoilModel,
    loads: &'a LoadSet,
    receivers: &'a [Receiver],
    /// Connectivity in the CPU schedule's element order.
    conn: Vec<[u32; 8]>,
    batches: Vec<Batch>,
    /// Per cell colour, the batch range of each cell of that colour.
    colour_cells: Vec<Vec<std::ops::Range<usize>>>,
    kernel: ChunkKernel,
    /// u_n, component-major.
    u: Vec<f32>,
    /// u_{n-1}.
    u_prev: Vec<f32>,
    /// f_int - f_ext: the loads are subtracted in place (no dense f_ext array).
    f_int: Vec<f32>,
    step: usize,
    n_steps: usize,
    traces: Vec<[f32; 3]>,
    ppv: Vec<f32>,
}

impl<'a> CpuSolver<'a> {
    /// Prepares a run of `n_steps` steps from rest; `loads` must be resampled at `model.dt`.
    pub fn new(
        model: &'a SoilModel,
        loads: &'a LoadSet,
        receivers: &'a [Receiver],
        n_steps: usize,
    ) -> Result<Self, SolverError> {
        if let Some(h) = loads.histories.iter().find(|h| h.len() < n_steps) {
            return Err(SolverError::Histories {
                have: h.len(),
                need: n_steps,
            });
        }
        if loads.histories.len() < loads.len() {
            return Err(SolverError::Histories {
                have: 0,
                need: n_steps,
            });
        }
        let (conn, batches, colour_cells) = schedule(model);
        let n3 = 3 * model.n_nodes;
        Ok(CpuSolver {
            model,
            loads,
            receivers,
            conn,
            batches,
            colour_cells,
            kernel: select_kernel(),
            u: vec![0.0; n3],
            u_prev: vec![0.0; n3],
            f_int: vec![0.0; n3],
            step: 0,
            n_steps,
            traces: vec![[0.0; 3]; n_steps * receivers.len()],
            ppv: vec![0.0; model.surface_nodes.len()],
        })
    }

    /// Sets u_n and u_{n-1} (component-major), e.g. for free-vibration checks.
    pub fn set_state(&mut self, u: &[f32], u_prev: &[f32]) {
        self.u.copy_from_slice(u);
        self.u_prev.copy_from_slice(u_prev);
    }

    /// u_n (component-major).
    pub fn displacement(&self) -> &[f32] {
        &self.u
    }

    /// u_{n-1} (component-major).
    pub fn previous_displacement(&self) -> &[f32] {
        &self.u_prev
    }

    /// Steps done so far.
    pub fn steps_done(&self) -> usize {
        self.step
    }

    /// out = K x with the assembled stiffness (no damping term); same kernel as the time loop.
    pub fn apply_stiffness(&self, x: &[f32], out: &mut [f32]) {
        out.fill(0.0);
        self.element_pass(x.as_ptr(), x.as_ptr(), out.as_mut_ptr(), 0.0);
    }

    /// Pass 1: f_int = sum over colours of K_kind w_e.
    pub fn internal_forces(&mut self) {
        self.f_int.fill(0.0);
        let f = self.f_int.as_mut_ptr();
        self.element_pass(
            self.u.as_ptr(),
            self.u_prev.as_ptr(),
            f,
            (1.0 / self.model.dt) as f32,
        );
    }

    fn element_pass(&self, u: *const f32, u_prev: *const f32, f: *mut f32, inv_dt: f32) {
        let ctx = Ctx {
            kinds: &self.model.stiffnesses,
            conn: &self.conn,
            u,
            u_prev,
            f,
            n_nodes: self.model.n_nodes,
            inv_dt,
        };
        let kernel = self.kernel;
        for cells in &self.colour_cells {
            cells.par_iter().for_each(|r| {
                // SAFETY: cells of one colour touch disjoint nodes and each cell runs on one
                // thread; indices come from the model's connectivity, all < n_nodes; the
                // kernel matches the CPU features.
                unsafe { kernel(&ctx, &self.batches[r.clone()]) }
            });
        }
    }

    /// Pass 2: the load entries at history sample `step`, subtracted from f_int in place
    /// (the update needs only f_ext - f_int).
    pub fn apply_loads(&mut self) {
        for e in &self.loads.entries {
            self.f_int[e.dof as usize] -=
                e.weight * self.loads.histories[e.load as usize][self.step];
        }
    }

    /// Pass 3: u_{n+1} = a u_n - b u_{n-1} + c (f_ext - f_int), written over u_{n-1}; then the
    /// buffers rotate so `u` holds u_{n+1} and `u_prev` holds u_n.
    pub fn update(&mut self) {
        let m = self.model;
        let (u, fi) = (&self.u, &self.f_int);
        self.u_prev
            .par_chunks_mut(DOFS_PER_TASK)
            .enumerate()
            .for_each(|(ci, up)| {
                let o = ci * DOFS_PER_TASK;
                let r = o..o + up.len();
                let it = up.iter_mut().zip(&u[r.clone()]).zip(&fi[r.clone()]);
                let co = m.update_a[r.clone()]
                    .iter()
                    .zip(&m.update_b[r.clone()])
                    .zip(&m.update_c[r]);
                for (((p, &un), &net), ((&a, &b), &c)) in it.zip(co) {
                    let next = a * un - b * *p - c * net;
                    *p = if next.abs() < FLUSH { 0.0 } else { next };
                }
            });
        std::mem::swap(&mut self.u, &mut self.u_prev);
    }

    fn node_velocity(&self, node: usize, inv_dt: f32) -> [f32; 3] {
        let n = self.model.n_nodes;
        [0, 1, 2].map(|c| (self.u[c * n + node] - self.u_prev[c * n + node]) * inv_dt)
    }

    /// Pass 4: receiver velocities (u_{n+1} - u_n)/dt, stored for this step.
    pub fn record_receivers(&mut self) {
        let inv_dt = (1.0 / self.model.dt) as f32;
        let nr = self.receivers.len();
        for (r, rec) in self.receivers.iter().enumerate() {
            let nodes = self.model.connectivity[rec.element as usize];
            let mut v = [0.0f32; 3];
            for (a, &node) in nodes.iter().enumerate() {
                let vn = self.node_velocity(node as usize, inv_dt);
                for c in 0..3 {
                    v[c] += rec.weights[a] * vn[c];
                }
            }
            self.traces[self.step * nr + r] = v;
        }
    }

    /// Pass 5: ppv = max(ppv, |v|) at the surface nodes.
    pub fn accumulate_ppv(&mut self) {
        let inv_dt = (1.0 / self.model.dt) as f32;
        for i in 0..self.ppv.len() {
            let v = self.node_velocity(self.model.surface_nodes[i] as usize, inv_dt);
            self.ppv[i] = self.ppv[i].max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
        }
    }

    /// Bytes per element held by the model and this solver together (all arrays).
    pub fn bytes_per_element(&self) -> f64 {
        let m = self.model;
        let v = |bytes: usize| bytes as f64;
        let model = v(m.coords.len() * 24
            + m.connectivity.len() * 32
            + m.element_stiffness.len() * 4
            + m.mesh_element.len() * 4)
            + v(m.stiffnesses.len() * std::mem::size_of::<ElementStiffness>())
            + v((m.mass.len()
                + m.damping.len()
                + m.update_a.len()
                + m.update_b.len()
                + m.update_c.len())
                * 4)
            + v(m.surface_nodes.len() * 4 + m.surface_faces.len() * 8);
        let solver = v(self.conn.len() * 32 + self.batches.len() * std::mem::size_of::<Batch>())
            + v(
                (self.u.len() + self.u_prev.len() + self.f_int.len() + self.ppv.len()) * 4
                    + self.traces.len() * 12,
            );
        (model + solver) / m.connectivity.len() as f64
    }

    /// One time step: the five passes.
    pub fn step(&mut self) {
        self.internal_forces();
        self.apply_loads();
        self.update();
        self.record_receivers();
        self.accumulate_ppv();
        self.step += 1;
    }

    /// Runs `steps` more steps (fewer if the run ends first), checking for blow-up every few
    /// steps and at the end.
    pub fn advance(
        &mut self,
        steps: usize,
        progress: Option<&ProgressBar>,
    ) -> Result<(), SolverError> {
        let end = (self.step + steps).min(self.n_steps);
        let every = (self.n_steps / 200).max(1);
        while self.step < end {
            self.step();
            if self.step.is_multiple_of(CHECK_EVERY) {
                self.check()?;
            }
            if let Some(pb) = progress
                && (self.step.is_multiple_of(every) || self.step == self.n_steps)
            {
                pb.set_position(self.step as u64);
            }
        }
        self.check()
    }

    /// Runs the remaining steps (see [`CpuSolver::advance`]).
    pub fn run(&mut self, progress: Option<&ProgressBar>) -> Result<(), SolverError> {
        self.advance(self.n_steps - self.step, progress)
    }

    fn check(&self) -> Result<(), SolverError> {
        let bad = self
            .u
            .par_iter()
            .any(|x| !x.is_finite() || x.abs() > BLOW_UP);
        if bad || self.ppv.iter().any(|x| !x.is_finite()) {
            return Err(SolverError::Unstable {
                step: self.step,
                time: self.step as f64 * self.model.dt,
            });
        }
        Ok(())
    }

    /// The recorded traces and PPV map.
    pub fn finish(self) -> RunOutput {
        let dt = self.model.dt;
        RunOutput {
            traces: Traces {
                names: self.receivers.iter().map(|r| r.name.clone()).collect(),
                time: (0..self.step).map(|s| (s as f64 + 0.5) * dt).collect(),
                data: self.traces[..self.step * self.receivers.len()].to_vec(),
            },
            ppv: PpvMap {
                nodes: self.model.surface_nodes.clone(),
                ppv: self.ppv,
            },
            dt,
            steps: self.step,
        }
    }
}

/// Runs `n_steps` steps from rest on the CPU and returns traces and PPV map.
pub fn run(
    model: &SoilModel,
    loads: &LoadSet,
    receivers: &[Receiver],
    n_steps: usize,
    progress: Option<&ProgressBar>,
) -> Result<RunOutput, SolverError> {
    let mut s = CpuSolver::new(model, loads, receivers, n_steps)?;
    s.run(progress)?;
    Ok(s.finish())
}

/// The CPU element order: (cell colour, cell, kind, model order); batches of up to `LANES`
/// elements of one kind; and per colour the batch range of each cell.
fn schedule(model: &SoilModel) -> Schedule {
    let ne = model.connectivity.len();
    let centroid = |e: usize| -> [f64; 3] {
        let x = model.element_coords(e);
        [0, 1, 2].map(|i| x.iter().map(|p| p[i]).sum::<f64>() / 8.0)
    };
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut extent = [0.0f64; 3];
    for e in 0..ne {
        let x = model.element_coords(e);
        for i in 0..3 {
            let (a, b) = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p[i]), b.max(p[i]))
                });
            extent[i] = extent[i].max(b - a);
            lo[i] = lo[i].min(a);
            hi[i] = hi[i].max(b);
        }
    }
    let volume: f64 = (0..3).map(|i| (hi[i] - lo[i]).max(1e-12)).product();
    let side = (volume * CELL_ELEMENTS / ne as f64).cbrt();
    let cell_size: [f64; 3] = [0, 1, 2].map(|i| side.max(1.0001 * extent[i]));
    let cells_along: [usize; 3] =
        [0, 1, 2].map(|i| ((hi[i] - lo[i]) / cell_size[i]).floor() as usize + 1);
    let cell_of = |e: usize| -> [usize; 3] {
        let c = centroid(e);
        [0, 1, 2].map(|i| (((c[i] - lo[i]) / cell_size[i]) as usize).min(cells_along[i] - 1))
    };
    let key = |e: usize| {
        let c = cell_of(e);
        let colour = (c[0] % 2) + 2 * (c[1] % 2) + 4 * (c[2] % 2);
        let cell = (c[2] * cells_along[1] + c[1]) * cells_along[0] + c[0];
        (colour, cell, model.element_stiffness[e], e)
    };
    let mut order: Vec<(usize, usize, u32, usize)> = (0..ne).map(key).collect();
    order.sort_unstable();
    let conn: Vec<[u32; 8]> = order.iter().map(|o| model.connectivity[o.3]).collect();
    let mut batches = Vec::new();
    let mut colour_cells: Vec<Vec<std::ops::Range<usize>>> = vec![Vec::new(); 8];
    let mut i = 0;
    while i < ne {
        let (colour, cell) = (order[i].0, order[i].1);
        let first = batches.len();
        while i < ne && order[i].0 == colour && order[i].1 == cell {
            let kind = order[i].2;
            let mut len = 0;
            while i + len < ne
                && len < LANES
                && order[i + len].0 == colour
                && order[i + len].1 == cell
                && order[i + len].2 == kind
            {
                len += 1;
            }
            batches.push(Batch {
                start: i as u32,
                len: len as u32,
                kind,
            });
            i += len;
        }
        colour_cells[colour].push(first..batches.len());
    }
    (conn, batches, colour_cells)
}

fn select_kernel() -> ChunkKernel {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            return chunk_avx512;
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return chunk_avx2;
        }
    }
    chunk_portable
}

/// # Safety
/// See [`chunk_body`].
unsafe fn chunk_portable(ctx: &Ctx, batches: &[Batch]) {
    unsafe { chunk_body::<false>(ctx, batches) }
}

/// # Safety
/// See [`chunk_body`]; the CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn chunk_avx2(ctx: &Ctx, batches: &[Batch]) {
    unsafe { chunk_body::<true>(ctx, batches) }
}

/// # Safety
/// See [`chunk_body`]; the CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn chunk_avx512(ctx: &Ctx, batches: &[Batch]) {
    unsafe { chunk_body::<true>(ctx, batches) }
}

/// Gather w = u + r (u - u_prev) (r = beta/dt), f = K w, scatter-add, for each batch.
///
/// # Safety
/// Every node index in the batches' connectivity is < n_nodes, the pointers cover
/// 3 n_nodes values, and no other task writes the nodes of these batches concurrently.
#[inline(always)]
unsafe fn chunk_body<const FMA: bool>(ctx: &Ctx, batches: &[Batch]) {
    let n = ctx.n_nodes;
    let mut w = [[0.0f32; LANES]; 24];
    let mut out = [[0.0f32; LANES]; 24];
    for b in batches {
        let kind = unsafe { ctx.kinds.get_unchecked(b.kind as usize) };
        let k = &kind.matrix;
        let r = kind.beta * ctx.inv_dt;
        let len = b.len as usize;
        let conn = unsafe {
            ctx.conn
                .get_unchecked(b.start as usize..b.start as usize + len)
        };
        for (l, nodes) in conn.iter().enumerate() {
            for (a, &node) in nodes.iter().enumerate() {
                for c in 0..3 {
                    let i = c * n + node as usize;
                    let (un, up) = unsafe { (*ctx.u.add(i), *ctx.u_prev.add(i)) };
                    w[3 * a + c][l] = un + r * (un - up);
                }
            }
        }
        for row in w.iter_mut().take(24) {
            row[len..].fill(0.0);
        }
        // f = K w, four rows at a time so each loaded w[j] feeds four FMAs.
        for ib in (0..24).step_by(4) {
            let mut acc = [[0.0f32; LANES]; 4];
            for (j, wj) in w.iter().enumerate() {
                for (rr, accr) in acc.iter_mut().enumerate() {
                    let kij = k[(ib + rr) * 24 + j];
                    for l in 0..LANES {
                        accr[l] = if FMA {
                            kij.mul_add(wj[l], accr[l])
                        } else {
                            accr[l] + kij * wj[l]
                        };
                    }
                }
            }
            out[ib..ib + 4].copy_from_slice(&acc);
        }
        for (l, nodes) in conn.iter().enumerate() {
            for (a, &node) in nodes.iter().enumerate() {
                for c in 0..3 {
                    unsafe { *ctx.f.add(c * n + node as usize) += out[3 * a + c][l] };
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::soil::material::Material;
    use crate::soil::mesh::structured::{Layer, MeshSpec, generate};
    use crate::soil::model::ModelOptions;

    /// Every kernel variant available on this CPU gives the portable kernel's forces (FMA
    /// rounding differs: 1e-5 relative to the largest force).
    #[test]
    fn kernel_variants_agree() {
        let spec = MeshSpec {
            half_model: false,
            x_symmetry: false,
            length: 3.0,
            width: 1.5,
            depth: 2.0,
            element_size: 0.5,
            max_element_size: Some(0.8),
            grading: 1.3,
            roi_length: Some(2.0),
            roi_width: None,
            roi_depth: Some(1.0),
            elements_per_wavelength: 10.0,
            frequency_max: None,
        };
        let mesh = generate(&spec, &[Layer::homogeneous("s")], None).unwrap();
        let mat = Material {
            beta: 1e-3,
            ..Material::from_wave_speed("s", 100.0, 0.3, 1800.0)
        };
        let model = SoilModel::assemble(&mesh, &[mat], &ModelOptions::default()).unwrap();
        let loads = LoadSet::default();
        let mut s = CpuSolver::new(&model, &loads, &[], 1).unwrap();
        let n3 = 3 * model.n_nodes;
        let u: Vec<f32> = (0..n3)
            .map(|i| ((i * 37 % 101) as f32 / 50.0 - 1.0) * 1e-3)
            .collect();
        let up: Vec<f32> = (0..n3)
            .map(|i| ((i * 53 % 97) as f32 / 48.0 - 1.0) * 1e-3)
            .collect();
        s.set_state(&u, &up);
        let mut kernels: Vec<ChunkKernel> = vec![chunk_portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                kernels.push(chunk_avx2);
            }
            if std::is_x86_feature_detected!("avx512f") {
                kernels.push(chunk_avx512);
            }
        }
        let results: Vec<Vec<f32>> = kernels
            .iter()
            .map(|&k| {
                s.kernel = k;
                s.internal_forces();
                s.f_int.clone()
            })
            .collect();
        let scale = results[0].iter().fold(0.0f32, |m, v| m.max(v.abs()));
        assert!(scale > 0.0);
        for r in &results[1..] {
            for (a, b) in r.iter().zip(&results[0]) {
                assert!((a - b).abs() <= 1e-5 * scale, "{a} {b}");
            }
        }
    }
}
