//! Quadrature rules on the reference cube, apart from the element families that use them.

use crate::soil::mesh::HEX8_REFERENCE;

/// Gauss abscissa of the 2-point rule.
const G: f64 = 0.577_350_269_189_625_8;

/// Points of the 2x2x2 Gauss rule: the cube's corners scaled by 1/sqrt(3), in the hex8
/// corner order (the summation order the element integrals keep). Exact for the trilinear
/// element's mass and for the volume of any hex8.
pub fn gauss_2x2x2() -> [[f64; 3]; 8] {
    HEX8_REFERENCE.map(|r| r.map(|c| c * G))
}

/// Weight of every point of [`gauss_2x2x2`].
pub const GAUSS_2X2X2_WEIGHT: f64 = 1.0;
