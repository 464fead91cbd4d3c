//! From a validated scenario to the soil stage's inputs: mesh, model, loads, receivers.

use crate::field::FieldError;
use crate::scenario::{History, LoadKind, MeshConfig, Scenario};
use crate::soil::damping::{Band, DampingForm};
use crate::soil::loads::{Footprint, LoadError, LoadSet, Placement, TimeFunction};
use crate::soil::mesh::MeshExtent;
use crate::soil::mesh::check::MeshCheckError;
use crate::soil::mesh::{BoundaryFace, Mesh};
use crate::soil::model::{
    AbsorbingLayers, ModelError, ModelOptions, Resolution, SoilModel, SourceLine,
    element_materials, resolution_of,
};
use crate::soil::receivers::{Receiver, ReceiverOutside, SurfaceLocator};
use crate::soil::spectral::{SpectralError, SpectralModel, SpectralOptions, SurfacePoints};
use crate::solver::cpu::apply_spectral_stiffness;
use crate::solver::spectral::SpectralReceiver;
use crate::track::config::track_bed;

/// Everything the soil stage needs, plus the scenario with all defaults resolved.
#[derive(Debug, Clone)]
pub struct Built {
    /// The scenario with every default filled in (what `scenario.resolved.toml` holds).
    pub resolved: Scenario,
    /// The assembled hex8 soil model.
    pub model: SoilModel,
    /// Loads, resampled at `model.dt` for `n_steps`.
    pub loads: LoadSet,
    /// The `[[receivers]]` placed in their elements.
    pub receivers: Vec<Receiver>,
    /// Steps of `model.dt` over `solver.duration`.
    pub n_steps: usize,
    /// Bounding box and symmetry planes of the mesh (generated or read).
    pub extent: MeshExtent,
    /// Non-fatal problems (e.g. elements too coarse for `mesh.frequency_max`).
    pub warnings: Vec<String>,
    /// Highest frequency (Hz) resolved in the region of interest at
    /// `mesh.elements_per_wavelength` elements per S wavelength.
    pub roi_frequency: f64,
    /// The region of interest's element that sets `roi_frequency`.
    pub roi_limit: Option<Resolution>,
}

impl Built {
    /// The band the region of interest resolves and the element that sets it, in words.
    pub fn describe_resolution(&self) -> String {
        let mut s = format!(
            "{:.1} Hz at {} in the region of interest",
            self.roi_frequency,
            self.resolved.per_wavelength()
        );
        if let Some(r) = &self.roi_limit {
            let m = &self.model.materials[r.material];
            s += &format!(
                " (set by its longest element edge against the S wavelength: {:.3} m in '{}', c_s = {:.0} m/s, at x = {:.2}, y = {:.2}, z = {:.2} m)",
                r.edge,
                m.name,
                m.cs(),
                r.centroid[0],
                r.centroid[1],
                r.centroid[2]
            );
        }
        s
    }
}

