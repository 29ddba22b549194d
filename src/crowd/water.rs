//! Water on the decks of a flooding ship, as the crowd feels it: how much a depth of
//! still water slows a walker, the depth beyond which nobody walks, and the flooding the
//! list and the water come from (a damage scenario, `scenario::handling`).
//!
//! Speed against depth (still water, walking, adults; `docs/model.md`, "Water on the
//! decks"):
//!
//! - Li, Song, Zhang & Bode 2026 (Acta Polytechnica CTU Proceedings 57, 226; 188 people,
//!   depths 0, 0.35, 0.60 and 0.90 m): from dry to 0.35 m the speed falls by 38.6 % (men)
//!   and 44.8 % (women), 41.7 % on average; deeper, "progressively smaller changes".
//!   "Evacuation under flooded conditions" (Qatar University, 2021; 0.08, 0.43 and 0.90 m:
//!   ankle, knee, waist): the speed falls monotonically with depth.
//! - The curve: linear from 1 dry to 0.583 at 0.35 m (the measured mean), then linear to
//!   0.40 at 0.90 m (ASSUMED: the second fall about half the first, as "progressively
//!   smaller" says; the papers' figures for 0.60 and 0.90 m were not at hand here).
//! - From 0.90 m (waist deep, the deepest either experiment walked in) the area is
//!   closed: nobody walks in it and whoever stands in it is trapped by water.

use crate::flood::{FloodOutcome, WaterArea};

/// Depth from which nobody walks [m] (waist deep; the deepest measured walking).
pub const IMPASSABLE_DEPTH_M: f64 = 0.90;
/// Depth of the measured first fall [m] and the speed factor there (Li et al. 2026).
const KNEE_DEPTH_M: f64 = 0.35;
const KNEE_FACTOR: f64 = 1.0 - 0.417;
/// Speed factor at the impassable depth (assumed, see the module note).
const WAIST_FACTOR: f64 = 0.40;
/// Depth from which a deck counts as flooded in the report [m] (ankle deep: the
/// shallowest depth the Qatar University experiment measured a slower walk in).
pub const FLOODED_DEPTH_M: f64 = 0.08;

/// Walking-speed factor in still water `depth_m` deep (1 dry, 0 from
/// `IMPASSABLE_DEPTH_M`).
pub fn wading_factor(depth_m: f64) -> f64 {
    if depth_m <= 0.0 {
        1.0
    } else if depth_m <= KNEE_DEPTH_M {
        1.0 - (1.0 - KNEE_FACTOR) * depth_m / KNEE_DEPTH_M
    } else if depth_m < IMPASSABLE_DEPTH_M {
        let s = (depth_m - KNEE_DEPTH_M) / (IMPASSABLE_DEPTH_M - KNEE_DEPTH_M);
        KNEE_FACTOR + s * (WAIST_FACTOR - KNEE_FACTOR)
    } else {
        0.0
    }
}

/// One moment of the flooding: heel, trim, sinkage.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FloodPoint {
    pub t_s: f64,
    pub heel_deg: f64,
    pub trim_deg: f64,
    pub sinkage_m: f64,
}

/// The flooding of a damage case, as the crowd and its report need it.
#[derive(Clone, Debug, PartialEq)]
pub struct Flooding {
    /// The breach (an id of the ship file's `subdivision.breaches`).
    pub breach: String,
    /// How long after the breach the alarm sounded [s]: the times here are since it.
    pub alarm_after_s: f64,
    /// The heel the master asks about [rad].
    pub critical_heel_rad: f64,
    /// When the heel first reaches it (interpolated; a capsize passes through every
    /// heel) [s]; `None` if it never does within the flooding computed.
    pub critical_t_s: Option<f64>,
    pub outcome: FloodOutcome,
    /// The damaged GM at the last equilibrium [m] (the slope of GZ there); `None` after a
    /// capsize or a sinking.
    pub gm_m: Option<f64>,
    /// Heel, trim and sinkage over time, at most `MAX_FLOOD_POINTS` points.
    pub history: Vec<FloodPoint>,
    /// The water on each deck (by deck index): the compartments whose floor it is.
    pub water: Vec<Vec<WaterArea>>,
}

/// Most points of the flooding history a report carries.
pub const MAX_FLOOD_POINTS: usize = 400;

impl Flooding {
    /// Whether any deck can take water.
    pub fn wets_decks(&self) -> bool {
        self.water.iter().any(|d| !d.is_empty())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_through_its_anchors() {
        assert_eq!(wading_factor(0.0), 1.0);
        // Li et al. 2026: −38.6 % (men) and −44.8 % (women) at 0.35 m
        let knee = wading_factor(0.35);
        assert!((1.0 - 0.448..=1.0 - 0.386).contains(&knee), "{knee}");
        assert!((knee - 0.583).abs() < 1e-9);
        // monotonic, smaller falls deeper, closed from waist depth
        let mut last = 1.0;
        for k in 1..=90 {
            let f = wading_factor(k as f64 * 0.01);
            assert!(f <= last, "{k}");
            last = f;
        }
        let first_slope = (1.0 - knee) / 0.35;
        let second_slope = (knee - wading_factor(0.8999)) / 0.55;
        assert!(second_slope < 0.5 * first_slope);
        assert_eq!(wading_factor(0.90), 0.0);
        assert_eq!(wading_factor(2.0), 0.0);
    }
}
