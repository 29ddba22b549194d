//! The forces on one person from everyone near them (HFV 2000, eq. 2–3, and the
//! queueing, squeezing, giving way and evasion of `sim`).
//!
//! Where the cells around a person are crowded the terms (`forces::agent_pair`,
//! `anisotropy`, `evasion`) run lane-wise over `wide::f32x4`: four neighbours per
//! instruction at the x86-64 baseline (SSE2), with no branch per neighbour (a cut-off or
//! a field of view is a mask), and `exp` a polynomial in the lanes instead of a libm call
//! per pair. Offsets from the person are taken in double precision and then rounded, so
//! single precision keeps them to 1e-7 m. Elsewhere the terms run one neighbour at a
//! time in double precision, where the lanes' set-up would cost more than it saves. The
//! sums over lanes run in a fixed order, so a seed gives the same bits on any number of
//! threads. They are not the scalar loop's bits; `tests` checks that the forces agree.

use wide::bytemuck::cast;
use wide::{f32x4, i32x4};

use crate::crowd::forces;
use crate::crowd::neighbours::{Neighbour, NeighbourGrid};
use crate::crowd::params::SocialForceParams;
use crate::geometry::Vec2;

/// Within this gap between bodies people heading opposite ways squeeze past each other
/// and sidestep [m].
const FACING_GAP: f64 = 0.5;
/// Frustration above which two people in each other's way settle who goes first [-].
const GIVE_WAY_FRUSTRATION: f64 = 0.3;
/// How much narrower two stuck people passing each other become [-] (shoulders turned:
/// a body 0.5 m wide is ≈ 0.25–0.3 m deep).
const SQUEEZE: f64 = 0.5;
/// Someone this close ahead (beyond touching) makes slow progress count as queueing [m].
const QUEUE_GAP: f64 = 0.4;
/// "Ahead" for `QUEUE_GAP`: within ≈ 45° of one's heading (cos) [-].
const AHEAD_COS: f64 = 0.7;

/// Whether a neighbour at centre distance `dist` (`r_sum` the two radii; `n_e` = n · my
/// heading, n pointing from them to me) stands close ahead: I queue behind them.
#[inline]
pub(super) fn close_ahead(dist: f64, r_sum: f64, n_e: f64) -> bool {
    dist < r_sum + QUEUE_GAP && -n_e > AHEAD_COS
}

/// What the pair forces read of the neighbours, one array per quantity in the order of
/// the step's neighbour array, with three far, still entries after the last so that
/// four lanes can be read from any place.
#[derive(Default)]
pub(super) struct Lanes {
    /// Positions stay double: a deck's coordinates reach a few hundred metres, where
    /// single precision resolves only 1.5e-5 m, enough to move HFV's sliding friction
    /// (κ = 2.4e5 kg/(m s)) by newtons. Differences from the person are small, and
    /// single precision keeps them to 1e-7 m.
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f32>,
    vy: Vec<f32>,
    hx: Vec<f32>,
    hy: Vec<f32>,
    radius: Vec<f32>,
    frustration: Vec<f32>,
    /// 1 walking, 0 still waiting for the alarm.
    walking: Vec<f32>,
}

impl Lanes {
    /// Lay out `near` (the step's neighbours, in the array's order), each quantity in one
    /// pass, then three entries after the last, masked off by every run's end: far, but
    /// finite, since masked lanes are still computed and must not make NaN.
    pub(super) fn lay_out(&mut self, near: &[Neighbour]) {
        fn fill<T: Copy>(v: &mut Vec<T>, near: &[Neighbour], of: impl Fn(&Neighbour) -> T, pad: T) {
            v.clear();
            v.extend(near.iter().map(of));
            v.extend([pad; 3]);
        }
        fill(&mut self.x, near, |n| n.pos.x, 1e6);
        fill(&mut self.y, near, |n| n.pos.y, 1e6);
        fill(&mut self.vx, near, |n| n.vel.x as f32, 0.0);
        fill(&mut self.vy, near, |n| n.vel.y as f32, 0.0);
        fill(&mut self.hx, near, |n| n.heading.x as f32, 0.0);
        fill(&mut self.hy, near, |n| n.heading.y as f32, 0.0);
        fill(&mut self.radius, near, |n| n.radius as f32, 0.0);
        fill(&mut self.frustration, near, |n| n.frustration as f32, 0.0);
        fill(
            &mut self.walking,
            near,
            |n| f32::from(u8::from(n.walking)),
            0.0,
        );
    }
}

