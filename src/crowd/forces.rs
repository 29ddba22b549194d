//! The social-force terms of one agent (Helbing & Molnár 1995; Helbing, Farkas & Vicsek
//! 2000), as pure functions of the frozen state of a step. Forces in N.

use crate::crowd::params::SocialForceParams;
use crate::geometry::Vec2;

/// Driving term m (v0 e − v) / τ (Helbing & Molnár 1995, eq. 2).
#[inline]
pub fn driving(p: &SocialForceParams, mass: f64, v0: f64, e: Vec2, v: Vec2) -> Vec2 {
    (e * v0 - v) * (mass / p.tau)
}

/// Weight of a social repulsion from something in direction `to_other` (unit) for an agent
/// heading `e`: 1 inside the field of view, `behind_weight` outside (Helbing & Molnár 1995).
#[inline]
pub fn anisotropy(p: &SocialForceParams, cos_half_fov: f64, e: Vec2, to_other: Vec2) -> f64 {
    if e.dot(to_other) >= cos_half_fov {
        1.0
    } else {
        p.behind_weight
    }
}

/// Force on agent k from agent j (HFV 2000, eq. 2–3), as (avoidance, contact):
/// A e^{min(r_kj − d, 0)/B} w n and k g(r_kj − d) n + κ g(r_kj − d) Δv_t t, with the
/// range B of `agent_range`. `n` points from j to k, `d` is the centre distance,
/// `dv` = v_j − v_k.
/// The friction is capped so that one step cannot reverse the tangential relative
/// velocity (explicit Euler would otherwise go unstable at deep overlaps).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn agent_pair(
    p: &SocialForceParams,
    mass: f64,
    dt: f64,
    r_sum: f64,
    d: f64,
    n: Vec2,
    dv: Vec2,
    weight: f64,
    range: f64,
) -> (Vec2, Vec2) {
    let overlap = r_sum - d;
    // The avoidance stops growing once bodies touch (deeper contact is the body force's):
    // growing on as e^{overlap/B}, it would push a packed crowd backwards (the social
    // force model's backward motion at high density; Chraibi, Seyfried & Schadschneider
    // 2010).
    let social = p.agent_strength * (overlap.min(0.0) / range).exp() * weight;
    let mut radial = 0.0;
    let mut f = Vec2::ZERO;
    if overlap > 0.0 {
        // Bodies yield softly by `body_yield`, then as HFV's (the wall stiffness).
        radial = p.body_force * overlap.min(p.body_yield)
            + p.wall_body_force * (overlap - p.body_yield).max(0.0);
        let t = n.perp();
        let dvt = dv.dot(t);
        let cap = mass * dvt.abs() / (2.0 * dt);
        f = t * (p.sliding_friction * overlap * dvt).clamp(-cap, cap);
    }
    (n * social, f + n * radial)
}

/// Avoidance brakes, it does not push back: the part of the summed avoidance `social`
/// against the desired direction `e` is held to the drive m v0/τ, so that a crowd packed
/// ahead stops a walker instead of driving it backwards (the social force model's
/// backward motion at high density; Chraibi, Seyfried & Schadschneider 2010). With
/// `side_avoidance_limit` κ and the way ahead free, the part across `e` is held to κ × the
/// drive as well (it steers, it does not hold still). Contact forces are not limited.
#[inline]
pub fn limit_avoidance(
    p: &SocialForceParams,
    mass: f64,
    v0: f64,
    e: Vec2,
    social: Vec2,
    free_ahead: bool,
) -> Vec2 {
    let back = social.dot(e);
    let max = mass * v0 / p.tau;
    let social = if back < -max {
        social + e * (-max - back)
    } else {
        social
    };
    match p.side_avoidance_limit {
        Some(k) if free_ahead => {
            let along = social.dot(e);
            let side = social - e * along;
            let (norm, limit) = (side.norm(), k * max);
            if norm > limit {
                e * along + side * (limit / norm)
            } else {
                social
            }
        }
        _ => social,
    }
}

/// Range B of the avoidance felt by a walker at `speed` with desired speed `v0`: from
/// `agent_range_standing` at a standstill to `agent_range` at the desired speed. The
/// faster one walks, the further ahead one keeps others: the space a pedestrian needs grows
/// linearly with speed (Seyfried et al. 2005, d = 0.36 m + 1.06 s · v; Johansson, Helbing &
/// Shukla 2007 make the repulsion depend on the step v Δt).
#[inline]
pub fn agent_range(p: &SocialForceParams, speed: f64, v0: f64) -> f64 {
    let s = if v0 > 1e-9 {
        (speed / v0).min(1.0)
    } else {
        0.0
    };
    p.agent_range_standing + (p.agent_range - p.agent_range_standing) * s
}

/// Desired speed at which the wall and agent repulsions have their nominal strength
/// [m/s] (Weidmann's free walking speed).
pub const WALL_REFERENCE_SPEED: f64 = 1.34;

/// Scale of the social repulsions felt by a walker of desired speed `v0` (times the gait
/// factor): v0 / 1.34 m/s, so that avoidance keeps the same proportion to each walker's
/// own drive m v0 / τ. A slow walker then stops where a brisk one would, instead of being
/// pushed back by the crowd ahead.
#[inline]
pub fn social_scale(v0: f64) -> f64 {
    v0 / WALL_REFERENCE_SPEED
}

