//! Local defects and the profile a wheel "sees" through its radius.
//!
//! Rail defects are combined into one rail level function y(s). Its corners are rounded with
//! radius rho = 0.01 Rw by a morphological opening (erosion then dilation by a disc of radius
//! rho), and a wheel of radius Rw rolling over the rounded rail has its centre on the upper
//! envelope c(x) = max_s [e(s) + sqrt((Rw + rho)^2 - (x - s)^2)] - Rw, where e is the eroded
//! rail. Both operations are evaluated on a fine grid around each cluster of defects; away
//! from them the seen profile is the rail level itself. A wheel flat is a chord on one wheel;
//! its rounded shape gives the closed-form centre drop (R - rho)(1 - cos(phi0' - |alpha|)).
//! A dipped joint and a crossing nose are a dip, the rail bent down on both sides of the
//! joint (or transfer point) with a kink there; a battered joint is a step and a ramp.

use std::f64::consts::PI;

use super::config::DefectSpec;
use super::roughness::Roughness;

/// Grid spacing of the envelope tables (m): 0.05 mm, small against rho = 4.6 mm.
const GRID: f64 = 5e-5;

/// Corner rounding radius as a fraction of the wheel radius (docs/method/vehicle-track.md, "Defects").
pub const ROUNDING: f64 = 0.01;

/// Piecewise rail level contributions of the rail defects.
#[derive(Debug, Clone)]
struct RailDefect {
    /// Start and end along x (m).
    from: f64,
    to: f64,
    kind: RailKind,
}

#[derive(Debug, Clone, Copy)]
enum RailKind {
    Ramp {
        height: f64,
    },
    Step {
        height: f64,
    },
    Pulse {
        height: f64,
    },
    /// Bent down to `depth` at `bottom`: -depth (1 - u)^2, u the distance from `bottom` over
    /// that side's length, so each side joins the level rail with zero slope and meets the
    /// other at `bottom` at slope 2 depth / its length.
    Dip {
        depth: f64,
        bottom: f64,
    },
}

impl RailDefect {
    fn level(&self, s: f64) -> f64 {
        match self.kind {
            RailKind::Ramp { height } => {
                height * ((s - self.from) / (self.to - self.from)).clamp(0.0, 1.0)
            }
            RailKind::Step { height } => {
                if s >= self.from {
                    height
                } else {
                    0.0
                }
            }
            // The raised side keeps its edges: a bump's top and a gap's rims are closed.
            RailKind::Pulse { height } => {
                let inside = if height > 0.0 {
                    s >= self.from && s <= self.to
                } else {
                    s > self.from && s < self.to
                };
                if inside { height } else { 0.0 }
            }
            RailKind::Dip { depth, bottom } => {
                let rest = if s <= self.from || s >= self.to {
                    0.0
                } else if s < bottom {
                    (s - self.from) / (bottom - self.from)
                } else {
                    (self.to - s) / (self.to - bottom)
                };
                -depth * rest * rest
            }
        }
    }
}

/// Envelope table of one cluster of rail defects.
#[derive(Debug, Clone)]
struct Cluster {
    x0: f64,
    values: Vec<f64>,
}

impl Cluster {
    /// The stretch of x its table spans: beyond it the seen profile is the rail level.
    fn span(&self) -> (f64, f64) {
        (self.x0, self.x0 + GRID * (self.values.len() - 1) as f64)
    }

    fn covers(&self, x: f64) -> bool {
        let (a, b) = self.span();
        x >= a && x <= b
    }

    fn eval(&self, x: f64) -> f64 {
        let t = (x - self.x0) / GRID;
        let i = (t.floor() as usize).min(self.values.len() - 2);
        let f = t - i as f64;
        self.values[i] * (1.0 - f) + self.values[i + 1] * f
    }
}

/// A flat on one wheel: rounded chord, repeating once per revolution.
#[derive(Debug, Clone, Copy)]
struct Flat {
    wheelset: usize,
    x: f64,
    /// Half angle of the eroded flat (rad).
    half_angle: f64,
}

/// The profiles seen by the wheel centres: rail defects for all wheels, flats per wheelset.
/// Up is positive: a wheel riding rigidly over the defect has its centre raised by `seen`.
#[derive(Debug, Clone)]
pub struct SeenProfile {
    radius: f64,
    rho: f64,
    rail: Vec<RailDefect>,
    clusters: Vec<Cluster>,
    flats: Vec<Flat>,
    /// The track's roughness, added to the defects' profile as is: its wavelengths (0.01 m
    /// and up) are long against the contact patch, so the wheel follows it.
    roughness: Option<Roughness>,
}

