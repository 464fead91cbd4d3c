//! Pass `internal_forces` (twin of `shaders/internal_forces.wgsl`): f_int = sum_e K_e w_e,
//! w = u_n + (beta/dt)(u_n - q), cell colour by cell colour (see `schedule`); q = u_{n-1}
//! (explicit damping) or the band-limited damping's lagged displacement.
//!
//! Hot loop: the elements of one cell and one stiffness are taken `LANES` at a time (a
//! [`Block`]); their inputs are gathered into a [DOFS][LANES] array so the element matrix is
//! applied with the inner loop over lanes (auto-vectorised; an AVX2+FMA or AVX-512 copy is
//! chosen at run time where present). A contiguous block (a row of a structured mesh) loads
//! and adds each dof's lanes as one vector: the scalar gathers and scatters, not the
//! matrix's FMAs, are what the kernel's time goes to otherwise.

use rayon::prelude::*;

use super::schedule::{Block, LANES};
use super::{CpuSolver, Isa};
use crate::soil::element::{DOFS, Nodes};
use crate::soil::model::ElementStiffness;

/// Pointers shared by the element-kernel tasks of one colour.
#[derive(Clone, Copy)]
pub(super) struct Ctx<'a> {
    stiffnesses: &'a [ElementStiffness],
    conn: &'a [Nodes],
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

/// The element kernel over a run of blocks, one variant per instruction set.
pub(super) type BlockKernel = unsafe fn(&Ctx, &[Block]);

impl CpuSolver<'_> {
    /// Pass 1: f_int = sum over colours of K_e w_e.
    pub fn internal_forces(&mut self) {
        self.f_int.fill(0.0);
        let f = self.f_int.as_mut_ptr();
        self.element_pass(
            self.u.as_ptr(),
            super::lagged(self.memory.as_ref(), &self.u_prev).as_ptr(),
            f,
            (1.0 / self.model.dt) as f32,
        );
    }

    /// out = K x with the assembled stiffness (no damping term); same kernel as the time loop.
    pub fn apply_stiffness(&self, x: &[f32], out: &mut [f32]) {
        out.fill(0.0);
        self.element_pass(x.as_ptr(), x.as_ptr(), out.as_mut_ptr(), 0.0);
    }

    fn element_pass(&self, u: *const f32, u_prev: *const f32, f: *mut f32, inv_dt: f32) {
        let ctx = Ctx {
            stiffnesses: &self.model.stiffnesses,
            conn: &self.schedule.conn,
            u,
            u_prev,
            f,
            n_nodes: self.model.n_nodes,
            inv_dt,
        };
        let kernel = self.kernel;
        for cells in &self.schedule.colour_cells {
            cells.par_iter().for_each(|r| {
                // SAFETY: cells of one colour touch disjoint nodes and each cell runs on one
                // thread; indices come from the model's connectivity, all < n_nodes; the
                // kernel matches the CPU features.
                unsafe { kernel(&ctx, &self.schedule.blocks[r.clone()]) }
            });
        }
    }
}

/// The fastest kernel variant this CPU runs.
pub(super) fn select_kernel() -> BlockKernel {
    match Isa::detect() {
        Isa::Portable => blocks_portable,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2Fma => blocks_avx2,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => blocks_avx512,
    }
}

/// # Safety
/// See [`blocks_body`].
unsafe fn blocks_portable(ctx: &Ctx, blocks: &[Block]) {
    unsafe { blocks_body::<false>(ctx, blocks) }
}

/// # Safety
/// See [`blocks_body`]; the CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn blocks_avx2(ctx: &Ctx, blocks: &[Block]) {
    unsafe { blocks_body::<true>(ctx, blocks) }
}

/// # Safety
/// See [`blocks_body`]; the CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn blocks_avx512(ctx: &Ctx, blocks: &[Block]) {
    unsafe { blocks_body::<true>(ctx, blocks) }
}

