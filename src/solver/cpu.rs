//! The native CPU backend (rayon). Deterministic: within a colour no two elements share a
//! node, so the scatter of each colour has no conflicts and every node sums its element
//! contributions in the same order whatever the thread count. Nothing is allocated inside
//! the time loop.
//!
//! Hot loop: elements of one colour and one kind are taken `LANES` at a time; their inputs
//! are gathered into a [24][LANES] block so the 24x24 kind matrix is applied with the inner
//! loop over lanes (auto-vectorised; an AVX2+FMA copy is chosen at run time where present).

use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::soil::loads::LoadSet;
use crate::soil::model::{ElementKind, SoilModel};
use crate::soil::receivers::Receiver;
use crate::solver::{PpvMap, RunOutput, SolverError, Traces};

/// Elements processed together by the element kernel.
pub const LANES: usize = 8;
/// Batches per rayon task.
const BATCHES_PER_TASK: usize = 64;
/// Dofs per rayon task in the update pass.
const DOFS_PER_TASK: usize = 16 * 1024;
/// Steps between checks for a non-finite or exploding solution.
const CHECK_EVERY: usize = 64;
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
    kinds: &'a [ElementKind],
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

/// The state and passes of a CPU run.
pub struct CpuSolver<'a> {
    model: &'a SoilModel,
    loads: &'a LoadSet,
    receivers: &'a [Receiver],
    batches: Vec<Batch>,
    colour_batches: Vec<std::ops::Range<usize>>,
    kernel: ChunkKernel,
    /// u_n, component-major.
    u: Vec<f32>,
    /// u_{n-1}.
    u_prev: Vec<f32>,
    f_int: Vec<f32>,
    f_ext: Vec<f32>,
    step: usize,
    n_steps: usize,
    traces: Vec<[f32; 3]>,
    ppv: Vec<f32>,
}

impl<'a> CpuSolver<'a> {
    /// Prepares a run of `n_steps` steps from rest; `loads` must be resampled at `model.dt`.
    pub fn new(model: &'a SoilModel, loads: &'a LoadSet, receivers: &'a [Receiver], n_steps: usize) -> Result<Self, SolverError> {
        if let Some(h) = loads.histories.iter().find(|h| h.len() < n_steps) {
            return Err(SolverError::Histories { have: h.len(), need: n_steps });
        }
        if loads.histories.len() < loads.len() {
            return Err(SolverError::Histories { have: 0, need: n_steps });
        }
        let mut batches = Vec::new();
        let mut colour_batches = Vec::new();
        for r in &model.colour_ranges {
            let first = batches.len();
            let mut e = r.start;
            while e < r.end {
                let kind = model.element_kind[e as usize];
                let mut len = 0;
                while e + len < r.end && len < LANES as u32 && model.element_kind[(e + len) as usize] == kind {
                    len += 1;
                }
                batches.push(Batch { start: e, len, kind });
                e += len;
            }
            colour_batches.push(first..batches.len());
        }
        let n3 = 3 * model.n_nodes;
        Ok(CpuSolver {
            model,
            loads,
            receivers,
            batches,
            colour_batches,
            kernel: select_kernel(),
            u: vec![0.0; n3],
            u_prev: vec![0.0; n3],
            f_int: vec![0.0; n3],
            f_ext: vec![0.0; n3],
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
        self.element_pass(self.u.as_ptr(), self.u_prev.as_ptr(), f, (1.0 / self.model.dt) as f32);
    }

    fn element_pass(&self, u: *const f32, u_prev: *const f32, f: *mut f32, inv_dt: f32) {
        let ctx = Ctx { kinds: &self.model.kinds, conn: &self.model.connectivity, u, u_prev, f, n_nodes: self.model.n_nodes, inv_dt };
        let kernel = self.kernel;
        for r in &self.colour_batches {
            self.batches[r.clone()].par_chunks(BATCHES_PER_TASK).for_each(|chunk| {
                let ctx = ctx;
                // SAFETY: batches of one colour touch disjoint nodes; indices come from the
                // model's connectivity, all < n_nodes; the kernel matches the CPU features.
                unsafe { kernel(&ctx, chunk) }
            });
        }
    }

    /// Pass 2: f_ext from the load entries at history sample `step`.
    pub fn apply_loads(&mut self) {
        for e in &self.loads.entries {
            self.f_ext[e.dof as usize] = 0.0;
        }
        for e in &self.loads.entries {
            self.f_ext[e.dof as usize] += e.weight * self.loads.histories[e.load as usize][self.step];
        }
    }

    /// Pass 3: u_{n+1} = a u_n - b u_{n-1} + c (f_ext - f_int), written over u_{n-1}; then the
    /// buffers rotate so `u` holds u_{n+1} and `u_prev` holds u_n.
    pub fn update(&mut self) {
        let m = self.model;
        let (u, fi, fe) = (&self.u, &self.f_int, &self.f_ext);
        self.u_prev.par_chunks_mut(DOFS_PER_TASK).enumerate().for_each(|(ci, up)| {
            let o = ci * DOFS_PER_TASK;
            let r = o..o + up.len();
            let it = up.iter_mut().zip(&u[r.clone()]).zip(&fi[r.clone()]).zip(&fe[r.clone()]);
            let co = m.update_a[r.clone()].iter().zip(&m.update_b[r.clone()]).zip(&m.update_c[r]);
            for ((((p, &un), &fint), &fext), ((&a, &b), &c)) in it.zip(co) {
                *p = a * un - b * *p + c * (fext - fint);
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
    pub fn advance(&mut self, steps: usize, progress: Option<&ProgressBar>) -> Result<(), SolverError> {
        let end = (self.step + steps).min(self.n_steps);
        let every = (self.n_steps / 200).max(1);
        while self.step < end {
            self.step();
            if self.step % CHECK_EVERY == 0 {
                self.check()?;
            }
            if let Some(pb) = progress {
                if self.step % every == 0 || self.step == self.n_steps {
                    pb.set_position(self.step as u64);
                }
            }
        }
        self.check()
    }

    /// Runs the remaining steps (see [`CpuSolver::advance`]).
    pub fn run(&mut self, progress: Option<&ProgressBar>) -> Result<(), SolverError> {
        self.advance(self.n_steps - self.step, progress)
    }

    fn check(&self) -> Result<(), SolverError> {
        let bad = self.u.par_iter().any(|x| !x.is_finite() || x.abs() > BLOW_UP);
        if bad || self.ppv.iter().any(|x| !x.is_finite()) {
            return Err(SolverError::Unstable { step: self.step, time: self.step as f64 * self.model.dt });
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
            ppv: PpvMap { nodes: self.model.surface_nodes.clone(), ppv: self.ppv },
            dt,
            steps: self.step,
        }
    }
}

/// Runs `n_steps` steps from rest on the CPU and returns traces and PPV map.
pub fn run(model: &SoilModel, loads: &LoadSet, receivers: &[Receiver], n_steps: usize, progress: Option<&ProgressBar>) -> Result<RunOutput, SolverError> {
    let mut s = CpuSolver::new(model, loads, receivers, n_steps)?;
    s.run(progress)?;
    Ok(s.finish())
}

fn select_kernel() -> ChunkKernel {
    #[cfg(target_arch = "x86_64")]
    {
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
        let k = &kind.stiffness;
        let r = kind.beta * ctx.inv_dt;
        let len = b.len as usize;
        let conn = unsafe { ctx.conn.get_unchecked(b.start as usize..b.start as usize + len) };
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
                        accr[l] = if FMA { kij.mul_add(wj[l], accr[l]) } else { accr[l] + kij * wj[l] };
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
