//! The trilinear 8-node hexahedron (node order of Gmsh and VTK, [`HEX8_REFERENCE`]).

use super::Element;
use crate::soil::mesh::HEX8_REFERENCE;

/// The trilinear hex8 element.
#[derive(Debug, Clone, Copy)]
pub struct Hex8;

impl Element for Hex8 {
    const NODES: usize = 8;
    const REFERENCE: &'static [[f64; 3]] = &HEX8_REFERENCE;

    fn shape(p: [f64; 3], n: &mut [f64]) {
        for (a, r) in HEX8_REFERENCE.iter().enumerate() {
            n[a] = 0.125 * (1.0 + r[0] * p[0]) * (1.0 + r[1] * p[1]) * (1.0 + r[2] * p[2]);
        }
    }

    fn shape_derivatives(p: [f64; 3], d: &mut [[f64; 3]]) {
        for (a, r) in HEX8_REFERENCE.iter().enumerate() {
            let f = [1.0 + r[0] * p[0], 1.0 + r[1] * p[1], 1.0 + r[2] * p[2]];
            d[a] = [
                0.125 * r[0] * f[1] * f[2],
                0.125 * f[0] * r[1] * f[2],
                0.125 * f[0] * f[1] * r[2],
            ];
        }
    }
}
