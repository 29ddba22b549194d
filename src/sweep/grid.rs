//! A sweep's grid: sea states × speeds × headings and, for a hazard sweep, the list's
//! initial heels × heel rates (Kim, Kim & Han 2020's hazard map), for a damage sweep the
//! alarm's delay after the breach ("muster now, or in ten minutes?"); its checks and the
//! base scenario at each point.

use serde::{Deserialize, Serialize};

use crate::analysis::advice::{Condition, GridPoint};
use crate::error::FieldError;
use crate::scenario::handling::{
    MAX_ALARM_AFTER_S, MAX_LIST_HEEL_DEG, check_angle_deg, check_heading_deg, check_heel_rate,
    check_speed_kn,
};
use crate::scenario::{ListInput, Scenario, SeaInput};

/// Largest number of grid points × replications one sweep may ask for.
pub const MAX_SWEEP_RUNS: usize = 100_000;

/// The grid of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Sea states [points, 0–9].
    pub sea_points: Vec<u8>,
    /// Ship speeds [kn].
    pub speeds_kn: Vec<f64>,
    /// Wave headings off the bow [deg].
    pub headings_deg: Vec<f64>,
    /// A hazard sweep's initial heels [deg]: the list at the alarm, growing at each of
    /// `heel_rates_deg_per_min` until `final_heel_deg`. Both lists or neither.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub initial_heels_deg: Vec<f64>,
    /// A hazard sweep's heel rates [deg/min].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub heel_rates_deg_per_min: Vec<f64>,
    /// Where a hazard sweep's list stops growing [deg, a magnitude: on each initial
    /// heel's side]; default `MAX_LIST_HEEL_DEG`, past where anyone can move (a capsize).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_heel_deg: Option<f64>,
    /// A damage sweep's alarms after the breach [s]: one question each, the flooding
    /// that much further on when people start (the base scenario names the breach).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub alarms_after_s: Vec<f64>,
}

impl Grid {
    /// A sweep over sea state, speed and heading alone.
    pub fn new(sea_points: Vec<u8>, speeds_kn: Vec<f64>, headings_deg: Vec<f64>) -> Self {
        Grid {
            sea_points,
            speeds_kn,
            headings_deg,
            initial_heels_deg: Vec::new(),
            heel_rates_deg_per_min: Vec::new(),
            final_heel_deg: None,
            alarms_after_s: Vec::new(),
        }
    }

    /// Whether this is a hazard sweep (a growing list at each point).
    pub fn is_hazard(&self) -> bool {
        !self.initial_heels_deg.is_empty() || !self.heel_rates_deg_per_min.is_empty()
    }

    /// The questions: sea state slowest, then initial heel, heel rate, alarm fastest.
    pub fn conditions(&self) -> Vec<Condition> {
        let lists: Vec<(Option<f64>, Option<f64>)> = if self.is_hazard() {
            let mut v = Vec::new();
            for &h in &self.initial_heels_deg {
                for &r in &self.heel_rates_deg_per_min {
                    v.push((Some(h), Some(r)));
                }
            }
            v
        } else {
            vec![(None, None)]
        };
        let alarms: Vec<Option<f64>> = if self.alarms_after_s.is_empty() {
            vec![None]
        } else {
            self.alarms_after_s.iter().copied().map(Some).collect()
        };
        let mut v = Vec::new();
        for &sea_points in &self.sea_points {
            for &(initial_heel_deg, heel_rate_deg_per_min) in &lists {
                for &alarm_after_s in &alarms {
                    v.push(Condition {
                        sea_points,
                        initial_heel_deg,
                        heel_rate_deg_per_min,
                        alarm_after_s,
                    });
                }
            }
        }
        v
    }

    /// Every point, question by question (`conditions`), then speed, heading fastest.
    pub fn points(&self) -> Vec<GridPoint> {
        let mut v = Vec::new();
        for c in self.conditions() {
            for &speed_kn in &self.speeds_kn {
                for &heading_deg in &self.headings_deg {
                    v.push(GridPoint {
                        sea_points: c.sea_points,
                        speed_kn,
                        heading_deg,
                        initial_heel_deg: c.initial_heel_deg,
                        heel_rate_deg_per_min: c.heel_rate_deg_per_min,
                        alarm_after_s: c.alarm_after_s,
                    });
                }
            }
        }
        v
    }

