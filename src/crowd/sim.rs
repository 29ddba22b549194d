//! The evacuation of one replication: agents on decks and stairs, stepped in fixed
//! stages (strategic → tactical → operational, as in JuPedSim): activation, stair
//! arrivals, neighbour grid, route steering, social forces, integration with a hard wall
//! constraint, and admission through doors and onto stairs.
//!
//! Every agent reads the frozen state of the step and writes only its own next state, so
//! the outcome is a pure function of (world, seed).

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::crowd::World;
use crate::crowd::deck_motion::{MOTION_FIRST_S, motion_series};
use crate::crowd::density::{DENSITY_DT, DeckDensity, DensityScratch};
use crate::crowd::forces;
use crate::crowd::neighbours::{Neighbour, NeighbourGrid};
use crate::crowd::openings::OnStair;
use crate::crowd::outcome::{
    AgentOutcome, DeckMii, Delay, FailureReason, FlowStats, Frame, MotionStats, Outcome, Place,
};
use crate::crowd::pairs::{self, Me, Rules};
use crate::crowd::population::{AgentSpec, MASS};
use crate::geometry::{Segment, Vec2};
use crate::sea::{MotionSeries, Stat};
use crate::ship::deck_map::{CLEARANCE_MARGIN, DeckMap, Opening, WALL_REACH};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum State {
    Waiting,
    Walking,
    OnStair,
    Done,
    Failed,
}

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

pub(super) struct Sim<'w> {
    pub(super) w: &'w World,
    pub(super) specs: Vec<AgentSpec>,
    pub(super) state: Vec<State>,
    pub(super) deck: Vec<u32>,
    pub(super) pos: Vec<Vec2>,
    pub(super) vel: Vec<Vec2>,
    pub(super) target: Vec<Vec2>,
    pub(super) goal: Vec<Option<Opening>>,
    pub(super) no_route: Vec<u32>,
    /// Smoothed speed along the desired direction [m/s] (time constant `PROGRESS_TAU`).
    pub(super) progress: Vec<f64>,
    /// Deck motion of this replication: its series (None in a calm sea).
    pub(super) series: Option<MotionSeries>,
    /// Per agent: what of the deck's in-plane pull friction cannot hold [m/s²] (zero while
    /// the person has footing), losing footing, holding point, time the demand has been
    /// back under the release level [s].
    pub(super) slide: Vec<Vec2>,
    /// Walking-speed factor from the deck's slope and accelerations (1 on a still deck),
    /// and its dynamic part alone.
    pub(super) gait: Vec<f64>,
    pub(super) gait_dyn: Vec<f64>,
    /// Bracing after a motion-induced interruption until this time [s]; whether the
    /// tipping criterion was exceeded at the last step.
    pub(super) brace_until: Vec<f64>,
    pub(super) tipping: Vec<bool>,
    /// Whether someone stands close ahead of the agent this step (queueing).
    pub(super) blocked_ahead: Vec<bool>,
    /// Giving way at a door until this time [s], stepping back in this direction.
    pub(super) giving_way: Vec<Option<(f64, Vec2)>>,
    /// Route cost to safety at the last re-plan [equivalent flat m].
    pub(super) route_cost: Vec<f64>,
    /// The spell of slow progress going on: length [s] and where it began.
    pub(super) spell: Vec<(f64, Vec2)>,
    pub(super) mii: Vec<DeckMii>,
    /// Desired direction and frustration (0–1) of each walker this step.
    pub(super) heading: Vec<Vec2>,
    pub(super) frustration: Vec<f64>,
    /// Density record per deck, and scratch counts for it.
    pub(super) density: Vec<DeckDensity>,
    pub(super) density_scratch: DensityScratch,
    pub(super) slipping: Vec<bool>,
    /// Past every footing, crawling included (`crowd::footing::Stance::Isolated`): only a
    /// handrail leading on moves the person.
    pub(super) isolated: Vec<bool>,
    pub(super) rail_point: Vec<Option<Vec2>>,
    pub(super) calm_for: Vec<f64>,
    pub(super) out: Vec<AgentOutcome>,
    /// Next time each exit (per deck) may let someone through [s].
    pub(super) exit_free_at: Vec<Vec<f64>>,
    pub(super) exit_stats: Vec<Vec<FlowStats>>,
    /// Per stair: next admission time and queue, for going up (0) and down (1).
    pub(super) stair_free_at: Vec<[f64; 2]>,
    pub(super) stair_queue: Vec<[VecDeque<OnStair>; 2]>,
    pub(super) stair_last_arrival: Vec<[f64; 2]>,
    pub(super) stair_stats: Vec<FlowStats>,
    /// Scratch: people waiting at each stair, counted every `QUEUE_EVERY` steps.
    pub(super) stair_waiting: Vec<usize>,
    pub(super) noise_rng: ChaCha8Rng,
    pub(super) seed: u64,
    pub(super) grid: NeighbourGrid,
    /// Per agent: no wall near it comes closer than this, this step [m] (`wall_forces`).
    wall_clearance: Vec<f64>,
    /// cos of half the field of view.
    cos_half_fov: f64,
    /// How far beyond a body's radius a wall still pushes it [m] (`WALL_PUSH_CUT`).
    wall_push_reach: f64,
    /// √dt, which scales the fluctuation [√s].
    sqrt_dt: f64,
}

