//! The water stage: how deep the water each person stands in is this step, from the
//! flooding's water on the decks (`flood::deck_water`), and what it leaves of their walk
//! (`crowd::water`).

use super::{Sim, State};
use crate::crowd::water::{IMPASSABLE_DEPTH_M, wading_factor};
use crate::flood::deck_water::depth_m;
use crate::geometry::Vec2;

/// Someone stopped at the edge of deep water this recently before the time limit is
/// counted as trapped by it (rather than merely out of time) [s].
const CUT_OFF_WITHIN_S: f64 = 5.0;
/// Someone held at the end within this distance of deep water on their way, behind the
/// first row at its edge, is cut off by it too [m] (about two people in a queue).
const CUT_OFF_QUEUE_M: f64 = 2.0;

impl Sim<'_> {
    /// Depth of the water at `p` on deck `d` this step [m] (0 on a dry deck).
    pub(super) fn depth_at(&self, d: usize, p: Vec2) -> f64 {
        let Some(f) = self.w.motion.as_ref().and_then(|m| m.flooding.as_ref()) else {
            return 0.0;
        };
        f.water[d]
            .iter()
            .zip(&self.water_planes[d])
            .find(|(a, _)| a.contains(p.x, p.y))
            .map_or(0.0, |(_, plane)| depth_m(plane, p.x, p.y))
    }

    /// Whether a move from `p` to `q` on deck `d` steps from walkable water (or a dry
    /// deck) into water too deep to walk in.
    pub(super) fn wading_into_deep_water(&self, d: usize, p: Vec2, q: Vec2) -> bool {
        !self.water_planes.is_empty()
            && !self.water_planes[d].is_empty()
            && self.depth_at(d, q) >= IMPASSABLE_DEPTH_M
            && self.depth_at(d, p) < IMPASSABLE_DEPTH_M
    }

    /// Whether person i, still aboard at `t_end`, was caught by water: standing in it
    /// too deep to walk, stopped at its edge just before the end, or queued behind those
    /// who are, with deep water within `CUT_OFF_QUEUE_M` ahead on their way.
    pub(super) fn trapped_by_water(&self, i: usize, t_end: f64) -> bool {
        if self.deep_water[i] || self.water_blocked_at[i] >= t_end - CUT_OFF_WITHIN_S {
            return true;
        }
        if self.water_planes.is_empty() {
            return false;
        }
        let (d, p, e) = (self.deck[i] as usize, self.pos[i], self.heading[i]);
        (1..=8).any(|k| {
            let ahead = p + e * (CUT_OFF_QUEUE_M * f64::from(k) / 8.0);
            self.depth_at(d, ahead) >= IMPASSABLE_DEPTH_M
        })
    }

    /// Depth under each person on a deck now, and the speed factor it leaves.
    pub(super) fn water_stage(&mut self, t: f64) {
        let Some(f) = self.w.motion.as_ref().and_then(|m| m.flooding.as_ref()) else {
            return;
        };
        if !f.wets_decks() {
            return;
        }
        for (planes, areas) in self.water_planes.iter_mut().zip(f.water.iter()) {
            for (p, a) in planes.iter_mut().zip(areas) {
                *p = a.plane_at(t);
            }
        }
        for i in 0..self.state.len() {
            if !matches!(self.state[i], State::Waiting | State::Walking) {
                continue;
            }
            let depth = self.depth_at(self.deck[i] as usize, self.pos[i]);
            self.wade[i] = wading_factor(depth);
            self.deep_water[i] = depth >= IMPASSABLE_DEPTH_M;
        }
    }
}