/// The person the forces act on.
pub(super) struct Me {
    pub pos: Vec2,
    pub vel: Vec2,
    /// Desired direction (unit).
    pub heading: Vec2,
    pub radius: f64,
    pub frustration: f64,
    /// Range B of their avoidance (`forces::agent_range`) [m].
    pub range: f64,
    /// Scale of the social repulsions (`forces::social_scale`).
    pub scale: f64,
    /// No wall comes closer than this: a neighbour nearer cannot be behind one [m].
    pub clearance: f64,
    /// Their own place in the neighbour array (not a neighbour of themselves).
    pub slot: u32,
}

/// The simulation's constants the pair terms read.
pub(super) struct Rules<'a> {
    pub params: &'a SocialForceParams,
    pub cos_half_fov: f64,
    pub mass: f64,
    pub dt: f64,
}

/// What one person feels of their neighbours.
#[derive(Debug, Default, PartialEq)]
pub(super) struct Felt {
    /// Summed avoidance (before `forces::limit_avoidance`) [N].
    pub avoidance: Vec2,
    /// Body contact, friction and evasion [N].
    pub contact: Vec2,
    /// Someone within a step straight ahead: slow progress is queueing.
    pub blocked: bool,
    /// Squeezing past someone coming the other way.
    pub oncoming: bool,
}

/// Four lanes of `o − v` from `k`, the difference taken in double precision.
#[inline]
fn from(o: f64, v: &[f64], k: usize) -> f32x4 {
    let v: &[f64; 4] = v[k..k + 4]
        .try_into()
        .expect("the lanes are padded by three");
    f32x4::new(v.map(|v| (o - v) as f32))
}

/// Four lanes of `v` from `k`.
#[inline]
fn at(v: &[f32], k: usize) -> f32x4 {
    f32x4::new(v[k..k + 4].try_into().expect("padded by three"))
}

/// log2(e), and ln 2 in two parts with the first's low bits zero, so that k · `LN2_HI`
/// is exact (Cody & Waite 1980; the single-precision split of Cephes' expf).
const LOG2_E: f32 = std::f32::consts::LOG2_E;
const LN2_HI: f32 = 0.693_359_4;
const LN2_LO: f32 = -2.121_944_4e-4;
/// 1.5 · 2^23: added and subtracted, it rounds to the nearest integer.
const ROUND: f32 = 12_582_912.0;

/// e^x lane-wise, held to |x| ≤ 80 (the force terms stay within ±15): x = k ln 2 + r
/// with |r| ≤ ln 2 / 2, e^r by its Taylor series to r^7 (remainder below 6e-9, a tenth
/// of single precision's unit), 2^k written into the exponent bits (Cody & Waite 1980,
/// "Software Manual for the Elementary Functions", ch. 6). The series is summed by
/// Estrin's scheme (Knuth, TAOCP vol. 2, §4.6.4): pairs of terms, then pairs of pairs,
/// so its chain of dependent operations is six deep, not Horner's fourteen (the pair
/// loop waits on that chain). `f32x4::exp` is the same with the handling of infinities,
/// NaN and subnormals the force terms never need.
#[inline]
fn exp(x: f32x4) -> f32x4 {
    let x = x.max(f32x4::splat(-80.0)).min(f32x4::splat(80.0));
    let k = (x * f32x4::splat(LOG2_E) + f32x4::splat(ROUND)) - f32x4::splat(ROUND);
    let r = (x - k * f32x4::splat(LN2_HI)) - k * f32x4::splat(LN2_LO);
    let c = f32x4::splat;
    let r2 = r * r;
    let low = (c(1.0) + r) + r2 * (c(0.5) + r * c(1.0 / 6.0));
    let high = (c(1.0 / 24.0) + r * c(1.0 / 120.0)) + r2 * (c(1.0 / 720.0) + r * c(1.0 / 5040.0));
    let e_r = low + (r2 * r2) * high;
    // k + 127 + 2^23 holds k + 127 in its low mantissa bits; shifted up 23 bits they
    // are the exponent of 2^k.
    let biased: i32x4 = cast(k + f32x4::splat(127.0 + 8_388_608.0));
    e_r * cast::<i32x4, f32x4>(biased << 23)
}

/// The set lanes of `mask`, lowest first.
fn lanes_of(mask: f32x4) -> impl Iterator<Item = usize> {
    let mut bits = mask.to_bitmask();
    std::iter::from_fn(move || {
        (bits != 0).then(|| {
            let b = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            b
        })
    })
}