/// An agent passes an opening when its centre crosses the opening's line or comes within
/// this margin of it [m].
const REACH_MARGIN: f64 = 0.02;
/// Steps between counts of the people queueing at stairs (0.1 s at the default dt).
const QUEUE_EVERY: u64 = 10;
/// A slipping agent this close to its handrail point holds on [m] (beyond its radius).
pub(super) const GRIP_REACH: f64 = 0.1;
/// How long one gives way [s] (about two steps back and a pause).
const GIVE_WAY_S: f64 = 1.5;
/// Speed at which the one who gives way steps back, as a share of its desired speed [-].
const GIVE_WAY_SPEED: f64 = 0.3;
/// Nearest wall points closer than this to one already counted are the same obstacle [m].
const WALL_MERGE: f64 = 0.05;
/// Most wall contacts one agent feels at once.
const MAX_WALL_CONTACTS: usize = 16;
/// A wall whose push has fallen below this share of its push at touching (A_W
/// e^{(r−d)/B_W}, HFV's wall term) is not felt [-]: at B_W 0.04 m that is 0.37 m beyond
/// the body, where 250 N have fallen to 0.025 N against walking drives of 60–250 N (the
/// 1 m reach of the first release cut its B_W 0.08 m, A_W 500 N term at 0.04 N).
const WALL_PUSH_CUT: f64 = 1e-4;
/// The sight line to a wall contact ends this short of it, so that the wall itself is not
/// in the way [m].
const SIGHT_SHORT: f64 = 0.01;
/// A rail leads along the route when it points within ≈ 78° of the next waypoint [-].
pub(super) const RAIL_MIN_ALIGNMENT: f64 = 0.2;
/// Time constant of the smoothed progress that measures frustration [s].
pub(super) const PROGRESS_TAU: f64 = 2.0;
/// Progress below this share of the desired speed frustrates [-].
pub(super) const FRUSTRATED_BELOW: f64 = 0.5;
/// How far a frustrated agent facing oncoming people turns to its right [rad] (≈ 70°).
const SIDESTEP_ANGLE: f64 = 1.2;
/// How much a frustrated agent's random fluctuation grows [-].
const FRUSTRATED_NOISE_GAIN: f64 = 4.0;

/// Factor on the fluctuation ε of an agent with this frustration (0–1).
#[inline]
pub(super) fn fluctuation_gain(frustration: f64) -> f64 {
    1.0 + FRUSTRATED_NOISE_GAIN * frustration
}
/// Progress towards the goal below this share of the desired speed is a delay [-].
const DELAYED_BELOW: f64 = 0.5;
/// Speed above which an agent counts as moving [m/s] (IMO test 5).
const MOVING_SPEED: f64 = 0.05;

