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
//! `QuestionPlan` is the one path, a state machine over rounds of *parts* (one option,
//! a contiguous range of replications, at most `PART_RUNS` runs): the CLI's `sweep`
//! runs every part of a round on this machine (`run_question`); the service makes each
//! part a job any worker process claims and replays the plan from the stored parts to
//! decide the next round or assemble the result (`service::sweeps`). Both give the same
//! numbers for the same request and seed, since a run depends only on the option and
//! its replication index and the plan only on the rows.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::analysis::adaptive::{AutoReplications, Convergence, Replications, next_total};
use crate::analysis::advice::{Advice, AdviceSettings, GridPoint, OptionRuns, Verdict, advise_sea};
use crate::analysis::ci::half_width;
use crate::analysis::imo::Assessment;
use crate::analysis::imo::AssessmentInput;
use crate::analysis::kde::{Kde, kde};
use crate::analysis::stats::{ShareStats, Summary, share_stats, summarize};
use crate::error::FieldError;
use crate::scenario::budget::Budgets;
use crate::scenario::handling::{check_heading_deg, check_speed_kn};
use crate::scenario::{EvalError, Scenario, SeaInput, ValidScenario, replication_seed};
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
        // An option listed twice would be compared with itself; headings 360° apart are
        // the same heading.
        once("sea_points", &self.sea_points, |&a, &b| a == b)?;
        once("speeds_kn", &self.speeds_kn, |&a, &b| a == b)?;
        once("headings_deg", &self.headings_deg, |&a: &f64, &b: &f64| {
            a.rem_euclid(360.0) == b.rem_euclid(360.0)
        })?;
        Ok(())
    }
}

/// Every value of `list` once: the error names the repeat and the first.
fn once<T: std::fmt::Display>(
    name: &str,
    list: &[T],
    same: impl Fn(&T, &T) -> bool,
) -> Result<(), FieldError> {
    for (i, v) in list.iter().enumerate() {
        if let Some(first) = list[..i].iter().position(|u| same(u, v)) {
            return Err(FieldError::new(
                format!("{name}[{i}]"),
                format!(
                    "{v} is the same option as {name}[{first}] ({})",
                    list[first]
                ),
            ));
        }
    }
    Ok(())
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

/// One replication of one grid point, as a row of `runs.csv` (and of a stored part's
/// result: `serde_json`'s `float_roundtrip` reads every number back bit for bit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    assessment: &AssessmentInput,
    at: GridPoint,
    rows: &[&RunRow],
    convergence: Option<Convergence>,
    simulated_response: bool,
    ship_zones: usize,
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
        imo: stats.map(|t| {
            let left_behind = rows.iter().filter(|r| r.failed > 0).count() as u32;
            assessment.assess(t.p95, simulated_response, ship_zones, left_behind)
        }),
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

/// Most runs in one part of a question (`QuestionPlan::next_parts`): a part is what one
/// worker claims at a time, so this bounds how long one grid point holds one worker (25
/// runs of the 500-person seed scenario take about a minute on one core) while keeping
/// the per-part cost (building the option's world, one claim and one result row) small
/// against the runs. Auto replications' batches are multiples of 10 runs, so 25 splits
/// a first batch of 20 into one part and a batch of 50 into two.
pub const PART_RUNS: u32 = 25;

/// One part of a question: replications `from..to` of option `option` (an index into
/// `QuestionPlan::options`), in round `round` (the first batch is round 0, each batch
/// auto replications add is the next).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    pub round: u32,
    pub option: usize,
    pub from: u32,
    pub to: u32,
}

/// What a part computed: its runs, replication `from` first, and whether the option's
/// world simulates response times (the IMO assessment needs it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartResult {
    pub rows: Vec<RunRow>,
    pub simulates_response: bool,
    /// The option's ship's main vertical zones (the assessment's limit); 0 in results
    /// stored before it was recorded, which the assessment reads as none drawn.
    #[serde(default)]
    pub vertical_zones: usize,
}