/// A mask with lane `b` cleared.
fn without(mask: f32x4, b: usize) -> f32x4 {
    let mut keep = [f32::from_bits(u32::MAX); 4];
    keep[b] = 0.0;
    mask & f32x4::new(keep)
}

/// Below this many people in the 3×3 cells around a person, the pair terms are summed
/// one neighbour at a time: the lanes' set-up (their layout, the masks of part-filled
/// lanes) costs more than it saves where a corridor holds a few people (on the built-in ship a
/// replication ran 6–14 % slower in lanes), and pays in a crowd (the IMO-9 room's ≈ 30
/// candidates a person: 45 % faster).
const LANES_FROM: usize = 16;

/// The forces on `me` from the neighbours in the `runs` of `grid`'s step array: in lanes
/// where the cells around `me` are crowded, one by one where they are not.
/// `hidden(k)` says whether neighbour k is behind a wall; it is asked only of neighbours
/// within the cut-off at least `me.clearance` away. `give_way(k, n)` is called, in the
/// array's order, for each walker both frustrated and in each other's way (whether `me`
/// steps back is the caller's, who knows the route costs); `n` points from them to `me`.
pub(super) fn felt(
    rules: &Rules,
    me: &Me,
    grid: &NeighbourGrid,
    runs: &[(u32, u32)],
    hidden: impl FnMut(usize) -> bool,
    give_way: impl FnMut(usize, Vec2),
) -> Felt {
    let candidates: u32 = runs.iter().map(|r| r.1 - r.0).sum();
    if (candidates as usize) < LANES_FROM {
        one_by_one(rules, me, grid.near(), runs, hidden, give_way)
    } else {
        in_lanes(rules, me, &grid.lanes(), runs, hidden, give_way)
    }
}

/// `felt` one neighbour at a time, in double precision, with the terms of `forces`.
fn one_by_one(
    rules: &Rules,
    me: &Me,
    near: &[Neighbour],
    runs: &[(u32, u32)],
    mut hidden: impl FnMut(usize) -> bool,
    mut give_way: impl FnMut(usize, Vec2),
) -> Felt {
    let p = rules.params;
    let cutoff2 = p.agent_cutoff * p.agent_cutoff;
    let e = me.heading;
    let mut felt = Felt::default();
    for &(start, end) in runs {
        for (k, nb) in (start as usize..).zip(&near[start as usize..end as usize]) {
            let dp = me.pos - nb.pos;
            let dist2 = dp.norm2();
            if k == me.slot as usize || dist2 > cutoff2 {
                continue;
            }
            let dist = dist2.sqrt().max(1e-6);
            let mut r_sum = me.radius + nb.radius;
            let close = dist < r_sum + FACING_GAP;
            // Nobody feels or dodges a person on the other side of a wall.
            if dist >= me.clearance && hidden(k) {
                continue;
            }
            // Coincident centres: pushed apart along a fixed, deterministic direction.
            let n = if dist2 > 1e-12 {
                dp * (1.0 / dist)
            } else {
                Vec2::new(1.0, 0.0)
            };
            let weight = forces::anisotropy(p, rules.cos_half_fov, e, -n) * me.scale;
            felt.blocked |= close_ahead(dist, r_sum, n.dot(e));
            let mut vj = Vec2::ZERO;
            if nb.walking {
                vj = nb.vel;
                let ej = nb.heading;
                if close && e.dot(ej) < -0.5 {
                    // Two stuck people heading opposite ways turn their shoulders and
                    // squeeze past each other (bodies 0.5 m wide are ~0.3 m deep).
                    r_sum *= 1.0 - SQUEEZE * me.frustration.min(nb.frustration);
                    felt.oncoming |= n.dot(e) < 0.0;
                }
                if me.frustration > GIVE_WAY_FRUSTRATION
                    && nb.frustration > GIVE_WAY_FRUSTRATION
                    && dist < r_sum + QUEUE_GAP
                    && -n.dot(e) > 0.3
                    && n.dot(ej) > 0.3
                {
                    give_way(k, n);
                }
                felt.contact += forces::evasion(p, r_sum, dist, n, e, ej);
            }
            let (avoid, contact) = forces::agent_pair(
                p,
                rules.mass,
                rules.dt,
                r_sum,
                dist,
                n,
                vj - me.vel,
                weight,
                me.range,
            );
            felt.avoidance += avoid;
            felt.contact += contact;
        }
    }
    felt
}