impl<'w> Sim<'w> {
    fn new(w: &'w World, seed: u64) -> Self {
        let specs = w.draw_population(seed);
        // The sea of this replication gets its own stream of the seed.
        let series = w
            .motion
            .as_ref()
            .filter(|m| !m.sea.is_calm() || m.record.is_some())
            .map(|m| motion_series(m, seed, MOTION_FIRST_S.min(w.settings.max_time_s + 1.0)));
        let mut noise_rng = ChaCha8Rng::seed_from_u64(seed);
        noise_rng.set_stream(1);
        let n = specs.len();
        let out = specs
            .iter()
            .map(|s| AgentOutcome {
                group: s.group,
                demographic: s.demographic,
                start_deck: s.deck,
                start: [s.pos.x, s.pos.y],
                response_s: s.response,
                moving_since_s: None,
                exit_time_s: None,
                exit: None,
                failure: None,
                isolated_at: None,
                distance_m: 0.0,
                stair_time_s: 0.0,
                hold_time_s: 0.0,
                slip_events: 0,
                mii_events: 0,
                free_walk_s: 0.0,
                queued_s: 0.0,
                stuck_s: 0.0,
                longest_delay: None,
                speed_flat: s.v_flat,
                speed_stairs_down: s.v_down,
                speed_stairs_up: s.v_up,
            })
            .collect();
        let exit_stats = w
            .ship
            .decks
            .iter()
            .map(|d| {
                d.exits
                    .iter()
                    .map(|e| FlowStats {
                        place: d.id.clone(),
                        id: e.id.clone(),
                        count: 0,
                        first_s: None,
                        last_s: None,
                        max_waiting: 0,
                    })
                    .collect()
            })
            .collect();
        let stair_stats = w
            .ship
            .stairs
            .iter()
            .map(|s| FlowStats {
                place: format!("{}–{}", s.from.deck, s.to.deck),
                id: s.id.clone(),
                count: 0,
                first_s: None,
                last_s: None,
                max_waiting: 0,
            })
            .collect();
        let ns = w.ship.stairs.len();
        Sim {
            w,
            state: vec![State::Waiting; n],
            deck: specs.iter().map(|s| s.deck as u32).collect(),
            pos: specs.iter().map(|s| s.pos).collect(),
            vel: vec![Vec2::ZERO; n],
            target: specs.iter().map(|s| s.pos).collect(),
            goal: vec![None; n],
            no_route: vec![0; n],
            progress: specs.iter().map(|s| s.v_flat).collect(),
            series,
            slide: vec![Vec2::ZERO; n],
            gait: vec![1.0; n],
            gait_dyn: vec![1.0; n],
            brace_until: vec![0.0; n],
            tipping: vec![false; n],
            blocked_ahead: vec![false; n],
            route_cost: vec![f64::INFINITY; n],
            giving_way: vec![None; n],
            spell: vec![(0.0, Vec2::ZERO); n],
            mii: if w.motion.is_some() {
                vec![DeckMii::default(); w.ship.decks.len()]
            } else {
                Vec::new()
            },
            heading: vec![Vec2::ZERO; n],
            frustration: vec![0.0; n],
            density: w
                .routes
                .decks
                .iter()
                .map(|d| DeckDensity::new(d.map.bounds.min, d.map.bounds.max))
                .collect(),
            density_scratch: DensityScratch::default(),
            slipping: vec![false; n],
            isolated: vec![false; n],
            rail_point: vec![None; n],
            calm_for: vec![0.0; n],
            out,
            exit_free_at: w
                .ship
                .decks
                .iter()
                .map(|d| vec![0.0; d.exits.len()])
                .collect(),
            exit_stats,
            stair_free_at: vec![[0.0; 2]; ns],
            stair_queue: (0..ns)
                .map(|_| [VecDeque::new(), VecDeque::new()])
                .collect(),
            stair_last_arrival: vec![[0.0; 2]; ns],
            stair_stats,
            stair_waiting: Vec::new(),
            noise_rng,
            seed,
            grid: NeighbourGrid::new(w, w.params.agent_cutoff),
            wall_clearance: vec![0.0; n],
            cos_half_fov: (w.params.field_of_view_deg.to_radians() * 0.5).cos(),
            wall_push_reach: w.params.wall_range * (1.0 / WALL_PUSH_CUT).ln(),
            sqrt_dt: w.settings.dt.sqrt(),
            specs,
        }
    }

