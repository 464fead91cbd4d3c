//! Sleeper load time histories: the stage's output consumed by the soil stage.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use super::TrackError;

/// Total vertical force (both rails) that the ballast under each sleeper transmits to the
/// ground, in N, positive pushing the ground down; sampled at `times`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SleeperLoads {
    /// Sample times in s, uniformly spaced from 0.
    pub times: Vec<f64>,
    /// Sleeper positions along the track in m, increasing.
    pub x: Vec<f64>,
    /// `force[k][n]`: sleeper `k` at time `times[n]`.
    pub force: Vec<Vec<f64>>,
}

/// Largest sleeper force |F| (N) a loads file may give: some 30 times a heavy axle's
/// (350 kN) whole load on one sleeper. Beyond it the file is not sleeper loads in N.
pub const MAX_SLEEPER_FORCE_N: f64 = 1e7;

/// Tension beyond this fraction of the largest compressive force is reported. The linear
/// ballast pulls on the ground as a sleeper rebounds after an impact (the tiny train's
/// 5 mm ramp: 36 % of its largest compression), so only loads that pull harder than they
/// push are: a sign reversed, or no train's loads.
const TENSION_FRACTION: f64 = 1.0;

/// The largest upward (tensile) force of a set of loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tension {
    /// Sleeper position (m) and time (s) of the largest tension.
    pub x: f64,
    /// Time of the largest tension (s).
    pub time: f64,
    /// The force (N, negative) and the largest compressive force of the set (N).
    pub force: f64,
    /// The largest compressive force of the set (N).
    pub largest_compression: f64,
}

/// Interval of uniformly spaced sample `times` (s); 0 for fewer than two.
pub fn sampling_interval(times: &[f64]) -> f64 {
    match times {
        [t0, t1, ..] => t1 - t0,
        _ => 0.0,
    }
}

impl SleeperLoads {
    /// Sampling interval in s.
    pub fn time_step(&self) -> f64 {
        sampling_interval(&self.times)
    }

    /// Refuses loads whose sleepers are not on `track`'s sleeper grid (origin + k spacing,
    /// to the 1 mm the file writes): loads from another track would put this scenario's
    /// footprints where its sleepers are not.
    pub fn check_grid(&self, track: &super::TrackConfig) -> Result<(), TrackError> {
        let (o, s) = (track.sleeper_origin, track.sleeper_spacing);
        match self.x.iter().find(|&&x| {
            let k = ((x - o) / s).round();
            (x - (o + k * s)).abs() > 1e-3
        }) {
            Some(&x) => Err(TrackError::OffGrid {
                x,
                origin: o,
                spacing: s,
            }),
            None => Ok(()),
        }
    }

    /// Refuses loads on other sleepers than `expected` (the positions this scenario's track
    /// exports, see [`super::exported_sleepers`]): fewer leave sleepers of the model unloaded,
    /// more fall outside it.
    pub fn check_sleepers(&self, expected: &[f64]) -> Result<(), TrackError> {
        let same = self.x.len() == expected.len()
            && self
                .x
                .iter()
                .zip(expected)
                .all(|(a, b)| (a - b).abs() <= 1e-3);
        if same {
            return Ok(());
        }
        // To the millimetre, as the files write them.
        let span = |x: &[f64]| match x {
            [first, .., last] => format!("x = {first:.3} to {last:.3} m"),
            [only] => format!("x = {only:.3} m"),
            [] => "none".to_string(),
        };
        Err(TrackError::SleeperCount {
            found: self.x.len(),
            found_span: span(&self.x),
            expected: expected.len(),
            expected_span: span(expected),
        })
    }

    /// The largest upward (tensile, negative) force, where it exceeds the largest
    /// compressive one.
    pub fn tension(&self) -> Option<Tension> {
        let mut most = (0.0, 0, 0);
        let mut largest_compression = 0.0f64;
        for (k, f) in self.force.iter().enumerate() {
            for (n, &v) in f.iter().enumerate() {
                largest_compression = largest_compression.max(v);
                if v < most.0 {
                    most = (v, k, n);
                }
            }
        }
        let (force, k, n) = most;
        (-force > TENSION_FRACTION * largest_compression).then(|| Tension {
            x: self.x[k],
            time: self.times[n],
            force,
            largest_compression,
        })
    }

