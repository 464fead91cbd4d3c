//! Which elements meet at each node: the (element, local node) pairs at every node in
//! element order, as one compressed table. The colouring and the stable step's matrix-free
//! product both walk it; element order makes both deterministic.

use crate::soil::element::{NODES, Nodes};

/// The pairs `NODES e + a` (element e, its local node a) at each node, in element order.
pub(super) struct Incidence {
    offsets: Vec<usize>,
    pairs: Vec<u32>,
}

impl Incidence {
    pub fn new(conn: &[Nodes], n_nodes: usize) -> Self {
        let mut offsets = vec![0usize; n_nodes + 1];
        for el in conn {
            for &node in el {
                offsets[node as usize + 1] += 1;
            }
        }
        for i in 0..n_nodes {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets[..n_nodes].to_vec();
        let mut pairs = vec![0u32; offsets[n_nodes]];
        for (e, el) in conn.iter().enumerate() {
            for (a, &node) in el.iter().enumerate() {
                pairs[fill[node as usize]] = (NODES * e + a) as u32;
                fill[node as usize] += 1;
            }
        }
        Incidence { offsets, pairs }
    }

    /// (element, local node) of every element at `node`, in element order.
    pub fn at(&self, node: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.pairs[self.offsets[node]..self.offsets[node + 1]]
            .iter()
            .map(|&ea| (ea as usize / NODES, ea as usize % NODES))
    }
}
