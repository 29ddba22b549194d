//! Doors and stairs: admission at the flow limits, the first-in first-out walk on a
//! stair, stepping off onto a free spot of the landing, and the stair's speed factor at
//! list and trim.

use nalgebra::Vector3;

use crate::crowd::footing::{self, Stance, Surface};
use crate::crowd::gait;
use crate::crowd::inertial::{DeckState, Footing};
use crate::crowd::sim::{Sim, State};
use crate::geometry::Vec2;
use crate::ship::deck_map::Opening;

/// A person walking up or down a stair, in first-in first-out order.
#[derive(Clone, Copy, Debug)]
pub(super) struct OnStair {
    pub(super) agent: usize,
    pub(super) entered: f64,
    pub(super) arrives: f64,
}

/// Passages a door may bank while nobody is at it (token bucket size - 1), so that the
/// step up to the door does not eat into its flow.
const DOOR_BURST: f64 = 1.0;

impl Sim<'_> {
    /// Admission through a door (IMO flow limit) or onto a stair (flow limit by width,
    /// then a first-in first-out walk at the agent's own stair speed).
    pub(super) fn try_admit(&mut self, i: usize, op: Opening, t: f64) -> bool {
        let w = self.w;
        let d = self.deck[i] as usize;
        match op {
            Opening::Exit(e) => {
                let exit = &w.ship.decks[d].exits[e];
                if t < self.exit_free_at[d][e] {
                    return false;
                }
                if let Some(f) = w.params.door_specific_flow {
                    // Specific flow scales with walking speed (hydraulic F = D·S).
                    let headway = 1.0 / (f * exit.segment.length() * self.gait[i]);
                    self.exit_free_at[d][e] =
                        self.exit_free_at[d][e].max(t - DOOR_BURST * headway) + headway;
                }
                self.state[i] = State::Done;
                self.out[i].exit_time_s = Some(t);
                self.out[i].exit = Some(exit.id.clone());
                let st = &mut self.exit_stats[d][e];
                st.count += 1;
                st.first_s.get_or_insert(t);
                st.last_s = Some(t);
                true
            }
            Opening::StairFrom(s) | Opening::StairTo(s) => {
                let up = matches!(op, Opening::StairFrom(_));
                let dir = usize::from(!up);
                if t < self.stair_free_at[s][dir] {
                    return false;
                }
                let stair = &w.ship.stairs[s];
                let specific = if up {
                    w.params.stair_up_specific_flow
                } else {
                    w.params.stair_down_specific_flow
                };
                let headway = 1.0 / (specific * stair.width * self.gait[i]);
                self.stair_free_at[s][dir] = t + headway;
                let v = if up {
                    self.specs[i].v_up
                } else {
                    self.specs[i].v_down
                } * self.stair_factor(s, up, i, t);
                let arrives =
                    (t + stair.length() / v).max(self.stair_last_arrival[s][dir] + headway);
                self.stair_last_arrival[s][dir] = arrives;
                self.stair_queue[s][dir].push_back(OnStair {
                    agent: i,
                    entered: t,
                    arrives,
                });
                self.state[i] = State::OnStair;
                let end = stair.end(up);
                self.deck[i] = w.ship.deck_index(&end.deck).expect("validated") as u32;
                self.pos[i] = end.segment.midpoint();
                self.vel[i] = Vec2::ZERO;
                let st = &mut self.stair_stats[s];
                st.count += 1;
                st.first_s.get_or_insert(t);
                st.last_s = Some(t);
                true
            }
        }
    }

    /// Speed factor of agent i on stair `s`: the ship's list and trim steepen one way of
    /// a stair and ease the other by the static pull along it; that extra slope slows or
    /// speeds the climb by the measured slope factors (SHEBA: walking up a trimmed stair is
    /// slowest; TNO: stairs up to 40 % slower up and 30 % down at list), and the motion
    /// slows it as on the flat. The list tilts the treads too: near the stair's footing
    /// limits people climb braced, past them hand over hand on the stair's handrails
    /// (`crowd::footing`), from the list when they step on (t [s]).
    pub(super) fn stair_factor(&self, s: usize, up: bool, i: usize, t: f64) -> f64 {
        let Some(m) = &self.w.motion else {
            return 1.0;
        };
        let stair = &self.w.ship.stairs[s];
        let (a, b) = (
            stair.end(!up).segment.midpoint(),
            stair.end(up).segment.midpoint(),
        );
        let along = (b - a).normalized();
        let mid = (a + b) * 0.5;
        let decks = &self.w.ship.decks;
        let z = 0.5
            * (decks[self.deck_index(&stair.from.deck)].z
                + decks[self.deck_index(&stair.to.deck)].z);
        let (heel, trim) = m.list_at(t);
        let level = DeckState::still(heel, trim);
        let f = Footing::at(&level, Vector3::new(mid.x, mid.y, z), Vector3::zeros());
        let pull_along = f.in_plane[0] * along.x + f.in_plane[1] * along.y;
        // The pull points downhill: against the way of travel it is an extra climb.
        let extra = (-pull_along / f.normal.max(1e-9)).atan();
        let tilt = f.in_plane[0].hypot(f.in_plane[1]) / f.normal.max(1e-9);
        let footing = match footing::stance(tilt, m.surfaces.mu(Surface::Stair)) {
            (Stance::Walk | Stance::Braced, k) => k,
            _ => m.params.rail_speed_factor,
        };
        gait::along_factor(extra, self.specs[i].slope_sensitivity) * self.gait_dyn[i] * footing
    }

    pub(super) fn deck_index(&self, id: &str) -> usize {
        self.w.ship.deck_index(id).expect("validated stair deck")
    }

    /// Step people off stairs whose walk is over, if there is room on the landing.
    pub(super) fn stair_arrivals(&mut self, t: f64, route_every: u32, count_waiting: bool) {
        for s in 0..self.stair_queue.len() {
            for dir in 0..2 {
                while let Some(&head) = self.stair_queue[s][dir].front() {
                    if head.arrives > t {
                        break;
                    }
                    let Some(p) = self.landing_spot(s, dir == 0, head.agent) else {
                        break; // landing full: the queue on the stair waits
                    };
                    self.stair_queue[s][dir].pop_front();
                    let i = head.agent;
                    let normal = self.w.landing_normals[s][usize::from(dir == 0)];
                    self.pos[i] = p;
                    self.vel[i] = normal * (0.5 * self.specs[i].v_flat);
                    self.state[i] = State::Walking;
                    self.out[i].stair_time_s += t - head.entered;
                    self.no_route[i] = 0;
                    self.replan(i, route_every);
                }
            }
        }
        if count_waiting {
            self.count_waiting_at_stairs();
        }
    }

    /// Count the people within 2 m of a stair's entry whose goal is that stair, into each
    /// stair's largest queue (one pass over the people for all stairs).
    fn count_waiting_at_stairs(&mut self) {
        let stairs = &self.w.ship.stairs;
        let mut waiting = std::mem::take(&mut self.stair_waiting);
        waiting.clear();
        waiting.resize(stairs.len(), 0);
        for i in 0..self.specs.len() {
            if self.state[i] != State::Walking {
                continue;
            }
            let (s, entry) = match self.goal[i] {
                Some(Opening::StairFrom(s)) => (s, &stairs[s].from),
                Some(Opening::StairTo(s)) => (s, &stairs[s].to),
                _ => continue,
            };
            if entry.segment.distance_to(self.pos[i]) < 2.0 {
                waiting[s] += 1;
            }
        }
        for (stats, &n) in self.stair_stats.iter_mut().zip(&waiting) {
            stats.max_waiting = stats.max_waiting.max(n);
        }
        self.stair_waiting = waiting;
    }

    /// A free spot just off the landing of stair `s` (at its upper end when `up`).
    pub(super) fn landing_spot(&self, s: usize, up: bool, i: usize) -> Option<Vec2> {
        let stair = &self.w.ship.stairs[s];
        let end = stair.end(up);
        let d = self.deck[i] as usize;
        let normal = self.w.landing_normals[s][usize::from(up)];
        let r = self.specs[i].radius;
        let seg = end.segment;
        let len = seg.length();
        let inset = (r / len).min(0.5);
        let map = &self.w.routes.decks[d].map;
        let mut best: Option<(f64, Vec2)> = None;
        for k in 0..7 {
            let frac = [0.5, 0.3, 0.7, 0.15, 0.85, 0.0, 1.0][k];
            let q = seg.point_at(inset + (1.0 - 2.0 * inset) * frac) + normal * (r + 0.05);
            if map.move_hits_wall(
                seg.point_at(inset + (1.0 - 2.0 * inset) * frac) + normal * 0.01,
                q,
            ) {
                continue;
            }
            let mut gap = f64::INFINITY;
            for j in 0..self.specs.len() {
                if j != i
                    && self.deck[j] as usize == d
                    && matches!(self.state[j], State::Walking | State::Waiting)
                {
                    gap = gap.min((self.pos[j] - q).norm() - r - self.specs[j].radius);
                }
            }
            if gap >= -0.1 * r && best.is_none_or(|(g, _)| gap > g) {
                best = Some((gap, q));
            }
        }
        best.map(|b| b.1)
    }
}