    /// The grid of one question: its condition's sea and list, every speed × heading.
    pub fn of_condition(&self, c: Condition) -> Grid {
        Grid {
            sea_points: vec![c.sea_points],
            initial_heels_deg: c.initial_heel_deg.into_iter().collect(),
            heel_rates_deg_per_min: c.heel_rate_deg_per_min.into_iter().collect(),
            alarms_after_s: c.alarm_after_s.into_iter().collect(),
            ..self.clone()
        }
    }

    /// The list at a hazard sweep's point: from its initial heel at its rate to the final
    /// heel (on the side of the initial heel, or starboard from upright).
    pub fn list_at(&self, at: &GridPoint) -> Option<ListInput> {
        let (h0, rate) = (at.initial_heel_deg?, at.heel_rate_deg_per_min?);
        let end = self.final_heel_deg.unwrap_or(MAX_LIST_HEEL_DEG).abs();
        Some(ListInput {
            initial_heel_deg: Some(h0),
            heel_rate_deg_per_min: Some(rate),
            final_heel_deg: Some(if h0 < 0.0 { -end } else { end }),
            points: None,
        })
    }

    /// Every list has a value and every value is one a scenario accepts; errors name
    /// the list and index (`speeds_kn[1]: …`).
    pub fn validate(&self) -> Result<(), FieldError> {
        let lists = [
            ("sea_points", self.sea_points.len()),
            ("speeds_kn", self.speeds_kn.len()),
            ("headings_deg", self.headings_deg.len()),
        ];
        for (name, n) in lists {
            if n == 0 {
                return Err(FieldError::new(name, "give at least one value"));
            }
        }
        if self.initial_heels_deg.is_empty() != self.heel_rates_deg_per_min.is_empty() {
            let missing = if self.initial_heels_deg.is_empty() {
                "initial_heels_deg"
            } else {
                "heel_rates_deg_per_min"
            };
            return Err(FieldError::new(
                missing,
                "a hazard sweep gives both initial_heels_deg and heel_rates_deg_per_min",
            ));
        }
        if self.final_heel_deg.is_some() && !self.is_hazard() {
            return Err(FieldError::new(
                "final_heel_deg",
                "is where a hazard sweep's list stops: give initial_heels_deg and \
                 heel_rates_deg_per_min too",
            ));
        }
        for (i, &h) in self.initial_heels_deg.iter().enumerate() {
            check_angle_deg(h, MAX_LIST_HEEL_DEG)
                .map_err(|e| e.under(&format!("initial_heels_deg[{i}]")))?;
        }
        for (i, &r) in self.heel_rates_deg_per_min.iter().enumerate() {
            check_heel_rate(r).map_err(|e| e.under(&format!("heel_rates_deg_per_min[{i}]")))?;
        }
        if let Some(end) = self.final_heel_deg {
            check_angle_deg(end, MAX_LIST_HEEL_DEG).map_err(|e| e.under("final_heel_deg"))?;
        }
        for (i, &a) in self.alarms_after_s.iter().enumerate() {
            if !(a.is_finite() && (0.0..=MAX_ALARM_AFTER_S).contains(&a)) {
                return Err(FieldError::new(
                    format!("alarms_after_s[{i}]"),
                    format!("must be at least 0 and at most {MAX_ALARM_AFTER_S} s, got {a}"),
                ));
            }
        }
        for (i, &points) in self.sea_points.iter().enumerate() {
            SeaInput::Points { points }
                .spec()
                // The list entry is the field, not the scenario's `sea.points`.
                .map_err(|e| FieldError::new(format!("sea_points[{i}]"), e.message))?;
        }
        for (i, &v) in self.speeds_kn.iter().enumerate() {
            check_speed_kn(v).map_err(|e| e.under(&format!("speeds_kn[{i}]")))?;
        }
        for (i, &h) in self.headings_deg.iter().enumerate() {
            check_heading_deg(h).map_err(|e| e.under(&format!("headings_deg[{i}]")))?;
        }
        // An option listed twice would be compared with itself; headings 360° apart are
        // the same heading.
        once("sea_points", &self.sea_points, |&a, &b| a == b)?;
        once("speeds_kn", &self.speeds_kn, |&a, &b| a == b)?;
        once("headings_deg", &self.headings_deg, |&a: &f64, &b: &f64| {
            a.rem_euclid(360.0) == b.rem_euclid(360.0)
        })?;
        once("initial_heels_deg", &self.initial_heels_deg, |a, b| a == b)?;
        once(
            "heel_rates_deg_per_min",
            &self.heel_rates_deg_per_min,
            |a, b| a == b,
        )?;
        once("alarms_after_s", &self.alarms_after_s, |a, b| a == b)?;
        Ok(())
    }
}