/// Why the soil stage cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// A `[mesh]` field.
    #[error(transparent)]
    Mesh(#[from] FieldError),
    /// The Gmsh file of `mesh.file` cannot be read or used.
    #[error("mesh.file = {path}: {what}")]
    MeshFile {
        /// The file.
        path: String,
        /// What is wrong with it.
        what: String,
    },
    /// The mesh fails a quality check.
    #[error(transparent)]
    MeshCheck(#[from] MeshCheckError),
    /// The soil model cannot be assembled.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A load cannot be placed on the mesh.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// A receiver the mesh does not hold.
    #[error(transparent)]
    Receiver(#[from] ReceiverOutside),
    /// The spectral elements cannot be built.
    #[error("solver.spectral_order: {0}")]
    Spectral(#[from] SpectralError),
}

impl Scenario {
    /// Fills the generator's size defaults (largest element, region of interest).
    pub fn resolve_mesh_sizes(&mut self) {
        if let MeshConfig::Structured(m) = &mut self.mesh {
            m.max_element_size.get_or_insert(m.element_size);
            m.roi_length.get_or_insert(m.length);
            m.roi_width.get_or_insert(m.width);
            m.roi_depth.get_or_insert(m.depth);
        }
    }

    /// The source segment the viscous-spring boundary's R is measured from, at the top of
    /// `mesh`: `absorbing.spring_source_x` on y = 0 if set; with a train the loaded stretch
    /// `[track.export_from, track.export_to]` on y = 0; else the x extent of the loads at
    /// the mean y of their centres; else the top centre (on the symmetry planes of a
    /// half or quarter model).
    fn spring_source(&self, mesh: &Mesh) -> SourceLine {
        let ext = mesh.extent();
        let z = ext.hi[2];
        let line = |x: [f64; 2], y: f64| SourceLine { x, y, z };
        if let Some(x) = self.absorbing.spring_source_x {
            return line(x, 0.0);
        }
        if self.train.is_some() {
            let t = self.track.clone().unwrap_or_default();
            return line([t.export_from, t.export_to], 0.0);
        }
        // The plan rectangle of each load: [x0, x1], [y0, y1].
        let rects: Vec<([f64; 2], [f64; 2])> = self
            .loads
            .iter()
            .filter_map(|l| match l.kind {
                LoadKind::Point => l.position.map(|p| ([p[0]; 2], [p[1]; 2])),
                LoadKind::Footprint => l.x_range.zip(l.y_range),
                LoadKind::Surface => {
                    let name = l.surface.as_deref().unwrap_or_default();
                    let pts: Vec<[f64; 3]> = mesh
                        .loaded_faces(name)
                        .flat_map(|b| mesh.face_nodes(b))
                        .map(|n| mesh.nodes[n as usize])
                        .collect();
                    let lo = |i: usize| pts.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min);
                    let hi = |i: usize| pts.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max);
                    (!pts.is_empty()).then(|| ([lo(0), hi(0)], [lo(1), hi(1)]))
                }
            })
            .collect();
        if rects.is_empty() {
            let centre = |i: usize, symmetric: bool| {
                if symmetric {
                    ext.lo[i]
                } else {
                    0.5 * (ext.lo[i] + ext.hi[i])
                }
            };
            let x = centre(0, ext.x_symmetry);
            return line([x, x], centre(1, ext.half_model));
        }
        let x0 = rects.iter().map(|r| r.0[0]).fold(f64::INFINITY, f64::min);
        let x1 = rects
            .iter()
            .map(|r| r.0[1])
            .fold(f64::NEG_INFINITY, f64::max);
        let y = rects.iter().map(|r| 0.5 * (r.1[0] + r.1[1])).sum::<f64>() / rects.len() as f64;
        line([x0, x1], y)
    }

    /// The absorbing layers, `absorbing.alpha_max` resolved (default pi c_s,min / thickness).
    fn absorbing_layers(&mut self) -> Option<AbsorbingLayers> {
        let t = self.absorbing.thickness;
        let cs_min = self.soil.cs_min();
        (t > 0.0).then(|| AbsorbingLayers {
            thickness: t,
            alpha_max: *self
                .absorbing
                .alpha_max
                .get_or_insert(std::f64::consts::PI * cs_min / t),
        })
    }

    /// This (resolved) scenario's `[[loads]]` on `on`, the named surfaces' faces from
    /// `mesh` (the mesh `on` was built from), not yet resampled.
    fn place_loads(&self, on: Placement, mesh: &Mesh) -> Result<LoadSet, BuildError> {
        let mut loads = LoadSet::default();
        for (i, l) in self.loads.iter().enumerate() {
            let field = format!("loads[{i}]");
            let f = match &l.history {
                History::Ricker { f0, amplitude, t0 } => TimeFunction::Ricker {
                    f0: *f0,
                    t0: t0.unwrap_or(1.5 / f0),
                    amplitude: *amplitude,
                },
                History::Table { time, value } => TimeFunction::Table {
                    time: time.clone(),
                    value: value.clone(),
                },
            };
            match l.kind {
                LoadKind::Point => loads.add_point(
                    on,
                    l.position.unwrap_or_default(),
                    l.direction,
                    f,
                    &format!("{field}.position"),
                )?,
                LoadKind::Footprint => {
                    let fp = Footprint {
                        x: l.x_range.unwrap_or_default(),
                        y: l.y_range.unwrap_or_default(),
                    };
                    loads.add_footprint(on, fp, l.direction, f, &field)?
                }
                LoadKind::Surface => {
                    let name = l.surface.as_deref().unwrap_or_default();
                    let faces: Vec<&BoundaryFace> = mesh.loaded_faces(name).collect();
                    if faces.is_empty() {
                        let known = mesh.loaded_surface_names();
                        return Err(LoadError::UnknownSurface {
                            field: format!("{field}.surface"),
                            name: name.to_string(),
                            known: if known.is_empty() {
                                "none".to_string()
                            } else {
                                known.join(", ")
                            },
                        }
                        .into());
                    }
                    loads
                        .add_surface(on, faces, l.direction, f)
                        .ok_or_else(|| LoadError::SurfaceNoArea {
                            field: format!("{field}.surface"),
                            name: name.to_string(),
                        })?
                }
            };
        }
        Ok(loads)
    }

    /// The spectral elements of order `order` on this scenario's mesh, with its materials,
    /// dashpots, springs and absorbing layers, at `solver.safety` of their own stable step (`solver.dt` is
    /// hex8's). The mesh is generated (or read) again, identically, so its elements are those the
    /// hex8 model's `mesh_element` names.
    pub fn build_spectral(&self, order: usize) -> Result<SpectralModel, BuildError> {
        let mut r = self.clone();
        r.resolve_mesh_sizes();
        let mesh = r
            .mesh
            .build(&r.soil, r.embankment.as_ref(), &track_bed(r.track.as_ref()))?
            .mesh;
        r.spectral_on(&mesh, order)
    }

    /// [`Scenario::build_spectral`] on `mesh`, this scenario's.
    fn spectral_on(&self, mesh: &Mesh, order: usize) -> Result<SpectralModel, BuildError> {
        let opts = SpectralOptions {
            order,
            dashpots: self.absorbing.dashpots,
            dt: None,
            safety: self.solver.safety,
            spring_source: self.absorbing.springs.then(|| self.spring_source(mesh)),
            absorbing: self.clone().absorbing_layers(),
            band_limited: self.damping_band(self.roi_limit(mesh)?),
        };
        Ok(SpectralModel::assemble(
            mesh,
            &self.soil.materials,
            &opts,
            apply_spectral_stiffness,
        )?)
    }

    /// The element that limits the band the region of interest resolves (at
    /// `mesh.elements_per_wavelength` point spacings per S wavelength; a spectral element
    /// spans N); a file mesh's region of interest is all of it (the mesh check judges each
    /// element).
    fn roi_limit(&self, mesh: &Mesh) -> Result<Option<Resolution>, BuildError> {
        let per_element = self.mesh.elements_per_wavelength() / self.solver.spacings_per_element();
        let materials = element_materials(mesh, &self.soil.materials)?;
        let elements =
            (0..mesh.elements.len()).map(|e| (mesh.element_coords(e), materials[e] as usize));
        Ok(match &self.mesh {
            MeshConfig::Structured(m) => {
                resolution_of(elements, &self.soil.materials, per_element, |c| {
                    m.in_region_of_interest(c)
                })
            }
            MeshConfig::File(_) => {
                resolution_of(elements, &self.soil.materials, per_element, |_| true)
            }
        })
    }

    /// The band over which band-limited damping follows Rayleigh's (None: the explicit
    /// form): 1 Hz to `solver.damping_band_hz`, else `coupling.low_pass` (the band the
    /// sleeper loads carry), else what the region of interest resolves (`roi`).
    fn damping_band(&self, roi: Option<Resolution>) -> Option<Band> {
        self.damping_band_over(roi.map_or(f64::INFINITY, |r| r.frequency))
    }

    /// [`Scenario::damping_band`] with the region of interest resolving `roi_hz`.
    pub(crate) fn damping_band_over(&self, roi_hz: f64) -> Option<Band> {
        if self.solver.damping != DampingForm::BandLimited {
            return None;
        }
        let high = self
            .solver
            .damping_band_hz
            .or(self.coupling.as_ref().and_then(|c| c.low_pass))
            .unwrap_or(roi_hz);
        high.is_finite().then(|| Band::up_to(high))
    }

    /// Generates the mesh, assembles the model, places loads and receivers, and resolves
    /// every default (mesh sizes, absorbing damping, Ricker delays, the damping band, the
    /// time step).
    pub fn build(&self) -> Result<Built, BuildError> {
        let mut r = self.clone();
        r.resolve_mesh_sizes();
        let absorbing = r.absorbing_layers();
        for l in &mut r.loads {
            if let History::Ricker { f0, t0, .. } = &mut l.history {
                t0.get_or_insert(1.5 / *f0);
            }
        }
        let built_mesh =
            r.mesh
                .build(&r.soil, r.embankment.as_ref(), &track_bed(r.track.as_ref()))?;
        let mesh = built_mesh.mesh;
        let spring_source = r.absorbing.springs.then(|| r.spring_source(&mesh));
        let roi_limit = r.roi_limit(&mesh)?;
        let band = r.damping_band(roi_limit);
        r.solver.damping_band_hz = band.map(|b| b.high_hz);
        let opts = ModelOptions {
            dashpots: r.absorbing.dashpots,
            absorbing,
            dt: r.solver.dt,
            safety: r.solver.safety,
            stiffness_rule: r.solver.stiffness_rule,
            spring_source,
            band_limited: band,
        };
        let model = SoilModel::assemble(&mesh, &r.soil.materials, &opts)?;
        r.solver.dt = Some(model.dt);
        r.solver.stiffness_point = Some(r.solver.stiffness_rule.point());
        let mut warnings = built_mesh.warnings;
        let roi_frequency = roi_limit.map_or(f64::INFINITY, |l| l.frequency);
        if let MeshConfig::Structured(m) = &r.mesh
            && let Some(f) = m.frequency_max
            && roi_frequency < f
        {
            warnings.push(format!(
                    "mesh.element_size = {} m is too coarse for mesh.frequency_max = {f} Hz: with {} the region of interest resolves {roi_frequency:.1} Hz",
                    m.element_size,
                    r.per_wavelength()
                ));
        }
        for (i, l) in r.loads.iter().enumerate() {
            if let History::Ricker { f0, .. } = l.history
                && f0 > roi_frequency
            {
                warnings.push(format!(
                    "loads[{i}].history.ricker.f0 = {f0} Hz lies above the {roi_frequency:.1} Hz the region of interest resolves with {}: most of the wavelet's energy is in frequencies the mesh cannot carry; lower f0 or refine the mesh",
                    r.per_wavelength()
                ));
            }
        }
        // validate() requires a duration without [train]; a prediction sets it from the passage.
        let n_steps = (r.solver.duration.unwrap_or(0.0) / model.dt).ceil() as usize;
        let mut loads = r.place_loads((&model).into(), &mesh)?;
        loads.resample(model.dt, n_steps);
        let surface = SurfaceLocator::new(&model);
        let receivers = r
            .receivers
            .iter()
            .map(|s| surface.locate(&s.name, s.x, s.y))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Built {
            resolved: r,
            model,
            loads,
            receivers,
            n_steps,
            extent: mesh.extent(),
            warnings,
            roi_frequency,
            roi_limit,
        })
    }
}