impl SeenProfile {
    /// Builds the profiles of `defects` for wheels of radius `radius` (sizes validated).
    pub fn new(defects: &[DefectSpec], radius: f64) -> Self {
        let rho = ROUNDING * radius;
        let mut rail = Vec::new();
        let mut flats = Vec::new();
        for d in defects {
            match *d {
                DefectSpec::Ramp { x, height, length } => rail.push(RailDefect {
                    from: x,
                    to: x + length,
                    kind: RailKind::Ramp { height },
                }),
                DefectSpec::StepUp { x, height } => rail.push(RailDefect {
                    from: x,
                    to: x,
                    kind: RailKind::Step { height },
                }),
                DefectSpec::StepDown { x, height } => rail.push(RailDefect {
                    from: x,
                    to: x,
                    kind: RailKind::Step { height: -height },
                }),
                DefectSpec::Pulse { x, height, length } => rail.push(RailDefect {
                    from: x,
                    to: x + length,
                    kind: RailKind::Pulse { height },
                }),
                // A gap as deep as it is long: far deeper than the wheel's dip l^2 / (8 Rw).
                DefectSpec::Gap { x, length } => rail.push(RailDefect {
                    from: x,
                    to: x + length,
                    kind: RailKind::Pulse { height: -length },
                }),
                // Sides of 4 depth / angle: slopes of angle / 2 at the joint, Jenkins et al.'s
                // alpha either side.
                DefectSpec::DippedJoint { x, angle, depth } => {
                    let side = 4.0 * depth / angle;
                    rail.push(dip(x - side, x, x + side, depth));
                }
                // The battered end: a step to height - depth, the chamfer rising to height.
                DefectSpec::BatteredJoint {
                    x,
                    height,
                    depth,
                    length,
                } => {
                    if height != depth {
                        rail.push(RailDefect {
                            from: x,
                            to: x,
                            kind: RailKind::Step {
                                height: height - depth,
                            },
                        });
                    }
                    rail.push(RailDefect {
                        from: x,
                        to: x + length,
                        kind: RailKind::Ramp { height: depth },
                    });
                }
                DefectSpec::CrossingNose {
                    x,
                    depth,
                    length,
                    nose_length,
                } => rail.push(dip(x - length, x, x + nose_length, depth)),
                DefectSpec::WheelFlat {
                    x,
                    length,
                    wheelset,
                } => {
                    let depth_line = (radius * radius - 0.25 * length * length).sqrt();
                    let cos = (depth_line - rho) / (radius - rho);
                    flats.push(Flat {
                        wheelset,
                        x,
                        half_angle: cos.clamp(-1.0, 1.0).acos(),
                    });
                }
            }
        }
        let mut profile = Self {
            radius,
            rho,
            rail,
            clusters: Vec::new(),
            flats,
            roughness: None,
        };
        profile.clusters = profile.build_clusters();
        profile
    }

    /// Raw (unrounded) rail level at `s`.
    pub fn rail_level(&self, s: f64) -> f64 {
        self.rail.iter().map(|d| d.level(s)).sum()
    }

    /// The same profile on a rail with `roughness`.
    pub fn with_roughness(mut self, roughness: Option<Roughness>) -> Self {
        self.roughness = roughness;
        self
    }

    /// Seen profile of the rail (defects and roughness) at wheel position `x` (m).
    pub fn rail_seen(&self, x: f64) -> f64 {
        let defects = match self.clusters.iter().find(|c| c.covers(x)) {
            Some(c) => c.eval(x),
            None => self.rail_level(x),
        };
        defects + self.roughness.as_ref().map_or(0.0, |r| r.level(x))
    }

    /// Centre drop (<= 0) caused by the flats of `wheelset` when its contact is at `x`.
    pub fn flat_seen(&self, wheelset: usize, x: f64) -> f64 {
        let r = self.radius;
        self.flats
            .iter()
            .filter(|f| f.wheelset == wheelset)
            .map(|f| {
                let turn = 2.0 * PI;
                let alpha = ((x - f.x) / r + PI).rem_euclid(turn) - PI;
                if alpha.abs() < f.half_angle {
                    -(r - self.rho) * (1.0 - (f.half_angle - alpha.abs()).cos())
                } else {
                    0.0
                }
            })
            .sum()
    }

    /// Seen profile of wheelset `wheelset` at `x`: rail defects plus its own flats.
    pub fn seen(&self, wheelset: usize, x: f64) -> f64 {
        self.rail_seen(x) + self.flat_seen(wheelset, x)
    }

