//! Sweeps: a grid over sea state × speed × heading around one scenario. Each sea state is
//! one question ("which speed and heading in this sea?") and one job; the question's
//! runs are split into *part* jobs (one option, at most `PART_RUNS` consecutive
//! replications) that any worker process claims, so one grid point never holds one
//! worker for long and a sweep spreads over every worker there is.
//!
//! The question's job is the coordinator, and it keeps nothing in memory: each time it
//! is claimed (at first, then again when the store has ended the last part of a round,
//! `Store::enqueue_parts`) its worker *joins*: it replays the core's plan
//! (`crate::sweep::QuestionPlan`) over the parts stored so far, round by round, and
//! either queues the next round's parts (auto replications) or stores the question's
//! result. The plan decides from the rows alone, so a replay after a crash decides
//! exactly what the lost join decided, and the result is the one `shipevac sweep`
//! computes in-process (`crate::sweep::run_question`) for the same request and seed.
//! This module adds what only the service knows: the job bodies, the parts' ids, the
//! jobs' state and the gain over the base scenario's own speed and heading.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::analysis::advice::{Advice, AdviceSettings, Condition, GridPoint};
use crate::analysis::ci::Ci;
use crate::scenario::{EvalError, Scenario, ValidScenario};
use crate::ship::Ship;
use crate::sweep::{
    Grid, PART_RUNS, PartResult, PartSpec, QuestionPlan, parse_option_like, run_part,
};

use super::config::{MAX_SWEEP_POINTS, MAX_SWEEP_REPLICATIONS};
use super::errors::ApiError;
use super::job_body::JobBody;
pub use super::job_body::{PartRef, Question};
use super::store::{JobStatus, NewPart, StoredPart, SweepPoint};

/// The body of `POST /api/v1/sweeps`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepRequest {
    #[serde(default)]
    pub name: String,
    /// The base scenario; its sea, speed and heading are replaced at each point. Its
    /// `replications` (a number or auto) apply to every option.
    pub scenario: Scenario,
    /// Sea states [points, 0–9]: one question, one advice each.
    pub sea_points: Vec<u8>,
    /// Ship speeds [kn].
    pub speeds_kn: Vec<f64>,
    /// Wave headings off the bow [deg].
    pub headings_deg: Vec<f64>,
    /// A hazard sweep (Kim, Kim & Han 2020's map): the list at the alarm [deg], growing
    /// at each of `heel_rates_deg_per_min` until `final_heel_deg` (default 45°); one
    /// question per sea state × initial heel × heel rate.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub initial_heels_deg: Vec<f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub heel_rates_deg_per_min: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_heel_deg: Option<f64>,
    /// A damage sweep ("muster now, or in ten minutes?"): the alarm this long after the
    /// base scenario's breach [s]; one question per sea state × alarm.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub alarms_after_s: Vec<f64>,
    /// How margins are judged (`tolerance_s`, default 10 s).
    #[serde(default)]
    pub advice: AdviceSettings,
}

impl SweepRequest {
    /// The grid (kept as flat lists in the body, as the dashboard sends them).
    pub fn grid(&self) -> Grid {
        Grid {
            sea_points: self.sea_points.clone(),
            speeds_kn: self.speeds_kn.clone(),
            headings_deg: self.headings_deg.clone(),
            initial_heels_deg: self.initial_heels_deg.clone(),
            heel_rates_deg_per_min: self.heel_rates_deg_per_min.clone(),
            final_heel_deg: self.final_heel_deg,
            alarms_after_s: self.alarms_after_s.clone(),
        }
    }

    /// The grid's points, sea state slowest, heading fastest.
    pub fn points(&self) -> Vec<GridPoint> {
        self.grid().points()
    }

