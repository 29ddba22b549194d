//! Strategic and tactical stages: each walker's next waypoint, desired direction and frustration.

use super::{FRUSTRATED_BELOW, Sim, State};
use crate::crowd::outcome::FailureReason;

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
        let field = &w.fields[w.group_field[self.specs[i].group]];
        match w.routes.steer_body(
            field,
            &w.ship,
            self.deck[i] as usize,
            self.pos[i],
            self.specs[i].radius,
        ) {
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
