//! IMO evacuation-time assessment (MSC.1/Circ.1238 Annex 1, Circ.1533):
//! 1.25 (R + T) + 2/3 (E + L) ≤ n, with T the 95th percentile of the simulated
//! travel time over replications. A verdict needs at least 50 runs (Circ.1533 asks for
//! at least 50 simulations of each case); fewer give "not assessed (N of 50 runs)", the
//! arithmetic shown as an estimate.

use serde::{Deserialize, Serialize};

use crate::error::FieldError;

/// Inputs of the assessment that the simulation does not produce.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AssessmentInput {
    /// R: awareness / response time added to the simulated time [s]. `None`: 10 min
    /// (the night case of the simplified analysis) when everyone starts at once in the
    /// simulation, 0 when the simulated population has its own response times.
    pub response_s: Option<f64>,
    /// E + L: embarkation and launching time [s], from trials. `None`: the muster list's
    /// (`analysis::abandonment`) when the runs went to its stations, else 30 min.
    pub embarkation_launching_s: Option<f64>,
    /// n: the limit [min]. `None`: 60 min, or 80 min for ships with more than three main
    /// vertical zones (`main_vertical_zones`).
    pub limit_min: Option<f64>,
    /// Number of main vertical zones of the ship. `None`: the ship's `vertical_zones`,
    /// or 3 when it draws none.
    pub main_vertical_zones: Option<u32>,
}

/// Fewest runs for a verdict (Circ.1533: at least 50 simulations a case).
pub const MIN_RUNS: u32 = 50;

/// What the assessment concludes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ImoVerdict {
    Pass,
    Fail,
    /// Fewer than `MIN_RUNS` runs: the arithmetic is an estimate, not a verdict.
    NotAssessed,
}

/// The assessment with every term shown.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Assessment {
    /// R [s]
    pub response_s: f64,
    /// T: 95th percentile of the simulated evacuation time over all runs [s]; `null`
    /// when not reached (too many runs left someone aboard for it).
    pub travel_s: Option<f64>,
    /// E + L [s]
    pub embarkation_launching_s: f64,
    /// Where E + L comes from: "given" (the user's, from trials), "muster list" (its
    /// survival craft, `analysis::abandonment`) or "default" (30 min).
    pub embarkation_launching_from: &'static str,
    /// 1.25 (R + T) + 2/3 (E + L) [s]; `null` with T.
    pub total_s: Option<f64>,
    /// n [s]
    pub limit_s: f64,
    /// Main vertical zones the limit was chosen for.
    pub main_vertical_zones: u32,
    /// Runs the assessment rests on, and the fewest a verdict needs.
    pub runs: u32,
    pub min_runs: u32,
    /// Runs that left someone aboard: the arrangement fails whatever the total
    /// (Circ.1238: everyone must get out).
    pub runs_left_behind: u32,
    /// People without a place in the survival craft that are left at the list (E + L
    /// from the muster list): a fail whatever the total.
    pub places_short: u64,
    /// Pass: within the limit with everybody out in every run, from at least `min_runs`.
    pub verdict: ImoVerdict,
    /// The verdict in words: "pass (36 min of 60)", "not assessed (20 of 50 runs; estimate
    /// 36 min of 60)".
    pub text: String,
}