    /// Writes `time_s,sleeper_x=12.600,...` then one row per sample.
    pub fn write_csv(&self, path: &Path) -> Result<(), TrackError> {
        let headers: Vec<String> = self.x.iter().map(|x| format!("sleeper_x={x:.3}")).collect();
        write_columns(path, &headers, &self.times, &self.force)
    }

    /// Reads and validates a file written by `write_csv` (uniform times from 0, increasing
    /// sleeper positions, finite values, complete rows).
    pub fn read_csv(path: &Path) -> Result<Self, TrackError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| TrackError::Io(path.display().to_string(), e))?;
        let bad = |line: usize, what: String| TrackError::LoadsFile {
            path: path.display().to_string(),
            line,
            what,
        };
        // A spreadsheet's byte-order mark and trailing empty columns are not data.
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        let trailing = |l: &'_ str| l.trim_end().trim_end_matches(',').to_string();
        let mut lines = text.lines().map(trailing);
        let header = lines.next().ok_or_else(|| bad(1, "empty file".into()))?;
        let mut cols = header.split(',');
        if cols.next().map(str::trim) != Some("time_s") {
            return Err(bad(1, "first column must be `time_s`".into()));
        }
        let x: Vec<f64> = cols
            .map(|c| {
                c.trim()
                    .strip_prefix("sleeper_x=")
                    .and_then(|v| v.parse().ok())
                    .ok_or_else(|| bad(1, format!("column `{c}` is not `sleeper_x=<metres>`")))
            })
            .collect::<Result<_, _>>()?;
        if x.is_empty() {
            return Err(bad(1, "no sleeper columns".into()));
        }
        if x.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bad(1, "sleeper positions must increase".into()));
        }
        let mut times = Vec::new();
        let mut force = vec![Vec::new(); x.len()];
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| bad(i + 2, format!("not a number: {e}")))?;
            if values.len() != x.len() + 1 {
                return Err(bad(
                    i + 2,
                    format!("{} values, expected {}", values.len(), x.len() + 1),
                ));
            }
            if values.iter().any(|v| !v.is_finite()) {
                return Err(bad(i + 2, "non-finite value".into()));
            }
            if let Some((k, v)) = values[1..]
                .iter()
                .enumerate()
                .find(|(_, v)| v.abs() > MAX_SLEEPER_FORCE_N)
            {
                return Err(bad(
                    i + 2,
                    format!(
                        "sleeper_x={} at time_s = {}: a force of {v:e} N is beyond any sleeper \
                         load (|F| <= {MAX_SLEEPER_FORCE_N:e} N); are the loads in N?",
                        x[k], values[0]
                    ),
                ));
            }
            times.push(values[0]);
            for (f, v) in force.iter_mut().zip(&values[1..]) {
                f.push(*v);
            }
        }
        if times.len() < 2 {
            return Err(bad(2, "need at least two time samples".into()));
        }
        // The step from the whole span: the written times carry 10 significant digits, so
        // the first difference alone drifts from the later rows of a long record.
        let n = times.len();
        let dt = (times[n - 1] - times[0]) / (n - 1) as f64;
        let off = times
            .iter()
            .enumerate()
            .position(|(k, t)| !(dt > 0.0 && (t - times[0] - k as f64 * dt).abs() <= 1e-4 * dt));
        if let Some(k) = off {
            return Err(bad(
                k + 2,
                format!(
                    "times must be uniformly spaced and increasing: time_s = {} where the step {dt:e} s from {} puts {}",
                    times[k],
                    times[0],
                    times[0] + k as f64 * dt
                ),
            ));
        }
        Ok(Self { times, x, force })
    }
}

/// Writes `time_s,<headers...>` then one row per time: `columns[k][n]` under `headers[k]`.
pub fn write_columns(
    path: &Path,
    headers: &[String],
    times: &[f64],
    columns: &[Vec<f64>],
) -> Result<(), TrackError> {
    let io = |e| TrackError::Io(path.display().to_string(), e);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let header = std::iter::once("time_s").chain(headers.iter().map(String::as_str));
    writeln!(out, "{}", header.collect::<Vec<_>>().join(",")).map_err(io)?;
    let rows = crate::io::csv::rows(times.len(), |n, row| {
        write!(row, "{:.9e}", times[n]).unwrap();
        for c in columns {
            write!(row, ",{:.9e}", c[n]).unwrap();
        }
        row.push('\n');
    });
    for chunk in rows {
        out.write_all(chunk.as_bytes()).map_err(io)?;
    }
    out.flush().map_err(io)
}
