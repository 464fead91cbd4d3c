//! Assembly step 5: element colours (no two elements of one colour share a node) and the
//! model's element order (colour, stiffness, mesh index).

use std::ops::Range;

use super::incidence::Incidence;
use crate::soil::element::Nodes;
use crate::soil::mesh::Mesh;

/// The model's element order.
pub(crate) struct Order {
    /// Mesh index of each model element.
    pub elements: Vec<u32>,
    /// Model element range of each colour.
    pub colour_ranges: Vec<Range<u32>>,
    /// Model index of each mesh element.
    pub new_index: Vec<u32>,
}

/// Colours the mesh, then orders its elements by (colour, stiffness, mesh index).
pub(crate) fn order(mesh: &Mesh, stiffness_of: &[u32]) -> Order {
    let n_el = mesh.elements.len();
    let colour = greedy_colouring(&mesh.elements, mesh.nodes.len());
    let mut elements: Vec<u32> = (0..n_el as u32).collect();
    elements.sort_by_key(|&e| (colour[e as usize], stiffness_of[e as usize], e));
    let n_colours = colour.iter().copied().max().unwrap_or(0) as usize + 1;
    let mut colour_ranges = vec![0u32..0u32; n_colours];
    let mut new_index = vec![0u32; n_el];
    for (i, &e) in elements.iter().enumerate() {
        new_index[e as usize] = i as u32;
        let r = &mut colour_ranges[colour[e as usize] as usize];
        if r.start == r.end {
            *r = i as u32..i as u32 + 1;
        } else {
            r.end = i as u32 + 1;
        }
    }
    Order {
        elements,
        colour_ranges,
        new_index,
    }
}

/// Greedy colouring: each element takes the lowest colour not used by an earlier element
/// sharing a node (8 colours on structured grids).
fn greedy_colouring(elements: &[Nodes], n_nodes: usize) -> Vec<u32> {
    let incidence = Incidence::new(elements, n_nodes);
    let mut colour = vec![u32::MAX; elements.len()];
    let mut used: Vec<u32> = Vec::new();
    for (e, el) in elements.iter().enumerate() {
        used.clear();
        for &n in el {
            for (o, _) in incidence.at(n as usize) {
                if colour[o] != u32::MAX {
                    used.push(colour[o]);
                }
            }
        }
        colour[e] = (0..).find(|c| !used.contains(c)).unwrap();
    }
    colour
}