/// Gather w = u + r (u - u_prev) (r = beta/dt), f = K w, scatter-add, for each block.
///
/// # Safety
/// Every node index in the blocks' connectivity is < n_nodes, the pointers cover
/// 3 n_nodes values, and no other task writes the nodes of these blocks concurrently.
#[inline(always)]
unsafe fn blocks_body<const FMA: bool>(ctx: &Ctx, blocks: &[Block]) {
    let mut w = [[0.0f32; LANES]; DOFS];
    let mut out = [[0.0f32; LANES]; DOFS];
    for (i, b) in blocks.iter().enumerate() {
        if let (Some(next), Some(after_next)) = (blocks.get(i + 1), blocks.get(i + 2)) {
            unsafe { prefetch(ctx, after_next, next.stiffness) };
        }
        let stiffness = unsafe { ctx.stiffnesses.get_unchecked(b.stiffness as usize) };
        let r = stiffness.beta * ctx.inv_dt;
        let conn = unsafe {
            ctx.conn
                .get_unchecked(b.start as usize..(b.start + b.len) as usize)
        };
        unsafe {
            if b.contiguous {
                load_rows(ctx, &conn[0], r, &mut w);
            } else {
                gather(ctx, conn, r, &mut w);
            }
        }
        apply_matrix::<FMA>(&stiffness.matrix, &w, &mut out);
        unsafe {
            if b.contiguous {
                add_rows(ctx, &conn[0], &out);
            } else {
                scatter_add(ctx, conn, &out);
            }
        }
    }
}

/// Asks the caches for the data of block `b` while an earlier one computes: its element
/// matrix when it is not that of the block before it (`current`), and for a
/// contiguous block the rows it reads and adds to. A step streams far more than the last
/// level cache holds (a graded site's thousands of matrices, the dof arrays), and the
/// hardware prefetchers do not follow a block's two dozen short rows, so without this the
/// kernel waits on each first touch.
///
/// # Safety
/// As [`blocks_body`].
#[inline(always)]
unsafe fn prefetch(ctx: &Ctx, b: &Block, current: u32) {
    #[cfg(target_arch = "x86_64")]
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        const LINE: usize = 64;
        let fetch = |p: *const f32| _mm_prefetch::<_MM_HINT_T0>(p.cast::<i8>());
        if b.stiffness != current {
            let m = ctx
                .stiffnesses
                .as_ptr()
                .add(b.stiffness as usize)
                .cast::<u8>();
            for at in (0..std::mem::size_of::<ElementStiffness>()).step_by(LINE) {
                fetch(m.add(at).cast());
            }
        }
        if b.contiguous {
            let first = &*ctx.conn.as_ptr().add(b.start as usize);
            // The corners pair along x (nodes n and n + 1): a pair's two rows are the
            // values n .. n + LANES, so the lower corner's fetches cover both.
            for &node in first
                .iter()
                .filter(|&&n| !first.contains(&(n.wrapping_sub(1))))
            {
                for c in 0..3 {
                    let i = c * ctx.n_nodes + node as usize;
                    for row in [ctx.u, ctx.u_prev, ctx.f.cast_const()] {
                        fetch(row.add(i));
                        fetch(row.add(i + LANES));
                    }
                }
            }
        }
    }
}

/// w = u + r (u - u_prev) of a contiguous block: lane l's node is `first`'s plus l, so
/// each dof's 16 lanes are one unaligned vector load.
///
/// # Safety
/// As [`blocks_body`]; `first + l` (l < LANES) are the block's nodes.
#[inline(always)]
unsafe fn load_rows(ctx: &Ctx, first: &Nodes, r: f32, w: &mut [[f32; LANES]; DOFS]) {
    for (a, &node) in first.iter().enumerate() {
        for c in 0..3 {
            let i = c * ctx.n_nodes + node as usize;
            // Borrowed in place: copying the 16 values out (`read_unaligned`) stores them in
            // halves and reloads them whole, which stalls store forwarding.
            let (un, up) = unsafe {
                (
                    &*ctx.u.add(i).cast::<[f32; LANES]>(),
                    &*ctx.u_prev.add(i).cast::<[f32; LANES]>(),
                )
            };
            // Whole rows: written lane by lane, the loop stays scalar once inlined.
            w[3 * a + c] = std::array::from_fn(|l| un[l] + r * (un[l] - up[l]));
        }
    }
}