    fn run(mut self, keep_frames: bool, cancel: &AtomicBool) -> Option<Outcome> {
        let s = self.w.settings;
        let dt = s.dt;
        // The cancel flag is read once per simulated second.
        let cancel_every = ((1.0 / dt).round() as u64).max(1);
        let max_steps = (s.max_time_s / dt).round() as u64;
        let route_every = ((s.route_interval_s / dt).round() as u64).max(1);
        let curve_every = ((s.curve_dt / dt).round() as u64).max(1);
        let density_every = ((DENSITY_DT / dt).round() as u64).max(1);
        let frame_every = s
            .trajectory_dt
            .filter(|_| keep_frames)
            .map(|f| ((f / dt).round() as u64).max(1));
        let mut curve = vec![0u32];
        let mut frames = Vec::new();
        let mut remaining = self.specs.len();
        let mut evacuated = 0usize;
        let mut step = 0u64;
        let mut agent_steps = 0u64;
        let mut acc = vec![Vec2::ZERO; self.specs.len()];
        let mut on_deck: Vec<bool> = Vec::with_capacity(self.specs.len());
        // When the next person still waiting for the alarm sets off [s].
        let mut next_wake = self
            .specs
            .iter()
            .map(|s| s.response)
            .fold(f64::INFINITY, f64::min);
        if frame_every.is_some() {
            frames.push(self.frame(0.0));
        }
        while remaining > 0 && step < max_steps {
            if step.is_multiple_of(cancel_every) && cancel.load(Ordering::Relaxed) {
                return None;
            }
            step += 1;
            let t = step as f64 * dt;
            if t >= next_wake {
                next_wake = f64::INFINITY;
                for i in 0..self.specs.len() {
                    if self.state[i] != State::Waiting {
                        continue;
                    }
                    if t >= self.specs[i].response {
                        self.state[i] = State::Walking;
                        self.no_route[i] = 0;
                        self.replan(i, route_every as u32);
                    } else {
                        next_wake = next_wake.min(self.specs[i].response);
                    }
                }
            }
            // Queues at stairs are counted every QUEUE_EVERY steps.
            self.stair_arrivals(t, route_every as u32, step.is_multiple_of(QUEUE_EVERY));
            // Reused each step: no allocation inside the step.
            on_deck.clear();
            on_deck.extend(
                self.state
                    .iter()
                    .map(|&s| matches!(s, State::Waiting | State::Walking)),
            );
            for i in 0..self.specs.len() {
                if self.state[i] == State::Walking && (step + i as u64).is_multiple_of(route_every)
                {
                    self.replan(i, route_every as u32);
                    if self.state[i] == State::Failed {
                        remaining -= 1;
                    }
                }
            }
            self.motion_stage(t, route_every as u32);
            self.headings();
            // Who stood on a deck at the start of the step, as their neighbours see them now.
            let (state, specs, pos, vel) = (&self.state, &self.specs, &self.pos, &self.vel);
            let (heading, frustration, cost) = (&self.heading, &self.frustration, &self.route_cost);
            self.grid.rebuild(
                |i| on_deck[i],
                &self.deck,
                pos,
                |i| Neighbour {
                    pos: pos[i],
                    vel: vel[i],
                    heading: heading[i],
                    radius: specs[i].radius,
                    frustration: frustration[i],
                    cost: cost[i],
                    index: i as u32,
                    walking: state[i] == State::Walking,
                },
            );
            for (i, a) in acc.iter_mut().enumerate() {
                *a = if self.state[i] == State::Walking {
                    agent_steps += 1;
                    self.acceleration(i, t)
                } else {
                    Vec2::ZERO
                };
            }
            for (i, &a) in acc.iter().enumerate() {
                if self.state[i] != State::Walking {
                    continue;
                }
                match self.advance(i, a, t) {
                    Some(State::Done) => {
                        remaining -= 1;
                        evacuated += 1;
                    }
                    Some(State::OnStair) | None => {}
                    Some(_) => unreachable!("advance ends on a deck, a stair or safety"),
                }
            }
            if step.is_multiple_of(density_every) {
                self.record_density();
            }
            if step.is_multiple_of(curve_every) {
                curve.push(evacuated as u32);
            }
            if let Some(fe) = frame_every
                && step.is_multiple_of(fe)
            {
                frames.push(self.frame(t));
            }
        }
        let t_end = step as f64 * dt;
        for i in 0..self.specs.len() {
            if !matches!(self.state[i], State::Done | State::Failed) {
                self.state[i] = State::Failed;
                self.out[i].failure = Some(if self.isolated[i] {
                    self.out[i].isolated_at = Some(Place {
                        deck: self.deck[i] as usize,
                        at: [self.pos[i].x, self.pos[i].y],
                    });
                    FailureReason::Isolated
                } else if self.slipping[i] {
                    FailureReason::NoFooting
                } else {
                    FailureReason::TimeLimit
                });
                self.end_spell(i);
            }
        }
        if !step.is_multiple_of(curve_every) {
            curve.push(evacuated as u32);
        }
        let evacuation_time_s = self
            .out
            .iter()
            .filter_map(|o| o.exit_time_s)
            .reduce(f64::max);
        let motion = self.series.as_ref().map(|series| {
            let upto = || series.samples.iter().take_while(|s| s.t <= t_end);
            let deg = 180.0 / std::f64::consts::PI;
            MotionStats {
                roll_deg: Stat::of(upto().map(|s| s.roll), deg),
                pitch_deg: Stat::of(upto().map(|s| s.pitch), deg),
                heave_m: Stat::of(upto().map(|s| s.heave), 1.0),
            }
        });
        Some(Outcome {
            seed: self.seed,
            evacuated,
            failed: self.specs.len() - evacuated,
            agents: self.out,
            evacuation_time_s,
            evacuated_curve: curve,
            curve_dt: curve_every as f64 * dt,
            exits: self.exit_stats.into_iter().flatten().collect(),
            stairs: self.stair_stats,
            sim_time_s: t_end,
            steps: step,
            agent_steps,
            motion,
            mii: self.mii,
            density: self.density,
            frames,
        })
    }

