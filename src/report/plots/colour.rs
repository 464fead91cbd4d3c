//! Colour maps for surface fields: viridis (sequential, for magnitudes such as PPV) and a
//! blue-white-red diverging map (for signed values such as vertical velocity).

use plotters::style::RGBColor;

/// Colour map of a surface plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColourMap {
    /// Viridis: perceptually uniform, readable in grey scale.
    #[default]
    Sequential,
    /// Blue (negative) - white (zero) - red (positive); the range is made symmetric about 0.
    Diverging,
}

const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// ColorBrewer RdBu, reversed so that negative is blue.
const BLUE_WHITE_RED: [(u8, u8, u8); 9] = [
    (5, 48, 97),
    (33, 102, 172),
    (67, 147, 195),
    (146, 197, 222),
    (247, 247, 247),
    (244, 165, 130),
    (214, 96, 77),
    (178, 24, 43),
    (103, 0, 31),
];

impl ColourMap {
    /// Colour of `t` in [0, 1] (clamped), linearly interpolated between anchors.
    pub(super) fn colour(self, t: f64) -> RGBColor {
        let table = match self {
            ColourMap::Sequential => &VIRIDIS,
            ColourMap::Diverging => &BLUE_WHITE_RED,
        };
        let s = t.clamp(0.0, 1.0) * (table.len() - 1) as f64;
        let i = (s.floor() as usize).min(table.len() - 2);
        let f = s - i as f64;
        let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
        let (a, b) = (table[i], table[i + 1]);
        RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
    }
}
