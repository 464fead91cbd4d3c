//! The assembled, backend-neutral soil model (see /work/notes/soil-contract.md).
//!
//! Layout as in the contract: elements ordered by colour (no two elements of one colour share
//! a node) and, within a colour, by kind; kinds hold K = lambda K_lambda + mu K_mu in f32;
//! node state is component-major (`c * n_nodes + node`); per-dof central-difference
//! coefficients `update_a/b/c` fold in the diagonal damping D = alpha M + C_dashpot.
//!
//! Additions to the contract (no deviation from it): `mass` (lumped nodal mass, for energy
//! checks), `damping` (the diagonal D, so the step can be changed), `materials`, `mesh_element` (the mesh index of each model element), `surface_faces` and
//! `surface_nodes` (for receivers, footprint loads and the PPV map), and `stats`.
//! The stable step uses each kind's exact highest element frequency (power iteration on
//! M_e^-1 K_e) in place of design.md's estimate omega_max ~ 2 c_p / h; with
//! xi = beta omega_max / 2 it is the same formula, dt = (2/omega_max)(sqrt(1+xi^2) - xi),
//! and by Irons' theorem it bounds the assembled mesh.

use std::collections::HashMap;
use std::ops::Range;

use crate::soil::element::{self, DegenerateElement};
use crate::soil::face::{face_coords, face_quadrature};
use crate::soil::material::Material;
use crate::soil::mesh::{FaceKind, HEX8_FACES, Mesh};

/// One deduplicated element geometry x material.
#[derive(Debug, Clone)]
pub struct ElementKind {
    /// lambda K_lambda + mu K_mu, 24x24 row-major, dof order node-major.
    pub stiffness: [f32; 576],
    /// Stiffness-proportional damping coefficient (s).
    pub beta: f32,
    /// Index into the model's materials.
    pub material: u16,
    /// Highest natural angular frequency of the free element (rad/s).
    pub omega_max: f64,
}

/// Absorbing layers (Caughey absorbing layer method): mass-proportional damping growing as
/// alpha_max * (d / thickness)^2 with the depth d into the layer from its inner edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AbsorbingLayers {
    /// Layer thickness measured inward from each absorbing outer face (m).
    pub thickness: f64,
    /// Mass-proportional damping at the outer face (1/s).
    pub alpha_max: f64,
}

/// How to assemble the model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOptions {
    /// Lysmer-Kuhlemeyer dashpots on faces tagged `Absorbing`.
    pub dashpots: bool,
    /// Absorbing layers next to the faces tagged `Absorbing`.
    pub absorbing: Option<AbsorbingLayers>,
    /// User time step (s); refused when above the stability limit. None: safety * limit.
    pub dt: Option<f64>,
    /// Fraction of the stability limit used when `dt` is None.
    pub safety: f64,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            dashpots: true,
            absorbing: None,
            dt: None,
            safety: 0.9,
        }
    }
}

/// A face on the traction-free (or loaded) top surface: model element and local face.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SurfaceFace {
    pub element: u32,
    pub face: u8,
}

/// Mesh statistics printed before a run.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelStats {
    pub elements: usize,
    pub nodes: usize,
    pub kinds: usize,
    pub colours: usize,
    /// Shortest element edge (m).
    pub min_edge: f64,
    /// Longest element edge outside the absorbing layers (m).
    pub max_edge: f64,
    /// min over elements outside the absorbing layers of c_s / (N h_max,e) (Hz), N =
    /// `elements_per_wavelength`.
    pub max_frequency: f64,
    pub elements_per_wavelength: f64,
}

impl std::fmt::Display for ModelStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "mesh: {} elements, {} nodes, {} element kinds, {} colours; edges {:.3} m .. {:.3} m; \
             the whole mesh (graded margins included) resolves up to {:.1} Hz at {} elements per S wavelength",
            self.elements,
            self.nodes,
            self.kinds,
            self.colours,
            self.min_edge,
            self.max_edge,
            self.max_frequency,
            self.elements_per_wavelength
        )
    }
}

/// Why a model cannot be assembled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("mesh region '{0}' has no material of that name")]
    UnknownMaterial(String),
    #[error("mesh element {element}: {source}")]
    Degenerate {
        element: usize,
        source: DegenerateElement,
    },
    #[error(
        "solver.dt = {dt:e} s is above the stability limit {limit:e} s (use at most the limit; the automatic choice is safety * limit)"
    )]
    StepAboveLimit { dt: f64, limit: f64 },
    #[error("solver.safety = {0}: must be in (0, 1]")]
    Safety(f64),
    #[error("the mesh has no elements")]
    Empty,
}

