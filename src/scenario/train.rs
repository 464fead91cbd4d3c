//! Checks of a train scenario's tables and of how they fit the soil model: the sleepers that
//! load the soil and the defect must lie on the meshed length of track.

use super::{Scenario, ScenarioError, invalid};

impl Scenario {
    /// Validates `[train]`, `[track]`, `[defects]`, `[coupling]`, `[assessment]`, `[fields]`.
    pub(super) fn validate_train(&self) -> Result<(), ScenarioError> {
        if let Some(a) = &self.assessment {
            a.validate()
                .map_err(|e| invalid("assessment", e.to_string()))?;
        }
        if let Some(f) = &self.fields {
            f.validate().map_err(|e| invalid("fields", e))?;
        }
        let Some(train) = &self.train else {
            for (name, present) in [
                ("track", self.track.is_some()),
                ("defects", self.defects.is_some()),
                ("coupling", self.coupling.is_some()),
            ] {
                if present {
                    return Err(invalid(
                        name,
                        format!(
                            "[{name}] needs a [train] table (it describes the train's passage)"
                        ),
                    ));
                }
            }
            return Ok(());
        };
        if !self.loads.is_empty() {
            return Err(invalid(
                "loads",
                "a scenario with [train] takes its loads from the vehicle/track stage: remove [[loads]] or [train]",
            ));
        }
        train.validate()?;
        let track = self.track.clone().unwrap_or_default();
        track.validate()?;
        let defects = self.defects.clone().unwrap_or_default();
        defects.validate(train.wheel_radius, 4 * train.consist().len())?;
        let coupling = self.coupling.clone().unwrap_or_default();
        coupling.validate().map_err(|e| invalid("coupling", e))?;

        let m = &self.mesh;
        if m.x_symmetry {
            return Err(invalid(
                "mesh.x_symmetry",
                "a train scenario needs the whole length along the track: set it to false",
            ));
        }
        let half = m.length / 2.0;
        let reach = coupling.footprint_length / 2.0;
        if track.export_from - reach < -half || track.export_to + reach > half {
            return Err(invalid(
                "track.export_from",
                format!(
                    "the loaded sleepers [{}, {}] m (+/- half a footprint, {reach} m) must lie on the soil model, x in [{}, {}] m (mesh.length = {})",
                    track.export_from, track.export_to, -half, half, m.length
                ),
            ));
        }
        for (i, d) in defects.list.iter().enumerate() {
            if !(track.export_from..=track.export_to).contains(&d.x()) {
                return Err(invalid(
                    format!("defects.list[{i}].x"),
                    format!(
                        "{} m is off the track over the soil model: it must be in [track.export_from, track.export_to] = [{}, {}] m",
                        d.x(),
                        track.export_from,
                        track.export_to
                    ),
                ));
            }
        }
        if let Some(e) = &self.embankment
            && coupling.footprint_width > e.crest_width
        {
            return Err(invalid(
                "coupling.footprint_width",
                format!(
                    "{} m is wider than the embankment crest ({} m)",
                    coupling.footprint_width, e.crest_width
                ),
            ));
        }
        Ok(())
    }
}