/// w = u + r (u - u_prev) of any block, lane by lane; unused lanes are zero.
///
/// # Safety
/// As [`blocks_body`].
#[inline(always)]
unsafe fn gather(ctx: &Ctx, conn: &[Nodes], r: f32, w: &mut [[f32; LANES]; DOFS]) {
    let n = ctx.n_nodes;
    for (l, nodes) in conn.iter().enumerate() {
        for (a, &node) in nodes.iter().enumerate() {
            for c in 0..3 {
                let i = c * n + node as usize;
                let (un, up) = unsafe { (*ctx.u.add(i), *ctx.u_prev.add(i)) };
                w[3 * a + c][l] = un + r * (un - up);
            }
        }
    }
    for row in w.iter_mut() {
        row[conn.len()..].fill(0.0);
    }
}

/// Rows of K the matvec takes at a time: each loaded w[j] feeds as many FMAs, in as many
/// independent accumulator chains. 6 measured 1.03-1.05x 4 on AVX-512 once the loads were
/// prefetched (12 accumulators with AVX2's 16 registers); 8 and 12 ran many times slower
/// in a standalone test of the matvec.
const MATVEC_ROWS: usize = 6;

/// out = K w, [`MATVEC_ROWS`] rows at a time.
#[inline(always)]
fn apply_matrix<const FMA: bool>(
    k: &[f32],
    w: &[[f32; LANES]; DOFS],
    out: &mut [[f32; LANES]; DOFS],
) {
    const { assert!(DOFS.is_multiple_of(MATVEC_ROWS)) };
    for ib in (0..DOFS).step_by(MATVEC_ROWS) {
        let mut acc = [[0.0f32; LANES]; MATVEC_ROWS];
        for (j, wj) in w.iter().enumerate() {
            for (rr, accr) in acc.iter_mut().enumerate() {
                let kij = k[(ib + rr) * DOFS + j];
                for l in 0..LANES {
                    accr[l] = if FMA {
                        kij.mul_add(wj[l], accr[l])
                    } else {
                        accr[l] + kij * wj[l]
                    };
                }
            }
        }
        out[ib..ib + MATVEC_ROWS].copy_from_slice(&acc);
    }
}

/// f += out of a contiguous block, one vector read-modify-write per dof (node by node, so
/// the lanes of one write are distinct nodes).
///
/// # Safety
/// As [`load_rows`].
#[inline(always)]
unsafe fn add_rows(ctx: &Ctx, first: &Nodes, out: &[[f32; LANES]; DOFS]) {
    for (a, &node) in first.iter().enumerate() {
        for c in 0..3 {
            let f = unsafe {
                &mut *ctx
                    .f
                    .add(c * ctx.n_nodes + node as usize)
                    .cast::<[f32; LANES]>()
            };
            let o = &out[3 * a + c];
            *f = std::array::from_fn(|l| f[l] + o[l]);
        }
    }
}

