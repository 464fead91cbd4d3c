//! Receivers on the top surface: located inside their element (not snapped to a node) and
//! interpolated with the shape weights of its element's nodes.

use crate::soil::element::{NODES, shape};
use crate::soil::face::{face_coords, face_point, face_to_reference};
use crate::soil::model::SoilModel;

/// A located receiver.
#[derive(Debug, Clone, PartialEq)]
pub struct Receiver {
    /// The receiver's name (its column in the records).
    pub name: String,
    /// Physical position on the surface.
    pub position: [f64; 3],
    /// Model element containing it.
    pub element: u32,
    /// Shape-function weights of the element's nodes at the receiver.
    pub weights: [f32; NODES],
}

/// A receiver the mesh does not hold: a plan position above no surface face, or a point
/// in no element (for either element family).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("receiver '{name}' at x = {x}, y = {y}{}", match .z {
    None => " is not above the meshed surface".to_string(),
    Some(z) => format!(", z = {z} lies in no element of the mesh"),
})]
pub struct ReceiverOutside {
    /// The receiver's name.
    pub name: String,
    /// Its x (m).
    pub x: f64,
    /// Its y (m).
    pub y: f64,
    /// The height of a point inside the mesh; None for a plan position on the surface.
    pub z: Option<f64>,
}

impl ReceiverOutside {
    /// The receiver `name` at the point `x`, held by no element.
    pub fn at_point(name: &str, x: [f64; 3]) -> Self {
        ReceiverOutside {
            name: name.into(),
            x: x[0],
            y: x[1],
            z: Some(x[2]),
        }
    }
}

impl Receiver {
    /// The receiver on the top surface at plan position (x, y) (for several, a
    /// [`SurfaceLocator`] indexes the faces once).
    pub fn on_surface(
        model: &SoilModel,
        name: &str,
        x: f64,
        y: f64,
    ) -> Result<Self, ReceiverOutside> {
        SurfaceLocator::new(model).locate(name, x, y)
    }
}

/// The top surface's faces by plan-view tile: a point is looked for among the faces whose
/// bounding box overlaps its tile, in the model's face order, so that it finds the face a
/// scan of every face would (the first that holds it) at the cost of a few; the far model
/// records some 9 000 points over 10 000 faces.
pub struct SurfaceLocator<'a> {
    model: &'a SoilModel,
    /// Per face, its plan-view corners (the face's own coordinates).
    faces: Vec<[[f64; 3]; 4]>,
    lo: [f64; 2],
    tile: [f64; 2],
    tiles: [usize; 2],
    /// Per tile (x fastest), the faces overlapping it, ascending.
    members: Vec<Vec<u32>>,
}

impl<'a> SurfaceLocator<'a> {
    /// The index of `model`'s top surface: about one face per tile.
    pub fn new(model: &'a SoilModel) -> Self {
        let faces: Vec<[[f64; 3]; 4]> = (model.surface_faces.iter())
            .map(|sf| face_coords(&model.element_coords(sf.element as usize), sf.face as usize))
            .collect();
        let boxes: Vec<([f64; 2], [f64; 2])> = faces.iter().map(plan_box).collect();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (a, b) in &boxes {
            for i in 0..2 {
                lo[i] = lo[i].min(a[i]);
                hi[i] = hi[i].max(b[i]);
            }
        }
        let side = (faces.len().max(1) as f64).sqrt();
        let span = [0, 1].map(|i| (hi[i] - lo[i]).max(1e-12));
        let aspect = (span[0] / span[1]).sqrt();
        let tiles = [aspect * side, side / aspect].map(|n| (n.ceil() as usize).clamp(1, 4096));
        let tile = [0, 1].map(|i| span[i] / tiles[i] as f64);
        let mut locator = SurfaceLocator {
            model,
            faces,
            lo,
            tile,
            tiles,
            members: vec![Vec::new(); tiles[0] * tiles[1]],
        };
        for (f, (a, b)) in boxes.iter().enumerate() {
            let (i0, j0) = locator.tile_of(a[0], a[1]);
            let (i1, j1) = locator.tile_of(b[0], b[1]);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    locator.members[j * tiles[0] + i].push(f as u32);
                }
            }
        }
        locator
    }

    /// The tile of plan point (x, y), clamped to the grid.
    fn tile_of(&self, x: f64, y: f64) -> (usize, usize) {
        let at = |v: f64, i: usize| {
            (((v - self.lo[i]) / self.tile[i]).floor().max(0.0) as usize).min(self.tiles[i] - 1)
        };
        (at(x, 0), at(y, 1))
    }

    /// The receiver `name` on the top surface at plan position (x, y).
    pub fn locate(&self, name: &str, x: f64, y: f64) -> Result<Receiver, ReceiverOutside> {
        let (i, j) = self.tile_of(x, y);
        for &f in &self.members[j * self.tiles[0] + i] {
            let (xf, sf) = (
                &self.faces[f as usize],
                &self.model.surface_faces[f as usize],
            );
            if let Some((s, t)) = invert_plan(xf, x, y) {
                let p = face_to_reference(sf.face as usize, s, t);
                return Ok(Receiver {
                    name: name.into(),
                    position: face_point(xf, s, t).x,
                    element: sf.element,
                    weights: shape(p).map(|w| w as f32),
                });
            }
        }
        Err(ReceiverOutside {
            name: name.into(),
            x,
            y,
            z: None,
        })
    }
}