    /// Check the grid (the core's checks), the advice settings and the service's limits
    /// on the sweep's size; the base scenario is checked by the caller.
    pub fn validate(&self) -> Result<(), ApiError> {
        crate::scenario::check_name("name", &self.name)?;
        crate::scenario::check_name("scenario.name", &self.scenario.name)?;
        self.grid().validate()?;
        crate::sweep::check_base(&self.scenario, &self.grid())?;
        self.advice.check()?;
        self.scenario
            .replications
            .check()
            .map_err(|e| e.under("scenario"))?;
        let n = self.points().len();
        if n > MAX_SWEEP_POINTS {
            return Err(ApiError::invalid(
                "sea_points",
                format!("the grid has {n} points, more than the limit of {MAX_SWEEP_POINTS}"),
            ));
        }
        let total = n as u64 * u64::from(self.scenario.replications.max_runs());
        if total > MAX_SWEEP_REPLICATIONS {
            return Err(ApiError::invalid(
                "scenario.replications",
                format!(
                    "up to {total} replications over the grid exceed the limit of \
                     {MAX_SWEEP_REPLICATIONS}"
                ),
            ));
        }
        Ok(())
    }

    /// The questions, one per sea state (× initial heel × heel rate on a hazard sweep)
    /// in the grid's order: job `i` is question `i`.
    pub fn questions(&self) -> Vec<Question> {
        self.grid()
            .conditions()
            .into_iter()
            .map(|c| {
                let mut scenario = self.scenario.clone();
                let mut list = match (c.initial_heel_deg, c.heel_rate_deg_per_min) {
                    (Some(h), Some(r)) => format!(", list {h}° + {r}°/min"),
                    _ => String::new(),
                };
                if let Some(a) = c.alarm_after_s {
                    list.push_str(&format!(", alarm +{a} s"));
                }
                scenario.name = format!(
                    "{} [{} pts{list}]",
                    if self.name.is_empty() {
                        &self.scenario.name
                    } else {
                        &self.name
                    },
                    c.sea_points
                );
                Question {
                    scenario,
                    sea_points: c.sea_points,
                    speeds_kn: self.speeds_kn.clone(),
                    headings_deg: self.headings_deg.clone(),
                    initial_heel_deg: c.initial_heel_deg,
                    heel_rate_deg_per_min: c.heel_rate_deg_per_min,
                    final_heel_deg: c.initial_heel_deg.and(self.final_heel_deg),
                    alarm_after_s: c.alarm_after_s,
                    advice: self.advice,
                    part_runs: PART_RUNS,
                }
            })
            .collect()
    }

    /// Each question's job name and stored body.
    pub fn job_bodies(&self) -> Vec<(String, String)> {
        self.questions()
            .into_iter()
            .map(|q| {
                let name = q.scenario.name.clone();
                (name, JobBody::SweepQuestion(q).to_stored())
            })
            .collect()
    }
}

impl Question {
    /// The grid of this question alone.
    pub fn grid(&self) -> Grid {
        Grid {
            sea_points: vec![self.sea_points],
            speeds_kn: self.speeds_kn.clone(),
            headings_deg: self.headings_deg.clone(),
            initial_heels_deg: self.initial_heel_deg.into_iter().collect(),
            heel_rates_deg_per_min: self.heel_rate_deg_per_min.into_iter().collect(),
            final_heel_deg: self.final_heel_deg,
            alarms_after_s: self.alarm_after_s.into_iter().collect(),
        }
    }

    /// What this question holds fixed: its sea state and list.
    pub fn condition(&self) -> Condition {
        Condition {
            sea_points: self.sea_points,
            initial_heel_deg: self.initial_heel_deg,
            heel_rate_deg_per_min: self.heel_rate_deg_per_min,
            alarm_after_s: self.alarm_after_s,
        }
    }

    /// The core's plan of this question.
    pub fn plan(&self) -> Result<QuestionPlan, EvalError> {
        QuestionPlan::new(
            &self.scenario,
            self.condition(),
            &self.grid(),
            &self.advice,
            self.part_runs,
        )
    }

