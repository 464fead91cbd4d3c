//! The plots of one run: velocity histories, spectra, PPV decay, contact forces, sleeper
//! loads. Each is a [`LineChart`] with the units and conventions of its quantity.

use super::chart::{Line, LineChart, Mark, Scale, VMarker};
use super::{PlotError, Series, check_finite};
use std::path::Path;

/// Frequency band of interest of the indicators [Hz] (model.md).
const BAND_HZ: (f64, f64) = (1.0, 80.0);

fn lines(series: &[Series], factor: f64) -> Vec<Line> {
    series
        .iter()
        .enumerate()
        .map(|(i, s)| Line::new(s.scaled_y(factor), Mark::Line, i))
        .collect()
}

/// Velocity time histories: x time [s], y velocity [m/s] (shown in mm/s), one line each.
pub fn velocity_histories(path: &Path, title: &str, series: &[Series]) -> Result<(), PlotError> {
    LineChart {
        title: title.to_string(),
        x_label: "time [s]".to_string(),
        y_label: "velocity [mm/s]".to_string(),
        lines: lines(series, 1e3),
        ..Default::default()
    }
    .write(path)
}

/// Frequency axis of [`spectra`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FreqAxis {
    Linear,
    #[default]
    Log,
}

/// Normalised amplitude spectra over 1-80 Hz: x frequency [Hz], y amplitude (any unit).
/// Each series is divided by its own maximum within the band, so shapes compare directly.
/// `markers` (e.g. passage frequencies) are drawn as labelled vertical lines.
pub fn spectra(
    path: &Path,
    title: &str,
    series: &[Series],
    markers: &[VMarker],
    axis: FreqAxis,
) -> Result<(), PlotError> {
    let mut out = Vec::new();
    for (i, s) in series.iter().enumerate() {
        check_finite(title, &format!("spectrum {:?}", s.label), &s.y)?;
        check_finite(title, &format!("frequencies of {:?}", s.label), &s.x)?;
        let (f, a): (Vec<f64>, Vec<f64>) =
            s.x.iter()
                .zip(&s.y)
                .filter(|(f, _)| (BAND_HZ.0..=BAND_HZ.1).contains(*f))
                .map(|(f, a)| (*f, a.abs()))
                .unzip();
        let peak = a.iter().copied().fold(0.0, f64::max);
        if peak == 0.0 {
            return Err(PlotError::Empty {
                plot: title.to_string(),
                what: format!(
                    "spectrum {:?} within 1-80 Hz (all zero or no bins)",
                    s.label
                ),
            });
        }
        let y = a.iter().map(|v| v / peak).collect();
        out.push(Line::new(Series::new(s.label.clone(), f, y), Mark::Line, i));
    }
    LineChart {
        title: title.to_string(),
        x_label: "frequency [Hz]".to_string(),
        y_label: "normalised amplitude [-]".to_string(),
        x_scale: match axis {
            FreqAxis::Linear => Scale::Linear,
            FreqAxis::Log => Scale::Log,
        },
        x_range: Some(BAND_HZ),
        // Headroom above the peak keeps the marker labels clear of the curves.
        y_range: Some((0.0, if markers.is_empty() { 1.08 } else { 1.22 })),
        lines: out,
        markers: markers.to_vec(),
        ..Default::default()
    }
    .write(path)
}

/// A decay law v = a d^-q (a: the value at d = 1 m, in m/s for PPV).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    pub a: f64,
    pub q: f64,
}

/// PPV against distance for one series, with its fitted law if any.
#[derive(Debug, Clone, PartialEq)]
pub struct DecaySeries {
    pub label: String,
    /// Distance from the track centre line [m].
    pub distance_m: Vec<f64>,
    /// PPV [m/s].
    pub ppv: Vec<f64>,
    pub fit: Option<PowerLaw>,
}

/// PPV against distance on log-log axes: markers for the receivers, the fitted A d^-q as a
/// dashed line of the same colour, q in the legend.
pub fn ppv_decay(path: &Path, title: &str, series: &[DecaySeries]) -> Result<(), PlotError> {
    let mut out = Vec::new();
    for (i, s) in series.iter().enumerate() {
        let label = match s.fit {
            Some(f) => format!("{} (q = {:.2})", s.label, f.q),
            None => s.label.clone(),
        };
        out.push(Line::new(
            Series::new(
                label,
                s.distance_m.clone(),
                s.ppv.iter().map(|v| v * 1e3).collect(),
            ),
            Mark::Markers,
            i,
        ));
        if let Some(f) = s.fit {
            check_finite(title, &format!("fit of {:?}", s.label), &[f.a, f.q])?;
            let (lo, hi) = s
                .distance_m
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &d| {
                    (a.min(d), b.max(d))
                });
            if lo > 0.0 && hi.is_finite() {
                let d: Vec<f64> = (0..=40)
                    .map(|k| lo * (hi / lo).powf(f64::from(k) / 40.0))
                    .collect();
                let v = d.iter().map(|d| f.a * d.powf(-f.q) * 1e3).collect();
                let mut fit = Line::new(Series::new(String::new(), d, v), Mark::Dashed, i);
                fit.in_legend = false;
                out.push(fit);
            }
        }
    }
    LineChart {
        title: title.to_string(),
        x_label: "distance from track centre [m]".to_string(),
        y_label: "PPV [mm/s]".to_string(),
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        lines: out,
        ..Default::default()
    }
    .write(path)
}

/// Abscissa of the contact-force plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Abscissa {
    #[default]
    Time,
    /// Position of the wheel along the track [m].
    Position,
}

/// Wheel/rail contact force per wheel: x time [s] or position [m], y force [N] (in kN).
pub fn contact_forces(
    path: &Path,
    title: &str,
    series: &[Series],
    abscissa: Abscissa,
) -> Result<(), PlotError> {
    LineChart {
        title: title.to_string(),
        x_label: match abscissa {
            Abscissa::Time => "time [s]",
            Abscissa::Position => "wheel position along the track [m]",
        }
        .to_string(),
        y_label: "contact force [kN]".to_string(),
        lines: lines(series, 1e-3),
        ..Default::default()
    }
    .write(path)
}

/// Load transmitted by a few sleepers: x time [s], y force [N] (shown in kN).
pub fn sleeper_loads(path: &Path, title: &str, series: &[Series]) -> Result<(), PlotError> {
    LineChart {
        title: title.to_string(),
        x_label: "time [s]".to_string(),
        y_label: "sleeper load [kN]".to_string(),
        lines: lines(series, 1e-3),
        ..Default::default()
    }
    .write(path)
}
