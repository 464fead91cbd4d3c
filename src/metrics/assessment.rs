//! All indicators of one receiver in one serialisable struct, the configuration the scenario
//! embeds as `[assessment]`, and the CSV / JSON writers.

use super::MetricsError;
use super::din4150::{
    self, AreaType, Din4150_2Verdict, Exposure, GuidelineValues, KbIndicators, Period,
};
use super::iso2631::{self, AccelerationMethod, WeightedAcceleration};
use super::ppv::{self, BuildingClass, Din4150_3Check, Peak};
use super::record::{Axis, Component, ReceiverTrace, VelocityRecord};
use super::spectrum::{self, AmplitudeSpectrum, Band, PassageFrequencies, TrainPassage};
use super::vdb::{self, EventFrequency, FtaVerdict, VelocityLevels};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// Assessment settings (`[assessment]` in a scenario). Every field has a default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AssessmentConfig {
    /// DIN 4150-2 area type (Table 1 row). Default: residential.
    pub area: AreaType,
    /// DIN 4150-2 period. Default: day.
    pub period: Period,
    /// Passages in the period, for the rating value KB_FTr; without it a KB_F,max between A_u
    /// and A_o gives the verdict "rating-needed". Default: none.
    pub passages: Option<u32>,
    /// Exposure time of one passage (s) for KB_FTr. Default: the record's duration.
    pub passage_duration_s: Option<f64>,
    /// DIN 4150-3 building class. Default: dwelling.
    pub building: BuildingClass,
    /// How acceleration is derived from velocity for Wm. Default: in-filter.
    pub acceleration: AccelerationMethod,
    /// Time constant of the running rms whose maximum is the MTVV (s). Default: 1.0
    /// (ISO 2631-1 6.3.1, "slow").
    pub mtvv_tau_s: f64,
    /// FTA event frequency class for the criteria. Default: frequent.
    pub fta_events: EventFrequency,
    /// Centre of the lowest and highest one-third-octave bands reported (Hz). Default: 1, 80.
    pub band_min_hz: f64,
    pub band_max_hz: f64,
    /// Highest frequency kept in the amplitude spectra (Hz). Default: 100.
    pub spectrum_max_hz: f64,
    /// The train, for its passage frequencies. Default: none.
    pub train: Option<TrainPassage>,
}

impl Default for AssessmentConfig {
    fn default() -> Self {
        Self {
            area: AreaType::default(),
            period: Period::default(),
            passages: None,
            passage_duration_s: None,
            building: BuildingClass::default(),
            acceleration: AccelerationMethod::default(),
            mtvv_tau_s: 1.0,
            fta_events: EventFrequency::default(),
            band_min_hz: 1.0,
            band_max_hz: 80.0,
            spectrum_max_hz: 100.0,
            train: None,
        }
    }
}

impl AssessmentConfig {
    /// Checks every field, naming the first bad one and what would be valid.
    pub fn validate(&self) -> Result<(), MetricsError> {
        let bad = |msg: String| Err(MetricsError::Config(msg));
        if !(self.mtvv_tau_s.is_finite() && self.mtvv_tau_s > 0.0) {
            return bad(format!(
                "assessment.mtvv_tau_s = {}: must be a positive number of seconds",
                self.mtvv_tau_s
            ));
        }
        if !(self.band_min_hz.is_finite() && self.band_min_hz > 0.0 && self.band_max_hz.is_finite())
        {
            return bad(format!(
                "assessment.band_min_hz = {}: must be a positive frequency",
                self.band_min_hz
            ));
        }
        if self.band_max_hz < self.band_min_hz {
            return bad(format!(
                "assessment.band_max_hz = {}: must be at least band_min_hz = {}",
                self.band_max_hz, self.band_min_hz
            ));
        }
        if !(self.spectrum_max_hz.is_finite() && self.spectrum_max_hz > 0.0) {
            return bad(format!(
                "assessment.spectrum_max_hz = {}: must be a positive frequency",
                self.spectrum_max_hz
            ));
        }
        if let Some(d) = self.passage_duration_s
            && !(d.is_finite() && d > 0.0)
        {
            return bad(format!(
                "assessment.passage_duration_s = {d}: must be a positive number of seconds"
            ));
        }
        if let Some(t) = &self.train {
            t.validate().map_err(MetricsError::Config)?;
        }
        Ok(())
    }
}

