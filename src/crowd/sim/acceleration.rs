//! Operational stage: the acceleration of one walker from the frozen state of the step.

use rand_distr::{Distribution, StandardNormal};

use super::{Sim, fluctuation_gain};
use crate::crowd::forces;
use crate::crowd::pairs::{self, Me, Rules};
use crate::crowd::population::MASS;
use crate::geometry::Vec2;

/// How long one gives way [s] (about two steps back and a pause).
const GIVE_WAY_S: f64 = 1.5;
/// Speed at which the one who gives way steps back, as a share of its desired speed [-].
const GIVE_WAY_SPEED: f64 = 0.3;
/// How far a frustrated agent facing oncoming people turns to its right [rad] (≈ 70°).
const SIDESTEP_ANGLE: f64 = 1.2;

impl Sim<'_> {
    /// Operational stage: the acceleration of agent i from the frozen state.
    pub(super) fn acceleration(&mut self, i: usize, t: f64) -> Vec2 {
        let p = &self.w.params;
        let dt = self.w.settings.dt;
        let d = self.deck[i] as usize;
        let (pi, vi, ri) = (self.pos[i], self.vel[i], self.specs[i].radius);
        let v0 = self.specs[i].v_flat * self.gait[i] * self.wade[i];
        let e = self.heading[i];
        // Frustration: 0 while the agent makes headway, 1 when it has been stuck for a few
        // seconds. Stuck people shuffle more (larger fluctuation, which breaks arches at
        // doors) and, facing someone coming the other way, step aside to their right.
        let frustration = self.frustration[i];
        let map = &self.w.routes.decks[d].map;
        let walls_near = map.walls_near(pi);
        let (walls, clearance) = self.wall_forces(i, map, walls_near, v0);
        self.wall_clearance[i] = clearance;
        let me = Me {
            pos: pi,
            vel: vi,
            heading: e,
            radius: ri,
            frustration,
            range: forces::agent_range(p, vi.norm(), v0),
            scale: forces::social_scale(v0),
            clearance,
            slot: self.grid.slot(i),
        };
        let rules = Rules {
            params: p,
            cos_half_fov: self.cos_half_fov,
            mass: MASS,
            dt,
        };
        let grid = &self.grid;
        let my_cost = (self.route_cost[i], i);
        let mut give_way: Option<Vec2> = None;
        let felt = pairs::felt(
            &rules,
            &me,
            grid,
            &grid.runs(d, pi),
            // A cabin's thin wall lies within the cut-off of the corridor behind it.
            |k| map.hits_any(walls_near, pi, grid.get(k as u32).pos),
            // Two people stuck at a door, each in the other's way: the one further from
            // safety steps back (otherwise the standoff lasts until noise breaks it).
            |k, n| {
                let nb = grid.get(k as u32);
                if (nb.cost, nb.index as usize) < my_cost {
                    give_way = Some(n);
                }
            },
        );
        let (social, oncoming, blocked) = (felt.avoidance, felt.oncoming, felt.blocked);
        let mut f = felt.contact;
        f += forces::limit_avoidance(p, MASS, v0, e, social, !blocked);
        // Facing someone heading the other way, a frustrated walker turns to its right.
        let mut drive_dir = e;
        if oncoming && frustration > 0.0 {
            let a = -SIDESTEP_ANGLE * frustration;
            drive_dir = Vec2::new(e.x * a.cos() - e.y * a.sin(), e.x * a.sin() + e.y * a.cos());
        }
        self.blocked_ahead[i] = blocked;
        if let Some(away) = give_way
            && self.giving_way[i].is_none_or(|g| t >= g.0 + GIVE_WAY_S)
        {
            // Give way for a while, then take one's turn (no new yield for as long).
            self.giving_way[i] = Some((t + GIVE_WAY_S, away));
        }
        f += if self.slipping[i] {
            // Lost footing: no walking drive; pulled to the handrail (the seed's F_ki),
            // steadied by the relaxation term, slid by what friction cannot hold.
            let rail = self.rail_point[i].unwrap_or(pi);
            forces::attraction(p, pi, rail) - vi * (MASS / p.tau) + self.slide[i] * MASS
        } else if t < self.brace_until[i] {
            // Tipped: stop and brace.
            -vi * (MASS / p.tau)
        } else if let Some((_, away)) = self.giving_way[i].filter(|g| t < g.0) {
            // Step back to make room.
            forces::driving(p, MASS, GIVE_WAY_SPEED * v0, away, vi)
        } else {
            forces::driving(p, MASS, v0, drive_dir, vi)
        };
        f += walls;
        if p.noise > 0.0 {
            let s = p.noise * fluctuation_gain(frustration) / self.sqrt_dt * MASS;
            let nx: f64 = StandardNormal.sample(&mut self.noise_rng);
            let ny: f64 = StandardNormal.sample(&mut self.noise_rng);
            f += Vec2::new(nx, ny) * s;
        }
        f * (1.0 / MASS)
    }
}