    /// The stretches of x (m) over which the rail's defects shape what the wheels' centres
    /// see (each cluster of defects with its corners' reach), sorted, for the integrator's
    /// longer steps elsewhere; beyond them the profile is level (a ramp's or step's new
    /// level included). `None` when a feature acts anywhere along the track: a wheel flat
    /// turns with its wheel, a roughness covers the rail.
    pub fn rail_spans(&self) -> Option<Vec<(f64, f64)>> {
        if !self.flats.is_empty() || self.roughness.is_some() {
            return None;
        }
        let mut spans: Vec<(f64, f64)> = self.clusters.iter().map(Cluster::span).collect();
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        Some(spans)
    }

    /// Shortest length along x over which a defect acts (m), for the time step choice: what
    /// the wheel's centre sees. It climbs a step's or a bump's corner on an arc of chord
    /// sqrt(2 R h), however short the bump (its top is level); it spans a gap and dips over
    /// the gap's length; it follows a ramp or a dip over theirs.
    pub fn shortest_feature(&self) -> Option<f64> {
        let chord = |height: f64| (2.0 * self.radius * height.abs()).sqrt();
        let rail = self.rail.iter().map(|d| match d.kind {
            RailKind::Step { height } => chord(height),
            RailKind::Pulse { height } if height > 0.0 => chord(height),
            _ => d.to - d.from,
        });
        let flats = self.flats.iter().map(|f| 2.0 * f.half_angle * self.radius);
        let roughness = self.roughness.iter().map(|r| r.shortest);
        rail.chain(flats).chain(roughness).reduce(f64::min)
    }

    /// Groups rail defects within reach of each other and tabulates their envelope.
    fn build_clusters(&self) -> Vec<Cluster> {
        let mut spans: Vec<(f64, f64)> = self.rail.iter().map(|d| (d.from, d.to)).collect();
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let relief: f64 = self.rail.iter().map(|d| d.kind_height().abs()).sum();
        // Farthest a rail point can influence the wheel centre: sqrt(2 (R + rho) relief).
        let reach = (2.0 * (self.radius + self.rho) * relief).sqrt() + 3.0 * self.rho + 1e-3;
        let mut merged: Vec<(f64, f64)> = Vec::new();
        for (a, b) in spans {
            match merged.last_mut() {
                Some(last) if a - last.1 < 2.0 * reach => last.1 = last.1.max(b),
                _ => merged.push((a, b)),
            }
        }
        merged
            .into_iter()
            .map(|(a, b)| self.tabulate(a - reach, b + reach, reach))
            .collect()
    }

    /// Envelope on [lo, hi]; the grid extends by `reach` on both sides so the window
    /// operations see the flat rail beyond.
    fn tabulate(&self, lo: f64, hi: f64, reach: f64) -> Cluster {
        // Grid on whole multiples of GRID, so every table samples the same points.
        let g0 = ((lo - reach) / GRID).floor() * GRID;
        let n = ((hi + reach - g0) / GRID).ceil() as usize + 1;
        let y: Vec<f64> = (0..n)
            .map(|i| self.rail_level(g0 + i as f64 * GRID))
            .collect();
        let wr = (self.rho / GRID).floor() as usize;
        let eroded: Vec<f64> = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(wr), (i + wr).min(n - 1));
                (a..=b)
                    .map(|j| {
                        let dx = (i as f64 - j as f64) * GRID;
                        y[j] - (self.rho * self.rho - dx * dx).max(0.0).sqrt()
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let big = self.radius + self.rho;
        let wd = (reach / GRID).ceil() as usize;
        let first = ((lo - g0) / GRID).round() as usize;
        let count = ((hi - lo) / GRID).ceil() as usize + 1;
        let values = (first..first + count)
            .map(|i| {
                let (a, b) = (i.saturating_sub(wd), (i + wd).min(n - 1));
                let top = (a..=b)
                    .map(|j| {
                        let dx = (i as f64 - j as f64) * GRID;
                        eroded[j] + (big * big - dx * dx).max(0.0).sqrt()
                    })
                    .fold(f64::NEG_INFINITY, f64::max);
                top - self.radius
            })
            .collect();
        Cluster {
            x0: g0 + first as f64 * GRID,
            values,
        }
    }
}

/// A dip of `depth` at `bottom`, from `from` to `to`.
fn dip(from: f64, bottom: f64, to: f64, depth: f64) -> RailDefect {
    RailDefect {
        from,
        to,
        kind: RailKind::Dip { depth, bottom },
    }
}

impl RailDefect {
    fn kind_height(&self) -> f64 {
        match self.kind {
            RailKind::Ramp { height } | RailKind::Step { height } | RailKind::Pulse { height } => {
                height
            }
            RailKind::Dip { depth, .. } => depth,
        }
    }
}
