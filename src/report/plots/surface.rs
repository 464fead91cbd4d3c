//! Bird's-eye maps of a scalar over the ground surface (PPV maps, velocity snapshots), with
//! a colour bar and the track drawn on top.

use super::colour::ColourMap;
use super::{Area, FONT, PlotError, check_finite, draw_err, render, tick};
use plotters::prelude::*;
use std::borrow::Cow;
use std::path::Path;

/// One surface face: four (x, y) corners in order around the face [m], and its value (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Quad {
    pub corners: [[f64; 2]; 4],
    pub value: f64,
}

/// A scalar over the ground surface, as faces or as a regular grid of cells.
#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceField {
    Quads(Vec<Quad>),
    /// `nx * ny` cells of size dx x dy from (x0, y0); `values[iy * nx + ix]`.
    Grid {
        x0: f64,
        y0: f64,
        dx: f64,
        dy: f64,
        nx: usize,
        ny: usize,
        values: Vec<f64>,
    },
}

impl SurfaceField {
    fn quads(&self) -> Cow<'_, [Quad]> {
        match self {
            SurfaceField::Quads(q) => Cow::Borrowed(q),
            SurfaceField::Grid {
                x0,
                y0,
                dx,
                dy,
                nx,
                values,
                ..
            } => Cow::Owned(
                values
                    .iter()
                    .enumerate()
                    .map(|(k, &value)| {
                        let (ix, iy) = ((k % nx) as f64, (k / nx) as f64);
                        let (xa, ya) = (x0 + ix * dx, y0 + iy * dy);
                        Quad {
                            corners: [[xa, ya], [xa + dx, ya], [xa + dx, ya + dy], [xa, ya + dy]],
                            value,
                        }
                    })
                    .collect(),
            ),
        }
    }

    fn validate(&self, plot: &str) -> Result<(), PlotError> {
        if let SurfaceField::Grid {
            dx,
            dy,
            nx,
            ny,
            values,
            x0,
            y0,
        } = self
        {
            check_finite(plot, "grid origin and spacing", &[*x0, *y0, *dx, *dy])?;
            if values.len() != nx * ny || *dx <= 0.0 || *dy <= 0.0 {
                return Err(PlotError::Empty {
                    plot: plot.to_string(),
                    what: format!(
                        "grid of {nx} x {ny} cells of {dx} x {dy} m with {} values (need nx*ny \
                         values and positive spacing)",
                        values.len()
                    ),
                });
            }
        }
        let q = self.quads();
        if q.is_empty() {
            return Err(PlotError::Empty {
                plot: plot.to_string(),
                what: "the surface field".to_string(),
            });
        }
        let vals: Vec<f64> = q.iter().map(|q| q.value).collect();
        check_finite(plot, "surface values", &vals)?;
        let xy: Vec<f64> = q
            .iter()
            .flat_map(|q| q.corners.iter().flatten().copied())
            .collect();
        check_finite(plot, "surface corners", &xy)
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        self.quads().iter().flat_map(|q| q.corners).fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), [x, y]| (a.min(x), b.max(x), c.min(y), d.max(y)),
        )
    }

    fn value_extent(&self) -> (f64, f64) {
        self.quads()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                (a.min(q.value), b.max(q.value))
            })
    }
}

/// How a surface field is shown.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceMap {
    pub title: String,
    /// Colour-bar label with unit, e.g. "PPV [mm/s]".
    pub value_label: String,
    /// Factor from the SI value to the shown unit (1e3 for m/s -> mm/s).
    pub value_factor: f64,
    pub colour_map: ColourMap,
    /// Colour range in shown units; default: the data range (symmetric for diverging maps).
    pub range: Option<(f64, f64)>,
    /// Track lines (rails, sleeper ends, embankment edges) as (x, y) polylines [m].
    pub track: Vec<Vec<(f64, f64)>>,
}

const BAR_W: u32 = 160;
const X_AREA: u32 = 58;
const Y_AREA: u32 = 78;
const MARGIN: u32 = 16;
const CAPTION: u32 = 40;