/// The assembled soil model.
#[derive(Debug, Clone)]
pub struct SoilModel {
    pub n_nodes: usize,
    pub coords: Vec<[f64; 3]>,
    pub connectivity: Vec<[u32; 8]>,
    pub element_kind: Vec<u32>,
    pub colour_ranges: Vec<Range<u32>>,
    /// Mesh index of each model element.
    pub mesh_element: Vec<u32>,
    pub kinds: Vec<ElementKind>,
    pub materials: Vec<Material>,
    /// Lumped nodal mass (kg).
    pub mass: Vec<f32>,
    /// Diagonal damping per dof (N s/m): alpha M + absorbing layers + dashpots; NaN marks a
    /// constrained (symmetry) dof.
    pub damping: Vec<f32>,
    pub update_a: Vec<f32>,
    pub update_b: Vec<f32>,
    pub update_c: Vec<f32>,
    /// Time step (s).
    pub dt: f64,
    /// Stability limit of the step (s).
    pub dt_limit: f64,
    pub surface_faces: Vec<SurfaceFace>,
    /// Sorted, deduplicated nodes of the surface faces (the PPV map's nodes).
    pub surface_nodes: Vec<u32>,
    pub stats: ModelStats,
}

impl SoilModel {
    /// Assembles `mesh` with `materials` (matched to mesh regions by name).
    pub fn assemble(
        mesh: &Mesh,
        materials: &[Material],
        opts: &ModelOptions,
    ) -> Result<Self, ModelError> {
        if mesh.elements.is_empty() {
            return Err(ModelError::Empty);
        }
        if !(opts.safety > 0.0 && opts.safety <= 1.0) {
            return Err(ModelError::Safety(opts.safety));
        }
        let region_material: Vec<u16> = mesh
            .regions
            .iter()
            .map(|r| {
                materials
                    .iter()
                    .position(|m| &m.name == r)
                    .map(|i| i as u16)
                    .ok_or_else(|| ModelError::UnknownMaterial(r.clone()))
            })
            .collect::<Result<_, _>>()?;
        let n_nodes = mesh.nodes.len();
        let n_el = mesh.elements.len();
        let element_x = |e: usize| mesh.elements[e].map(|n| mesh.nodes[n as usize]);

        // Absorbing sides: bounding-box sides that carry faces tagged Absorbing.
        let (lo, hi) = bounding_box(&mesh.nodes);
        let tol = 1e-9 * (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
        let mut absorbing_side = [[false; 2]; 3];
        for bf in mesh
            .boundary
            .iter()
            .filter(|b| b.kind == FaceKind::Absorbing)
        {
            let x = face_coords(&element_x(bf.element as usize), bf.face as usize);
            for i in 0..3 {
                if x.iter().all(|p| (p[i] - lo[i]).abs() <= tol) {
                    absorbing_side[i][0] = true;
                }
                if x.iter().all(|p| (p[i] - hi[i]).abs() <= tol) {
                    absorbing_side[i][1] = true;
                }
            }
        }
        let layer_alpha = |c: [f64; 3]| -> f64 {
            let Some(l) = opts.absorbing else { return 0.0 };
            let mut d: f64 = 0.0;
            for i in 0..3 {
                if absorbing_side[i][0] {
                    d = d.max(l.thickness - (c[i] - lo[i]));
                }
                if absorbing_side[i][1] {
                    d = d.max(l.thickness - (hi[i] - c[i]));
                }
            }
            let r = (d / l.thickness).clamp(0.0, 1.0);
            l.alpha_max * r * r
        };

        // Kinds: geometry (relative to node 0, quantised) x material.
        let mut kind_of: HashMap<([i64; 21], u16), u32> = HashMap::new();
        let mut kinds = Vec::new();
        let mut shares: Vec<[f64; 8]> = Vec::new();
        let mut elem_kind = vec![0u32; n_el];
        let quantum = 1e-7 * (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
        for e in 0..n_el {
            let x = element_x(e);
            let mut key = [0i64; 21];
            for a in 1..8 {
                for i in 0..3 {
                    key[3 * (a - 1) + i] = ((x[a][i] - x[0][i]) / quantum).round() as i64;
                }
            }
            let mat = region_material[mesh.element_region[e] as usize];
            let next = kinds.len() as u32;
            let k = *kind_of.entry((key, mat)).or_insert(next);
            if k == next {
                let ints = element::integrate(&x)
                    .map_err(|source| ModelError::Degenerate { element: e, source })?;
                let m = &materials[mat as usize];
                let (lam, mu) = (m.lambda(), m.mu());
                let mut k64 = [0.0f64; 576];
                for ((k, kl), km) in k64.iter_mut().zip(&ints.k_lambda).zip(&ints.k_mu) {
                    *k = lam * kl + mu * km;
                }
                let masses = ints.volume_share.map(|v| v * m.density);
                kinds.push(ElementKind {
                    stiffness: k64.map(|v| v as f32),
                    beta: m.beta as f32,
                    material: mat,
                    omega_max: element::max_frequency(&k64, &masses),
                });
                shares.push(ints.volume_share);
            }
            elem_kind[e] = k;
        }

        // Stable step (centred central difference with lagged stiffness damping).
        let dt_limit = kinds
            .iter()
            .map(|k| stable_step(k.omega_max, k.beta as f64))
            .fold(f64::INFINITY, f64::min);
        let dt = match opts.dt {
            Some(dt) if dt > dt_limit => {
                return Err(ModelError::StepAboveLimit {
                    dt,
                    limit: dt_limit,
                });
            }
            Some(dt) => dt,
            None => opts.safety * dt_limit,
        };

        // Lumped mass and diagonal damping.
        let mut mass = vec![0.0f64; n_nodes];
        let mut damp = vec![0.0f64; 3 * n_nodes];
        let mut min_edge = f64::INFINITY;
        let mut max_edge: f64 = 0.0;
        let mut max_frequency = f64::INFINITY;
        let per_wavelength = 10.0;
        for (e, &k) in elem_kind.iter().enumerate() {
            let k = k as usize;
            let m = &materials[kinds[k].material as usize];
            let x = element_x(e);
            let centroid = element::map_point(&x, [0.0; 3]);
            let alpha = m.alpha + layer_alpha(centroid);
            let (emin, emax) = edge_range(&x);
            min_edge = min_edge.min(emin);
            if layer_alpha(centroid) == 0.0 {
                max_edge = max_edge.max(emax);
                max_frequency = max_frequency.min(m.cs() / (per_wavelength * emax));
            }
            for (a, &n) in mesh.elements[e].iter().enumerate() {
                let ma = m.density * shares[k][a];
                mass[n as usize] += ma;
                for c in 0..3 {
                    damp[c * n_nodes + n as usize] += alpha * ma;
                }
            }
        }
        let mut fixed = vec![false; 3 * n_nodes];
        for bf in &mesh.boundary {
            let e = bf.element as usize;
            let xf = face_coords(&element_x(e), bf.face as usize);
            let nodes = HEX8_FACES[bf.face as usize].map(|a| mesh.elements[e][a] as usize);
            match bf.kind {
                FaceKind::Absorbing if opts.dashpots => {
                    let m = &materials[region_material[mesh.element_region[e] as usize] as usize];
                    let (zp, zs) = (m.density * m.cp(), m.density * m.cs());
                    for p in face_quadrature(&xf, 2, [-1.0, 1.0], [-1.0, 1.0]) {
                        for q in 0..4 {
                            for c in 0..3 {
                                // Diagonal Lysmer dashpot: rho c_p along the normal, rho c_s
                                // across it (exact for axis-aligned faces).
                                let nn = p.normal[c] * p.normal[c];
                                damp[c * n_nodes + nodes[q]] +=
                                    p.area * p.shape[q] * (zs + (zp - zs) * nn);
                            }
                        }
                    }
                }
                FaceKind::Symmetry => {
                    let p = crate::soil::face::face_point(&xf, 0.0, 0.0);
                    let c = (0..3)
                        .max_by(|&i, &j| p.normal[i].abs().total_cmp(&p.normal[j].abs()))
                        .unwrap();
                    for n in nodes {
                        fixed[c * n_nodes + n] = true;
                    }
                }
                _ => {}
            }
        }
        for (i, d) in damp.iter_mut().enumerate() {
            if fixed[i] {
                *d = f64::NAN; // marks a constrained dof for `set_coefficients`
            }
        }

        // Colour, then order by (colour, kind, mesh index).
        let colour = greedy_colouring(&mesh.elements, n_nodes);
        let mut order: Vec<u32> = (0..n_el as u32).collect();
        order.sort_by_key(|&e| (colour[e as usize], elem_kind[e as usize], e));
        let n_colours = colour.iter().copied().max().unwrap_or(0) as usize + 1;
        let mut colour_ranges = vec![0u32..0u32; n_colours];
        let mut new_index = vec![0u32; n_el];
        for (i, &e) in order.iter().enumerate() {
            new_index[e as usize] = i as u32;
            let r = &mut colour_ranges[colour[e as usize] as usize];
            if r.start == r.end {
                *r = i as u32..i as u32 + 1;
            } else {
                r.end = i as u32 + 1;
            }
        }
        let surface_faces: Vec<SurfaceFace> = mesh
            .boundary
            .iter()
            .filter(|b| matches!(b.kind, FaceKind::FreeSurface | FaceKind::Loaded(_)))
            .map(|b| SurfaceFace {
                element: new_index[b.element as usize],
                face: b.face,
            })
            .collect();
        let mut surface_nodes: Vec<u32> = surface_faces
            .iter()
            .flat_map(|f| {
                HEX8_FACES[f.face as usize]
                    .map(|a| mesh.elements[order[f.element as usize] as usize][a])
            })
            .collect();
        surface_nodes.sort_unstable();
        surface_nodes.dedup();

        let stats = ModelStats {
            elements: n_el,
            nodes: n_nodes,
            kinds: kinds.len(),
            colours: n_colours,
            min_edge,
            max_edge,
            max_frequency,
            elements_per_wavelength: per_wavelength,
        };
        let mut model = SoilModel {
            n_nodes,
            coords: mesh.nodes.clone(),
            connectivity: order.iter().map(|&e| mesh.elements[e as usize]).collect(),
            element_kind: order.iter().map(|&e| elem_kind[e as usize]).collect(),
            colour_ranges,
            mesh_element: order,
            kinds,
            materials: materials.to_vec(),
            mass: mass.iter().map(|&m| m as f32).collect(),
            damping: damp.iter().map(|&d| d as f32).collect(),
            update_a: vec![0.0; 3 * n_nodes],
            update_b: vec![0.0; 3 * n_nodes],
            update_c: vec![0.0; 3 * n_nodes],
            dt,
            dt_limit,
            surface_faces,
            surface_nodes,
            stats,
        };
        model.set_coefficients(dt);
        Ok(model)
    }

    /// Changes the time step (refused above the stability limit).
    pub fn set_time_step(&mut self, dt: f64) -> Result<(), ModelError> {
        if !(dt > 0.0 && dt <= self.dt_limit) {
            return Err(ModelError::StepAboveLimit {
                dt,
                limit: self.dt_limit,
            });
        }
        self.set_coefficients(dt);
        Ok(())
    }

    /// Sets dt and the update coefficients without the stability check (for experiments on
    /// the stability limit itself).
    pub fn set_time_step_unchecked(&mut self, dt: f64) {
        self.set_coefficients(dt);
    }

    fn set_coefficients(&mut self, dt: f64) {
        self.dt = dt;
        for i in 0..3 * self.n_nodes {
            let (m, d) = (self.mass[i % self.n_nodes] as f64, self.damping[i] as f64);
            let (a, b, c) = if d.is_nan() || m == 0.0 {
                (0.0, 0.0, 0.0)
            } else {
                let den = m + 0.5 * d * dt;
                (2.0 * m / den, (m - 0.5 * d * dt) / den, dt * dt / den)
            };
            self.update_a[i] = a as f32;
            self.update_b[i] = b as f32;
            self.update_c[i] = c as f32;
        }
    }

    /// Corner coordinates of model element `e`.
    pub fn element_coords(&self, e: usize) -> [[f64; 3]; 8] {
        self.connectivity[e].map(|n| self.coords[n as usize])
    }

    /// Highest frequency (Hz) resolved with `n` elements per S wavelength (outside the layers).
    pub fn resolved_frequency(&self, n: f64) -> f64 {
        self.stats.max_frequency * self.stats.elements_per_wavelength / n
    }

    /// Highest frequency (Hz) resolved with `n` elements per S wavelength by the elements
    /// whose centroid satisfies `inside` (e.g. the region of interest); infinite if none.
    pub fn resolved_frequency_in(&self, n: f64, inside: impl Fn([f64; 3]) -> bool) -> f64 {
        self.resolution_in(n, inside)
            .map_or(f64::INFINITY, |r| r.frequency)
    }

    /// The element that limits [`Self::resolved_frequency_in`]: the one whose longest edge
    /// is the largest against its material's S wavelength; `None` if no element is inside.
    pub fn resolution_in(&self, n: f64, inside: impl Fn([f64; 3]) -> bool) -> Option<Resolution> {
        (0..self.connectivity.len())
            .filter_map(|e| {
                let x = self.element_coords(e);
                let c = crate::soil::element::map_point(&x, [0.0; 3]);
                inside(c).then(|| {
                    let material = self.kinds[self.element_kind[e] as usize].material as usize;
                    let edge = edge_range(&x).1;
                    Resolution {
                        frequency: self.materials[material].cs() / (n * edge),
                        edge,
                        material,
                        centroid: c,
                    }
                })
            })
            .min_by(|a, b| a.frequency.total_cmp(&b.frequency))
    }
}

/// What limits the band a part of the mesh resolves: its element with the longest edge
/// against the S wavelength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// c_s / (n h) of that element (Hz).
    pub frequency: f64,
    /// Its longest edge (m).
    pub edge: f64,
    /// Its material (index into the model's materials).
    pub material: usize,
    pub centroid: [f64; 3],
}

fn bounding_box(nodes: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in nodes {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    (lo, hi)
}

/// Shortest and longest of the 12 edges.
fn edge_range(x: &[[f64; 3]; 8]) -> (f64, f64) {
    const EDGES: [[usize; 2]; 12] = [
        [0, 1],
        [1, 2],
        [2, 3],
        [3, 0],
        [4, 5],
        [5, 6],
        [6, 7],
        [7, 4],
        [0, 4],
        [1, 5],
        [2, 6],
        [3, 7],
    ];
    let mut r = (f64::INFINITY, 0.0f64);
    for [a, b] in EDGES {
        let l = ((x[a][0] - x[b][0]).powi(2)
            + (x[a][1] - x[b][1]).powi(2)
            + (x[a][2] - x[b][2]).powi(2))
        .sqrt();
        r = (r.0.min(l), r.1.max(l));
    }
    r
}

/// Greedy colouring: each element takes the lowest colour not used by an earlier element
/// sharing a node (8 colours on structured grids).
/// Stable step of the centred central difference with lagged stiffness damping `beta` for
/// an element whose highest angular frequency is `omega_max`.
fn stable_step(omega_max: f64, beta: f64) -> f64 {
    let xi = beta * omega_max / 2.0;
    2.0 / omega_max * ((1.0 + xi * xi).sqrt() - xi)
}

/// The stable step of one box element of `material` with edges `size` (m): the run's step
/// estimated before a mesh exists (the smallest element and the fastest material).
pub fn box_step(material: &Material, size: [f64; 3]) -> f64 {
    let [a, b, c] = size;
    let x = [
        [0.0, 0.0, 0.0],
        [a, 0.0, 0.0],
        [a, b, 0.0],
        [0.0, b, 0.0],
        [0.0, 0.0, c],
        [a, 0.0, c],
        [a, b, c],
        [0.0, b, c],
    ];
    let Ok(ints) = element::integrate(&x) else {
        return 0.0;
    };
    let (lam, mu) = (material.lambda(), material.mu());
    let mut k = [0.0f64; 576];
    for ((k, kl), km) in k.iter_mut().zip(&ints.k_lambda).zip(&ints.k_mu) {
        *k = lam * kl + mu * km;
    }
    let masses = ints.volume_share.map(|v| v * material.density);
    stable_step(element::max_frequency(&k, &masses), material.beta)
}

fn greedy_colouring(elements: &[[u32; 8]], n_nodes: usize) -> Vec<u32> {
    let mut start = vec![0u32; n_nodes + 1];
    for el in elements {
        for &n in el {
            start[n as usize + 1] += 1;
        }
    }
    for i in 0..n_nodes {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut adj = vec![0u32; start[n_nodes] as usize];
    for (e, el) in elements.iter().enumerate() {
        for &n in el {
            adj[fill[n as usize] as usize] = e as u32;
            fill[n as usize] += 1;
        }
    }
    let mut colour = vec![u32::MAX; elements.len()];
    let mut used: Vec<u32> = Vec::new();
    for (e, el) in elements.iter().enumerate() {
        used.clear();
        for &n in el {
            for &o in &adj[start[n as usize] as usize..start[n as usize + 1] as usize] {
                if colour[o as usize] != u32::MAX {
                    used.push(colour[o as usize]);
                }
            }
        }
        colour[e] = (0..).find(|c| !used.contains(c)).unwrap();
    }
    colour
}
