//! What the report keeps of one replication: a few kilobytes, taken from its outcome
//! as the run ends so that the outcome (≈ 0.3 kB a person) can be dropped and a
//! scenario's memory stays flat in its replications.

use crate::analysis::stats::EvacuationTimes;
use crate::analysis::summary::LastOut;
use crate::crowd::World;
use crate::crowd::outcome::{DeckMii, FailureReason, Frame, MotionStats, Outcome, Place};

/// One replication as the report reads it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunDigest {
    pub seed: u64,
    /// When everyone was out [s]; `None` when someone was left aboard.
    pub evacuation_time_s: Option<f64>,
    /// When the last person who got out did [s].
    pub last_exit_s: Option<f64>,
    /// The time limit cut the run with someone aboard.
    pub time_limited: bool,
    pub evacuated: usize,
    pub failed: usize,
    /// People in the run.
    pub people: usize,
    /// Number evacuated at t = 0, dt, 2 dt, … (`curve_dt`).
    pub evacuated_curve: Vec<u32>,
    pub curve_dt: f64,
    pub last_out: Option<LastOut>,
    /// Longest time anyone was stuck [s].
    pub max_stuck_s: f64,
    /// Time without footing of each person who lost it, in person order [s].
    pub held_s: Vec<f64>,
    /// People who failed: no route, time limit, no footing, isolated, trapped by water.
    pub failures: [usize; 5],
    /// People sent to another assembly station than their own (theirs unreachable).
    pub reassigned: usize,
    /// Where each isolated person was at the time limit: (deck index, x, y).
    pub isolated_at: Vec<Place>,
    /// Where each person trapped by water was at the time limit.
    pub trapped_at: Vec<Place>,
    pub motion: Option<MotionStats>,
    pub mii: Vec<DeckMii>,
    /// Frames for replay (only of the replication asked for).
    pub frames: Vec<Frame>,
}

impl RunDigest {
    /// The evacuation times of `runs`, all of `world` (its time limit).
    pub fn times(world: &World, runs: &[RunDigest]) -> Option<EvacuationTimes> {
        let times: Vec<Option<f64>> = runs.iter().map(|o| o.evacuation_time_s).collect();
        let cut = runs.iter().filter(|o| o.time_limited).count();
        EvacuationTimes::of(&times, cut, world.settings.max_time_s)
    }

    /// The digest of `o`, a run of `world`.
    pub fn of(world: &World, o: &Outcome) -> Self {
        let failed_by = |r: FailureReason| o.agents.iter().filter(|a| a.failure == Some(r)).count();
        RunDigest {
            seed: o.seed,
            evacuation_time_s: o.evacuation_time_s,
            last_exit_s: o.last_exit_s,
            time_limited: o.time_limited,
            evacuated: o.evacuated,
            failed: o.failed,
            people: o.agents.len(),
            evacuated_curve: o.evacuated_curve.clone(),
            curve_dt: o.curve_dt,
            last_out: LastOut::of(world, o),
            max_stuck_s: o.agents.iter().map(|a| a.stuck_s).fold(0.0, f64::max),
            held_s: o
                .agents
                .iter()
                .filter(|a| a.slip_events > 0)
                .map(|a| a.hold_time_s)
                .collect(),
            failures: [
                failed_by(FailureReason::NoRoute),
                failed_by(FailureReason::TimeLimit),
                failed_by(FailureReason::NoFooting),
                failed_by(FailureReason::Isolated),
                failed_by(FailureReason::TrappedByWater),
            ],
            reassigned: o.agents.iter().filter(|a| a.reassigned).count(),
            isolated_at: o.agents.iter().filter_map(|a| a.isolated_at).collect(),
            trapped_at: o.agents.iter().filter_map(|a| a.trapped_at).collect(),
            motion: o.motion,
            mii: o.mii.clone(),
            frames: o.frames.clone(),
        }
    }
}
