//! A sweep over sea state × speed × heading: one *question* per sea state ("which speed
//! and heading in this sea?"), its *options* the speeds × headings. Every option runs
//! the same scenario's replications with the same seeds (common random numbers:
//! replication i of every option has the same people in the same cabins, the same
//! response times and the same sea phases, all drawn from seed-derived stream i and
//! from nothing about the grid point), so differences between options are the effect
//! of the ship handling, not of the draw, and the advice compares options pairwise
//! (`analysis::advice`).
//!
//! With auto replications (`analysis::adaptive`) a question runs in rounds: every
//! option its first batch; then more runs for each option whose own statistic is not
//! yet within ±half-width, and for the best option and every option whose margin to it
//! is `not_resolved`, until all is resolved or `max`. Each round's batch sizes follow
//! from the results alone, so the answer is the same for the same seed on any number
//! of threads.
//!
//! `run_question` is the one path: the CLI's `sweep` runs it per sea state, the API runs
//! each sea state's question as one job (`service::sweeps`).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::analysis::adaptive::{Convergence, next_total};
use crate::analysis::advice::{Advice, AdviceSettings, GridPoint, OptionRuns, Verdict, advise_sea};
use crate::analysis::ci::half_width;
use crate::analysis::imo::Assessment;
use crate::analysis::kde::{Kde, kde};
use crate::analysis::stats::{ShareStats, Summary, share_stats, summarize};
use crate::error::FieldError;
use crate::handling::{check_heading_deg, check_speed_kn};
use crate::scenario::{EvalError, Scenario, SeaInput, replication_seed};
use crate::ship::Ship;

/// Largest number of grid points × replications one sweep may ask for.
pub const MAX_SWEEP_RUNS: usize = 100_000;

/// The grid of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Sea states [points, 0–9].
    pub sea_points: Vec<u8>,
    /// Ship speeds [kn].
    pub speeds_kn: Vec<f64>,
    /// Wave headings off the bow [deg].
    pub headings_deg: Vec<f64>,
}

impl Grid {
    /// Every point, sea state slowest, heading fastest.
    pub fn points(&self) -> Vec<GridPoint> {
        let mut v = Vec::new();
        for &sea_points in &self.sea_points {
            for &speed_kn in &self.speeds_kn {
                for &heading_deg in &self.headings_deg {
                    v.push(GridPoint {
                        sea_points,
                        speed_kn,
                        heading_deg,
                    });
                }
            }
        }
        v
    }

    /// Every list has a value and every value is one a scenario accepts; errors name
    /// the list and index (`speeds_kn[1]: …`).
    pub fn validate(&self) -> Result<(), FieldError> {
        let lists = [
            ("sea_points", self.sea_points.len()),
            ("speeds_kn", self.speeds_kn.len()),
            ("headings_deg", self.headings_deg.len()),
        ];
        for (name, n) in lists {
            if n == 0 {
                return Err(FieldError::new(name, "give at least one value"));
            }
        }
        for (i, &points) in self.sea_points.iter().enumerate() {
            SeaInput::Points { points }
                .spec()
                // The list entry is the field, not the scenario's `sea.points`.
                .map_err(|e| FieldError::new(format!("sea_points[{i}]"), e.message))?;
        }
        for (i, &v) in self.speeds_kn.iter().enumerate() {
            check_speed_kn(v).map_err(|e| e.under(&format!("speeds_kn[{i}]")))?;
        }
        for (i, &h) in self.headings_deg.iter().enumerate() {
            check_heading_deg(h).map_err(|e| e.under(&format!("headings_deg[{i}]")))?;
        }
        Ok(())
    }
}

/// A sweep sets each point's sea state, so its base scenario's sea must be one a sea
/// state can replace: a measured motion record (the motion the ship made at one speed
/// and heading) cannot be swept over speeds and headings.
pub fn check_base(base: &Scenario) -> Result<(), FieldError> {
    if matches!(base.sea, SeaInput::Record { .. }) {
        return Err(FieldError::new(
            "scenario.sea",
            "a sweep sets the sea state of each point; a measured motion record holds one \
             speed and heading and cannot be swept (run it as a scenario)",
        ));
    }
    Ok(())
}

