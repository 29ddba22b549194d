//! Wall time per stage of the step (issue 36: "per-stage timers in `shipevac bench`"),
//! taken only when a caller asks for it (`World::run_timed`): a run without it pays one
//! branch per stage and computes exactly the same.

use std::time::Instant;

/// The stages of one step, in the order `Sim::run` takes them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// People whose response time has come set off.
    Wake,
    /// Stair arrivals, queues and flights.
    Stairs,
    /// Route replanning (each person every route interval).
    Routes,
    /// The deck's motion at each person: apparent acceleration, footing, tipping.
    Motion,
    /// Water on the decks: wading, depth, blocked ways.
    Water,
    /// Desired headings from the route fields.
    Headings,
    /// The neighbour grid rebuilt.
    Grid,
    /// Each walker's acceleration: driving, pair and wall forces, the deck's load.
    Forces,
    /// Moving each walker, openings and arrivals.
    Advance,
    /// Density, the evacuated curve and replay frames.
    Records,
}

impl Stage {
    pub const ALL: [Stage; 10] = [
        Stage::Wake,
        Stage::Stairs,
        Stage::Routes,
        Stage::Motion,
        Stage::Water,
        Stage::Headings,
        Stage::Grid,
        Stage::Forces,
        Stage::Advance,
        Stage::Records,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Wake => "wake",
            Stage::Stairs => "stairs",
            Stage::Routes => "routes",
            Stage::Motion => "deck motion",
            Stage::Water => "water",
            Stage::Headings => "headings",
            Stage::Grid => "neighbour grid",
            Stage::Forces => "forces",
            Stage::Advance => "advance",
            Stage::Records => "records",
        }
    }
}

/// Seconds spent in each stage over a run's steps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageTimes {
    pub seconds: [f64; 10],
    pub steps: u64,
}

impl StageTimes {
    pub fn total(&self) -> f64 {
        self.seconds.iter().sum()
    }

    /// Seconds in `stage`.
    pub fn of(&self, stage: Stage) -> f64 {
        self.seconds[stage as usize]
    }
}

/// A stopwatch over the stages: each `lap` charges the time since the last to a stage.
pub struct StageClock {
    last: Instant,
    pub times: StageTimes,
}

impl StageClock {
    pub fn new() -> StageClock {
        StageClock {
            last: Instant::now(),
            times: StageTimes::default(),
        }
    }

    /// Start a step (the time before it belongs to no stage).
    pub fn start(&mut self) {
        self.last = Instant::now();
        self.times.steps += 1;
    }

    pub fn lap(&mut self, stage: Stage) {
        let now = Instant::now();
        self.times.seconds[stage as usize] += (now - self.last).as_secs_f64();
        self.last = now;
    }
}

impl Default for StageClock {
    fn default() -> Self {
        StageClock::new()
    }
}

/// Charge the time since the last lap to `stage`, when timing.
pub(super) fn lap(clock: &mut Option<&mut StageClock>, stage: Stage) {
    if let Some(c) = clock {
        c.lap(stage);
    }
}