    /// Join the question's job `id` from its stored parts: replay the plan over every
    /// round whose parts are all done; then queue the first round that has none
    /// (`Join::Parts`), or, when the plan needs no more runs, its result as JSON for the
    /// store (`Join::Done`). A failed or cancelled part fails the question, naming it.
    pub fn join(&self, id: &str, stored: &[StoredPart]) -> Result<Join, EvalError> {
        let mut plan = self.plan()?;
        let by_id: HashMap<&str, &StoredPart> = stored.iter().map(|p| (p.id.as_str(), p)).collect();
        loop {
            let want = plan.next_parts();
            if want.is_empty() {
                let r = plan.finish()?;
                return serde_json::to_value(&r).map(Join::Done).map_err(|e| {
                    EvalError::Internal(format!("sweep result does not serialise: {e}"))
                });
            }
            let ids: Vec<String> = want.iter().map(|p| part_id(id, p)).collect();
            if ids.iter().all(|i| !by_id.contains_key(i.as_str())) {
                return Ok(Join::Parts(self.new_parts(id, &want)));
            }
            let mut results = Vec::with_capacity(want.len());
            for (spec, pid) in want.iter().zip(&ids) {
                match part_state(by_id.get(pid.as_str()).copied(), pid)? {
                    PartState::Done(text) => {
                        let r: PartResult = serde_json::from_str(text).map_err(|e| {
                            EvalError::Internal(format!("stored result of part {pid}: {e}"))
                        })?;
                        results.push((*spec, r));
                    }
                    PartState::Failed(m) => return Ok(Join::Failed(m)),
                }
            }
            plan.absorb(results)?;
        }
    }

    /// The part jobs of one round: id, name and body each.
    fn new_parts(&self, id: &str, parts: &[PartSpec]) -> Vec<NewPart> {
        let options = self.grid().points();
        parts
            .iter()
            .map(|p| {
                let at = options[p.option];
                NewPart {
                    id: part_id(id, p),
                    name: format!(
                        "{} · {} kn, {}° · runs {}–{}",
                        self.scenario.name,
                        at.speed_kn,
                        at.heading_deg,
                        p.from,
                        p.to - 1
                    ),
                    body: JobBody::SweepPart(PartRef {
                        question: id.to_string(),
                        part: *p,
                    })
                    .to_stored(),
                }
            })
            .collect()
    }
}

/// A part of a round as its join finds it, once some of the round's parts are stored.
pub enum PartState<'a> {
    /// Done, with its stored result.
    Done(&'a str),
    /// Failed or cancelled: the job it is part of fails with this message.
    Failed(String),
}

/// The state of the part `pid` of a round with stored parts: done or ended otherwise; an
/// error when it is missing or still open, which the store's settling never allows.
pub fn part_state<'a>(p: Option<&'a StoredPart>, pid: &str) -> Result<PartState<'a>, EvalError> {
    let Some(p) = p else {
        return Err(EvalError::Internal(format!(
            "part {pid} is missing while others of its round are stored"
        )));
    };
    match p.status {
        JobStatus::Done => Ok(PartState::Done(p.report.as_deref().unwrap_or_default())),
        JobStatus::Failed => Ok(PartState::Failed(format!(
            "{} (part {pid})",
            p.error.as_deref().unwrap_or("failed")
        ))),
        JobStatus::Cancelled => Ok(PartState::Failed(format!("part {pid} was cancelled"))),
        s @ (JobStatus::Queued | JobStatus::Running) => Err(EvalError::Internal(format!(
            "part {pid} is still {} at the join",
            s.as_str()
        ))),
    }
}

/// What a join decided.
#[derive(Clone, Debug, PartialEq)]
pub enum Join {
    /// Queue these parts (the next round) and wait for them.
    Parts(Vec<NewPart>),
    /// The question's result (`crate::sweep::QuestionResult` as JSON).
    Done(Value),
    /// A part failed or was cancelled: the question fails with this message.
    Failed(String),
}

/// The job id of a part: its question's, the round, the option and the first
/// replication, so that it is the same in every replay of the plan and a second insert
/// of the same part is refused by the primary key.
pub fn part_id(question: &str, p: &PartSpec) -> String {
    format!("{question}.{}.{}.{}", p.round, p.option, p.from)
}

/// The last option this process parsed, with its question's id. The parts of a question
/// differ only in sea, speed and heading, so a worker builds the ship's route graph once
/// per question instead of once per part (0.6 s on the built-in ship, as long as a
/// part's runs of 100 people); the world is the same as a full parse
/// (`ValidScenario::for_point`).
type ParsedOption = (String, Arc<ValidScenario>);
static LAST_OPTION: Mutex<Option<ParsedOption>> = Mutex::new(None);

