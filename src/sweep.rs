//! A sweep over sea state × speed × heading: every grid point runs the same scenario's
//! replications with the same seeds (common random numbers: the same people in the same
//! cabins and the same sea phases everywhere, so differences between points are the
//! effect of the sea and the ship handling, not of the draw).

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::advice::{Advice, GridPoint, advise};
use crate::analysis::imo::Assessment;
use crate::analysis::kde::{Kde, kde};
use crate::analysis::stats::{Summary, summarize};
use crate::crowd::outcome::Outcome;
use crate::scenario::{Scenario, SeaInput, replication_seed};
use crate::ship::Ship;

/// Largest number of grid points × replications one sweep may ask for.
pub const MAX_SWEEP_RUNS: usize = 100_000;

/// The grid of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    pub sea_points: Vec<u8>,
    pub speeds_kn: Vec<f64>,
    pub headings_deg: Vec<f64>,
}

impl Grid {
    pub fn points(&self) -> Vec<(u8, f64, f64)> {
        let mut v = Vec::new();
        for &s in &self.sea_points {
            for &k in &self.speeds_kn {
                for &h in &self.headings_deg {
                    v.push((s, k, h));
                }
            }
        }
        v
    }
}

/// One replication of one grid point, as a row of `runs.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunRow {
    pub sea_points: u8,
    pub speed_kn: f64,
    pub heading_deg: f64,
    pub replication: u32,
    pub seed: u64,
    pub evacuation_time_s: Option<f64>,
    pub evacuated: usize,
    pub failed: usize,
    pub evacuated_share: f64,
    pub lost_footing_share: f64,
}

/// Statistics of one grid point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointSummary {
    pub sea_points: u8,
    pub speed_kn: f64,
    pub heading_deg: f64,
    pub evacuation_time_s: Option<Summary>,
    pub evacuated_share_mean: f64,
    pub failed_mean: f64,
    pub evacuation_time_kde: Option<Kde>,
    pub evacuated_share_kde: Option<Kde>,
    pub imo: Option<Assessment>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepResult {
    pub agents: usize,
    pub replications: u32,
    pub grid: Vec<PointSummary>,
    pub advice: Vec<Advice>,
    #[serde(skip)]
    pub rows: Vec<RunRow>,
    /// Agent updates computed over the whole sweep.
    pub agent_steps: u64,
}

fn point_summary(
    sc: &Scenario,
    (s, k, h): (u8, f64, f64),
    outs: &[Outcome],
    simulated_response: bool,
) -> PointSummary {
    let times: Vec<f64> = outs.iter().filter_map(|o| o.evacuation_time_s).collect();
    let shares: Vec<f64> = outs
        .iter()
        .map(|o| 100.0 * o.evacuated as f64 / o.agents.len().max(1) as f64)
        .collect();
    let stats = summarize(&times);
    PointSummary {
        sea_points: s,
        speed_kn: k,
        heading_deg: h,
        evacuation_time_s: stats,
        evacuated_share_mean: shares.iter().sum::<f64>() / shares.len().max(1) as f64 / 100.0,
        failed_mean: outs.iter().map(|o| o.failed as f64).sum::<f64>() / outs.len().max(1) as f64,
        evacuation_time_kde: kde(&times, 200),
        evacuated_share_kde: kde(&shares, 200),
        imo: stats.map(|t| sc.assessment.assess(t.p95, simulated_response)),
    }
}

/// Run the sweep. `progress(done, total)` is called after every replication.
pub fn run(
    base: &Scenario,
    ship: &Ship,
    grid: &Grid,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<SweepResult, String> {
    let points = grid.points();
    if points.is_empty() {
        return Err("grid: needs at least one sea state, speed and heading".into());
    }
    let total = points.len() as u64 * u64::from(base.replications);
    if total as usize > MAX_SWEEP_RUNS {
        return Err(format!(
            "grid: {total} runs exceed the limit of {MAX_SWEEP_RUNS}"
        ));
    }
    base.assessment.validate()?;
    let done = AtomicU64::new(0);
    let mut rows = Vec::new();
    let mut summaries = Vec::new();
    let mut grid_points = Vec::new();
    let mut agent_steps = 0;
    let mut agents = 0;
    for &(s, k, h) in &points {
        let mut sc = base.clone();
        sc.sea = SeaInput::Points { points: s };
        sc.speed_kn = k;
        sc.heading_deg = h;
        let world = sc
            .world(ship.clone())
            .map_err(|e| format!("grid point {s} points, {k} kn, {h}°: {e}"))?;
        let outs: Vec<Outcome> = (0..sc.replications)
            .into_par_iter()
            .map(|r| {
                let o = world.run_with(replication_seed(sc.seed, r), false);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                o
            })
            .collect();
        for (r, o) in outs.iter().enumerate() {
            let n = o.agents.len().max(1) as f64;
            rows.push(RunRow {
                sea_points: s,
                speed_kn: k,
                heading_deg: h,
                replication: r as u32,
                seed: o.seed,
                evacuation_time_s: o.evacuation_time_s,
                evacuated: o.evacuated,
                failed: o.failed,
                evacuated_share: o.evacuated as f64 / n,
                lost_footing_share: o.agents.iter().filter(|a| a.slip_events > 0).count() as f64
                    / n,
            });
            agent_steps += o.agent_steps;
            agents = o.agents.len();
        }
        let simulated_response = world.simulates_response();
        summaries.push(point_summary(&sc, (s, k, h), &outs, simulated_response));
        grid_points.push(GridPoint {
            sea_points: s,
            speed_kn: k,
            heading_deg: h,
            times_s: outs.iter().filter_map(|o| o.evacuation_time_s).collect(),
        });
    }
    Ok(SweepResult {
        agents,
        replications: base.replications,
        grid: summaries,
        advice: advise(&grid_points),
        rows,
        agent_steps,
    })
}
