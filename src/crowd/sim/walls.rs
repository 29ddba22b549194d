//! The walls' push on one walker: each obstacle once, nearest first, hidden ones not at all.

use super::Sim;
use crate::crowd::forces;
use crate::crowd::population::MASS;
use crate::geometry::{Segment, Vec2};
use crate::ship::deck_map::{CLEARANCE_MARGIN, DeckMap, WALL_REACH};

/// Nearest wall points closer than this to one already counted are the same obstacle [m].
const WALL_MERGE: f64 = 0.05;
/// Most wall contacts one agent feels at once.
const MAX_WALL_CONTACTS: usize = 16;
/// A wall whose push has fallen below this share of its push at touching (A_W
/// e^{(r−d)/B_W}, HFV's wall term) is not felt [-]: at B_W 0.04 m that is 0.37 m beyond
/// the body, where 250 N have fallen to 0.025 N against walking drives of 60–250 N (the
/// 1 m reach of the first release cut its B_W 0.08 m, A_W 500 N term at 0.04 N).
pub(super) const WALL_PUSH_CUT: f64 = 1e-4;
/// The sight line to a wall contact ends this short of it, so that the wall itself is not
/// in the way [m].
const SIGHT_SHORT: f64 = 0.01;

impl Sim<'_> {
    /// The walls' push on agent i walking at v0, from the walls `near` it on `map` that
    /// come within its reach (`WALL_PUSH_CUT`). Each obstacle pushes once: the nearest
    /// points of walls are taken nearest first, and one that lies within `WALL_MERGE` of
    /// a point already taken (the end of one wall where another meets it, the post of a
    /// door) or that is hidden behind another wall (the far face of a thin cabin wall)
    /// adds nothing. Summed per segment, a door post would push two or three times and
    /// hold slow walkers in cabin doorways.
    ///
    /// Also returns a lower bound on the distance from the agent to every wall near it
    /// (at most the reach): a segment from the agent shorter than that crosses none.
    pub(super) fn wall_forces(
        &self,
        i: usize,
        map: &DeckMap,
        near: &[u32],
        v0: f64,
    ) -> (Vec2, f64) {
        let p = &self.w.params;
        let dt = self.w.settings.dt;
        let (pi, vi, ri) = (self.pos[i], self.vel[i], self.specs[i].radius);
        // Walls keep their proportion to the walker's own drive at the speed they walk now.
        let wall_scale = v0 / forces::WALL_REFERENCE_SPEED;
        let mut found: [(f64, Vec2, u32); MAX_WALL_CONTACTS] =
            [(0.0, Vec2::ZERO, 0); MAX_WALL_CONTACTS];
        let mut n = 0;
        // A centre on a wall (closer than 1e-9 m) gets no push from it, but it hides.
        let mut on_wall = false;
        let mut overflow = false;
        let reach = (ri + self.wall_push_reach).min(WALL_REACH);
        let mut clearance = reach;
        for &wi in near {
            let wall = &map.walls[wi as usize];
            let (w, wb) = (&wall.seg, &wall.bounds);
            // A wall whose bounding box lies beyond reach cannot come within it.
            if pi.x < wb.min.x - reach
                || pi.x > wb.max.x + reach
                || pi.y < wb.min.y - reach
                || pi.y > wb.max.y + reach
            {
                continue;
            }
            let c = w.closest_point(pi);
            let dist = (pi - c).norm();
            clearance = clearance.min(dist);
            if dist < 1e-9 {
                on_wall = true;
            } else if dist <= reach {
                if n < MAX_WALL_CONTACTS {
                    found[n] = (dist, c, wi);
                    n += 1;
                } else {
                    overflow = true;
                }
            }
        }
        let found = &mut found[..n];
        // Nearest first (ties by wall index: the keys are distinct, so this is the one
        // order there is). An insertion sort: there are a handful.
        for k in 1..found.len() {
            let mut m = k;
            while m > 0 && (found[m].0, found[m].2) < (found[m - 1].0, found[m - 1].2) {
                found.swap(m, m - 1);
                m -= 1;
            }
        }
        let mut taken: [Vec2; MAX_WALL_CONTACTS] = [Vec2::ZERO; MAX_WALL_CONTACTS];
        let mut n_taken = 0;
        let mut f = Vec2::ZERO;
        for (m, &(dist, c, wi)) in found.iter().enumerate() {
            if taken[..n_taken]
                .iter()
                .any(|&q| (q - c).norm2() < WALL_MERGE * WALL_MERGE)
            {
                continue;
            }
            let sight = Segment::new(pi, c + (pi - c) * (SIGHT_SHORT / dist));
            // The sight line ends 1 cm short of the wall, so a wall crossing it comes
            // closer than `dist` − 1 cm: one of the contacts found before this one. Every
            // wall near is looked at only when that need not hold (a centre on a wall, a
            // contact within 1 cm, contacts beyond `MAX_WALL_CONTACTS`).
            let sight_bounds = sight.bounds();
            let hides = |wj: u32| wj != wi && map.wall_meets(wj, &sight, &sight_bounds);
            let hidden = if on_wall || overflow || dist <= SIGHT_SHORT {
                near.iter().any(|&wj| hides(wj))
            } else {
                found[..m].iter().any(|&(_, _, wj)| hides(wj))
            };
            if hidden {
                continue;
            }
            taken[n_taken] = c;
            n_taken += 1;
            let n = (pi - c) * (1.0 / dist);
            f += forces::wall(p, MASS, dt, ri, dist, n, vi, wall_scale);
        }
        // Rounding in the distance must not let a crossing through.
        (f, (clearance - CLEARANCE_MARGIN).max(0.0))
    }
}