/// Indicators of one velocity component.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ComponentIndicators {
    pub label: String,
    pub axis: Option<Axis>,
    /// Peak |v| (m/s) with time and frequency.
    pub peak: Peak,
    /// ISO 2631-2 <a_w> and MTVV (m/s^2).
    pub weighted_acceleration: WeightedAcceleration,
    /// DIN 4150-2 KB_F,max and KB_FTm.
    pub kb: KbIndicators,
    /// rms velocity and VdB levels.
    pub levels: VelocityLevels,
    /// Amplitude spectrum of the velocity (m/s), normalised alongside.
    pub spectrum: AmplitudeSpectrum,
    /// One-third-octave band levels of the velocity.
    pub bands: Vec<Band>,
}

/// PPV of the receiver: largest component (DIN 4150-3) and vector form (SN 640312a).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PpvSummary {
    /// Label of the component with the largest peak.
    pub component: String,
    pub max_component: Peak,
    /// Peak of sqrt(vx^2+vy^2+vz^2) over the directed components; `None` with fewer than 2.
    pub vector: Option<Peak>,
    pub din4150_3: Din4150_3Check,
}

/// ISO 2631-2 result of the receiver: the component with the largest <a_w>.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Iso2631Summary {
    pub component: String,
    pub a_w_rms: f64,
    /// Largest MTVV over the components (m/s^2).
    pub mtvv: f64,
}

/// DIN 4150-2 result of the receiver: the component with the largest KB_F,max.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Din4150_2Summary {
    pub component: String,
    pub kb_f_max: f64,
    pub kb_ftm: f64,
    /// KB_FTr, when the passages per period are known.
    pub kb_ftr: Option<f64>,
    pub area: AreaType,
    pub period: Period,
    pub guideline: GuidelineValues,
    pub verdict: Din4150_2Verdict,
}

/// FTA result of the receiver: the component with the loudest 1 s rms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FtaSummary {
    pub component: String,
    pub levels: VelocityLevels,
    pub verdicts: Vec<FtaVerdict>,
}

/// Every indicator of one receiver.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReceiverIndicators {
    pub receiver: String,
    pub duration_s: f64,
    pub sample_rate_hz: f64,
    pub ppv: PpvSummary,
    pub iso2631: Iso2631Summary,
    pub din4150_2: Din4150_2Summary,
    pub fta: FtaSummary,
    /// Train passage frequencies, when a train is configured.
    pub passage_frequencies: Option<PassageFrequencies>,
    pub components: Vec<ComponentIndicators>,
}

/// Indicators of every receiver of a record.
pub fn assess_record(
    record: &VelocityRecord,
    cfg: &AssessmentConfig,
) -> Result<Vec<ReceiverIndicators>, MetricsError> {
    record
        .receivers()
        .iter()
        .map(|r| assess_receiver(r, record.dt, cfg))
        .collect()
}

/// Label and value of the component maximising `key`.
fn loudest(
    c: &[ComponentIndicators],
    key: impl Fn(&ComponentIndicators) -> f64,
) -> &ComponentIndicators {
    c.iter()
        .fold(&c[0], |best, x| if key(x) > key(best) { x } else { best })
}

/// Every indicator of one receiver whose components are sampled at step `dt` (m/s).
pub fn assess_receiver(
    receiver: &ReceiverTrace<'_>,
    dt: f64,
    cfg: &AssessmentConfig,
) -> Result<ReceiverIndicators, MetricsError> {
    cfg.validate()?;
    check_input(receiver, dt, cfg)?;
    let components: Vec<ComponentIndicators> = receiver
        .components
        .iter()
        .map(|c| assess_component(c, dt, cfg))
        .collect();
    let n = receiver.components[0].velocity.len();
    let duration_s = n as f64 * dt;

    let by_peak = loudest(&components, |c| c.peak.value);
    let directed: Vec<&[f64]> = receiver
        .components
        .iter()
        .filter(|c| c.axis.is_some())
        .map(|c| c.velocity)
        .collect();
    let ppv = PpvSummary {
        component: by_peak.label.clone(),
        max_component: by_peak.peak,
        vector: (directed.len() >= 2).then(|| ppv::vector_peak(&directed, dt)),
        din4150_3: ppv::din4150_3(&by_peak.peak, cfg.building),
    };

    let by_aw = loudest(&components, |c| c.weighted_acceleration.a_w_rms);
    let iso2631 = Iso2631Summary {
        component: by_aw.label.clone(),
        a_w_rms: by_aw.weighted_acceleration.a_w_rms,
        mtvv: components
            .iter()
            .map(|c| c.weighted_acceleration.mtvv)
            .fold(0.0, f64::max),
    };

    let by_kb = loudest(&components, |c| c.kb.kb_f_max);
    let guideline = GuidelineValues::of(cfg.area, cfg.period);
    let kb_ftr = cfg.passages.map(|passages| {
        let exposure = Exposure {
            passages,
            passage_duration_s: cfg.passage_duration_s.unwrap_or(duration_s),
        };
        din4150::rating(by_kb.kb.kb_ftm, exposure, cfg.period)
    });
    let din4150_2 = Din4150_2Summary {
        component: by_kb.label.clone(),
        kb_f_max: by_kb.kb.kb_f_max,
        kb_ftm: by_kb.kb.kb_ftm,
        kb_ftr,
        area: cfg.area,
        period: cfg.period,
        guideline,
        verdict: din4150::verdict(by_kb.kb.kb_f_max, kb_ftr, guideline),
    };

    let by_level = loudest(&components, |c| c.levels.v_rms_max_1s);
    let fta = FtaSummary {
        component: by_level.label.clone(),
        levels: by_level.levels.clone(),
        verdicts: vdb::fta_verdicts(by_level.levels.max_1s_vdb_re_1uin_s, cfg.fta_events),
    };

    Ok(ReceiverIndicators {
        receiver: receiver.name.clone(),
        duration_s,
        sample_rate_hz: 1.0 / dt,
        ppv,
        iso2631,
        din4150_2,
        fta,
        passage_frequencies: cfg.train.map(|t| t.frequencies()),
        components,
    })
}

