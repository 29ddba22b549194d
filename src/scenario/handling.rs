//! Ship handling as the crew gives it at every door (CLI `run`, `motion`, `sweep`; API
//! scenarios and sweeps): the ranges of speed and wave heading, checked in one place
//! (`Scenario::deck_motion` calls them too). Knots and degrees, as at the edge; the
//! scenario converts them once.

use crate::error::FieldError;

/// Fastest ship speed accepted [kn] (the seed paper sweeps up to 25 kn).
pub const MAX_SPEED_KN: f64 = 30.0;

/// Ship speed through the water [kn]: 0 to `MAX_SPEED_KN`. The error has no path; the
/// caller puts it `under` the field it checked.
pub fn check_speed_kn(v: f64) -> Result<(), FieldError> {
    if v.is_finite() && (0.0..=MAX_SPEED_KN).contains(&v) {
        Ok(())
    } else {
        Err(FieldError::new(
            "",
            format!("must be between 0 and {MAX_SPEED_KN} kn, got {v}"),
        ))
    }
}

/// Most a wave heading may be off the bow either way [deg]: a full turn. Beyond it an
/// angle is a typing slip (3000 for 300), not a heading.
pub const MAX_HEADING_DEG: f64 = 360.0;

/// Wave heading off the bow [deg] (0 head seas, 90 beam from starboard, 180 following,
/// 270 or −90 beam from port): within ±`MAX_HEADING_DEG`.
pub fn check_heading_deg(h: f64) -> Result<(), FieldError> {
    if h.is_finite() && h.abs() <= MAX_HEADING_DEG {
        Ok(())
    } else {
        Err(FieldError::new(
            "",
            format!(
                "must be an angle between -{MAX_HEADING_DEG} and {MAX_HEADING_DEG} degrees, \
                 got {}",
                crate::error::short(h)
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_edges_of_the_speed_range_are_accepted_and_beyond_refused() {
        assert!(check_speed_kn(0.0).is_ok());
        assert!(check_speed_kn(MAX_SPEED_KN).is_ok());
        for v in [-0.1, MAX_SPEED_KN + 0.1, f64::NAN, f64::INFINITY] {
            assert!(check_speed_kn(v).is_err(), "{v}");
        }
        for h in [-360.0, -90.0, 0.0, 270.0, 360.0] {
            assert!(check_heading_deg(h).is_ok(), "{h}");
        }
        for h in [-360.1, 361.0, 1e308, f64::NAN, f64::NEG_INFINITY] {
            assert!(check_heading_deg(h).is_err(), "{h}");
        }
    }
}
