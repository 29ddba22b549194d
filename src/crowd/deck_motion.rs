//! The motion stage of a step: the deck's pull at each walker (gravity on the inclined
//! deck and the ship's accelerations), what friction carries and what it cannot, losing
//! footing and holding on, tipping (motion-induced interruptions), the gait factor.

use nalgebra::Vector3;

use crate::crowd::footing::{self, Stance, Surface};
use crate::crowd::gait;
use crate::crowd::inertial::{DeckState, Footing, tipping_ratio};
use crate::crowd::sim::{GRIP_REACH, RAIL_MIN_ALIGNMENT, Sim, State};
use crate::crowd::world::DeckMotion;
use crate::geometry::Vec2;
use crate::sea::MotionSeries;
use crate::sea::sea_state::G;

/// Time step of the ship-motion integration [s] (RK4; sampled by linear interpolation).
const MOTION_DT: f64 = 0.05;
/// First span of motion computed for a replication [s] (most evacuations of the built-in
/// ship end within it); doubled as the evacuation goes on.
pub(super) const MOTION_FIRST_S: f64 = 200.0;
/// Mixed into the replication seed for its sea, so sea and crowd streams differ.
const MOTION_SEED_SALT: u64 = 0x5EA5_7A7E_0000_0001;
/// Slowest gait the deck's motion alone brings people to [-].
const MIN_GAIT: f64 = 0.5;

/// The ship motion of a replication over [0, duration]: its own sea, or the record.
pub fn motion_series(m: &DeckMotion, seed: u64, duration: f64) -> MotionSeries {
    if let Some(r) = &m.record {
        return r.over(duration);
    }
    crate::sea::simulate_model(
        &m.hull,
        &m.sea,
        &crate::sea::FieldConfig::default(),
        m.speed_m_s,
        m.heading_rad,
        duration,
        MOTION_DT,
        seed ^ MOTION_SEED_SALT,
    )
    .expect("motion inputs validated by World::new")
    .series
}