/// f += out of any block, lane by lane.
///
/// # Safety
/// As [`blocks_body`].
#[inline(always)]
unsafe fn scatter_add(ctx: &Ctx, conn: &[Nodes], out: &[[f32; LANES]; DOFS]) {
    for (l, nodes) in conn.iter().enumerate() {
        for (a, &node) in nodes.iter().enumerate() {
            for c in 0..3 {
                unsafe { *ctx.f.add(c * ctx.n_nodes + node as usize) += out[3 * a + c][l] };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::soil::loads::LoadSet;
    use crate::soil::material::Material;
    use crate::soil::mesh::structured::{Layer, MeshSpec, generate};
    use crate::soil::model::{ModelOptions, SoilModel};

    /// A solver of `model` at a state with every dof moved.
    fn solver_at_a_state<'a>(model: &'a SoilModel, loads: &'a LoadSet) -> CpuSolver<'a> {
        let mut s = CpuSolver::new(model, loads, &[], 1).unwrap();
        let n3 = 3 * model.n_nodes;
        let u: Vec<f32> = (0..n3)
            .map(|i| ((i * 37 % 101) as f32 / 50.0 - 1.0) * 1e-3)
            .collect();
        let up: Vec<f32> = (0..n3)
            .map(|i| ((i * 53 % 97) as f32 / 48.0 - 1.0) * 1e-3)
            .collect();
        s.set_state(&u, &up);
        s
    }

    /// A soil with beta damping on a generated mesh of `length` x 1.5 x 2 m, uniform 0.5 m
    /// elements but for a graded metre at either end.
    fn model_of(length: f64) -> SoilModel {
        let spec = MeshSpec {
            half_model: false,
            x_symmetry: false,
            length,
            width: 1.5,
            depth: 2.0,
            element_size: 0.5,
            max_element_size: Some(0.8),
            grading: 1.3,
            roi_length: Some(length - 2.0),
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
        SoilModel::assemble(&mesh, &[mat], &ModelOptions::default()).unwrap()
    }

    /// Every kernel variant available on this CPU gives the portable kernel's forces (FMA
    /// rounding differs: 1e-5 relative to the largest force).
    #[test]
    fn kernel_variants_agree() {
        let model = model_of(12.0);
        let loads = LoadSet::default();
        let mut s = solver_at_a_state(&model, &loads);
        assert!(s.schedule.contiguous_share() > 0.3);
        let mut kernels: Vec<BlockKernel> = vec![blocks_portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                kernels.push(blocks_avx2);
            }
            if std::is_x86_feature_detected!("avx512f") {
                kernels.push(blocks_avx512);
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

    /// The scheduled kernel, contiguous blocks and gathered ones alike, gives the element
    /// by element product sum_e K_e w_e (f64, model order), w = u + (beta/dt)(u - u_prev),
    /// to f32 rounding (1e-5 of the largest force), on a mesh whose rows fill contiguous
    /// blocks and whose graded margins do not.
    #[test]
    fn scheduled_kernel_is_the_element_sum() {
        let model = model_of(14.0);
        let loads = LoadSet::default();
        let mut s = solver_at_a_state(&model, &loads);
        let share = s.schedule.contiguous_share();
        assert!(share > 0.3 && share < 1.0, "contiguous share {share}");
        s.internal_forces();
        let n = model.n_nodes;
        let (u, up) = (s.displacement(), s.previous_displacement());
        let mut f = vec![0.0f64; 3 * n];
        for (e, nodes) in model.connectivity.iter().enumerate() {
            let k = &model.stiffnesses[model.element_stiffness[e] as usize];
            let r = k.beta as f64 / model.dt;
            let w: Vec<f64> = (0..DOFS)
                .map(|d| {
                    let i = (d % 3) * n + nodes[d / 3] as usize;
                    u[i] as f64 + r * (u[i] as f64 - up[i] as f64)
                })
                .collect();
            for row in 0..DOFS {
                let i = (row % 3) * n + nodes[row / 3] as usize;
                f[i] += (0..DOFS)
                    .map(|j| k.matrix[row * DOFS + j] as f64 * w[j])
                    .sum::<f64>();
            }
        }
        let scale = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 0.0);
        for (i, (a, b)) in s.f_int.iter().zip(&f).enumerate() {
            assert!((*a as f64 - b).abs() <= 1e-5 * scale, "dof {i}: {a} {b}");
        }
    }
}