/// The soil stage on spectral elements: a [`Built`]'s mesh as elements of order N, its
/// loads and receivers placed on their GLL points.
pub struct SpectralBuilt {
    /// The assembled spectral-element model.
    pub model: SpectralModel,
    /// Resampled at `model.dt` for `n_steps`.
    pub loads: LoadSet,
    /// The `[[receivers]]` placed on the elements' GLL points.
    pub receivers: Vec<SpectralReceiver>,
    /// Steps of `model.dt` over `solver.duration`.
    pub n_steps: usize,
    /// The top surface's GLL points (the PPV map's) and their quads.
    pub surface: SurfacePoints,
}

impl Built {
    /// This soil stage on spectral elements of `order` (`solver.spectral_order`): the same
    /// mesh, generated or read again, the same loads (point forces by the element's
    /// Lagrange basis, tractions against it by (N + 1) x (N + 1) Gauss points per face),
    /// receivers and top surface, at the spectral model's own stable step.
    pub fn spectral(&self, order: usize) -> Result<SpectralBuilt, BuildError> {
        let r = &self.resolved;
        let mesh = r
            .mesh
            .build(&r.soil, r.embankment.as_ref(), &track_bed(r.track.as_ref()))?
            .mesh;
        let model = r.spectral_on(&mesh, order)?;
        let n_steps = (r.solver.duration.unwrap_or(0.0) / model.dt).ceil() as usize;
        let on = Placement {
            geometry: &self.model,
            spectral: Some(&model),
        };
        let mut loads = r.place_loads(on, &mesh)?;
        loads.resample(model.dt, n_steps);
        let receivers = spectral_receivers(&model, self)?;
        let hex8 = &self.model;
        let surface = model.surface_points(
            hex8.surface_faces
                .iter()
                .map(|f| (hex8.mesh_element[f.element as usize], f.face)),
        );
        Ok(SpectralBuilt {
            model,
            loads,
            receivers,
            n_steps,
            surface,
        })
    }
}

/// `built`'s receivers on `model`, the spectral elements on its mesh.
pub fn spectral_receivers(
    model: &SpectralModel,
    built: &Built,
) -> Result<Vec<SpectralReceiver>, BuildError> {
    built
        .receivers
        .iter()
        .map(|r| {
            SpectralReceiver::of_hex8(model, &built.model, r)
                .ok_or_else(|| ReceiverOutside::at_point(&r.name, r.position).into())
        })
        .collect()
}