/// The base scenario at one grid point: its sea, speed and heading replaced, all else
/// (population, seed, replications) kept.
pub fn point_scenario(base: &Scenario, at: GridPoint) -> Scenario {
    let mut sc = base.clone();
    sc.sea = SeaInput::Points {
        points: at.sea_points,
    };
    sc.speed_kn = at.speed_kn;
    sc.heading_deg = at.heading_deg;
    sc
}

/// One replication of one grid point, as a row of `runs.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunRow {
    #[serde(flatten)]
    pub at: GridPoint,
    pub replication: u32,
    pub seed: u64,
    pub evacuation_time_s: Option<f64>,
    pub agents: usize,
    pub evacuated: usize,
    pub failed: usize,
    pub evacuated_share: f64,
    pub lost_footing_share: f64,
    pub agent_steps: u64,
}

/// Statistics of one grid point, each with its 95 % interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointSummary {
    #[serde(flatten)]
    pub at: GridPoint,
    /// Runs of this option.
    pub replications: u32,
    pub evacuation_time_s: Option<Summary>,
    pub evacuated_share: ShareStats,
    pub failed_mean: f64,
    /// What auto replications did for this option's own statistic (absent when fixed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub convergence: Option<Convergence>,
    pub evacuation_time_kde: Option<Kde>,
    pub evacuated_share_kde: Option<Kde>,
    pub imo: Option<Assessment>,
}

/// One sea state's question: its options' statistics and the advice.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuestionResult {
    pub sea_points: u8,
    pub agents: usize,
    /// Runs over all options.
    pub runs: u64,
    pub agent_steps: u64,
    /// Speeds slowest, headings fastest.
    pub points: Vec<PointSummary>,
    pub advice: Option<Advice>,
    #[serde(skip)]
    pub rows: Vec<RunRow>,
}

/// The whole sweep: every question's points and advice.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepResult {
    pub agents: usize,
    /// The scenario's replications (a number or the auto settings).
    pub replications: crate::scenario::Replications,
    pub tolerance_s: f64,
    /// Runs over the whole sweep.
    pub runs: u64,
    pub grid: Vec<PointSummary>,
    pub advice: Vec<Advice>,
    #[serde(skip)]
    pub rows: Vec<RunRow>,
    /// Agent updates computed over the whole sweep.
    pub agent_steps: u64,
}

fn point_summary(
    sc: &Scenario,
    at: GridPoint,
    rows: &[&RunRow],
    convergence: Option<Convergence>,
    simulated_response: bool,
) -> PointSummary {
    let times: Vec<f64> = rows.iter().filter_map(|r| r.evacuation_time_s).collect();
    let shares: Vec<f64> = rows.iter().map(|r| 100.0 * r.evacuated_share).collect();
    let stats = summarize(&times);
    PointSummary {
        at,
        replications: rows.len() as u32,
        evacuation_time_s: stats,
        evacuated_share: share_stats(
            &rows
                .iter()
                .map(|r| (r.evacuated, r.agents))
                .collect::<Vec<_>>(),
        ),
        failed_mean: rows.iter().map(|r| r.failed as f64).sum::<f64>() / rows.len().max(1) as f64,
        convergence,
        evacuation_time_kde: kde(&times, 200),
        evacuated_share_kde: kde(&shares, 200),
        imo: stats.map(|t| sc.assessment.assess(t.p95, simulated_response)),
    }
}

/// Check a sweep's size: options × most runs each within `MAX_SWEEP_RUNS`.
pub fn check_size(base: &Scenario, grid: &Grid) -> Result<(), FieldError> {
    let total = grid.points().len() as u64 * u64::from(base.replications.max_runs());
    if total as usize > MAX_SWEEP_RUNS {
        return Err(FieldError::new(
            "grid",
            format!("{total} runs exceed the limit of {MAX_SWEEP_RUNS}"),
        ));
    }
    Ok(())
}

