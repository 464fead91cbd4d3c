//! The CPU's element schedule. The CPU does not sweep the model's fine colours (8 sweeps
//! over all the nodes per step would stream the state from memory 8 times on large meshes).
//! It cuts the domain into cells of about 2k elements (by element centroid; the cell is at
//! least as wide as any element along each axis) and colours the cells by the parity of
//! their indices: cells of one colour share no node, each cell runs on one thread in a
//! fixed order, so the sum at every node has the same order whatever the thread count, and
//! a cell's nodes stay in cache while its elements are processed.

use std::ops::Range;

use crate::soil::element::{NODES, Nodes};
use crate::soil::model::SoilModel;

/// Elements of one block, processed together by the element kernel.
pub const LANES: usize = 16;
/// Cell colours: the parities of the three cell indices.
const PARITY_COLOURS: usize = 8;
/// Target number of elements per cache cell.
const CELL_ELEMENTS: f64 = 2048.0;
/// A cell's length along x over its width and height: the structured mesh numbers nodes x
/// fastest, so a cell about 32 x 8 x 8 elements holds rows long enough for two contiguous
/// blocks each.
const X_ELONGATION: f64 = 4.0;

/// Up to `LANES` consecutive elements of one stiffness within one cell: what the element
/// kernel takes at once.
#[derive(Debug, Clone, Copy)]
pub(super) struct Block {
    pub start: u32,
    pub len: u32,
    pub stiffness: u32,
    /// `LANES` elements whose every node index is one more than the previous element's
    /// (a row of a structured mesh): the kernel loads and stores whole vectors instead of
    /// gathering.
    pub contiguous: bool,
}

/// The element order of the CPU backend.
pub(super) struct Schedule {
    /// Connectivity in the schedule's element order: by cell colour, cell and stiffness, then
    /// the contiguous blocks and the gathered ones (see [`Schedule::push_group`]).
    pub conn: Vec<Nodes>,
    pub blocks: Vec<Block>,
    /// Per cell colour, the block range of each cell of that colour.
    pub colour_cells: Vec<Vec<Range<usize>>>,
}

impl Schedule {
    pub fn of(model: &SoilModel) -> Self {
        let ne = model.connectivity.len();
        let centroid = |e: usize| -> [f64; 3] {
            let x = model.element_coords(e);
            [0, 1, 2].map(|i| x.iter().map(|p| p[i]).sum::<f64>() / NODES as f64)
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
        let aspect = [
            X_ELONGATION.powf(2.0 / 3.0),
            X_ELONGATION.powf(-1.0 / 3.0),
            X_ELONGATION.powf(-1.0 / 3.0),
        ];
        let cell_size: [f64; 3] = [0, 1, 2].map(|i| (side * aspect[i]).max(1.0001 * extent[i]));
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
            // By first node within a stiffness: a structured mesh's rows come out in order.
            let first_node = model.connectivity[e][0];
            (colour, cell, model.element_stiffness[e], first_node, e)
        };
        let mut order: Vec<(usize, usize, u32, u32, usize)> = (0..ne).map(key).collect();
        order.sort_unstable();
        let mut schedule = Schedule {
            conn: Vec::with_capacity(ne),
            blocks: Vec::new(),
            colour_cells: vec![Vec::new(); PARITY_COLOURS],
        };
        let mut i = 0;
        while i < ne {
            let (colour, cell) = (order[i].0, order[i].1);
            let first = schedule.blocks.len();
            while i < ne && order[i].0 == colour && order[i].1 == cell {
                let stiffness = order[i].2;
                let group: Vec<Nodes> = order[i..]
                    .iter()
                    .take_while(|o| o.0 == colour && o.1 == cell && o.2 == stiffness)
                    .map(|o| model.connectivity[o.4])
                    .collect();
                i += group.len();
                schedule.push_group(&group, stiffness);
            }
            schedule.colour_cells[colour].push(first..schedule.blocks.len());
        }
        schedule
    }

    /// The blocks of one cell's elements of one stiffness (in model order): every run of
    /// `LANES` elements whose nodes follow on by one becomes a contiguous block, the rest
    /// are gathered `LANES` at a time.
    fn push_group(&mut self, group: &[Nodes], stiffness: u32) {
        let follows = |a: &Nodes, b: &Nodes| a.iter().zip(b).all(|(&a, &b)| b == a + 1);
        let mut scattered: Vec<Nodes> = Vec::new();
        let mut run = 0;
        while run < group.len() {
            let mut end = run + 1;
            while end < group.len() && follows(&group[end - 1], &group[end]) {
                end += 1;
            }
            let mut start = run;
            while end - start >= LANES {
                self.push_block(&group[start..start + LANES], stiffness, true);
                start += LANES;
            }
            scattered.extend_from_slice(&group[start..end]);
            run = end;
        }
        for chunk in scattered.chunks(LANES) {
            self.push_block(chunk, stiffness, false);
        }
    }

    fn push_block(&mut self, elements: &[Nodes], stiffness: u32, contiguous: bool) {
        self.blocks.push(Block {
            start: self.conn.len() as u32,
            len: elements.len() as u32,
            stiffness,
            contiguous,
        });
        self.conn.extend_from_slice(elements);
    }

    /// The share of the elements in contiguous blocks (their kernel loads whole vectors).
    #[cfg(test)]
    pub fn contiguous_share(&self) -> f64 {
        let n: u32 = self
            .blocks
            .iter()
            .filter(|b| b.contiguous)
            .map(|b| b.len)
            .sum();
        n as f64 / self.conn.len().max(1) as f64
    }
}