/// Run one part: its replications on the rayon pool (each single-threaded and seeded
/// from the scenario's seed and its index alone, so a part's runs are the same whoever
/// runs them and however the question is split). `on_run` after every run; stops with
/// `Cancelled` when `cancel` is set.
pub fn run_part(
    option: &ValidScenario,
    at: GridPoint,
    part: &PartSpec,
    on_run: &(dyn Fn() + Sync),
    cancel: &AtomicBool,
) -> Result<PartResult, EvalError> {
    let seed = option.scenario().seed;
    let rows: Option<Vec<RunRow>> = (part.from..part.to)
        .into_par_iter()
        .map(|k| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let o = option.world().run_with(replication_seed(seed, k), false);
            on_run();
            let n = o.agents.len().max(1) as f64;
            Some(RunRow {
                at,
                replication: k,
                seed: o.seed,
                evacuation_time_s: o.evacuation_time_s,
                agents: o.agents.len(),
                evacuated: o.evacuated,
                failed: o.failed,
                evacuated_share: o.evacuated as f64 / n,
                lost_footing_share: o.agents.iter().filter(|a| a.slip_events > 0).count() as f64
                    / n,
                agent_steps: o.agent_steps,
            })
        })
        .collect();
    Ok(PartResult {
        rows: rows.ok_or(EvalError::Cancelled)?,
        simulates_response: option.world().simulates_response(),
        vertical_zones: option.world().ship.vertical_zones.len(),
    })
}

/// One sea state's question as a state machine, free of threads and I/O, so that the
/// CLI (all parts on this machine's rayon pool) and the service (each part a job any
/// worker claims, the state kept in the database) run the same decisions and give the
/// same numbers: `next_parts` says what the current round still needs, `absorb` takes
/// the round's results (in any order) and decides the next round (auto replications:
/// the options whose statistic or margin is still open get more runs), `finish` makes
/// the points and the paired advice once `next_parts` is empty.
///
/// Everything it decides follows from the rows absorbed, never from who ran them or
/// when, so replaying the stored parts of a question rebuilds the very same plan (the
/// service's join does that: it keeps no state in memory between rounds).
#[derive(Clone, Debug)]
pub struct QuestionPlan {
    sea_points: u8,
    options: Vec<GridPoint>,
    settings: AdviceSettings,
    replications: Replications,
    seed: u64,
    assessment: AssessmentInput,
    part_runs: u32,
    round: u32,
    /// Per option: its runs so far, replication 0 first.
    rows: Vec<Vec<RunRow>>,
    /// Per option: the runs it must have at the end of this round.
    targets: Vec<u32>,
    /// Per option: its run count after each round (`Convergence::batches`).
    batches: Vec<Vec<u32>>,
    simulates_response: Vec<Option<bool>>,
    /// Per option: its ship's main vertical zones, from its parts.
    vertical_zones: Vec<usize>,
}

impl QuestionPlan {
    /// The plan of every speed × heading of `grid` at `sea_points`, checking what the
    /// question needs beyond each option's own scenario (parsed by whoever runs it);
    /// at most `part_runs` runs per part.
    pub fn new(
        base: &Scenario,
        sea_points: u8,
        grid: &Grid,
        settings: &AdviceSettings,
        part_runs: u32,
    ) -> Result<QuestionPlan, EvalError> {
        settings.check()?;
        check_base(base)?;
        base.assessment.validate()?;
        base.replications.check()?;
        if part_runs == 0 {
            return Err(EvalError::Internal(
                "a part must hold at least one run".into(),
            ));
        }
        let options: Vec<GridPoint> = grid
            .points()
            .into_iter()
            .filter(|p| p.sea_points == sea_points)
            .collect();
        let n = options.len();
        Ok(QuestionPlan {
            sea_points,
            options,
            settings: *settings,
            replications: base.replications,
            seed: base.seed,
            assessment: base.assessment,
            part_runs,
            round: 0,
            rows: vec![Vec::new(); n],
            targets: vec![base.replications.first_batch(); n],
            batches: vec![Vec::new(); n],
            simulates_response: vec![None; n],
            vertical_zones: vec![0; n],
        })
    }

    /// The options, speeds slowest, headings fastest.
    pub fn options(&self) -> &[GridPoint] {
        &self.options
    }

    /// The round `next_parts` belongs to.
    pub fn round(&self) -> u32 {
        self.round
    }

    /// Most runs the question may take (every option at its maximum).
    pub fn most_runs(&self) -> u64 {
        self.options.len() as u64 * u64::from(self.replications.max_runs())
    }