/// E + L when neither the user nor a muster list gives it [s] (Circ.1238: 30 min).
pub const DEFAULT_EL_S: f64 = 30.0 * 60.0;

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
        if let Some(el) = self.embarkation_launching_s
            && !ok(el, 7200.0)
        {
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

    /// Assess a travel time T [s] (`None`: not reached) over `runs` runs, of which
    /// `runs_left_behind` left someone aboard; `simulated_response` tells whether the
    /// simulation already included response times, `ship_zones` how many main vertical
    /// zones the ship draws (0: none).
    pub fn assess(
        &self,
        travel_s: Option<f64>,
        simulated_response: bool,
        ship_zones: usize,
        runs: u32,
        runs_left_behind: u32,
    ) -> Assessment {
        self.assess_with_places(
            travel_s,
            simulated_response,
            ship_zones,
            runs,
            runs_left_behind,
            0,
        )
    }

    /// `assess`, with `places_short` people left without a place in the survival craft
    /// (the muster list's craft lost at the list, `analysis::abandonment`): the ship then
    /// fails whatever the total (SOLAS III/21.1.4: everyone launched).
    pub fn assess_with_places(
        &self,
        travel_s: Option<f64>,
        simulated_response: bool,
        ship_zones: usize,
        runs: u32,
        runs_left_behind: u32,
        places_short: u64,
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
        let limit_s = limit_min * 60.0;
        let el = self.embarkation_launching_s.unwrap_or(DEFAULT_EL_S);
        let total_s = travel_s.map(|t| 1.25 * (response_s + t) + 2.0 / 3.0 * el);
        let within =
            total_s.is_some_and(|t| t <= limit_s) && runs_left_behind == 0 && places_short == 0;
        let verdict = if runs < MIN_RUNS {
            ImoVerdict::NotAssessed
        } else if within {
            ImoVerdict::Pass
        } else {
            ImoVerdict::Fail
        };
        let min = |s: f64| (s / 60.0).round();
        let arithmetic = match total_s {
            Some(t) => format!("{} min of {}", min(t), min(limit_s)),
            None => "T not reached".to_string(),
        };
        let mut aboard = match runs_left_behind {
            0 => String::new(),
            1 => "; people left aboard in 1 run".to_string(),
            k => format!("; people left aboard in {k} runs"),
        };
        if places_short > 0 {
            aboard.push_str(&format!(
                "; {places_short} without a place in the survival craft"
            ));
        }
        let text = match verdict {
            ImoVerdict::NotAssessed => {
                format!("not assessed ({runs} of {MIN_RUNS} runs; estimate {arithmetic}{aboard})")
            }
            ImoVerdict::Pass => format!("pass ({arithmetic}, {runs} runs)"),
            ImoVerdict::Fail => format!("fail ({arithmetic}{aboard}, {runs} runs)"),
        };
        Assessment {
            response_s,
            travel_s,
            embarkation_launching_s: el,
            embarkation_launching_from: if self.embarkation_launching_s.is_some() {
                "given"
            } else {
                "default"
            },
            total_s,
            limit_s,
            main_vertical_zones: zones,
            runs,
            min_runs: MIN_RUNS,
            runs_left_behind,
            places_short,
            verdict,
            text,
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
        .assess(Some(438.0), false, 0, 50, 0);
        assert!((a.total_s.unwrap() - (41.0 * 60.0 + 37.5)).abs() < 1e-9);
        assert!(a.verdict == ImoVerdict::Pass && a.limit_s == 3600.0);
        assert_eq!(a.text, "pass (42 min of 60, 50 runs)");
        // The same times with one run that left someone aboard fail.
        let input = AssessmentInput {
            response_s: Some(600.0),
            ..Default::default()
        };
        let b = input.assess(Some(438.0), false, 0, 50, 1);
        assert_eq!(b.total_s, a.total_s);
        assert_eq!(b.verdict, ImoVerdict::Fail);
        // Fewer than 50 runs: no verdict, the arithmetic as an estimate.
        let c = input.assess(Some(438.0), false, 0, 20, 0);
        assert_eq!(c.verdict, ImoVerdict::NotAssessed);
        assert_eq!(
            c.text,
            "not assessed (20 of 50 runs; estimate 42 min of 60)"
        );
        // Craft lost at the list leave people without a place: a fail with its reason.
        let e = input.assess_with_places(Some(438.0), false, 0, 50, 0, 12);
        assert_eq!(e.verdict, ImoVerdict::Fail);
        assert_eq!(
            e.text,
            "fail (42 min of 60; 12 without a place in the survival craft, 50 runs)"
        );
        // T not reached: no total, and a fail from 50 runs.
        let d = input.assess(None, false, 0, 50, 5);
        assert_eq!((d.total_s, d.verdict), (None, ImoVerdict::Fail));
    }

    #[test]
    fn more_than_three_zones_allow_80_min() {
        let input = AssessmentInput {
            main_vertical_zones: Some(4),
            ..Default::default()
        };
        let a = input.assess(Some(2100.0), true, 0, 50, 0);
        assert_eq!(a.limit_s, 4800.0);
        assert!(a.total_s.unwrap() > 3600.0 && a.verdict == ImoVerdict::Pass);
        // Unless told, the zones are the ship's: four drawn give 80 min, none 60.
        let d = AssessmentInput::default();
        assert_eq!(d.assess(Some(2100.0), true, 4, 50, 0).limit_s, 4800.0);
        assert_eq!(d.assess(Some(2100.0), true, 0, 50, 0).limit_s, 3600.0);
        let three = AssessmentInput {
            main_vertical_zones: Some(3),
            ..Default::default()
        };
        assert_eq!(three.assess(Some(2100.0), true, 4, 50, 0).limit_s, 3600.0);
    }
}