    fn frame(&self, t: f64) -> Frame {
        let mut agents = Vec::new();
        for i in 0..self.specs.len() {
            match self.state[i] {
                State::Waiting | State::Walking => {
                    agents.push((
                        i as u32,
                        self.deck[i] as u16,
                        self.pos[i].x as f32,
                        self.pos[i].y as f32,
                    ));
                }
                State::OnStair => {
                    agents.push((
                        i as u32,
                        self.deck[i] as u16,
                        self.pos[i].x as f32,
                        self.pos[i].y as f32,
                    ));
                }
                _ => {}
            }
        }
        Frame { t, agents }
    }

    /// Desired direction and frustration of every walker, read by its neighbours' forces.
    fn headings(&mut self) {
        for i in 0..self.specs.len() {
            if self.state[i] == State::Walking {
                let v0 = self.specs[i].v_flat * self.gait[i];
                self.heading[i] = (self.target[i] - self.pos[i]).normalized();
                self.frustration[i] =
                    (1.0 - self.progress[i] / (FRUSTRATED_BELOW * v0)).clamp(0.0, 1.0);
            }
        }
    }

    /// Count everyone on each deck into its density grid.
    fn record_density(&mut self) {
        for d in 0..self.density.len() {
            let (state, deck, pos) = (&self.state, &self.deck, &self.pos);
            let on = (0..pos.len())
                .filter(|&i| {
                    deck[i] as usize == d && matches!(state[i], State::Walking | State::Waiting)
                })
                .map(|i| pos[i]);
            self.density[d].sample(on, &mut self.density_scratch);
        }
    }