    /// The parts of the current round: per option (in order) the runs it still lacks,
    /// in consecutive ranges of at most `part_runs`. Empty once the question is
    /// resolved (or at its fixed replications).
    pub fn next_parts(&self) -> Vec<PartSpec> {
        let mut parts = Vec::new();
        for (option, rows) in self.rows.iter().enumerate() {
            let mut from = rows.len() as u32;
            while from < self.targets[option] {
                let to = (from + self.part_runs).min(self.targets[option]);
                parts.push(PartSpec {
                    round: self.round,
                    option,
                    from,
                    to,
                });
                from = to;
            }
        }
        parts
    }

    /// Take the results of every part `next_parts` gave (any order), then plan the next
    /// round. Results that are not exactly this round's parts are refused (a bug or a
    /// corrupt store, never the user's input), leaving the plan as it was.
    pub fn absorb(&mut self, mut results: Vec<(PartSpec, PartResult)>) -> Result<(), EvalError> {
        results.sort_by_key(|(p, _)| (p.option, p.from));
        let want = self.next_parts();
        let got: Vec<PartSpec> = results.iter().map(|(p, _)| *p).collect();
        if got != want {
            return Err(EvalError::Internal(format!(
                "round {} of sea state {}: got parts {got:?}, expected {want:?}",
                self.round, self.sea_points
            )));
        }
        for (p, r) in &results {
            let at = self.options[p.option];
            let ks: Vec<u32> = r.rows.iter().map(|r| r.replication).collect();
            if ks != (p.from..p.to).collect::<Vec<_>>() || r.rows.iter().any(|r| r.at != at) {
                return Err(EvalError::Internal(format!(
                    "part {p:?} of sea state {}: its rows are not replications {}..{} at {at:?}",
                    self.sea_points, p.from, p.to
                )));
            }
        }
        for (p, r) in results {
            self.rows[p.option].extend(r.rows);
            self.simulates_response[p.option] = Some(r.simulates_response);
            self.vertical_zones[p.option] = r.vertical_zones;
        }
        for (i, b) in self.batches.iter_mut().enumerate() {
            if b.last() != Some(&(self.rows[i].len() as u32)) {
                b.push(self.rows[i].len() as u32);
            }
        }
        self.round += 1;
        if let Some(auto) = self.replications.auto() {
            self.plan_more(auto);
        }
        Ok(())
    }

    /// Auto replications' next round: each option's own statistic, then the margins
    /// still open (the best option's runs grow with its rivals', so pairs stay paired).
    fn plan_more(&mut self, auto: AutoReplications) {
        let tol = self.settings.tolerance_s;
        let runs = option_runs(&self.options, &self.rows);
        for (i, r) in runs.iter().enumerate() {
            let n = self.rows[i].len() as u32;
            let times: Vec<f64> = r.times_s.iter().flatten().copied().collect();
            let ci = summarize(&times).map_or([None, None], |s| s.get(auto.statistic).1);
            let half = half_width(ci);
            if half.is_none_or(|h| h > auto.half_width_s) {
                self.targets[i] =
                    self.targets[i].max(next_total(n, half, auto.half_width_s, auto.max));
            }
        }
        if let Some(adv) = advise_sea(self.sea_points, &runs, &self.settings, self.seed) {
            let b = self
                .options
                .iter()
                .position(|p| *p == adv.best)
                .unwrap_or(0);
            for c in adv
                .comparisons
                .iter()
                .filter(|c| c.verdict == Verdict::NotResolved)
            {
                let Some(j) = self
                    .options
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
                let n = self.rows[j].len().min(self.rows[b].len()) as u32;
                let want = next_total(n, half, aim, auto.max);
                self.targets[j] = self.targets[j].max(want);
                self.targets[b] = self.targets[b].max(want);
            }
        }
    }

    /// The points and the advice, once `next_parts` is empty.
    pub fn finish(self) -> Result<QuestionResult, EvalError> {
        if !self.next_parts().is_empty() {
            return Err(EvalError::Internal(format!(
                "sea state {}: finished with parts of round {} still to run",
                self.sea_points, self.round
            )));
        }
        let auto = self.replications.auto();
        let runs = option_runs(&self.options, &self.rows);
        let advice = advise_sea(self.sea_points, &runs, &self.settings, self.seed);
        let points: Vec<PointSummary> = self
            .options
            .iter()
            .enumerate()
            .map(|(i, &at)| {
                let refs: Vec<&RunRow> = self.rows[i].iter().collect();
                let convergence = auto.map(|a| {
                    let times: Vec<f64> = refs.iter().filter_map(|r| r.evacuation_time_s).collect();
                    let (v, ci) = summarize(&times).map_or((None, [None, None]), |s| {
                        let (v, ci) = s.get(a.statistic);
                        (Some(v), ci)
                    });
                    Convergence::new(&a, v, ci, self.batches[i].clone())
                });
                point_summary(
                    &self.assessment,
                    at,
                    &refs,
                    convergence,
                    self.simulates_response[i].unwrap_or(false),
                    self.vertical_zones[i],
                )
            })
            .collect();
        let rows: Vec<RunRow> = self.rows.into_iter().flatten().collect();
        Ok(QuestionResult {
            sea_points: self.sea_points,
            agents: rows.first().map_or(0, |r| r.agents),
            runs: rows.len() as u64,
            agent_steps: rows.iter().map(|r| r.agent_steps).sum(),
            points,
            advice,
            rows,
        })
    }
}