/// Force on an agent of radius `r` from a wall whose nearest point is at distance `d` in
/// direction −n (HFV 2000, eq. 4): [s A_W e^{(r − d)/B_W} + k g(r − d)] n − κ g(r − d)(v·t) t.
/// The social part is scaled by `s` = v0 / 1.34 m/s, so that it keeps the same proportion
/// to each walker's own drive m v0/τ: a slow walker keeps as far off walls as a brisk one
/// and, like them, still fits through a door a little wider than the body. The contact
/// terms are HFV's, unscaled.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn wall(
    p: &SocialForceParams,
    mass: f64,
    dt: f64,
    r: f64,
    d: f64,
    n: Vec2,
    v: Vec2,
    s: f64,
) -> Vec2 {
    let overlap = r - d;
    let mut radial = s * p.wall_strength * (overlap / p.wall_range).exp();
    let mut f = Vec2::ZERO;
    if overlap > 0.0 {
        radial += p.wall_body_force * overlap;
        let t = n.perp();
        let vt = v.dot(t);
        let cap = mass * vt.abs() / dt;
        f = t * (-(p.wall_sliding_friction * overlap * vt)).clamp(-cap, cap);
    }
    f + n * radial
}

/// Sidestep to the right of an oncoming person (Helbing & Molnár 1995 explain lane
/// formation by a slight asymmetry of evasion; "keep right" as in Moussaïd et al. 2009's
/// data): a push of `evasion` × the social repulsion, at right angles to the heading `e`,
/// while j is ahead and heading the other way (its desired direction `ej` more than 120°
/// from `e`). It breaks the head-on deadlocks of the symmetric model and leaves people
/// queueing the same way alone.
#[inline]
pub fn evasion(p: &SocialForceParams, r_sum: f64, d: f64, n: Vec2, e: Vec2, ej: Vec2) -> Vec2 {
    let ahead = -n.dot(e);
    if p.evasion <= 0.0 || ahead <= 0.0 || e.dot(ej) > -0.5 {
        return Vec2::ZERO;
    }
    let right = Vec2::new(e.y, -e.x);
    right * (p.evasion * p.agent_strength * ((r_sum - d) / p.agent_range).exp() * ahead)
}

/// Attraction towards a point (the seed's F_ki: handrails, companions): a pull of
/// `attraction_strength` that fades linearly to zero within `attraction_range` of it, so
/// the agent settles there instead of overshooting.
#[inline]
pub fn attraction(p: &SocialForceParams, from: Vec2, to: Vec2) -> Vec2 {
    let d = to - from;
    let dist = d.norm();
    if dist < 1e-9 {
        return Vec2::ZERO;
    }
    d * (p.attraction_strength * (dist / p.attraction_range).min(1.0) / dist)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sideways_avoidance_is_bounded_only_with_the_way_ahead_free() {
        let e = Vec2::new(1.0, 0.0);
        // 80 kg at 1 m/s, τ 0.5 s: a drive of 160 N; 300 N from the side, 50 N from ahead.
        let social = Vec2::new(-50.0, 300.0);
        let unbounded = SocialForceParams {
            side_avoidance_limit: None,
            ..SocialForceParams::default()
        };
        assert_eq!(
            limit_avoidance(&unbounded, 80.0, 1.0, e, social, true),
            social
        );
        let p = SocialForceParams {
            side_avoidance_limit: Some(0.3),
            ..unbounded
        };
        let free = limit_avoidance(&p, 80.0, 1.0, e, social, true);
        assert!(
            (free.x + 50.0).abs() < 1e-9 && (free.y - 48.0).abs() < 1e-9,
            "{free:?}"
        );
        assert_eq!(limit_avoidance(&p, 80.0, 1.0, e, social, false), social);
        // The backward part is held to the drive either way.
        let back = limit_avoidance(&p, 80.0, 1.0, e, Vec2::new(-400.0, 0.0), false);
        assert!((back.x + 160.0).abs() < 1e-9 && back.y == 0.0);
    }

    #[test]
    fn repulsion_at_contact_equals_a() {
        let p = SocialForceParams::default();
        let f = agent_pair(
            &p,
            80.0,
            0.01,
            0.6,
            0.6,
            Vec2::new(1.0, 0.0),
            Vec2::ZERO,
            1.0,
            p.agent_range,
        );
        let f = f.0 + f.1;
        assert!((f.x - p.agent_strength).abs() < 1e-9 && f.y == 0.0);
    }

    #[test]
    fn body_force_grows_with_overlap() {
        let p = SocialForceParams::default();
        let f = wall(
            &p,
            80.0,
            0.01,
            0.3,
            0.25,
            Vec2::new(0.0, 1.0),
            Vec2::ZERO,
            1.0,
        );
        let expect = p.wall_strength * (0.05 / p.wall_range).exp() + p.wall_body_force * 0.05;
        assert!((f.y - expect).abs() < 1e-9);
    }

    #[test]
    fn attraction_points_at_target_and_fades() {
        let p = SocialForceParams::default();
        let far = attraction(&p, Vec2::ZERO, Vec2::new(3.0, 4.0));
        assert!((far.norm() - p.attraction_strength).abs() < 1e-9);
        assert!(far.x > 0.0 && far.y > 0.0);
        let near = attraction(&p, Vec2::ZERO, Vec2::new(0.1, 0.0));
        assert!(near.norm() < far.norm());
    }
}