/// Every value of `list` once: the error names the repeat and the first.
fn once<T: std::fmt::Display>(
    name: &str,
    list: &[T],
    same: impl Fn(&T, &T) -> bool,
) -> Result<(), FieldError> {
    for (i, v) in list.iter().enumerate() {
        if let Some(first) = list[..i].iter().position(|u| same(u, v)) {
            return Err(FieldError::new(
                format!("{name}[{i}]"),
                format!(
                    "{v} is the same option as {name}[{first}] ({})",
                    list[first]
                ),
            ));
        }
    }
    Ok(())
}

/// A sweep sets each point's sea state, so its base scenario's sea must be one a sea
/// state can replace: a measured motion record (the motion the ship made at one speed
/// and heading) cannot be swept over speeds and headings. A hazard sweep sets each
/// point's list, so its base scenario has none of its own.
pub fn check_base(base: &Scenario, grid: &Grid) -> Result<(), FieldError> {
    if matches!(base.sea, SeaInput::Record { .. }) {
        return Err(FieldError::new(
            "scenario.sea",
            "a sweep sets the sea state of each point; a measured motion record holds one \
             speed and heading and cannot be swept (run it as a scenario)",
        ));
    }
    if !grid.alarms_after_s.is_empty() && base.damage.is_none() {
        return Err(FieldError::new(
            "alarms_after_s",
            "is when the alarm sounds after a breach: give the base scenario a damage \
             (its breach)",
        ));
    }
    if grid.is_hazard() && base.damage.is_some() {
        return Err(FieldError::new(
            "scenario.damage",
            "a hazard sweep sets the list of each point; a damage case's list comes from \
             its flooding (sweep alarms_after_s instead)",
        ));
    }
    if grid.is_hazard() && (base.list.is_some() || base.heel_deg != 0.0 || base.trim_deg != 0.0) {
        return Err(FieldError::new(
            "scenario.list",
            "a hazard sweep sets the list of each point from initial_heels_deg and \
             heel_rates_deg_per_min; give the base scenario no list, heel_deg or trim_deg",
        ));
    }
    Ok(())
}

/// The base scenario at one grid point: its sea, speed and heading replaced (and on a
/// hazard sweep its list), all else (population, seed, replications) kept.
pub fn point_scenario(base: &Scenario, grid: &Grid, at: GridPoint) -> Scenario {
    let mut sc = base.clone();
    sc.sea = SeaInput::Points {
        points: at.sea_points,
    };
    sc.speed_kn = at.speed_kn;
    sc.heading_deg = at.heading_deg;
    if let Some(list) = grid.list_at(&at) {
        sc.list = Some(list);
    }
    if let (Some(a), Some(d)) = (at.alarm_after_s, sc.damage.as_mut()) {
        d.alarm_after_s = a;
    }
    sc
}

