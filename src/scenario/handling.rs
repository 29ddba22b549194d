//! Ship handling as the crew gives it at every door (CLI `run`, `motion`, `sweep`; API
//! scenarios and sweeps): the ranges of speed and wave heading, checked in one place
//! (`Scenario::deck_motion` calls them too). Knots and degrees, as at the edge; the
//! scenario converts them once.

use crate::crowd::list::{ListCurve, MAX_LIST_POINTS};
use crate::crowd::water::{FloodPoint, Flooding, MAX_FLOOD_POINTS};
use crate::error::FieldError;
use crate::flood::{FloodCase, FloodHistory, FloodOutcome, FloodSettings, WaterArea, simulate};
use crate::ship::layout::Ship;

use super::document::{DamageInput, ListInput};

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

/// Steepest static heel accepted [deg]: what the API has always promised. A list that
/// grows may go on to `MAX_LIST_HEEL_DEG`, where people are isolated.
pub const MAX_HEEL_DEG: f64 = 30.0;
pub use crate::crowd::world::{MAX_LIST_HEEL_DEG, MAX_TRIM_DEG};

/// `v` [deg] within ±`lim`, or the error (no path: the caller puts it `under` the field).
pub fn check_angle_deg(v: f64, lim: f64) -> Result<(), FieldError> {
    if v.is_finite() && v.abs() <= lim {
        Ok(())
    } else {
        Err(FieldError::new(
            "",
            format!(
                "must be between -{lim} and {lim} degrees, got {}",
                crate::error::short(v)
            ),
        ))
    }
}

/// Fastest heel rate a list may grow at [deg/min]: 1° a second, a capsize in under a
/// minute, beyond which an evacuation is not the question.
pub const MAX_HEEL_RATE_DEG_MIN: f64 = 60.0;

/// A heel rate above 0 and at most `MAX_HEEL_RATE_DEG_MIN` [deg/min].
pub fn check_heel_rate(rate: f64) -> Result<(), FieldError> {
    if rate.is_finite() && rate > 0.0 && rate <= MAX_HEEL_RATE_DEG_MIN {
        return Ok(());
    }
    Err(FieldError::new(
        "",
        format!(
            "must be above 0 and at most {MAX_HEEL_RATE_DEG_MIN} °/min, got {}",
            crate::error::short(rate)
        ),
    ))
}

/// The list over time [rad] from the scenario's `heel_deg` / `trim_deg` or its `list`
/// (never both); errors name the field (`list.points[2]`).
pub fn list_curve(
    heel_deg: f64,
    trim_deg: f64,
    list: Option<&ListInput>,
) -> Result<ListCurve, FieldError> {
    check_angle_deg(heel_deg, MAX_HEEL_DEG).map_err(|e| e.under("heel_deg"))?;
    check_angle_deg(trim_deg, MAX_TRIM_DEG).map_err(|e| e.under("trim_deg"))?;
    let Some(list) = list else {
        return Ok(ListCurve::constant(
            heel_deg.to_radians(),
            trim_deg.to_radians(),
        ));
    };
    if heel_deg != 0.0 || trim_deg != 0.0 {
        return Err(FieldError::new(
            "list",
            "give heel_deg and trim_deg (a constant list) or list, not both",
        ));
    }
    let points = match (
        &list.points,
        list.initial_heel_deg,
        list.heel_rate_deg_per_min,
        list.final_heel_deg,
    ) {
        (Some(p), None, None, None) => p.clone(),
        (None, Some(h0), Some(rate), Some(h1)) => {
            check_angle_deg(h0, MAX_LIST_HEEL_DEG).map_err(|e| e.under("list.initial_heel_deg"))?;
            check_angle_deg(h1, MAX_LIST_HEEL_DEG).map_err(|e| e.under("list.final_heel_deg"))?;
            check_heel_rate(rate).map_err(|e| e.under("list.heel_rate_deg_per_min"))?;
            let t1 = (h1 - h0).abs() / rate * 60.0;
            if t1 > 0.0 {
                vec![[0.0, h0, 0.0], [t1, h1, 0.0]]
            } else {
                vec![[0.0, h0, 0.0]]
            }
        }
        _ => {
            return Err(FieldError::new(
                "list",
                "give points ([[t_s, heel_deg, trim_deg], …]) or initial_heel_deg, \
                 heel_rate_deg_per_min and final_heel_deg",
            ));
        }
    };
    for (k, p) in points.iter().enumerate() {
        check_angle_deg(p[1], MAX_LIST_HEEL_DEG)
            .and(check_angle_deg(p[2], MAX_TRIM_DEG))
            .map_err(|e| e.under(&format!("list.points[{k}]")))?;
    }
    ListCurve::new(
        points
            .iter()
            .map(|p| [p[0], p[1].to_radians(), p[2].to_radians()])
            .collect(),
        "list.points",
    )
}

/// Least damaged GM the roll is computed at [m]: a stable equilibrium has GM > 0; at a
/// loll the slope of GZ can be tiny, and the roll period would run to minutes.
pub const MIN_DAMAGED_GM_M: f64 = 0.05;

