//! Strategic and tactical stages: each walker's next waypoint, desired direction and frustration.

use super::{FRUSTRATED_BELOW, Sim, State};
use crate::crowd::outcome::FailureReason;
use crate::ship::routes::RouteField;
use crate::ship::targets::Destination;

impl Sim<'_> {
    /// Desired direction and frustration of every walker, read by its neighbours' forces.
    pub(super) fn headings(&mut self) {
        for i in 0..self.specs.len() {
            if self.state[i] == State::Walking {
                let v0 = self.specs[i].v_flat * self.gait[i];
                self.heading[i] = (self.target[i] - self.pos[i]).normalized();
                self.frustration[i] =
                    (1.0 - self.progress[i] / (FRUSTRATED_BELOW * v0)).clamp(0.0, 1.0);
            }
        }
    }

    /// Strategic/tactical stage: the next visible waypoint down the route.
    pub(in crate::crowd) fn replan(&mut self, i: usize, steps_since: u32) {
        let w = self.w;
        let (deck, pos, radius) = (self.deck[i] as usize, self.pos[i], self.specs[i].radius);
        let steer = |fields: &[RouteField], key: usize| {
            w.routes
                .steer_body(&fields[key], &w.ship, deck, pos, radius)
        };
        let fields = w.fields_at(self.now);
        let mut key = self.field_key[i];
        let mut steer_now = steer(fields, key);
        if steer_now.is_none()
            && matches!(w.destination(key), Destination::Station(_))
            && let Some(any) = w.key_of(&Destination::AnyStation)
            && let Some(s) = steer(fields, any)
        {
            // Their own station cut off (by water): the nearest other, counted as such.
            (key, steer_now) = (any, Some(s));
            self.field_key[i] = any;
            self.out[i].reassigned = true;
        }
        if steer_now.is_none() && !std::ptr::eq(fields, w.fields.as_slice()) {
            // Water has closed the way. Standing where the water closes the route field
            // (its leaf's centre too deep) but not too deep oneself: out along the route
            // one knew. Elsewhere: cut off, waiting for the water to fall or the end.
            let dry = steer(&w.fields, key);
            let cell_closed = w.routes.cost_at(&fields[key], deck, pos).is_none()
                && w.routes.cost_at(&w.fields[key], deck, pos).is_some();
            if cell_closed && !self.deep_water[i] {
                steer_now = dry;
            } else if dry.is_some() {
                self.target[i] = pos;
                self.goal[i] = None;
                self.no_route[i] = 0;
                self.water_blocked_at[i] = self.now;
                return;
            }
        }
        match steer_now {
            Some(s) => {
                self.target[i] = s.target;
                self.goal[i] = s.goal;
                self.route_cost[i] = s.cost;
                self.no_route[i] = 0;
            }
            None => {
                self.no_route[i] += steps_since;
                self.target[i] = self.pos[i];
                self.goal[i] = None;
                if self.no_route[i] >= w.settings.no_route_steps {
                    self.state[i] = State::Failed;
                    self.out[i].failure = Some(FailureReason::NoRoute);
                }
            }
        }
    }
}
