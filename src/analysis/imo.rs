//! IMO evacuation-time assessment (MSC.1/Circ.1238 Annex 1, Circ.1533):
//! 1.25 (R + T) + 2/3 (E + L) ≤ n, with T the 95th percentile of the simulated
//! travel time over replications.

use serde::{Deserialize, Serialize};

use crate::error::FieldError;

/// Inputs of the assessment that the simulation does not produce.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AssessmentInput {
    /// R: awareness / response time added to the simulated time [s]. `None`: 10 min
    /// (the night case of the simplified analysis) when everyone starts at once in the
    /// simulation, 0 when the simulated population has its own response times.
    pub response_s: Option<f64>,
    /// E + L: embarkation and launching time [s] (30 min when unknown).
    pub embarkation_launching_s: f64,
    /// n: the limit [min]. `None`: 60 min, or 80 min for ships with more than three main
    /// vertical zones (`main_vertical_zones`).
    pub limit_min: Option<f64>,
    /// Number of main vertical zones of the ship. `None`: the ship's `vertical_zones`,
    /// or 3 when it draws none.
    pub main_vertical_zones: Option<u32>,
}

impl Default for AssessmentInput {
    fn default() -> Self {
        AssessmentInput {
            response_s: None,
            embarkation_launching_s: 30.0 * 60.0,
            limit_min: None,
            main_vertical_zones: None,
        }
    }
}

/// The assessment with every term shown.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Assessment {
    /// R [s]
    pub response_s: f64,
    /// T: 95th percentile of the simulated evacuation time [s].
    pub travel_s: f64,
    /// E + L [s]
    pub embarkation_launching_s: f64,
    /// 1.25 (R + T) + 2/3 (E + L) [s]
    pub total_s: f64,
    /// n [s]
    pub limit_s: f64,
    /// Main vertical zones the limit was chosen for.
    pub main_vertical_zones: u32,
    /// Runs that left someone aboard: T is then only the last exit of those who got out,
    /// and the arrangement fails whatever the total (Circ.1238: everyone must get out).
    pub runs_left_behind: u32,
    /// Within the limit with everybody out in every run.
    pub pass: bool,
}

/// Zones a ship's plans draw when it draws none (the assessment's former default).
const DEFAULT_ZONES: u32 = 3;

impl AssessmentInput {
    pub fn validate(&self) -> Result<(), FieldError> {
        let ok = |v: f64, hi: f64| v.is_finite() && (0.0..=hi).contains(&v);
        if let Some(r) = self.response_s
            && !ok(r, 7200.0)
        {
            return Err(FieldError::new(
                "assessment.response_s",
                format!("must be within 0–7200 s, got {r}"),
            ));
        }
        if !ok(self.embarkation_launching_s, 7200.0) {
            return Err(FieldError::new(
                "assessment.embarkation_launching_s",
                "must be within 0–7200 s",
            ));
        }
        if let Some(n) = self.limit_min
            && !(n.is_finite() && n > 0.0 && n <= 600.0)
        {
            return Err(FieldError::new(
                "assessment.limit_min",
                format!("must be above 0 and at most 600, got {n}"),
            ));
        }
        Ok(())
    }

    /// Assess a travel time T [s]; `simulated_response` tells whether the simulation already
    /// included response times, `ship_zones` how many main vertical zones the ship draws
    /// (0: none) and `runs_left_behind` how many runs left someone aboard.
    pub fn assess(
        &self,
        travel_s: f64,
        simulated_response: bool,
        ship_zones: usize,
        runs_left_behind: u32,
    ) -> Assessment {
        let response_s = self
            .response_s
            .unwrap_or(if simulated_response { 0.0 } else { 600.0 });
        let zones = self.main_vertical_zones.unwrap_or(match ship_zones {
            0 => DEFAULT_ZONES,
            n => u32::try_from(n).unwrap_or(u32::MAX),
        });
        let limit_min = self
            .limit_min
            .unwrap_or(if zones > 3 { 80.0 } else { 60.0 });
        let total_s = 1.25 * (response_s + travel_s) + 2.0 / 3.0 * self.embarkation_launching_s;
        Assessment {
            response_s,
            travel_s,
            embarkation_launching_s: self.embarkation_launching_s,
            total_s,
            limit_s: limit_min * 60.0,
            main_vertical_zones: zones,
            runs_left_behind,
            pass: total_s <= limit_min * 60.0 && runs_left_behind == 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circ_1238_worked_example_gives_41_min_38_s() {
        // 1.25 (10 min + 7 min 18 s) + 2/3 · 30 min = 41 min 37.5 s ("41 min 38 s").
        let a = AssessmentInput {
            response_s: Some(600.0),
            ..Default::default()
        }
        .assess(438.0, false, 0, 0);
        assert!((a.total_s - (41.0 * 60.0 + 37.5)).abs() < 1e-9);
        assert!(a.pass && a.limit_s == 3600.0);
        // The same times with one run that left someone aboard fail.
        let b = AssessmentInput {
            response_s: Some(600.0),
            ..Default::default()
        }
        .assess(438.0, false, 0, 1);
        assert_eq!(b.total_s, a.total_s);
        assert!(!b.pass);
    }

    #[test]
    fn more_than_three_zones_allow_80_min() {
        let input = AssessmentInput {
            main_vertical_zones: Some(4),
            ..Default::default()
        };
        let a = input.assess(2100.0, true, 0, 0);
        assert_eq!(a.limit_s, 4800.0);
        assert!(a.total_s > 3600.0 && a.pass);
        // Unless told, the zones are the ship's: four drawn give 80 min, none 60.
        let d = AssessmentInput::default();
        assert_eq!(d.assess(2100.0, true, 4, 0).limit_s, 4800.0);
        assert_eq!(d.assess(2100.0, true, 0, 0).limit_s, 3600.0);
        let three = AssessmentInput {
            main_vertical_zones: Some(3),
            ..Default::default()
        };
        assert_eq!(three.assess(2100.0, true, 4, 0).limit_s, 3600.0);
    }
}