fn check_input(
    receiver: &ReceiverTrace<'_>,
    dt: f64,
    cfg: &AssessmentConfig,
) -> Result<(), MetricsError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(MetricsError::BadStep(dt));
    }
    let first = receiver
        .components
        .first()
        .ok_or_else(|| MetricsError::NoComponents(receiver.name.clone()))?;
    let expected = first.velocity.len();
    for c in &receiver.components {
        if c.velocity.len() != expected {
            return Err(MetricsError::LengthMismatch {
                receiver: receiver.name.clone(),
                label: c.label.clone(),
                first: first.label.clone(),
                expected,
                found: c.velocity.len(),
            });
        }
        if let Some((index, &value)) = c.velocity.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(MetricsError::NonFinite {
                label: c.label.clone(),
                index,
                value,
            });
        }
    }
    let duration_s = expected as f64 * dt;
    if duration_s < super::MIN_DURATION_S {
        return Err(MetricsError::TooShort {
            receiver: receiver.name.clone(),
            duration_s,
            min_s: super::MIN_DURATION_S,
        });
    }
    let band_hz = cfg.band_max_hz.max(super::filters::BAND_LIMIT_HZ.1);
    if 1.0 / dt <= 2.0 * band_hz {
        return Err(MetricsError::SampleRateTooLow {
            receiver: receiver.name.clone(),
            rate_hz: 1.0 / dt,
            band_hz,
            min_hz: 2.0 * band_hz,
        });
    }
    Ok(())
}

fn assess_component(c: &Component<'_>, dt: f64, cfg: &AssessmentConfig) -> ComponentIndicators {
    let v = c.velocity;
    let a_w = iso2631::weighted_acceleration(v, dt, cfg.acceleration);
    ComponentIndicators {
        label: c.label.clone(),
        axis: c.axis,
        peak: ppv::component_peak(v, dt),
        weighted_acceleration: iso2631::summarise(&a_w, dt, cfg.mtvv_tau_s),
        kb: din4150::summarise(&din4150::kb_f(v, dt), dt),
        levels: vdb::velocity_levels(v, dt),
        spectrum: spectrum::amplitude_spectrum(v, dt, cfg.spectrum_max_hz),
        bands: spectrum::third_octave_bands(v, dt, cfg.band_min_hz, cfg.band_max_hz),
    }
}

/// Header of the one-line-per-receiver CSV.
pub const CSV_HEADER: &str = "receiver,ppv_component,ppv_m_s,ppv_time_s,ppv_frequency_hz,\
ppv_vector_m_s,din4150_3_building,din4150_3_limit_m_s,din4150_3_complies,a_w_component,a_w_rms_m_s2,\
mtvv_m_s2,kb_component,kb_f_max,kb_ftm,kb_ftr,din4150_2_area,din4150_2_period,a_u,a_o,a_r,\
din4150_2_verdict,vdb_component,v_rms_max_1s_m_s,max_1s_vdb_re_5e-8_m_s,max_1s_vdb_re_1uin_s,\
overall_vdb_re_5e-8_m_s,overall_vdb_re_1uin_s,fta_events,fta_cat1_complies,fta_cat2_complies,\
fta_cat3_complies,dominant_frequency_hz";

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), |v| format!("{v:e}"))
}

/// A level in dB with 2 decimals; empty for a zero signal (-inf dB).
fn db(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        String::new()
    }
}