/// Check a sweep's size: options × most runs each within `MAX_SWEEP_RUNS`.
pub fn check_size(base: &Scenario, grid: &Grid) -> Result<(), FieldError> {
    let total = grid.points().len() as u64 * u64::from(base.replications.max_runs());
    if total as usize > MAX_SWEEP_RUNS {
        return Err(FieldError::new(
            "grid",
            format!("{total} runs exceed the limit of {MAX_SWEEP_RUNS}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::handling::MAX_HEEL_RATE_DEG_MIN;

    fn grid() -> Grid {
        Grid::new(vec![3], vec![0.0, 10.0], vec![0.0, 90.0])
    }

    #[test]
    fn points_run_sea_slowest_heading_fastest() {
        let p = grid().points();
        assert_eq!(p.len(), 4);
        assert_eq!((p[1].speed_kn, p[1].heading_deg), (0.0, 90.0));
        assert_eq!((p[2].speed_kn, p[2].heading_deg), (10.0, 0.0));
    }

    #[test]
    fn bad_values_are_refused_naming_list_and_index() {
        let mut g = grid();
        g.speeds_kn
            .push(crate::scenario::handling::MAX_SPEED_KN + 1.0);
        assert!(
            g.validate()
                .unwrap_err()
                .to_string()
                .starts_with("speeds_kn[2]: ")
        );
        let mut g = grid();
        g.headings_deg.clear();
        assert!(
            g.validate()
                .unwrap_err()
                .to_string()
                .starts_with("headings_deg: ")
        );
        let mut g = grid();
        g.sea_points.push(12);
        assert!(
            g.validate()
                .unwrap_err()
                .to_string()
                .starts_with("sea_points[1]: ")
        );
    }

    #[test]
    fn an_option_listed_twice_is_refused_headings_a_full_turn_apart_too() {
        let err = |g: Grid| g.validate().unwrap_err().to_string();
        let mut g = grid();
        g.speeds_kn.push(10.0);
        assert!(err(g).starts_with("speeds_kn[2]: 10 is the same option as speeds_kn[1]"));
        let mut g = grid();
        g.headings_deg.push(-270.0);
        assert!(err(g).starts_with("headings_deg[2]: -270 is the same option as headings_deg[1]"));
        let mut g = grid();
        g.sea_points.push(3);
        assert!(err(g).starts_with("sea_points[1]: "));
        let mut g = grid();
        g.headings_deg.push(270.0);
        assert!(
            g.validate().is_ok(),
            "beam seas from port are not from starboard"
        );
    }

    #[test]
    fn a_hazard_grid_has_one_question_per_sea_initial_heel_and_rate() {
        let mut g = grid();
        g.initial_heels_deg = vec![0.0, -10.0];
        g.heel_rates_deg_per_min = vec![0.5, 1.0, 4.0];
        g.validate().unwrap();
        let c = g.conditions();
        assert_eq!(c.len(), 6);
        assert_eq!(
            (c[1].initial_heel_deg, c[1].heel_rate_deg_per_min),
            (Some(0.0), Some(1.0))
        );
        assert_eq!(g.points().len(), 6 * 4);
        let q = g.of_condition(c[4]);
        assert_eq!(q.points().len(), 4);
        assert!(q.points().iter().all(|p| p.condition() == c[4]));
        // A list to port grows to port.
        let l = g.list_at(&q.points()[0]).unwrap();
        assert_eq!(l.final_heel_deg, Some(-MAX_LIST_HEEL_DEG));
        // The final heel is a magnitude: on the initial heel's side whatever its sign.
        g.final_heel_deg = Some(-30.0);
        let up = g.points()[0];
        assert_eq!(up.initial_heel_deg, Some(0.0));
        assert_eq!(g.list_at(&up).unwrap().final_heel_deg, Some(30.0));
        assert!(grid().list_at(&grid().points()[0]).is_none());
    }

    #[test]
    fn a_hazard_grid_is_refused_with_one_list_or_bad_values() {
        let err = |g: Grid| g.validate().unwrap_err().to_string();
        let mut g = grid();
        g.initial_heels_deg = vec![0.0];
        assert!(err(g).starts_with("heel_rates_deg_per_min: "));
        let mut g = grid();
        g.initial_heels_deg = vec![0.0];
        g.heel_rates_deg_per_min = vec![MAX_HEEL_RATE_DEG_MIN * 2.0];
        assert!(err(g).starts_with("heel_rates_deg_per_min[0]: "));
        let mut g = grid();
        g.initial_heels_deg = vec![0.0, 50.0];
        g.heel_rates_deg_per_min = vec![1.0];
        assert!(err(g).starts_with("initial_heels_deg[1]: "));
        let mut g = grid();
        g.final_heel_deg = Some(20.0);
        assert!(err(g).starts_with("final_heel_deg: "));
    }
}
