//! Routes round water too deep to walk in: as a flooding closes parts of the decks (and
//! opens them again when the water moves), the route fields change with it.
//!
//! The flooding is the same in every run of a scenario, so its route fields are computed
//! once, when the world is built: a quadtree leaf is closed while the water at its centre
//! stands at least `IMPASSABLE_DEPTH_M` deep, and each change in the set of closed leaves
//! over the flooding's samples starts an epoch with its own fields (at most
//! `MAX_EPOCHS`, evenly chosen from the changes when there are more).

use std::sync::Arc;

use crate::crowd::water::{Flooding, IMPASSABLE_DEPTH_M};
use crate::flood::deck_water::depth_m;
use crate::ship::routes::{RouteField, Routes};
use crate::ship::targets::Destination;

/// Most route epochs a flooding gets after the dry one (each costs a Dijkstra over the
/// whole ship per route group).
pub const MAX_EPOCHS: usize = 20;

/// The route fields over a flooding: epoch 0 is the dry ship's, from time −∞.
#[derive(Clone, Debug)]
pub struct WaterRoutes {
    /// Start of each epoch after the dry one [s], increasing.
    starts_s: Vec<f64>,
    /// The fields of each epoch after the dry one, per route key (as `World::fields`).
    fields: Vec<Arc<Vec<RouteField>>>,
}

impl WaterRoutes {
    /// The epochs of `flooding` on `routes`, with fields for each of `keys`; `None` when
    /// no leaf of any deck is ever closed by water.
    pub fn of(routes: &Routes, keys: &[Destination], flooding: &Flooding) -> Option<Self> {
        // (node, deck, area, centre) of every leaf over a floor that can take water
        let mut wet = Vec::new();
        for (d, areas) in flooding.water.iter().enumerate() {
            if areas.is_empty() {
                continue;
            }
            for (leaf, cell) in routes.decks[d].tree.cells.iter().enumerate() {
                let c = cell.centre;
                if let Some(a) = areas.iter().position(|a| a.contains(c.x, c.y)) {
                    wet.push((routes.cell_node(d, leaf), d, a, c));
                }
            }
        }
        let first = flooding.water.iter().flatten().next()?;
        let times = first.times();
        // The closed leaves at each sample, kept where they change.
        let mut changes: Vec<(f64, Vec<usize>)> = Vec::new();
        let mut last: Vec<usize> = Vec::new();
        for (k, &t) in times.iter().enumerate() {
            let closed: Vec<usize> = wet
                .iter()
                .filter(|&&(_, d, a, c)| {
                    let plane = &flooding.water[d][a].planes()[k];
                    depth_m(plane, c.x, c.y) >= IMPASSABLE_DEPTH_M
                })
                .map(|&(node, ..)| node)
                .collect();
            if closed != last {
                changes.push((t, closed.clone()));
                last = closed;
            }
        }
        if changes.is_empty() {
            return None;
        }
        let chosen: Vec<&(f64, Vec<usize>)> = if changes.len() <= MAX_EPOCHS {
            changes.iter().collect()
        } else {
            // evenly spaced, the first and the last change kept
            (0..MAX_EPOCHS)
                .map(|j| &changes[j * (changes.len() - 1) / (MAX_EPOCHS - 1)])
                .collect()
        };
        let mut blocked = vec![false; routes.nodes.len()];
        let fields = chosen
            .iter()
            .map(|(_, closed)| {
                blocked.fill(false);
                for &n in closed {
                    blocked[n] = true;
                }
                Arc::new(
                    keys.iter()
                        .map(|k| routes.field_avoiding(k, &blocked))
                        .collect(),
                )
            })
            .collect();
        Some(WaterRoutes {
            starts_s: chosen.iter().map(|(t, _)| *t).collect(),
            fields,
        })
    }

    /// The epoch in force at time t: 0 (dry) before the first change.
    pub fn epoch_at(&self, t: f64) -> usize {
        self.starts_s.partition_point(|&s| s <= t)
    }

    /// The fields of epoch `e` ≥ 1.
    pub fn fields(&self, e: usize) -> &[RouteField] {
        &self.fields[e - 1]
    }

    /// Number of epochs after the dry one.
    pub fn epochs(&self) -> usize {
        self.starts_s.len()
    }
}
