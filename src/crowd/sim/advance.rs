//! Integration of one walker's step: the move, the hard wall constraint, passing its goal opening.

use super::{PROGRESS_TAU, Sim, State};
use crate::geometry::{Segment, Vec2};
use crate::ship::deck_map::Opening;
use crate::ship::targets::Destination;

/// An agent passes an opening when its centre crosses the opening's line or comes within
/// this margin of it [m].
const REACH_MARGIN: f64 = 0.02;
/// Speed above which an agent counts as moving [m/s] (IMO test 5).
const MOVING_SPEED: f64 = 0.05;

/// Move from p with velocity v for dt; on hitting a wall, keep only the velocity along
/// it and try again; if that is blocked too, stay put.
fn slide(p: Vec2, v: Vec2, dt: f64, hit: impl Fn(Vec2, Vec2) -> Option<Segment>) -> (Vec2, Vec2) {
    let q = p + v * dt;
    let Some(wall) = hit(p, q) else {
        return (q, v);
    };
    let along = (wall.b - wall.a).normalized();
    let v2 = along * v.dot(along);
    let q2 = p + v2 * dt;
    if hit(p, q2).is_none() {
        (q2, v2)
    } else {
        (p, Vec2::ZERO)
    }
}

impl Sim<'_> {
    /// Integrate agent i over one step (semi-implicit Euler), keep its centre in free
    /// space, and let it through its goal opening when it reaches one with room.
    pub(super) fn advance(&mut self, i: usize, a: Vec2, t: f64) -> Option<State> {
        let w = self.w;
        let dt = w.settings.dt;
        let d = self.deck[i] as usize;
        let map = &w.routes.decks[d].map;
        let v_flat = self.specs[i].v_flat;
        let holding = self.holding(i);
        if holding && self.rail_point[i].is_none() {
            // Nothing to hold on to: they stay where they are.
            self.vel[i] = Vec2::ZERO;
            self.end_spell(i);
            return None;
        }
        let v = if holding {
            self.along_rail(i)
        } else {
            let vmax = v_flat * self.gait[i] * self.wade[i] * w.params.max_speed_factor;
            let v = self.vel[i] + a * dt;
            let speed = v.norm();
            if speed > vmax { v * (vmax / speed) } else { v }
        };
        let p = self.pos[i];
        // Hard constraint: the centre never crosses a wall. A move into a wall slides along
        // it; if the slide is blocked too (a corner), the agent stays where it was, which
        // is free by induction.
        // A move shorter than the clearance found this step crosses no wall.
        let clear2 = self.wall_clearance[i] * self.wall_clearance[i];
        let wall_hit = |a: Vec2, b: Vec2| {
            if (b - a).norm2() < clear2 {
                None
            } else {
                map.wall_hit(a, b)
            }
        };
        let (mut q, mut v) = slide(p, v, dt, wall_hit);
        // Nobody steps into water too deep to walk in: they stop at its edge.
        if self.wading_into_deep_water(d, p, q) {
            (q, v) = (p, Vec2::ZERO);
            self.water_blocked_at[i] = t;
        }
        // Openings: the goal opening admits when the centre crosses its line and it has
        // room; every other opening (and a full goal) is a wall to this agent. Admitting
        // on mere touch would let people vanish half a body before the door, its posts
        // never narrowing the stream (a 1 m door then passed 3.1 p/s; Seyfried et al.
        // 2009 and the flow-measuring lines of their experiments count the crossing).
        let mut admitted = None;
        for &o in map.openings_near(p) {
            let (seg, op) = map.openings[o as usize];
            if self.goal[i] == Some(op)
                && (seg.distance_to(q) <= REACH_MARGIN || seg.intersects(&Segment::new(p, q)))
                && self.try_admit(i, op, t)
            {
                admitted = Some(op);
                break;
            }
            if seg.intersects(&Segment::new(p, q)) {
                (q, v) = slide(p, v, dt, |a, b| {
                    wall_hit(a, b).or_else(|| seg.intersects(&Segment::new(a, b)).then_some(seg))
                });
            }
        }
        // The step's heading: target and start of the move are those `headings` saw.
        let heading = self.heading[i];
        let k = dt / PROGRESS_TAU;
        self.progress[i] += k * (v.dot(heading) - self.progress[i]);
        if holding {
            self.rail_point[i] = self.nearest_rail(d, q).or(self.rail_point[i]);
        }
        self.account(i, v.dot(heading), t);
        self.out[i].distance_m += (q - p).norm();
        if self.out[i].moving_since_s.is_none() && v.norm() > MOVING_SPEED {
            self.out[i].moving_since_s = Some(t);
        }
        self.pos[i] = q;
        self.vel[i] = v;
        if admitted.is_some() {
            self.end_spell(i);
        }
        if admitted.is_none() && self.arrived(i, d, q, t) {
            self.end_spell(i);
            return Some(State::Done);
        }
        admitted.map(|op| match op {
            Opening::Exit(_) => {
                // Out, and counted; they walk on past the line at their own pace for a
                // moment, still in the way of the next (see `walk_on`).
                self.walk_on_until[i] = t + w.params.exit_walk_on_s;
                self.vel[i] = heading * (v_flat * self.gait[i] * self.wade[i]);
                State::Done
            }
            _ => State::OnStair,
        })
    }

    /// Whether agent i has gone out by an exit and is still walking on beyond it at t.
    pub(super) fn walking_on(&self, i: usize, t: f64) -> bool {
        self.state[i] == State::Done && t < self.walk_on_until[i]
    }

    /// Those who have just gone out by an exit walk on, straight and unhindered: removed
    /// at the line, the first of a queue would have nobody ahead and take the whole push
    /// of the crowd behind (with the bottleneck calibration's candidate a 1 m exit passed
    /// 2.4 p/s where a door with room behind it passes 1.9; docs/model.md, "Flow through
    /// a bottleneck by its width").
    pub(super) fn walk_on(&mut self, t: f64) {
        let dt = self.w.settings.dt;
        for i in 0..self.specs.len() {
            if self.walking_on(i, t) {
                self.pos[i] += self.vel[i] * dt;
            }
        }
    }

    /// Whether agent i, heading for an assembly or duty station, has reached it at `q` on
    /// deck `d`; if so they are done, at time t.
    fn arrived(&mut self, i: usize, d: usize, q: Vec2, t: f64) -> bool {
        let w = self.w;
        let dest = w.destination(self.field_key[i]);
        let Some(id) = w.routes.targets.reached(dest, d, q) else {
            return false;
        };
        self.state[i] = State::Done;
        self.out[i].exit_time_s = Some(t);
        self.out[i].exit = Some(id.to_string());
        let targets = &w.routes.targets;
        let k = match dest {
            Destination::CrewPost(k) => targets.stations.len() + k,
            _ => targets
                .stations
                .iter()
                .position(|s| s.id == id)
                .expect("a station"),
        };
        let st = &mut self.target_stats[k];
        st.count += 1;
        st.first_s.get_or_insert(t);
        st.last_s = Some(t);
        true
    }
}