/// Run one sea state's question: every speed × heading of `grid` at `sea_points`, until
/// resolved (auto) or the fixed replications. `progress(done, most)` after every run;
/// stops when `cancel` is set.
pub fn run_question(
    base: &Scenario,
    ship: &Ship,
    sea_points: u8,
    grid: &Grid,
    settings: &AdviceSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
    cancel: &AtomicBool,
) -> Result<QuestionResult, EvalError> {
    settings.check()?;
    check_base(base)?;
    base.assessment.validate()?;
    let options: Vec<GridPoint> = grid
        .points()
        .into_iter()
        .filter(|p| p.sea_points == sea_points)
        .collect();
    let mut parsed = Vec::new();
    for &at in &options {
        let sc = point_scenario(base, at);
        let v = sc.parse(ship.clone()).map_err(|e| FieldError {
            message: format!(
                "{} (at the grid point {} points, {} kn, {}°)",
                e.message, at.sea_points, at.speed_kn, at.heading_deg
            ),
            ..e
        })?;
        parsed.push(v);
    }
    let reps = base.replications;
    let auto = reps.auto();
    let most = options.len() as u64 * u64::from(reps.max_runs());
    let done = AtomicU64::new(0);
    let mut rows: Vec<Vec<RunRow>> = vec![Vec::new(); options.len()];
    let mut targets: Vec<u32> = vec![reps.first_batch(); options.len()];
    let mut batches: Vec<Vec<u32>> = vec![Vec::new(); options.len()];
    let tol = settings.tolerance_s;
    loop {
        // This round's runs, all options together, in a fixed order.
        let jobs: Vec<(usize, u32)> = (0..options.len())
            .flat_map(|i| (rows[i].len() as u32..targets[i]).map(move |k| (i, k)))
            .collect();
        if jobs.is_empty() {
            break;
        }
        let new: Option<Vec<RunRow>> = jobs
            .par_iter()
            .map(|&(i, k)| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                let o = parsed[i]
                    .world()
                    .run_with(replication_seed(base.seed, k), false);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, most);
                let n = o.agents.len().max(1) as f64;
                Some(RunRow {
                    at: options[i],
                    replication: k,
                    seed: o.seed,
                    evacuation_time_s: o.evacuation_time_s,
                    agents: o.agents.len(),
                    evacuated: o.evacuated,
                    failed: o.failed,
                    evacuated_share: o.evacuated as f64 / n,
                    lost_footing_share: o.agents.iter().filter(|a| a.slip_events > 0).count()
                        as f64
                        / n,
                    agent_steps: o.agent_steps,
                })
            })
            .collect();
        for (&(i, _), r) in jobs.iter().zip(new.ok_or(EvalError::Cancelled)?) {
            rows[i].push(r);
        }
        for (i, b) in batches.iter_mut().enumerate() {
            if b.last() != Some(&(rows[i].len() as u32)) {
                b.push(rows[i].len() as u32);
            }
        }
        let Some(auto) = auto else { break };
        // Next round: each option's own statistic, then the margins still open.
        let runs = option_runs(&options, &rows);
        for (i, r) in runs.iter().enumerate() {
            let n = rows[i].len() as u32;
            let times: Vec<f64> = r.times_s.iter().flatten().copied().collect();
            let ci = summarize(&times).map_or([None, None], |s| s.get(auto.statistic).1);
            let half = half_width(ci);
            if half.is_none_or(|h| h > auto.half_width_s) {
                targets[i] = targets[i].max(next_total(n, half, auto.half_width_s, auto.max));
            }
        }
        if let Some(adv) = advise_sea(sea_points, &runs, settings, base.seed) {
            let b = options.iter().position(|p| *p == adv.best).unwrap_or(0);
            for c in adv
                .comparisons
                .iter()
                .filter(|c| c.verdict == Verdict::NotResolved)
            {
                let Some(j) = options
                    .iter()
                    .position(|p| p.speed_kn == c.speed_kn && p.heading_deg == c.heading_deg)
                else {
                    continue;
                };
                // Resolved once the half-width is below |d| (excludes 0) or τ − |d|
                // (within ±τ), whichever is easier.
                let d = c.margin_s.abs();
                let aim = (tol - d).max(d).max(tol / 4.0);
                let half = c.margin_ci95.map(|[lo, hi]| 0.5 * (hi - lo));
                let n = rows[j].len().min(rows[b].len()) as u32;
                let want = next_total(n, half, aim, auto.max);
                targets[j] = targets[j].max(want);
                targets[b] = targets[b].max(want);
            }
        }
    }
    let runs = option_runs(&options, &rows);
    let advice = advise_sea(sea_points, &runs, settings, base.seed);
    let points: Vec<PointSummary> = options
        .iter()
        .enumerate()
        .map(|(i, &at)| {
            let sc = parsed[i].scenario();
            let refs: Vec<&RunRow> = rows[i].iter().collect();
            let convergence = auto.map(|a| {
                let times: Vec<f64> = refs.iter().filter_map(|r| r.evacuation_time_s).collect();
                let (v, ci) = summarize(&times).map_or((None, [None, None]), |s| {
                    let (v, ci) = s.get(a.statistic);
                    (Some(v), ci)
                });
                Convergence::new(&a, v, ci, batches[i].clone())
            });
            point_summary(
                sc,
                at,
                &refs,
                convergence,
                parsed[i].world().simulates_response(),
            )
        })
        .collect();
    let rows: Vec<RunRow> = rows.into_iter().flatten().collect();
    Ok(QuestionResult {
        sea_points,
        agents: rows.first().map_or(0, |r| r.agents),
        runs: rows.len() as u64,
        agent_steps: rows.iter().map(|r| r.agent_steps).sum(),
        points,
        advice,
        rows,
    })
}

