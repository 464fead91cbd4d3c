//! Shared pieces of the vehicle/track stage's tests: AM96 units, a passage of them, and
//! how far two passages' series are apart.

use railvib::track::{
    self, DefectConfig, DefectSpec, Speed, StageOutput, TrackConfig, TrainConfig,
};

/// `units` AM96 units (three cars, 12 axles each) at 120 km/h.
pub fn train(units: usize) -> TrainConfig {
    TrainConfig {
        speed_kmh: Speed::from_kmh(120.0),
        units: Some(units),
        cars: railvib::track::TrainPreset::Am96.entry().unit(),
        ..Default::default()
    }
}

/// The passage of one unit over `list` on track `t`.
pub fn run(t: &TrackConfig, list: Vec<DefectSpec>) -> StageOutput {
    run_of(&train(1), t, list)
}

/// The passage of `train` over `list` on track `t`.
pub fn run_of(train: &TrainConfig, t: &TrackConfig, list: Vec<DefectSpec>) -> StageOutput {
    track::run(
        train,
        t,
        &DefectConfig { list },
        &railvib::observe::Silent,
        "vehicle/track",
    )
    .unwrap()
}

fn peak(series: &[Vec<f64>]) -> f64 {
    series.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()))
}

/// Largest difference between two sets of series, relative to the first's peak.
pub fn difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(b)
        .flat_map(|(x, y)| {
            assert_eq!(x.len(), y.len());
            x.iter().zip(y).map(|(p, q)| (p - q).abs())
        })
        .fold(0.0f64, f64::max);
    worst / peak(a)
}
