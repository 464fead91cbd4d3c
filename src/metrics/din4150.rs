//! DIN 4150-2 (1999): KB_F(t), KB_F,max, the cycle rating KB_FTr and the guideline values
//! A_u, A_o, A_r of Table 1 with the verdict of section 6.5.

use super::filters::Weighting;
use super::time_weighting::{argmax, exponential_rms};
use serde::{Deserialize, Serialize};

/// Time constant of the "F" (fast) exponential time weighting (s).
pub const KB_TAU_S: f64 = 0.125;
/// Length of a rating cycle ("Takt") (s).
pub const CYCLE_S: f64 = 30.0;
/// Cycle maxima at or below this are set to zero in KB_FTm (DIN 4150-2, 6.4).
pub const CYCLE_FLOOR: f64 = 0.1;

/// Area categories of DIN 4150-2 Table 1 (rows 1-5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum AreaType {
    /// Row 1: industrial areas.
    Industrial,
    /// Row 2: commercial areas.
    Commercial,
    /// Row 3: mixed areas (core, village, mixed use).
    Mixed,
    /// Row 4: general and purely residential areas.
    #[default]
    Residential,
    /// Row 5: specially protected areas (hospitals, spa areas).
    Protected,
}

/// Assessment period: day 06-22 h (T_r = 16 h), night 22-06 h (T_r = 8 h).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Period {
    #[default]
    Day,
    Night,
}

impl Period {
    /// Rating time T_r (s).
    pub fn rating_time_s(self) -> f64 {
        match self {
            Period::Day => 16.0 * 3600.0,
            Period::Night => 8.0 * 3600.0,
        }
    }
}

/// Guideline values of DIN 4150-2 Table 1 (dimensionless KB values).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GuidelineValues {
    pub a_u: f64,
    pub a_o: f64,
    pub a_r: f64,
}

impl GuidelineValues {
    /// Table 1 row for an area and period.
    pub fn of(area: AreaType, period: Period) -> Self {
        let (a_u, a_o, a_r) = match (area, period) {
            (AreaType::Industrial, Period::Day) => (0.4, 6.0, 0.2),
            (AreaType::Industrial, Period::Night) => (0.3, 0.6, 0.15),
            (AreaType::Commercial, Period::Day) => (0.3, 6.0, 0.15),
            (AreaType::Commercial, Period::Night) => (0.2, 0.4, 0.1),
            (AreaType::Mixed, Period::Day) => (0.2, 5.0, 0.1),
            (AreaType::Mixed, Period::Night) => (0.15, 0.3, 0.07),
            (AreaType::Residential, Period::Day) => (0.15, 3.0, 0.07),
            (AreaType::Residential, Period::Night) => (0.1, 0.2, 0.05),
            (AreaType::Protected, Period::Day) => (0.1, 3.0, 0.05),
            (AreaType::Protected, Period::Night) => (0.1, 0.15, 0.05),
        };
        Self { a_u, a_o, a_r }
    }
}

/// Outcome of the DIN 4150-2 procedure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Din4150_2Verdict {
    /// KB_F,max <= A_u.
    Complies,
    /// A_u < KB_F,max <= A_o and KB_FTr <= A_r.
    CompliesByRating,
    /// A_u < KB_F,max <= A_o and KB_FTr > A_r.
    ExceedsRating,
    /// A_u < KB_F,max <= A_o, but no passage count was given, so KB_FTr is unknown.
    RatingNeeded,
    /// KB_F,max > A_o.
    Exceeds,
}

/// How many passages of the assessed kind happen in the period, and how long each exposes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exposure {
    pub passages: u32,
    /// Exposure time of one passage (s).
    pub passage_duration_s: f64,
}

/// DIN 4150-2 result for one component (dimensionless: velocity in mm/s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KbIndicators {
    pub kb_f_max: f64,
    /// Time of KB_F,max from the start of the record (s).
    pub kb_f_max_time_s: f64,
    /// KB_FTm of the record: quadratic mean of the 30 s cycle maxima (floor 0.1 applied).
    pub kb_ftm: f64,
}

/// KB_F(t), dimensionless (the KB-weighted velocity in mm/s through the "F" time weighting),
/// from a velocity record in m/s.
pub fn kb_f(velocity: &[f64], dt: f64) -> Vec<f64> {
    let kb: Vec<f64> = Weighting::kb()
        .apply(velocity, dt)
        .iter()
        .map(|v| v * 1e3)
        .collect();
    exponential_rms(&kb, dt, KB_TAU_S)
}

/// KB_F,max and KB_FTm from a KB_F(t) history.
pub fn summarise(kb_f: &[f64], dt: f64) -> KbIndicators {
    let (i, kb_f_max) = argmax(kb_f);
    let per_cycle = ((CYCLE_S / dt).round() as usize).max(1);
    let maxima: Vec<f64> = kb_f
        .chunks(per_cycle)
        .map(|c| argmax(c).1)
        .map(|m| if m <= CYCLE_FLOOR { 0.0 } else { m })
        .collect();
    let kb_ftm = (maxima.iter().map(|m| m * m).sum::<f64>() / maxima.len().max(1) as f64).sqrt();
    KbIndicators {
        kb_f_max,
        kb_f_max_time_s: i as f64 * dt,
        kb_ftm,
    }
}

/// KB_FTr = KB_FTm sqrt(T_e / T_r) for `exposure` in `period` (one kind of event).
pub fn rating(kb_ftm: f64, exposure: Exposure, period: Period) -> f64 {
    let t_e = exposure.passages as f64 * exposure.passage_duration_s;
    kb_ftm * (t_e / period.rating_time_s()).sqrt()
}

/// Verdict of DIN 4150-2 6.5 from KB_F,max and, where needed, KB_FTr.
pub fn verdict(kb_f_max: f64, kb_ftr: Option<f64>, g: GuidelineValues) -> Din4150_2Verdict {
    if kb_f_max <= g.a_u {
        Din4150_2Verdict::Complies
    } else if kb_f_max > g.a_o {
        Din4150_2Verdict::Exceeds
    } else {
        match kb_ftr {
            None => Din4150_2Verdict::RatingNeeded,
            Some(r) if r <= g.a_r => Din4150_2Verdict::CompliesByRating,
            Some(_) => Din4150_2Verdict::ExceedsRating,
        }
    }
}