fn option_runs(options: &[GridPoint], rows: &[Vec<RunRow>]) -> Vec<OptionRuns> {
    options
        .iter()
        .zip(rows)
        .map(|(&at, r)| OptionRuns {
            at,
            times_s: r.iter().map(|r| r.evacuation_time_s).collect(),
        })
        .collect()
}

/// Run the sweep: one question per sea state, in ascending order of the grid's list.
/// `progress(done, most)` is called after every replication.
pub fn run(
    base: &Scenario,
    ship: &Ship,
    grid: &Grid,
    settings: &AdviceSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<SweepResult, FieldError> {
    grid.validate()?;
    check_base(base)?;
    check_size(base, grid)?;
    let most = grid.points().len() as u64 * u64::from(base.replications.max_runs());
    let never = AtomicBool::new(false);
    let mut result = SweepResult {
        agents: 0,
        replications: base.replications,
        tolerance_s: settings.tolerance_s,
        runs: 0,
        grid: Vec::new(),
        advice: Vec::new(),
        rows: Vec::new(),
        agent_steps: 0,
    };
    for &sea in &grid.sea_points {
        let before = result.runs;
        let q = run_question(
            base,
            ship,
            sea,
            grid,
            settings,
            &|d, _| progress(before + d, most),
            &never,
        )
        .map_err(|e| match e {
            EvalError::Invalid(f) => f,
            other => FieldError::new("", other.to_string()),
        })?;
        result.agents = q.agents;
        result.runs += q.runs;
        result.agent_steps += q.agent_steps;
        result.grid.extend(q.points);
        result.advice.extend(q.advice);
        result.rows.extend(q.rows);
    }
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Grid {
        Grid {
            sea_points: vec![3],
            speeds_kn: vec![0.0, 10.0],
            headings_deg: vec![0.0, 90.0],
        }
    }

    #[test]
    fn points_run_sea_slowest_heading_fastest() {
        let p = grid().points();
        assert_eq!(p.len(), 4);
        assert_eq!((p[1].speed_kn, p[1].heading_deg), (0.0, 90.0));
        assert_eq!((p[2].speed_kn, p[2].heading_deg), (10.0, 0.0));
    }

    #[test]
    fn bad_values_are_refused_naming_list_and_index() {
        let mut g = grid();
        g.speeds_kn.push(crate::handling::MAX_SPEED_KN + 1.0);
        assert!(
            g.validate()
                .unwrap_err()
                .to_string()
                .starts_with("speeds_kn[2]: ")
        );
        let mut g = grid();
        g.headings_deg.clear();
        assert!(
            g.validate()
                .unwrap_err()
                .to_string()
                .starts_with("headings_deg: ")
        );
        let mut g = grid();
        g.sea_points.push(12);
        assert!(
            g.validate()
                .unwrap_err()
                .to_string()
                .starts_with("sea_points[1]: ")
        );
    }
}
