//! The ship's list over time: heel and trim, piecewise linear between given instants and
//! held after the last one (a flooding ship's list as it comes; a constant list is one
//! point). The crowd feels the list of the moment, with the sea's motion on top.

use crate::error::FieldError;

/// Most points in a list curve (one a second for an hour and more).
pub const MAX_LIST_POINTS: usize = 10_000;

/// Heel (> 0 starboard down) and trim (> 0 bow down) over time [s, rad].
#[derive(Clone, Debug, PartialEq)]
pub struct ListCurve {
    /// (t, heel, trim), times strictly increasing, the first at t ≥ 0.
    points: Vec<[f64; 3]>,
}

impl Default for ListCurve {
    fn default() -> Self {
        ListCurve::constant(0.0, 0.0)
    }
}

impl ListCurve {
    /// A list that does not change [rad].
    pub fn constant(heel: f64, trim: f64) -> Self {
        ListCurve {
            points: vec![[0.0, heel, trim]],
        }
    }

    /// A list through `points` (t [s], heel [rad], trim [rad]). Before the first point the
    /// list is the first point's, after the last the last's. Errors name the point under
    /// `path` (`list.points[3]`).
    pub fn new(points: Vec<[f64; 3]>, path: &str) -> Result<Self, FieldError> {
        if points.is_empty() || points.len() > MAX_LIST_POINTS {
            return Err(FieldError::new(
                path,
                format!(
                    "give 1 to {MAX_LIST_POINTS} points [t_s, heel_deg, trim_deg], got {}",
                    points.len()
                ),
            ));
        }
        for (k, p) in points.iter().enumerate() {
            if !(p.iter().all(|v| v.is_finite()) && p[0] >= 0.0) {
                return Err(FieldError::new(
                    format!("{path}[{k}]"),
                    "t_s must be 0 or more and every value finite",
                ));
            }
            if k > 0 && p[0] <= points[k - 1][0] {
                return Err(FieldError::new(
                    format!("{path}[{k}]"),
                    format!(
                        "times must increase: {} s after {} s",
                        p[0],
                        points[k - 1][0]
                    ),
                ));
            }
        }
        Ok(ListCurve { points })
    }

    /// (heel, trim) at time t [rad].
    pub fn at(&self, t: f64) -> (f64, f64) {
        let p = &self.points;
        let k = p.partition_point(|q| q[0] <= t);
        if k == 0 {
            return (p[0][1], p[0][2]);
        }
        if k == p.len() {
            let l = p[k - 1];
            return (l[1], l[2]);
        }
        let (a, b) = (p[k - 1], p[k]);
        let s = (t - a[0]) / (b[0] - a[0]);
        (a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2]))
    }

    /// Whether the list is zero throughout.
    pub fn is_level(&self) -> bool {
        self.points.iter().all(|p| p[1] == 0.0 && p[2] == 0.0)
    }

    /// Whether the list changes over time.
    pub fn varies(&self) -> bool {
        self.points
            .windows(2)
            .any(|w| w[0][1] != w[1][1] || w[0][2] != w[1][2])
    }

    /// The largest |heel| and |trim| of the curve [rad] (at its points: it is linear
    /// between them).
    pub fn max_abs(&self) -> (f64, f64) {
        self.points.iter().fold((0.0f64, 0.0f64), |(h, t), p| {
            (h.max(p[1].abs()), t.max(p[2].abs()))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    fn ramp() -> ListCurve {
        ListCurve::new(
            vec![[0.0, 0.0, 0.0], [600.0, 25.0 * DEG, 2.0 * DEG]],
            "list.points",
        )
        .unwrap()
    }

    #[test]
    fn a_ramp_is_linear_between_its_points_and_held_after_the_last() {
        let l = ramp();
        let (h, t) = l.at(300.0);
        assert!((h - 12.5 * DEG).abs() < 1e-12 && (t - 1.0 * DEG).abs() < 1e-12);
        assert_eq!(l.at(5000.0), (25.0 * DEG, 2.0 * DEG));
        assert_eq!(l.at(0.0), (0.0, 0.0));
        assert!(l.varies() && !l.is_level());
    }

    #[test]
    fn times_must_increase_and_the_bad_point_is_named() {
        let e = ListCurve::new(vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], "list.points").unwrap_err();
        assert_eq!(e.path, "list.points[1]");
        let e = ListCurve::new(vec![], "list.points").unwrap_err();
        assert_eq!(e.path, "list.points");
        let e = ListCurve::new(vec![[-1.0, 0.0, 0.0]], "list.points").unwrap_err();
        assert_eq!(e.path, "list.points[0]");
    }
}
