//! What a replication keeps besides positions: replay frames, density, each walker's delays.

use super::{Sim, State};
use crate::crowd::outcome::{Delay, Frame};
use crate::geometry::Vec2;

/// Progress towards the goal below this share of the desired speed is a delay [-].
const DELAYED_BELOW: f64 = 0.5;

impl Sim<'_> {
    pub(super) fn frame(&self, t: f64) -> Frame {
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

    /// Count everyone on each deck into its density grid.
    pub(super) fn record_density(&mut self) {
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

    /// Where agent i's step went: free walking, queueing behind others, stuck with free
    /// space ahead, or held by the deck (counted in the motion stage).
    pub(super) fn account(&mut self, i: usize, progress: f64, t: f64) {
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
    pub(super) fn end_spell(&mut self, i: usize) {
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