/// `felt` four neighbours at a time, in the order of the array: the cut-off, the field of
/// view, contact, squeezing and evasion are masks over the four.
fn in_lanes(
    rules: &Rules,
    me: &Me,
    lanes: &Lanes,
    runs: &[(u32, u32)],
    mut hidden: impl FnMut(usize) -> bool,
    mut give_way: impl FnMut(usize, Vec2),
) -> Felt {
    let p = rules.params;
    let s = |v: f64| f32x4::splat(v as f32);
    let lane = f32x4::new([0.0, 1.0, 2.0, 3.0]);
    let cutoff2 = s(p.agent_cutoff * p.agent_cutoff);
    let clearance2 = (me.clearance * me.clearance) as f32;
    let (zero, one) = (f32x4::ZERO, f32x4::ONE);
    let (vix, viy) = (s(me.vel.x), s(me.vel.y));
    let (ex, ey) = (s(me.heading.x), s(me.heading.y));
    let (ri, fi) = (s(me.radius), s(me.frustration));
    let cos_half_fov = s(rules.cos_half_fov);
    let behind = s(p.behind_weight);
    let scale = s(me.scale);
    let strength = s(p.agent_strength);
    let range = s(me.range);
    let evasion = s(p.evasion * p.agent_strength);
    let evasion_range = s(p.agent_range);
    let (body, yield_, stiff) = (s(p.body_force), s(p.body_yield), s(p.wall_body_force));
    let friction = s(p.sliding_friction);
    let cap_per_dvt = s(rules.mass / (2.0 * rules.dt));
    let frustrated = me.frustration > GIVE_WAY_FRUSTRATION;
    let (mut ax, mut ay) = (zero, zero);
    let (mut cx, mut cy) = (zero, zero);
    let mut dodge = zero;
    let (mut blocked, mut oncoming) = (zero, zero);
    for &(start, end) in runs {
        for k in (start as usize..end as usize).step_by(4) {
            // Who of these four is within the cut-off (and not `me`).
            let dx = from(me.pos.x, &lanes.x, k);
            let dy = from(me.pos.y, &lanes.y, k);
            let d2 = dx * dx + dy * dy;
            let mut inside = lane.simd_lt(f32x4::splat((end as usize - k) as f32));
            inside &= d2.simd_le(cutoff2);
            if let Some(own) = (me.slot as usize).checked_sub(k).filter(|&b| b < 4) {
                inside = without(inside, own);
            }
            if !inside.any() {
                continue;
            }
            // Nobody feels or dodges a person on the other side of a wall.
            for b in lanes_of(inside & d2.simd_ge(f32x4::splat(clearance2))) {
                if hidden(k + b) {
                    inside = without(inside, b);
                }
            }
            let dist = d2.sqrt().max(s(1e-6));
            // Coincident centres: pushed apart along a fixed, deterministic direction.
            let coincident = d2.simd_le(s(1e-12));
            let inv = one / dist;
            let nx = coincident.select(one, dx * inv);
            let ny = coincident.select(zero, dy * inv);
            // n · e: how far behind me (positive) or ahead (negative) they are.
            let n_e = nx * ex + ny * ey;
            let weight = (-n_e).simd_ge(cos_half_fov).select(one, behind) * scale;
            let r_sum0 = ri + at(&lanes.radius, k);
            blocked |= inside & dist.simd_lt(r_sum0 + s(QUEUE_GAP)) & (-n_e).simd_gt(s(AHEAD_COS));
            let moving = at(&lanes.walking, k).simd_gt(s(0.5));
            let walking = inside & moving;
            let (hx, hy) = (at(&lanes.hx, k), at(&lanes.hy, k));
            let e_ej = ex * hx + ey * hy;
            let fj = at(&lanes.frustration, k);
            // Two stuck people heading opposite ways turn their shoulders and squeeze past
            // each other (bodies 0.5 m wide are ~0.3 m deep).
            let squeeze = walking & dist.simd_lt(r_sum0 + s(FACING_GAP)) & e_ej.simd_lt(s(-0.5));
            let r_sum = squeeze.select(r_sum0 * (one - s(SQUEEZE) * fi.min(fj)), r_sum0);
            oncoming |= squeeze & n_e.simd_lt(zero);
            if frustrated {
                let n_ej = nx * hx + ny * hy;
                let in_way = walking
                    & fj.simd_gt(s(GIVE_WAY_FRUSTRATION))
                    & dist.simd_lt(r_sum + s(QUEUE_GAP))
                    & (-n_e).simd_gt(s(0.3))
                    & n_ej.simd_gt(s(0.3));
                let (nxa, nya) = (nx.to_array(), ny.to_array());
                for b in lanes_of(in_way) {
                    let n = Vec2::new(f64::from(nxa[b]), f64::from(nya[b]));
                    give_way(k + b, n);
                }
            }
            // Sidestep to the right of someone ahead coming the other way (`forces::evasion`).
            let ahead = -n_e;
            let evading = walking & ahead.simd_gt(zero) & e_ej.simd_le(s(-0.5));
            if p.evasion > 0.0 && evading.any() {
                let push = evasion * exp((r_sum - dist) / evasion_range) * ahead;
                dodge += evading.select(push, zero);
            }
            // Avoidance and body contact (`forces::agent_pair`).
            let overlap = r_sum - dist;
            let social = inside.select(strength * exp(overlap.min(zero) / range) * weight, zero);
            ax += social * nx;
            ay += social * ny;
            let touching = inside & overlap.simd_gt(zero);
            if touching.any() {
                let radial = body * overlap.min(yield_) + stiff * (overlap - yield_).max(zero);
                let (tx, ty) = (-ny, nx);
                let dvx = moving.select(at(&lanes.vx, k), zero) - vix;
                let dvy = moving.select(at(&lanes.vy, k), zero) - viy;
                let dvt = dvx * tx + dvy * ty;
                let cap = cap_per_dvt * dvt.abs();
                let slide = (friction * overlap * dvt).max(-cap).min(cap);
                cx += touching.select(tx * slide + nx * radial, zero);
                cy += touching.select(ty * slide + ny * radial, zero);
            }
        }
    }
    let sum = |v: f32x4| f64::from(v.reduce_add());
    let right = Vec2::new(me.heading.y, -me.heading.x);
    Felt {
        avoidance: Vec2::new(sum(ax), sum(ay)),
        contact: Vec2::new(sum(cx), sum(cy)) + right * sum(dodge),
        blocked: blocked.any(),
        oncoming: oncoming.any(),
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    fn unit(rng: &mut ChaCha8Rng) -> Vec2 {
        let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        Vec2::new(a.cos(), a.sin())
    }

    /// A crowd around `me` at a queue's density or a crush's, some walking the other
    /// way, some frustrated, some touching.
    fn crowd(rng: &mut ChaCha8Rng, n: usize, spread: f64, me: &Me) -> Vec<Neighbour> {
        (0..n)
            .map(|k| {
                let offset = unit(rng) * (spread * rng.random_range(0.0f64..1.0).sqrt());
                Neighbour {
                    pos: if k == me.slot as usize {
                        me.pos
                    } else {
                        me.pos + offset
                    },
                    vel: unit(rng) * rng.random_range(0.0..1.5),
                    heading: unit(rng),
                    radius: rng.random_range(0.2..0.28),
                    frustration: rng.random_range(0.0..1.0),
                    cost: 0.0,
                    index: k as u32,
                    walking: rng.random_bool(0.85),
                }
            })
            .collect()
    }

    #[test]
    fn four_lanes_give_the_scalar_forces() {
        let params = SocialForceParams {
            sliding_friction: 240_000.0,
            ..SocialForceParams::default()
        };
        let rules = Rules {
            params: &params,
            cos_half_fov: (params.field_of_view_deg.to_radians() * 0.5).cos(),
            mass: 80.0,
            dt: 0.02,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut touching, mut oncoming, mut blocked, mut in_way) = (0, 0, 0, 0);
        for case in 0..2000 {
            let mut me = Me {
                pos: Vec2::new(rng.random_range(0.0..250.0), rng.random_range(0.0..40.0)),
                vel: unit(&mut rng) * rng.random_range(0.0..1.5),
                heading: unit(&mut rng),
                radius: rng.random_range(0.2..0.28),
                frustration: rng.random_range(0.0..1.0),
                range: rng.random_range(params.agent_range_standing..params.agent_range),
                scale: rng.random_range(0.5..1.2),
                clearance: f64::INFINITY,
                slot: 0,
            };
            let n = rng.random_range(1..40);
            me.slot = rng.random_range(0..n) as u32;
            let spread = if case % 2 == 0 { 1.5 } else { 0.8 };
            let nbs = crowd(&mut rng, n, spread, &me);
            let mut lanes = Lanes::default();
            lanes.lay_out(&nbs);
            // The neighbours in runs as the grid gives them: three, any may be empty.
            let cut = [rng.random_range(0..=n), rng.random_range(0..=n)];
            let (a, b) = (cut[0].min(cut[1]) as u32, cut[0].max(cut[1]) as u32);
            let runs = [(0, a), (a, b), (b, n as u32)];
            let mut asked = Vec::new();
            let got = in_lanes(&rules, &me, &lanes, &runs, |_| false, |k, _| asked.push(k));
            let mut want_in_way = Vec::new();
            let want = one_by_one(
                &rules,
                &me,
                &nbs,
                &runs,
                |_| false,
                |k, _| want_in_way.push(k),
            );
            // Single precision: forces agree to 1e-4 of the largest term felt.
            let scale = 1.0 + want.avoidance.norm().max(want.contact.norm());
            let tol = 1e-4 * scale.max(params.agent_strength);
            assert!(
                (got.avoidance - want.avoidance).norm() < tol,
                "case {case}: avoidance {:?} against {:?}",
                got.avoidance,
                want.avoidance
            );
            assert!(
                (got.contact - want.contact).norm() < tol,
                "case {case}: contact {:?} against {:?}",
                got.contact,
                want.contact
            );
            assert_eq!(got.blocked, want.blocked, "case {case}");
            assert_eq!(got.oncoming, want.oncoming, "case {case}");
            assert_eq!(asked, want_in_way, "case {case}");
            touching += usize::from(want.contact.norm() > 1.0);
            oncoming += usize::from(want.oncoming);
            blocked += usize::from(want.blocked);
            in_way += usize::from(!want_in_way.is_empty());
        }
        // The cases reach every branch of the scalar loop.
        assert!(touching > 500 && oncoming > 100 && blocked > 500 && in_way > 100);
    }

    #[test]
    fn a_neighbour_behind_a_wall_is_not_felt() {
        let params = SocialForceParams::default();
        let rules = Rules {
            params: &params,
            cos_half_fov: 0.0,
            mass: 80.0,
            dt: 0.02,
        };
        let me = Me {
            pos: Vec2::new(5.0, 5.0),
            vel: Vec2::ZERO,
            heading: Vec2::new(1.0, 0.0),
            radius: 0.25,
            frustration: 0.0,
            range: params.agent_range,
            scale: 1.0,
            clearance: 0.4,
            slot: 0,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut nbs = crowd(&mut rng, 3, 0.1, &me);
        nbs[1].pos = Vec2::new(5.3, 5.0); // nearer than the wall: always felt
        nbs[2].pos = Vec2::new(5.9, 5.0); // beyond the wall's clearance
        let mut lanes = Lanes::default();
        lanes.lay_out(&nbs);
        let both = |runs: &[(u32, u32)], hidden: &dyn Fn(usize) -> bool| {
            let mut asked = Vec::new();
            let mut ask = |k| {
                asked.push(k);
                hidden(k)
            };
            let lanes = in_lanes(&rules, &me, &lanes, runs, &mut ask, |_, _| {});
            let mut ask_too = |k| hidden(k);
            let one = one_by_one(&rules, &me, &nbs, runs, &mut ask_too, |_, _| {});
            (lanes, one, asked)
        };
        let (behind, behind_one, asked) = both(&[(0, 3)], &|_| true);
        assert_eq!(
            asked,
            vec![2],
            "only neighbours beyond the clearance are asked about"
        );
        let (open, open_one, _) = both(&[(0, 3)], &|_| false);
        let (only_near, only_near_one, _) = both(&[(0, 2)], &|_| false);
        assert_eq!(behind, only_near);
        assert_eq!(behind_one, only_near_one);
        assert!(open.avoidance.x < only_near.avoidance.x);
        assert!(open_one.avoidance.x < only_near_one.avoidance.x);
    }

    #[test]
    fn exp_within_a_few_units_of_single_precision() {
        for i in 0..=20_000 {
            let x = -30.0 + 40.0 * i as f32 / 20_000.0;
            let got = exp(f32x4::splat(x)).to_array()[0];
            let want = f64::from(x).exp();
            let rel = ((f64::from(got) - want) / want).abs();
            assert!(
                rel < 4.0 * f64::from(f32::EPSILON),
                "e^{x}: {got} against {want}"
            );
        }
        assert_eq!(exp(f32x4::splat(0.0)).to_array()[0], 1.0);
        assert!(exp(f32x4::splat(-1e9)).to_array()[0] > 0.0);
    }
}