/// Parse option `at` of a sweep: the base scenario there, its errors naming the point,
/// sharing the ship and route graph of another option's world `like` when given.
pub fn parse_option_like(
    base: &Scenario,
    ship: &Ship,
    at: GridPoint,
    like: Option<&ValidScenario>,
) -> Result<ValidScenario, FieldError> {
    let sc = point_scenario(base, at);
    match like {
        Some(v) => v.for_point(&sc, &Budgets::default()),
        None => sc.parse(ship.clone()),
    }
    .map_err(|e| FieldError {
        message: format!(
            "{} (at the grid point {} points, {} kn, {}°)",
            e.message, at.sea_points, at.speed_kn, at.heading_deg
        ),
        ..e
    })
}

/// Run one sea state's question on this machine: every speed × heading of `grid` at
/// `sea_points`, round after round of `QuestionPlan`, each round's parts together on
/// the rayon pool. `progress(done, most)` after every run; stops when `cancel` is set.
/// The options share the ship and route graph of `like` when given (another question's
/// world), else of the first option's.
#[allow(clippy::too_many_arguments)]
pub fn run_question(
    base: &Scenario,
    ship: &Ship,
    sea_points: u8,
    grid: &Grid,
    settings: &AdviceSettings,
    like: Option<&ValidScenario>,
    progress: &(dyn Fn(u64, u64) + Sync),
    cancel: &AtomicBool,
) -> Result<QuestionResult, EvalError> {
    let mut plan = QuestionPlan::new(base, sea_points, grid, settings, PART_RUNS)?;
    // The options differ only in how the deck moves: one route graph for all of them.
    let mut parsed: Vec<ValidScenario> = Vec::new();
    for &at in plan.options() {
        parsed.push(parse_option_like(base, ship, at, like.or(parsed.first()))?);
    }
    let most = plan.most_runs();
    let done = AtomicU64::new(0);
    let on_run = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, most);
    loop {
        let parts = plan.next_parts();
        if parts.is_empty() {
            break;
        }
        let options = plan.options();
        let results = parts
            .par_iter()
            .map(|p| run_part(&parsed[p.option], options[p.option], p, &on_run, cancel))
            .collect::<Result<Vec<_>, _>>()?;
        plan.absorb(parts.into_iter().zip(results).collect())?;
    }
    plan.finish()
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
    // Every question sails the same ship: one world build for the whole sweep.
    let first = grid.points().first().copied();
    let template = match first {
        Some(at) => Some(parse_option_like(base, ship, at, None)?),
        None => None,
    };
    for &sea in &grid.sea_points {
        let before = result.runs;
        let q = run_question(
            base,
            ship,
            sea,
            grid,
            settings,
            template.as_ref(),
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
        g.speeds_kn
            .push(crate::scenario::handling::MAX_SPEED_KN + 1.0);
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

    #[test]
    fn an_option_listed_twice_is_refused_headings_a_full_turn_apart_too() {
        let err = |g: Grid| g.validate().unwrap_err().to_string();
        let mut g = grid();
        g.speeds_kn.push(10.0);
        assert!(err(g).starts_with("speeds_kn[2]: 10 is the same option as speeds_kn[1]"));
        let mut g = grid();
        g.headings_deg.push(-270.0);
        assert!(err(g).starts_with("headings_deg[2]: -270 is the same option as headings_deg[1]"));
        let mut g = grid();
        g.sea_points.push(3);
        assert!(err(g).starts_with("sea_points[1]: "));
        let mut g = grid();
        g.headings_deg.push(270.0);
        assert!(
            g.validate().is_ok(),
            "beam seas from port are not from starboard"
        );
    }
}