impl PartRef {
    /// Run the part of `question` on `ship`: parse its option (errors name the grid
    /// point) and run its replications (`crate::sweep::run_part`); its result as JSON
    /// for the store. `progress` from 0 to 1 over the part's runs.
    pub fn run(
        &self,
        question: &Question,
        ship: &Ship,
        progress: &(dyn Fn(f64) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Value, EvalError> {
        let p = &self.part;
        let at = *question.grid().points().get(p.option).ok_or_else(|| {
            EvalError::Internal(format!(
                "part {p:?}: the question has no option {}",
                p.option
            ))
        })?;
        let like = LAST_OPTION
            .lock()
            .ok()
            .and_then(|g| g.as_ref().filter(|(q, _)| *q == self.question).cloned());
        let option = Arc::new(parse_option_like(
            &question.scenario,
            &question.grid(),
            ship,
            at,
            like.as_ref().map(|(_, v)| v.as_ref()),
        )?);
        if let Ok(mut g) = LAST_OPTION.lock() {
            *g = Some((self.question.clone(), option.clone()));
        }
        let total = f64::from(p.to.saturating_sub(p.from).max(1));
        let done = AtomicU64::new(0);
        let r = run_part(
            &option,
            at,
            p,
            &|| progress((done.fetch_add(1, Ordering::Relaxed) + 1) as f64 / total),
            cancel,
        )?;
        serde_json::to_value(&r)
            .map_err(|e| EvalError::Internal(format!("part result does not serialise: {e}")))
    }
}

/// One point of `GET /api/v1/sweeps/{id}`.
#[derive(Clone, Debug, Serialize)]
pub struct PointResult {
    #[serde(flatten)]
    pub at: GridPoint,
    /// The job of this point's sea state.
    pub job_id: String,
    pub status: JobStatus,
    /// The sea state's parts done over parts queued so far (auto replications queue
    /// more rounds, so it may step back), 1 when done.
    pub progress: f64,
    /// Runs of this option.
    pub replications: Option<u32>,
    /// 95th percentile of the evacuation time over all replications [s] (`null` before
    /// any, or not reached: too many runs left people aboard), and its 95 % interval.
    pub p95_s: Option<f64>,
    pub p95_ci95: Option<Ci>,
    /// Mean evacuation time of the runs with everyone out [s].
    pub mean_s: Option<f64>,
    /// Mean share of people evacuated per run [0–1], and of people isolated by the
    /// list (a hazard sweep's map).
    pub evacuated_share_mean: Option<f64>,
    pub isolated_mean: Option<f64>,
}

/// Advice for one sea state: the core's advice (best option, every margin with its
/// paired interval and verdict, the paragraph for the crew) and the service's
/// additions.
#[derive(Clone, Debug, Serialize)]
pub struct SweepAdvice {
    #[serde(flatten)]
    pub advice: Advice,
    /// Present when the base scenario's speed and heading are on the grid: how much the
    /// best choice gains over them [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain_over_current_s: Option<f64>,
    /// The question's job finished (advice is only given then).
    pub complete: bool,
}

/// The whole sweep view.
#[derive(Clone, Debug, Serialize)]
pub struct SweepView {
    pub id: String,
    pub name: String,
    /// `done` when every point is final, else `running`.
    pub status: &'static str,
    pub points_total: usize,
    pub points_done: usize,
    /// Part jobs queued so far over every sea state (auto replications add rounds as
    /// they go), and how many are done.
    pub parts_known: i64,
    pub parts_done: i64,
    pub tolerance_s: f64,
    pub points: Vec<PointResult>,
    pub advice: Vec<SweepAdvice>,
}

/// What `GET /api/v1/sweeps/{id}/events` sends: the sweep's state and its counts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepEvent {
    pub id: String,
    /// `done` when every sea state is final, else `running`.
    pub status: &'static str,
    pub points_total: usize,
    pub points_done: usize,
    /// Part jobs queued so far (auto replications add rounds) and those done.
    pub parts_known: i64,
    pub parts_done: i64,
}

impl From<&SweepView> for SweepEvent {
    fn from(v: &SweepView) -> SweepEvent {
        SweepEvent {
            id: v.id.clone(),
            status: v.status,
            points_total: v.points_total,
            points_done: v.points_done,
            parts_known: v.parts_known,
            parts_done: v.parts_done,
        }
    }
}

/// What `view` reads of a question's stored result, `crate::sweep::QuestionResult`
/// (which the core only serialises; its `PointSummary` and `analysis::stats::Summary`
/// derive no `Deserialize`): each option's runs and evacuation-time statistics, in grid
/// order, and the advice.
#[derive(Deserialize)]
struct StoredQuestion {
    points: Vec<StoredPoint>,
    advice: Option<Advice>,
}

/// What `view` reads of a stored `crate::sweep::PointSummary`.
#[derive(Deserialize)]
struct StoredPoint {
    replications: u32,
    evacuation_time_s: Option<StoredTimes>,
    evacuated_share: Option<StoredShare>,
    /// Absent in results stored before it was counted.
    #[serde(default)]
    isolated_mean: f64,
}

/// What `view` reads of a stored `crate::analysis::stats::ShareStats`.
#[derive(Deserialize)]
struct StoredShare {
    mean: f64,
}

/// What `view` reads of a stored `crate::analysis::stats::EvacuationTimes` [s]: p95 over
/// all runs (`null`: not reached), and the complete runs' mean.
#[derive(Deserialize)]
struct StoredTimes {
    p95: Option<f64>,
    p95_ci95: Ci,
    #[serde(default)]
    complete: Option<StoredComplete>,
}

#[derive(Deserialize)]
struct StoredComplete {
    mean: f64,
}

/// Assemble the view of a stored sweep: point `j` of question `i`'s stored result is
/// the `j`-th speed × heading of sea state `i`.
pub fn view(id: &str, req: &SweepRequest, stored: &[SweepPoint]) -> SweepView {
    let per_question = req.speeds_kn.len() * req.headings_deg.len();
    let grid = req.points();
    let mut points = Vec::new();
    let mut advice = Vec::new();
    for sp in stored {
        let Ok(i) = usize::try_from(sp.index) else {
            continue;
        };
        // A result that does not read (written by a version with other fields) shows
        // as a point without statistics rather than failing the whole view.
        let report: Option<StoredQuestion> = sp
            .report
            .as_deref()
            .and_then(|r| serde_json::from_str(r).ok());
        for (j, &at) in grid
            .iter()
            .skip(i * per_question)
            .take(per_question)
            .enumerate()
        {
            let p = report.as_ref().and_then(|r| r.points.get(j));
            let t = p.and_then(|p| p.evacuation_time_s.as_ref());
            points.push(PointResult {
                at,
                job_id: sp.job.id.clone(),
                status: sp.job.status,
                progress: if sp.job.status == JobStatus::Done {
                    1.0
                } else if sp.parts_known > 0 {
                    sp.parts_done as f64 / sp.parts_known as f64
                } else {
                    sp.job.progress
                },
                replications: p.map(|p| p.replications),
                p95_s: t.and_then(|t| t.p95),
                p95_ci95: t.map(|t| t.p95_ci95),
                mean_s: t.and_then(|t| t.complete.as_ref()).map(|c| c.mean),
                evacuated_share_mean: p.and_then(|p| p.evacuated_share.as_ref().map(|s| s.mean)),
                isolated_mean: p.map(|p| p.isolated_mean),
            });
        }
        if let Some(a) = report.and_then(|r| r.advice) {
            let current = points
                .iter()
                .rev()
                .take(per_question)
                .find(|p| {
                    p.at.speed_kn == req.scenario.speed_kn
                        && p.at.heading_deg == req.scenario.heading_deg
                })
                .and_then(|p| p.p95_s);
            advice.push(SweepAdvice {
                gain_over_current_s: current.zip(a.best_p95_s).map(|(c, b)| c - b),
                complete: sp.job.status.is_final(),
                advice: a,
            });
        }
    }
    let done = points.iter().filter(|p| p.status.is_final()).count();
    SweepView {
        id: id.to_string(),
        name: req.name.clone(),
        status: if done == points.len() {
            "done"
        } else {
            "running"
        },
        points_total: points.len(),
        points_done: done,
        parts_known: stored.iter().map(|p| p.parts_known).sum(),
        parts_done: stored.iter().map(|p| p.parts_done).sum(),
        tolerance_s: req.advice.tolerance_s,
        points,
        advice,
    }
}