impl SurfaceMap {
    fn colour_range(&self, fields: &[&SurfaceField]) -> Result<(f64, f64), PlotError> {
        let (lo, hi) = match self.range {
            Some(r) => r,
            None => fields
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
                    let (c, d) = f.value_extent();
                    (a.min(c * self.value_factor), b.max(d * self.value_factor))
                }),
        };
        check_finite(&self.title, "colour range", &[lo, hi, self.value_factor])?;
        let (lo, hi) = match self.colour_map {
            ColourMap::Diverging => {
                let m = lo.abs().max(hi.abs());
                (-m, m)
            }
            ColourMap::Sequential => (lo, hi),
        };
        Ok(if hi > lo {
            (lo, hi)
        } else {
            (lo - 1.0, lo + 1.0)
        })
    }

    fn draw_panel(
        &self,
        area: &Area<'_>,
        caption: &str,
        field: &SurfaceField,
        (lo, hi): (f64, f64),
    ) -> Result<(), PlotError> {
        let e = draw_err(&self.title);
        let (x0, x1, y0, y1) = field.bounds();
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT, 22))
            .margin(MARGIN)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(&e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x along track [m]")
            .y_desc("y across track [m]")
            .axis_desc_style((FONT, 18))
            .label_style((FONT, 15))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(&e)?;
        let quads = field.quads();
        let colour = |q: &Quad| {
            self.colour_map
                .colour((q.value * self.value_factor - lo) / (hi - lo))
        };
        let outline = |q: &Quad| {
            let mut p: Vec<(f64, f64)> = q.corners.iter().map(|c| (c[0], c[1])).collect();
            p.push(p[0]);
            p
        };
        chart
            .draw_series(
                quads
                    .iter()
                    .map(|q| Polygon::new(outline(q), colour(q).filled())),
            )
            .map_err(&e)?;
        // The fill leaves the far edge pixels of each face blank; a same-colour outline
        // closes those seams (visible as white dashes at the domain edges otherwise).
        chart
            .draw_series(
                quads
                    .iter()
                    .map(|q| PathElement::new(outline(q), colour(q).stroke_width(1))),
            )
            .map_err(&e)?;
        chart
            .draw_series(
                self.track
                    .iter()
                    .map(|p| PathElement::new(p.clone(), BLACK.stroke_width(2))),
            )
            .map_err(&e)?;
        Ok(())
    }

    fn draw_bar(&self, area: &Area<'_>, (lo, hi): (f64, f64), top: u32) -> Result<(), PlotError> {
        let e = draw_err(&self.title);
        let mut chart = ChartBuilder::on(area)
            .margin_top(top)
            .margin_bottom(MARGIN + X_AREA)
            .margin_left(14)
            .margin_right(6)
            .set_label_area_size(LabelAreaPosition::Right, 90)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(&e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(&self.value_label)
            .axis_desc_style((FONT, 18))
            .label_style((FONT, 15))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(&e)?;
        let n = 200;
        chart
            .draw_series((0..n).map(|k| {
                let (a, b) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
                Rectangle::new(
                    [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
                    self.colour_map.colour((a + b) / 2.0).filled(),
                )
            }))
            .map_err(&e)?;
        Ok(())
    }
}

/// Inner plot height for an inner width, keeping metres square (clamped for slivers).
fn inner_height(field: &SurfaceField, inner_w: u32, min: u32, max: u32) -> u32 {
    let (x0, x1, y0, y1) = field.bounds();
    let h = f64::from(inner_w) * (y1 - y0) / (x1 - x0).max(1e-9);
    (h.round() as u32).clamp(min, max)
}

/// One bird's-eye map of `field` with a colour bar.
pub fn surface_map(path: &Path, map: &SurfaceMap, field: &SurfaceField) -> Result<(), PlotError> {
    field.validate(&map.title)?;
    let range = map.colour_range(&[field])?;
    let w = 1150;
    let inner_w = w - BAR_W - Y_AREA - 2 * MARGIN;
    let h = inner_height(field, inner_w, 260, 1000) + X_AREA + CAPTION + 2 * MARGIN;
    render(path, &map.title, (w, h), |root| {
        let (left, right) = root.split_horizontally(w - BAR_W);
        map.draw_panel(&left, &map.title, field, range)?;
        map.draw_bar(&right, range, MARGIN + CAPTION)
    })
}

/// Several frames (time [s], field) as a grid of panels with one shared colour bar; for
/// signed fields use [`ColourMap::Diverging`].
pub fn surface_snapshots(
    path: &Path,
    map: &SurfaceMap,
    frames: &[(f64, SurfaceField)],
    cols: usize,
) -> Result<(), PlotError> {
    if frames.is_empty() {
        return Err(PlotError::Empty {
            plot: map.title.clone(),
            what: "the list of snapshots".to_string(),
        });
    }
    for (t, f) in frames {
        check_finite(&map.title, "snapshot time", &[*t])?;
        f.validate(&map.title)?;
    }
    let fields: Vec<&SurfaceField> = frames.iter().map(|(_, f)| f).collect();
    let range = map.colour_range(&fields)?;
    let cols = cols.clamp(1, frames.len());
    let rows = frames.len().div_ceil(cols);
    let panel_w = 600;
    let panel_h = inner_height(&frames[0].1, panel_w - Y_AREA - 2 * MARGIN, 160, 700)
        + X_AREA
        + CAPTION
        + 2 * MARGIN;
    let title_h = 50;
    let size = (
        cols as u32 * panel_w + BAR_W,
        rows as u32 * panel_h + title_h,
    );
    render(path, &map.title, size, |root| {
        let body = root
            .margin(8, 0, 0, 0)
            .titled(&map.title, (FONT, 28))
            .map_err(draw_err(&map.title))?;
        let (left, right) = body.split_horizontally(cols as u32 * panel_w);
        for ((t, f), panel) in frames.iter().zip(left.split_evenly((rows, cols))) {
            map.draw_panel(&panel, &format!("t = {t:.3} s"), f, range)?;
        }
        map.draw_bar(&right, range, MARGIN + CAPTION)
    })
}
