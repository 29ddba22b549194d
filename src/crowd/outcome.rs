//! What one replication produces: per-agent fates, the evacuated-share curve, flows
//! through exits and stairs, and optionally the trajectories for replay.

use serde::Serialize;

use crate::sea::Stat;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureReason {
    /// No route to safety for `no_route_steps` consecutive steps (the seed's rule).
    NoRoute,
    /// Still on board at the time limit.
    TimeLimit,
    /// Lost footing in a sudden motion (the deck's pull beyond what friction holds) and
    /// still holding on at the time limit.
    NoFooting,
    /// The list beyond what anyone can move on, even on all fours, and no handrail leading
    /// on (`crowd::footing`): isolated where they were at the time limit.
    Isolated,
    /// Standing in water too deep to walk in (`crowd::water::IMPASSABLE_DEPTH_M`) at the
    /// time limit.
    TrappedByWater,
}

/// A point on a deck.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Place {
    /// Deck index.
    pub deck: usize,
    /// Ship frame [m].
    pub at: [f64; 2],
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AgentOutcome {
    /// Index of the population group.
    pub group: usize,
    /// IMO group name, or "custom".
    pub demographic: &'static str,
    pub start_deck: usize,
    pub start: [f64; 2],
    /// Response (pre-movement) time [s].
    pub response_s: f64,
    /// When the agent first walked faster than 0.05 m/s [s].
    pub moving_since_s: Option<f64>,
    /// When the agent reached safety [s].
    pub exit_time_s: Option<f64>,
    /// Id of the exit used (or of the assembly or duty station reached).
    pub exit: Option<String>,
    /// Sent to another assembly station than their own: theirs could not be reached.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub reassigned: bool,
    pub failure: Option<FailureReason>,
    /// Where an isolated person was at the time limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub isolated_at: Option<Place>,
    /// Where a person trapped by water was at the time limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trapped_at: Option<Place>,
    /// Walked on decks [m] (stairs excluded).
    pub distance_m: f64,
    /// Time spent on stairs [s].
    pub stair_time_s: f64,
    /// Time held by the moving deck [s]: without footing (making for, holding or moving
    /// along a handrail) or bracing after a motion-induced interruption.
    pub hold_time_s: f64,
    /// Times the agent lost its footing.
    pub slip_events: u32,
    /// Motion-induced interruptions: times the agent tipped and stopped to brace.
    pub mii_events: u32,
    /// Time walking at at least half the desired speed towards the goal [s].
    pub free_walk_s: f64,
    /// Time slower than that behind other people (queueing) [s].
    pub queued_s: f64,
    /// Time slower than that with nobody ahead: not moving towards the goal with free
    /// space ahead (pinned against a wall, lost the way) [s].
    pub stuck_s: f64,
    /// The longest spell of queueing or being stuck: its length [s], deck and where it
    /// began.
    pub longest_delay: Option<Delay>,
    /// Desired flat speed drawn for the agent [m/s].
    pub speed_flat: f64,
    pub speed_stairs_down: f64,
    pub speed_stairs_up: f64,
}

/// A spell of slow progress of one agent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Delay {
    pub s: f64,
    pub deck: usize,
    pub at: [f64; 2],
}

/// Motion-induced interruptions on one deck of one replication.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct DeckMii {
    pub events: u32,
    /// Time people spent walking on the deck (the exposure) [s].
    pub person_s: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlowStats {
    /// Deck id for an exit, stair id for a stair.
    pub place: String,
    pub id: String,
    pub count: usize,
    pub first_s: Option<f64>,
    pub last_s: Option<f64>,
    /// Largest number of people waiting at its entry at once.
    pub max_waiting: usize,
}

impl FlowStats {
    /// Mean flow between the first and the last passage [p/s].
    pub fn mean_flow(&self) -> Option<f64> {
        match (self.first_s, self.last_s) {
            (Some(a), Some(b)) if b > a && self.count > 1 => {
                Some((self.count - 1) as f64 / (b - a))
            }
            _ => None,
        }
    }
}

/// Positions at one instant: `[agent, deck, x, y]` for everyone on a deck or a stair
/// (on a stair, deck is that of its lower end and x, y are interpolated).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    pub t: f64,
    pub agents: Vec<(u32, u16, f32, f32)>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    pub seed: u64,
    pub agents: Vec<AgentOutcome>,
    /// Time the last person reached safety when everyone did [s]; `None` when someone
    /// was left aboard (the run never finished: see `last_exit_s`).
    pub evacuation_time_s: Option<f64>,
    /// Time the last person who got out did [s]; `None` when nobody did.
    pub last_exit_s: Option<f64>,
    /// The time limit cut the run with someone still aboard (walking, queueing,
    /// isolated or without footing), rather than a lack of any route.
    pub time_limited: bool,
    pub evacuated: usize,
    pub failed: usize,
    /// Number evacuated at t = 0, dt, 2 dt, … (`curve_dt`).
    pub evacuated_curve: Vec<u32>,
    pub curve_dt: f64,
    pub exits: Vec<FlowStats>,
    pub stairs: Vec<FlowStats>,
    /// Simulated time [s] and steps.
    pub sim_time_s: f64,
    pub steps: u64,
    /// Agent updates computed (walking agents × steps): the unit of crowd work.
    pub agent_steps: u64,
    /// The ship motion this replication ran in, over its duration (None: still and level).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionStats>,
    /// Motion-induced interruptions per deck (empty on a still deck).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub mii: Vec<DeckMii>,
    /// Density record per deck (cell counts; see `analysis::density`).
    #[serde(skip)]
    pub density: Vec<crate::crowd::density::DeckDensity>,
    /// Frames for replay, when asked for.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<Frame>,
}

/// Statistics of the motion a replication ran in.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MotionStats {
    pub roll_deg: Stat,
    pub pitch_deg: Stat,
    pub heave_m: Stat,
}
