//! The step loop of one replication: the stages in order every step, then its outcome.

use std::sync::atomic::{AtomicBool, Ordering};

use super::stages::{Stage, StageClock, lap};
use super::{Sim, State};
use crate::crowd::density::DENSITY_DT;
use crate::crowd::neighbours::Neighbour;
use crate::crowd::outcome::{FailureReason, MotionStats, Outcome, Place};
use crate::geometry::Vec2;
use crate::sea::Stat;

/// Steps between counts of the people queueing at stairs (0.1 s at the default dt).
const QUEUE_EVERY: u64 = 10;

impl Sim<'_> {
    /// Run to the end (or `None` when cancelled), charging each stage's wall time to
    /// `clock` when given.
    pub(super) fn run(
        mut self,
        keep_frames: bool,
        cancel: &AtomicBool,
        mut clock: Option<&mut StageClock>,
    ) -> Option<Outcome> {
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
            self.now = t;
            if let Some(c) = clock.as_mut() {
                c.start();
            }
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
            lap(&mut clock, Stage::Wake);
            // Queues at stairs are counted every QUEUE_EVERY steps.
            self.stair_arrivals(t, route_every as u32, step.is_multiple_of(QUEUE_EVERY));
            lap(&mut clock, Stage::Stairs);
            // Reused each step: no allocation inside the step.
            on_deck.clear();
            on_deck.extend((0..self.specs.len()).map(|i| {
                matches!(self.state[i], State::Waiting | State::Walking) || self.walking_on(i, t)
            }));
            for i in 0..self.specs.len() {
                if self.state[i] == State::Walking && (step + i as u64).is_multiple_of(route_every)
                {
                    self.replan(i, route_every as u32);
                    if self.state[i] == State::Failed {
                        remaining -= 1;
                    }
                }
            }
            lap(&mut clock, Stage::Routes);
            self.motion_stage(t, route_every as u32);
            lap(&mut clock, Stage::Motion);
            self.water_stage(t);
            lap(&mut clock, Stage::Water);
            self.headings();
            lap(&mut clock, Stage::Headings);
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
                    walking: state[i] != State::Waiting,
                },
            );
            lap(&mut clock, Stage::Grid);
            for (i, a) in acc.iter_mut().enumerate() {
                *a = if self.state[i] == State::Walking {
                    agent_steps += 1;
                    self.acceleration(i, t)
                } else {
                    Vec2::ZERO
                };
            }
            lap(&mut clock, Stage::Forces);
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
            self.walk_on(t);
            lap(&mut clock, Stage::Advance);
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
            lap(&mut clock, Stage::Records);
        }
        let t_end = step as f64 * dt;
        for i in 0..self.specs.len() {
            if !matches!(self.state[i], State::Done | State::Failed) {
                self.state[i] = State::Failed;
                let place = Place {
                    deck: self.deck[i] as usize,
                    at: [self.pos[i].x, self.pos[i].y],
                };
                self.out[i].failure = Some(if self.trapped_by_water(i, t_end) {
                    self.out[i].trapped_at = Some(place);
                    FailureReason::TrappedByWater
                } else if self.isolated[i] {
                    self.out[i].isolated_at = Some(place);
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
        let last_exit_s = self
            .out
            .iter()
            .filter_map(|o| o.exit_time_s)
            .reduce(f64::max);
        // A run that left someone aboard has no evacuation time (its last exit is only a
        // lower bound of one).
        let everyone_out = evacuated == self.specs.len();
        let time_limited = self
            .out
            .iter()
            .any(|o| o.failure.is_some_and(|f| f != FailureReason::NoRoute));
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
            evacuation_time_s: if everyone_out { last_exit_s } else { None },
            last_exit_s,
            time_limited,
            evacuated_curve: curve,
            curve_dt: curve_every as f64 * dt,
            exits: self
                .exit_stats
                .into_iter()
                .flatten()
                .chain(self.target_stats)
                .collect(),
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
}
