//! The evacuation of one replication: agents on decks and stairs, stepped in fixed
//! stages (strategic → tactical → operational, as in JuPedSim): activation, stair
//! arrivals, neighbour grid, route steering, social forces, integration with a hard wall
//! constraint, and admission through doors and onto stairs.
//!
//! Every agent reads the frozen state of the step and writes only its own next state, so
//! the outcome is a pure function of (world, seed).
//!
//! By stage: `run` the step loop and the outcome, `steer` where each walker heads,
//! `acceleration` the forces on it with `walls` their wall term, `advance` the move and
//! passing openings, `records` what a replication keeps besides positions (frames,
//! density, delays); `deck_motion` and `openings` beside this module add the motion stage
//! and the doors and stairs.

mod acceleration;
mod advance;
mod records;
mod run;
pub mod stages;
mod steer;
mod wading;
mod walls;

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::crowd::World;
use crate::crowd::deck_motion::{MOTION_FIRST_S, motion_series};
use crate::crowd::density::{DeckDensity, DensityScratch};
use crate::crowd::neighbours::NeighbourGrid;
use crate::crowd::openings::OnStair;
use crate::crowd::outcome::{AgentOutcome, DeckMii, FlowStats, Outcome};
use crate::crowd::population::AgentSpec;
use crate::crowd::world::EvacuateTo;
use crate::geometry::Vec2;
use crate::sea::MotionSeries;
use crate::ship::deck_map::Opening;
use crate::ship::targets::Destination;
use walls::WALL_PUSH_CUT;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum State {
    Waiting,
    Walking,
    OnStair,
    Done,
    Failed,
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
    /// Walking-speed factor from the water the agent stands in (1 dry, `crowd::water`),
    /// and whether it is too deep to walk in.
    pub(super) wade: Vec<f64>,
    pub(super) deep_water: Vec<bool>,
    /// When the agent last stopped at the edge of water too deep to walk in [s].
    pub(super) water_blocked_at: Vec<f64>,
    /// The time of this step [s] (for the route fields in force, `World::fields_at`).
    pub(super) now: f64,
    /// The depth plane of each water area of each deck at this step (`flood::deck_water`).
    pub(super) water_planes: Vec<Vec<[f64; 3]>>,
    pub(super) calm_for: Vec<f64>,
    pub(super) out: Vec<AgentOutcome>,
    /// Next time each exit (per deck) may let someone through [s].
    pub(super) exit_free_at: Vec<Vec<f64>>,
    /// Until when someone who has gone out by an exit still walks on beyond it [s]: a
    /// neighbour to those behind, no longer on the deck (`exit_walk_on_s`).
    pub(super) walk_on_until: Vec<f64>,
    pub(super) exit_stats: Vec<Vec<FlowStats>>,
    /// Per agent: the index of the route field it follows (`World::keys`).
    pub(super) field_key: Vec<usize>,
    /// Arrivals at each assembly station, then at each duty station.
    pub(super) target_stats: Vec<FlowStats>,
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

/// A slipping agent this close to its handrail point holds on [m] (beyond its radius).
pub(super) const GRIP_REACH: f64 = 0.1;
/// A rail leads along the route when it points within ≈ 78° of the next waypoint [-].
pub(super) const RAIL_MIN_ALIGNMENT: f64 = 0.2;
/// Time constant of the smoothed progress that measures frustration [s].
pub(super) const PROGRESS_TAU: f64 = 2.0;
/// Progress below this share of the desired speed frustrates [-].
pub(super) const FRUSTRATED_BELOW: f64 = 0.5;
/// How much a frustrated agent's random fluctuation grows [-].
const FRUSTRATED_NOISE_GAIN: f64 = 4.0;

/// Factor on the fluctuation ε of an agent with this frustration (0–1).
#[inline]
pub(super) fn fluctuation_gain(frustration: f64) -> f64 {
    1.0 + FRUSTRATED_NOISE_GAIN * frustration
}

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
        let mut out: Vec<AgentOutcome> = specs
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
                reassigned: false,
                failure: None,
                isolated_at: None,
                trapped_at: None,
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
        let targets = &w.routes.targets;
        let target_stats = targets
            .stations
            .iter()
            .map(|s| (s.deck, &s.id))
            .chain(targets.posts.iter().map(|p| (p.deck, &p.id)))
            .filter(|_| w.settings.evacuate_to == EvacuateTo::AssemblyStations)
            .map(|(d, id)| FlowStats {
                place: w.ship.decks[d].id.clone(),
                id: id.clone(),
                count: 0,
                first_s: None,
                last_s: None,
                max_waiting: 0,
            })
            .collect();
        let field_key = specs
            .iter()
            .zip(out.iter_mut())
            .map(|(s, o)| {
                let key = w
                    .key_of(&s.destination)
                    .expect("a field for every destination");
                // Someone whose own station cannot be reached from where they start goes
                // to the nearest that can.
                let own = w.routes.cost_at(&w.fields[key], s.deck, s.pos);
                match (&s.destination, own, w.key_of(&Destination::AnyStation)) {
                    (Destination::Station(_), None, Some(any))
                        if w.routes.cost_at(&w.fields[any], s.deck, s.pos).is_some() =>
                    {
                        o.reassigned = true;
                        any
                    }
                    _ => key,
                }
            })
            .collect();
        let ns = w.ship.stairs.len();
        Sim {
            field_key,
            target_stats,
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
            wade: vec![1.0; n],
            deep_water: vec![false; n],
            water_blocked_at: vec![f64::NEG_INFINITY; n],
            now: 0.0,
            water_planes: w
                .motion
                .as_ref()
                .and_then(|m| m.flooding.as_ref())
                .map(|f| f.water.iter().map(|d| vec![[0.0; 3]; d.len()]).collect())
                .unwrap_or_default(),
            calm_for: vec![0.0; n],
            out,
            walk_on_until: vec![f64::NEG_INFINITY; n],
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
}

impl World {
    /// Run one replication with its own seed (with replay frames if the settings ask).
    pub fn run(&self, seed: u64) -> Outcome {
        self.run_with(seed, self.settings.trajectory_dt.is_some())
    }

    /// Run one replication, keeping replay frames only if `frames`.
    pub fn run_with(&self, seed: u64, frames: bool) -> Outcome {
        Sim::new(self, seed)
            .run(frames, &AtomicBool::new(false), None)
            .expect("never cancelled")
    }

    /// `run_with` without frames, with the wall time each stage of the step took.
    pub fn run_timed(&self, seed: u64) -> (Outcome, stages::StageTimes) {
        let mut clock = stages::StageClock::new();
        let o = Sim::new(self, seed)
            .run(false, &AtomicBool::new(false), Some(&mut clock))
            .expect("never cancelled");
        (o, clock.times)
    }

    /// `run_with`, stopping within a simulated second once `cancel` is set (`None`).
    pub fn run_cancellable(&self, seed: u64, frames: bool, cancel: &AtomicBool) -> Option<Outcome> {
        if cancel.load(Ordering::Relaxed) {
            return None;
        }
        Sim::new(self, seed).run(frames, cancel, None)
    }
}