    /// Strategic/tactical stage: the next visible waypoint down the route.
    pub(super) fn replan(&mut self, i: usize, steps_since: u32) {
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

    /// Operational stage: the acceleration of agent i from the frozen state.
    fn acceleration(&mut self, i: usize, t: f64) -> Vec2 {
        let p = &self.w.params;
        let dt = self.w.settings.dt;
        let d = self.deck[i] as usize;
        let (pi, vi, ri) = (self.pos[i], self.vel[i], self.specs[i].radius);
        let v0 = self.specs[i].v_flat * self.gait[i];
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
        f += forces::limit_avoidance(p, MASS, v0, e, social);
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
    fn wall_forces(&self, i: usize, map: &DeckMap, near: &[u32], v0: f64) -> (Vec2, f64) {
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

    /// Integrate agent i over one step (semi-implicit Euler), keep its centre in free
    /// space, and let it through its goal opening when it reaches one with room.
    fn advance(&mut self, i: usize, a: Vec2, t: f64) -> Option<State> {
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
            let vmax = v_flat * self.gait[i] * w.params.max_speed_factor;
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
        admitted.map(|op| match op {
            Opening::Exit(_) => State::Done,
            _ => State::OnStair,
        })
    }

    /// Where agent i's step went: free walking, queueing behind others, stuck with free
    /// space ahead, or held by the deck (counted in the motion stage).
    fn account(&mut self, i: usize, progress: f64, t: f64) {
        let dt = self.w.settings.dt;
        if self.slipping[i] || t < self.brace_until[i] {
            self.end_spell(i);
            return;
        }
        let out = &mut self.out[i];
        if progress >= DELAYED_BELOW * self.specs[i].v_flat * self.gait[i] {
            out.free_walk_s += dt;
            self.end_spell(i);
            return;
        }
        if self.blocked_ahead[i] {
            out.queued_s += dt;
        } else {
            out.stuck_s += dt;
        }
        let spell = &mut self.spell[i];
        if spell.0 == 0.0 {
            spell.1 = self.pos[i];
        }
        spell.0 += dt;
    }

    /// Close agent i's spell of slow progress, keeping the longest.
    fn end_spell(&mut self, i: usize) {
        let (s, at) = self.spell[i];
        if s > 0.0 && self.out[i].longest_delay.is_none_or(|l| s > l.s) {
            self.out[i].longest_delay = Some(Delay {
                s,
                deck: self.deck[i] as usize,
                at: [at.x, at.y],
            });
        }
        self.spell[i] = (0.0, Vec2::ZERO);
    }
}

impl World {
    /// Run one replication with its own seed (with replay frames if the settings ask).
    pub fn run(&self, seed: u64) -> Outcome {
        self.run_with(seed, self.settings.trajectory_dt.is_some())
    }

    /// Run one replication, keeping replay frames only if `frames`.
    pub fn run_with(&self, seed: u64, frames: bool) -> Outcome {
        Sim::new(self, seed)
            .run(frames, &AtomicBool::new(false))
            .expect("never cancelled")
    }

    /// `run_with`, stopping within a simulated second once `cancel` is set (`None`).
    pub fn run_cancellable(&self, seed: u64, frames: bool, cancel: &AtomicBool) -> Option<Outcome> {
        if cancel.load(Ordering::Relaxed) {
            return None;
        }
        Sim::new(self, seed).run(frames, cancel)
    }
}