/// A face's plan-view bounding box, padded as [`invert_plan`] pads it.
fn plan_box(xf: &[[f64; 3]; 4]) -> ([f64; 2], [f64; 2]) {
    let lo = [0, 1].map(|i| xf.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min));
    let hi = [0, 1].map(|i| xf.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max));
    let pad = 1e-9 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    (lo.map(|v| v - pad), hi.map(|v| v + pad))
}

/// Face coordinates (s, t) whose plan-view position is (x, y), if inside the face.
fn invert_plan(xf: &[[f64; 3]; 4], x: f64, y: f64) -> Option<(f64, f64)> {
    let (lo, hi) = plan_box(xf);
    if x < lo[0] || x > hi[0] || y < lo[1] || y > hi[1] {
        return None;
    }
    let (mut s, mut t) = (0.0, 0.0);
    for _ in 0..30 {
        let n = crate::soil::face::face_shape(s, t);
        let (mut px, mut py, mut xs, mut xt, mut ys, mut yt) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        const R: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
        for q in 0..4 {
            px += n[q] * xf[q][0];
            py += n[q] * xf[q][1];
            let ds = 0.25 * R[q][0] * (1.0 + R[q][1] * t);
            let dt = 0.25 * R[q][1] * (1.0 + R[q][0] * s);
            xs += ds * xf[q][0];
            ys += ds * xf[q][1];
            xt += dt * xf[q][0];
            yt += dt * xf[q][1];
        }
        let det = xs * yt - xt * ys;
        if det.abs() < 1e-300 {
            return None;
        }
        let (rx, ry) = (px - x, py - y);
        let ds = (yt * rx - xt * ry) / det;
        let dt = (-ys * rx + xs * ry) / det;
        s -= ds;
        t -= dt;
        if ds.abs().max(dt.abs()) < 1e-12 {
            let tol = 1e-9;
            return (s.abs() <= 1.0 + tol && t.abs() <= 1.0 + tol)
                .then_some((s.clamp(-1.0, 1.0), t.clamp(-1.0, 1.0)));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::soil::material::Material;
    use crate::soil::mesh::structured::{Layer, MeshSpec, generate};
    use crate::soil::model::ModelOptions;

    /// The tiled search finds, for points inside faces, on their shared edges and corners
    /// and outside the surface, what a scan of every face in order finds.
    #[test]
    fn the_locator_finds_what_a_scan_of_every_face_finds() {
        let spec = MeshSpec {
            half_model: true,
            x_symmetry: false,
            length: 9.0,
            width: 4.0,
            depth: 2.0,
            element_size: 0.5,
            max_element_size: Some(1.2),
            grading: 1.4,
            roi_length: Some(4.0),
            roi_width: Some(2.0),
            roi_depth: Some(1.0),
            elements_per_wavelength: 10.0,
            frequency_max: None,
        };
        let mesh = generate(&spec, &[Layer::homogeneous("s")], None).unwrap();
        let soil = Material::from_wave_speed("s", 100.0, 0.3, 1800.0);
        let model = SoilModel::assemble(&mesh, &[soil], &ModelOptions::default()).unwrap();
        let scan = |x: f64, y: f64| {
            model.surface_faces.iter().find_map(|sf| {
                let xf = face_coords(&model.element_coords(sf.element as usize), sf.face as usize);
                invert_plan(&xf, x, y).map(|st| (sf.element, st))
            })
        };
        let locator = SurfaceLocator::new(&model);
        let (mut found, mut outside) = (0, 0);
        // Steps of 0.125 m hit the 0.5 m nodes and edges; the grid runs past the surface.
        for i in -4..=80 {
            for j in -4..=40 {
                let (x, y) = (-5.0 + 0.125 * i as f64, -0.5 + 0.125 * j as f64);
                match (locator.locate("p", x, y), scan(x, y)) {
                    (Ok(r), Some((element, (s, t)))) => {
                        assert_eq!(r.element, element, "at ({x}, {y})");
                        let sf = model.surface_faces.iter().find(|f| f.element == element);
                        let p = face_to_reference(sf.unwrap().face as usize, s, t);
                        assert_eq!(r.weights, shape(p).map(|w| w as f32), "at ({x}, {y})");
                        found += 1;
                    }
                    (Err(e), None) => {
                        assert_eq!((e.x, e.y, e.z), (x, y, None));
                        outside += 1;
                    }
                    (a, b) => panic!("at ({x}, {y}): located {a:?}, scanned {b:?}"),
                }
            }
        }
        assert!(
            found > 2000 && outside > 300,
            "{found} found, {outside} outside"
        );
    }
}
