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

/// Force on agent k from agent j (HFV 2000, eq. 2–3):
/// [A e^{(r_kj − d)/B} w + k g(r_kj − d)] n + κ g(r_kj − d) Δv_t t.
/// `n` points from j to k, `d` is the centre distance, `dv` = v_j − v_k.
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
) -> Vec2 {
    let overlap = r_sum - d;
    let mut radial = p.agent_strength * (overlap / p.agent_range).exp() * weight;
    let mut f = Vec2::ZERO;
    if overlap > 0.0 {
        radial += p.body_force * overlap;
        let t = n.perp();
        let dvt = dv.dot(t);
        let cap = mass * dvt.abs() / (2.0 * dt);
        f = t * (p.sliding_friction * overlap * dvt).clamp(-cap, cap);
    }
    f + n * radial
}

/// Desired speed at which the wall repulsion has its nominal strength [m/s] (Weidmann's
/// free walking speed).
pub const WALL_REFERENCE_SPEED: f64 = 1.34;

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
        radial += p.body_force * overlap;
        let t = n.perp();
        let vt = v.dot(t);
        let cap = mass * vt.abs() / dt;
        f = t * (-(p.sliding_friction * overlap * vt)).clamp(-cap, cap);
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
        );
        assert!((f.x - 2000.0).abs() < 1e-9 && f.y == 0.0);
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
        let expect = p.wall_strength * (0.05f64 / 0.08).exp() + 1.2e5 * 0.05;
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