impl Sim<'_> {
    /// Deck-motion stage, for each walker: the gait on the sloping, moving deck; whether
    /// friction still holds them (beyond it the excess slides them and they make for the
    /// nearest handrail, or get their footing back); whether they tip (a motion-induced
    /// interruption: they stop and brace).
    pub(super) fn motion_stage(&mut self, t: f64, route_every: u32) {
        let w = self.w;
        let Some(m) = &w.motion else {
            return;
        };
        // The motion is computed ahead in growing spans; the integration is deterministic, so
        // a longer series starts with the shorter one bit for bit.
        if let Some(series) = &self.series
            && t > series.duration() - 1.0
            && series.duration() < self.w.settings.max_time_s + 1.0
        {
            let longer = (2.0 * series.duration()).min(self.w.settings.max_time_s + 1.0);
            self.series = Some(motion_series(m, self.seed, longer));
        }
        // The list curve's heel and trim now; a record's samples carry their own list.
        let (curve_heel, curve_trim) = m.list.at(t);
        let state = match &self.series {
            Some(series) => DeckState::from_sample(curve_heel, curve_trim, &series.at(t)),
            None => DeckState::still(curve_heel, curve_trim),
        };
        // The list of the moment, which the gait table and the tipping estimator take as
        // the ground: the curve's, with a record's slow part.
        let (heel, trim) = m.list_at(t);
        let mp = m.params;
        let dt = self.w.settings.dt;
        // The still, listed deck pulls everyone alike: no rates, so no term depends on where
        // a person stands or how they move.
        let steady = Footing::at(
            &DeckState::still(heel, trim),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        let steady_pull = Vec2::new(steady.in_plane[0], steady.in_plane[1]);
        let slope = steady_pull * (1.0 / steady.normal.max(1e-9));
        // What each kind of floor leaves people at this list (`crowd::footing`), indexed by
        // `Surface as usize` (the enum's declaration order).
        let floor = |kind: Surface| {
            let mu = m.surfaces.mu(kind);
            (mu, footing::stance(slope.norm(), mu))
        };
        let floors = [
            floor(Surface::Interior),
            floor(Surface::OpenDeck),
            floor(Surface::Stair),
        ];
        // Roll and pitch accelerate the body's centre at h/3 more than the feet.
        let at_body = state.shift(Vector3::new(0.0, 0.0, mp.cg_height_m / 3.0));
        for i in 0..self.specs.len() {
            if self.state[i] != State::Walking {
                continue;
            }
            let d = self.deck[i] as usize;
            let (p, v) = (self.pos[i], self.vel[i]);
            let (mu, (stance, stance_factor)) = floors[self.w.floors[d].at(p) as usize];
            let r = Vector3::new(p.x, p.y, self.w.ship.decks[d].z);
            let v3 = Vector3::new(v.x, v.y, 0.0);
            let footing = Footing::at(&state, r, v3);
            let pull = Vec2::new(footing.in_plane[0], footing.in_plane[1]);
            // The static list: its slope slows the gait as measured (crowd::gait), and near
            // or past the floor's limits the stance does (crowd::footing); what the motion
            // adds shortens steps and widens the stance (k_gait).
            let dir = (self.target[i] - p).normalized();
            self.gait_dyn[i] =
                (1.0 - mp.gait_slowdown * (pull - steady_pull).norm() / G).max(MIN_GAIT);
            // The isolated move only towards and along a rail, at hand-over-hand speed.
            let stance_factor = if stance == Stance::Isolated {
                mp.rail_speed_factor
            } else {
                stance_factor
            };
            self.gait[i] = gait::slope_factor(slope, dir, self.specs[i].slope_sensitivity)
                * self.gait_dyn[i]
                * stance_factor;
            if stance >= Stance::Crawl {
                // Nobody stands: on all fours, knees and hands hold (no slip, no tipping);
                // past that only a handrail leading on moves anyone: they make for the
                // nearest at hand-over-hand speed, slid by what all fours cannot hold.
                self.mii[d].person_s += dt;
                let isolated = stance == Stance::Isolated;
                self.slide[i] = if isolated {
                    let hold = (mu + footing::CRAWL_MARGIN) * footing.normal.max(0.0);
                    pull.normalized() * (pull.norm() - hold).max(0.0)
                } else {
                    Vec2::ZERO
                };
                if isolated != self.isolated[i] || (!isolated && self.slipping[i]) {
                    self.isolated[i] = isolated;
                    self.slipping[i] = isolated;
                    self.calm_for[i] = 0.0;
                    self.rail_point[i] = if isolated {
                        self.nearest_rail(d, p)
                    } else {
                        None
                    };
                    if !isolated {
                        self.replan(i, route_every);
                    }
                }
                if isolated {
                    self.out[i].hold_time_s += dt;
                }
                continue;
            }
            if self.isolated[i] {
                // The list eased: back on one's feet.
                self.isolated[i] = false;
                self.slipping[i] = false;
                self.rail_point[i] = None;
                self.replan(i, route_every);
            }
            // Friction carries the pull up to μ N; only the excess moves the person.
            let limit = mu * footing.normal.max(0.0);
            let pull_norm = pull.norm();
            let excess = pull_norm - limit;
            self.slide[i] = if excess > 0.0 {
                pull.normalized() * excess
            } else {
                Vec2::ZERO
            };
            // The stage runs only on a moving deck, which has an MII record per deck.
            self.mii[d].person_s += dt;
            let ratio = footing.demand_ratio(mu);
            let uncomfortable =
                |share: f64| mp.comfort_threshold.is_some_and(|a| pull_norm > share * a);
            if !self.slipping[i] {
                if ratio > 1.0 || uncomfortable(1.0) {
                    self.slipping[i] = true;
                    self.calm_for[i] = 0.0;
                    self.out[i].slip_events += 1;
                    self.rail_point[i] = self.nearest_rail(d, p);
                } else {
                    // Tipping (Graham 1990): counted when the estimator crosses its limit.
                    let body = footing.shifted(at_body);
                    let lfe = [
                        body.in_plane[0] - steady.in_plane[0],
                        body.in_plane[1] - steady.in_plane[1],
                    ];
                    let tips = tipping_ratio(lfe, body.normal, &mp) > 1.0;
                    if tips && !self.tipping[i] {
                        self.out[i].mii_events += 1;
                        self.mii[d].events += 1;
                        self.brace_until[i] = t + mp.brace_s;
                    }
                    self.tipping[i] = tips;
                }
            } else if ratio < mp.release_ratio && !uncomfortable(mp.release_ratio) {
                self.calm_for[i] += dt;
                if self.calm_for[i] >= mp.release_after_s {
                    self.slipping[i] = false;
                    self.rail_point[i] = None;
                    self.replan(i, route_every);
                }
            } else {
                self.calm_for[i] = 0.0;
            }
            if self.slipping[i] || t < self.brace_until[i] {
                self.out[i].hold_time_s += dt;
            }
        }
    }

    /// The nearest point of a handrail on deck `d`, if the deck has any.
    pub(super) fn nearest_rail(&self, d: usize, p: Vec2) -> Option<Vec2> {
        self.w.handrails[d]
            .iter()
            .map(|s| s.closest_point(p))
            .min_by(|a, b| (*a - p).norm2().total_cmp(&(*b - p).norm2()))
    }

    /// Whether a slipping agent holds still: at its handrail, or with none to go to.
    pub(super) fn holding(&self, i: usize) -> bool {
        self.slipping[i]
            && self.rail_point[i]
                .is_none_or(|q| (q - self.pos[i]).norm() <= self.specs[i].radius + GRIP_REACH)
    }

    /// Hand over hand along the handrail agent i holds, towards its route: the velocity,
    /// zero where the rail ends or leads away from the route.
    pub(super) fn along_rail(&self, i: usize) -> Vec2 {
        let Some(m) = &self.w.motion else {
            return Vec2::ZERO;
        };
        let d = self.deck[i] as usize;
        let p = self.pos[i];
        let nearest = |q: Vec2| {
            self.w.handrails[d]
                .iter()
                .map(|s| (s.distance_to(q), s))
                .min_by(|a, b| a.0.total_cmp(&b.0))
        };
        let Some((_, rail)) = nearest(p) else {
            return Vec2::ZERO;
        };
        let along = (rail.b - rail.a).normalized();
        let s = along.dot((self.target[i] - p).normalized());
        if s.abs() < RAIL_MIN_ALIGNMENT {
            return Vec2::ZERO;
        }
        let v = along * (s.signum() * m.params.rail_speed_factor * self.specs[i].v_flat);
        let reach = self.specs[i].radius + GRIP_REACH;
        match nearest(p + v * self.w.settings.dt) {
            Some((dist, _)) if dist <= reach => v,
            _ => Vec2::ZERO,
        }
    }
}