/// The kebab-case name of a guideline enum, as the indicator files write it.
pub(crate) fn kebab<T: Serialize>(x: &T) -> String {
    serde_json::to_value(x)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// One CSV row (matching [`CSV_HEADER`]).
pub fn csv_row(r: &ReceiverIndicators) -> String {
    let dominant = r
        .components
        .iter()
        .find(|c| c.label == r.ppv.component)
        .map(|c| c.spectrum.dominant_frequency_hz);
    let d2 = &r.din4150_2;
    let fta = |i: usize| {
        r.fta
            .verdicts
            .get(i)
            .map_or(String::new(), |v| v.complies.to_string())
    };
    [
        r.receiver.clone(),
        r.ppv.component.clone(),
        format!("{:e}", r.ppv.max_component.value),
        format!("{}", r.ppv.max_component.time_s),
        opt(r.ppv.max_component.frequency_hz),
        opt(r.ppv.vector.map(|p| p.value)),
        kebab(&r.ppv.din4150_3.building),
        format!("{:e}", r.ppv.din4150_3.limit_m_s),
        r.ppv.din4150_3.complies.to_string(),
        r.iso2631.component.clone(),
        format!("{:e}", r.iso2631.a_w_rms),
        format!("{:e}", r.iso2631.mtvv),
        d2.component.clone(),
        format!("{:e}", d2.kb_f_max),
        format!("{:e}", d2.kb_ftm),
        opt(d2.kb_ftr),
        kebab(&d2.area),
        kebab(&d2.period),
        d2.guideline.a_u.to_string(),
        d2.guideline.a_o.to_string(),
        d2.guideline.a_r.to_string(),
        kebab(&d2.verdict),
        r.fta.component.clone(),
        format!("{:e}", r.fta.levels.v_rms_max_1s),
        db(r.fta.levels.max_1s_vdb_re_5e8_m_s),
        db(r.fta.levels.max_1s_vdb_re_1uin_s),
        db(r.fta.levels.overall_vdb_re_5e8_m_s),
        db(r.fta.levels.overall_vdb_re_1uin_s),
        r.fta
            .verdicts
            .first()
            .map_or(String::new(), |v| kebab(&v.events)),
        fta(0),
        fta(1),
        fta(2),
        opt(dominant),
    ]
    .join(",")
}

/// A writer of one indicator file.
pub type Writer = fn(&Path, &[ReceiverIndicators]) -> std::io::Result<()>;

/// Every indicator file of a set of receivers, by file name: what `railvib assess` and each
/// passage of a prediction write.
pub const FILES: [(&str, Writer); 4] = [
    ("indicators.csv", write_csv),
    ("indicators.json", write_json),
    ("bands.csv", write_bands_csv),
    ("spectra.csv", write_spectra_csv),
];

/// Writes the indicators, one row per receiver.
pub fn write_csv(path: &Path, results: &[ReceiverIndicators]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "{CSV_HEADER}")?;
    for r in results {
        writeln!(f, "{}", csv_row(r))?;
    }
    f.flush()
}

/// Writes the one-third-octave band levels, one row per component and band.
pub fn write_bands_csv(path: &Path, results: &[ReceiverIndicators]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        f,
        "receiver,component,nominal_hz,centre_hz,rms_m_s,level_db_re_5e-8_m_s"
    )?;
    for r in results {
        for c in &r.components {
            for b in &c.bands {
                let level = db(b.level_db_re_5e8_m_s);
                writeln!(
                    f,
                    "{},{},{},{},{:e},{level}",
                    r.receiver, c.label, b.nominal_hz, b.centre_hz, b.rms
                )?;
            }
        }
    }
    f.flush()
}

/// Writes the amplitude spectra, one row per component and frequency bin.
pub fn write_spectra_csv(path: &Path, results: &[ReceiverIndicators]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        f,
        "receiver,component,frequency_hz,amplitude_m_s,normalised"
    )?;
    for r in results {
        for c in &r.components {
            let s = &c.spectrum;
            for k in 0..s.frequency_hz.len() {
                writeln!(
                    f,
                    "{},{},{},{:e},{:e}",
                    r.receiver, c.label, s.frequency_hz[k], s.amplitude[k], s.normalised[k]
                )?;
            }
        }
    }
    f.flush()
}

/// Writes everything (spectra included) as pretty JSON (a zero signal's -inf dB as null).
pub fn write_json(path: &Path, results: &[ReceiverIndicators]) -> std::io::Result<()> {
    let f = std::io::BufWriter::new(std::fs::File::create(path)?);
    serde_json::to_writer_pretty(f, results).map_err(std::io::Error::other)
}