/// A damage case's flooding and the list over time [rad] it gives: the ship file's
/// subdivision flooded through the breach for `t_end_s` (`flood::simulate`), its heel
/// and trim at every step, held after the last, and the water on each deck tied to a
/// compartment. Past the crowd's limit (a capsize) the heel is held at 45°.
pub fn damage_flooding(
    ship: &Ship,
    d: &DamageInput,
    t_end_s: f64,
) -> Result<(ListCurve, Flooding), FieldError> {
    let c = d.critical_heel_deg;
    if !(c.is_finite() && c > 0.0 && c <= MAX_LIST_HEEL_DEG) {
        return Err(FieldError::new(
            "damage.critical_heel_deg",
            format!("must be above 0 and at most {MAX_LIST_HEEL_DEG}°, got {c}"),
        ));
    }
    let (case, history) = flood_history(ship, d, t_end_s)?;
    let s = &history.samples;
    // at most MAX_LIST_POINTS points, the last always kept
    let thin = |max: usize| {
        let every = s.len().div_ceil(max - 1).max(1);
        s.iter()
            .step_by(every)
            .chain(s.last().filter(|_| (s.len() - 1) % every != 0))
    };
    let limit = MAX_LIST_HEEL_DEG.to_radians();
    let mut points: Vec<[f64; 3]> = thin(MAX_LIST_POINTS)
        .map(|p| [p.t_s, p.heel_rad.clamp(-limit, limit), p.trim_rad])
        .collect();
    if points.is_empty() {
        points.push([0.0, 0.0, 0.0]);
    }
    let intact = s.first().map_or(0.0, |p| p.draught_m);
    let sub = ship.subdivision.as_ref().expect("flooded, so subdivided");
    let mut water = vec![Vec::new(); ship.decks.len()];
    for (k, comp) in sub.compartments.iter().enumerate() {
        if let Some(deck) = comp.deck.as_ref().and_then(|id| ship.deck_index(id)) {
            water[deck].push(WaterArea::of(&case, &history, k));
        }
    }
    // the damaged GM at the last equilibrium (none after a capsize or sinking)
    let gm_m = match history.outcome {
        FloodOutcome::Settled | FloodOutcome::TimeLimit => s
            .last()
            .and_then(|last| crate::analysis::damage::stability(&case, &history, last))
            .map(|st| st.gm_at_equilibrium_m),
        _ => None,
    };
    let flooding = Flooding {
        breach: d.breach.clone(),
        alarm_after_s: d.alarm_after_s,
        gm_m,
        critical_heel_rad: c.to_radians(),
        critical_t_s: crate::analysis::damage::critical_time(&history, c),
        outcome: history.outcome,
        history: thin(MAX_FLOOD_POINTS)
            .map(|p| FloodPoint {
                t_s: p.t_s,
                heel_deg: p.heel_rad.to_degrees(),
                trim_deg: p.trim_rad.to_degrees(),
                sinkage_m: p.draught_m - intact,
            })
            .collect(),
        water,
    };
    Ok((ListCurve::new(points, "damage")?, flooding))
}

/// A head across an opening below which a damage scenario's flooding counts it equalised
/// [m]. A millimetre moves no water anyone on deck could feel, and near equal levels the
/// √(Δh) law is infinitely stiff: at `shipevac flood`'s 1 µm the built-in bow collision's
/// deck-1 spaces, joined by 4 m² of fire doors, take 8,000 steps (8 s) to settle, at 1 mm
/// 0.09 s, with the same heel, trim and sinkage to the printed digits.
pub const DAMAGE_EQUALISED_HEAD_M: f64 = 1e-3;

/// Latest alarm after the breach a damage scenario may ask about [s] (the flooding is
/// computed that much longer).
pub const MAX_ALARM_AFTER_S: f64 = 3600.0;

/// The flooding settings of a damage scenario whose time limit is `t_end_s`.
pub fn damage_flood_settings(t_end_s: f64) -> FloodSettings {
    FloodSettings {
        t_end_s,
        equalised_head_m: DAMAGE_EQUALISED_HEAD_M,
        ..FloodSettings::default()
    }
}

/// The flooding of a damage case for `t_end_s`; errors name `damage.breach`.
pub fn flood_history(
    ship: &Ship,
    d: &DamageInput,
    t_end_s: f64,
) -> Result<(FloodCase, FloodHistory), FieldError> {
    let sub = ship.subdivision.as_ref().ok_or_else(|| {
        FieldError::new(
            "damage.breach",
            "the ship has no subdivision to flood (docs/ship-format.md, \"Subdivision\")",
        )
    })?;
    let case = sub
        .flood_case(Some(&d.breach))
        .map_err(|e| FieldError::new("damage.breach", e))?;
    let delay = d.alarm_after_s;
    if !(delay.is_finite() && (0.0..=MAX_ALARM_AFTER_S).contains(&delay)) {
        return Err(FieldError::new(
            "damage.alarm_after_s",
            format!("must be at least 0 and at most {MAX_ALARM_AFTER_S} s, got {delay}"),
        ));
    }
    let settings = damage_flood_settings(t_end_s + delay);
    let history = simulate(&case, &settings)
        .map_err(|e| FieldError::new("damage", e.to_string()))?
        .since(delay);
    if let FloodOutcome::Capsize { t_s, .. } | FloodOutcome::Sinking { t_s } = history.outcome
        && t_s <= 0.0
    {
        return Err(FieldError::new(
            "damage.alarm_after_s",
            format!(
                "she is lost {:.0} s after the breach, before the alarm at {delay} s",
                t_s + delay
            ),
        ));
    }
    Ok((case, history))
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
