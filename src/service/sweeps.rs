//! Sweeps: a grid over sea state × speed × heading around one scenario. Each sea state is
//! one question ("which speed and heading in this sea?") and one job: its options share
//! random numbers and, with auto replications, add runs to the options still in
//! contention, so a question cannot be split over jobs. The grid, its checks, the run
//! and the paired advice are the core's (`crate::sweep::run_question`,
//! `crate::analysis::advice`), the very path `shipevac sweep` takes, so the API gives
//! the same numbers and advice for the same request and seed; this module adds what
//! only the service knows: the jobs' state and the gain over the base scenario's own
//! speed and heading.

use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::analysis::advice::{AdviceSettings, GridPoint};
use crate::analysis::ci::Ci;
use crate::scenario::{EvalError, Scenario};
use crate::ship::Ship;
use crate::sweep::{Grid, run_question};

use super::errors::ApiError;
use super::store::{JobStatus, SweepPoint};
use super::{MAX_SWEEP_POINTS, MAX_SWEEP_REPLICATIONS};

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
    /// How margins are judged (`tolerance_s`, default 10 s).
    #[serde(default)]
    pub advice: AdviceSettings,
}

/// One sea state of a sweep: the body of its job (`{"sweep_question": {…}}`).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Question {
    pub scenario: Scenario,
    pub sea_points: u8,
    pub speeds_kn: Vec<f64>,
    pub headings_deg: Vec<f64>,
    pub advice: AdviceSettings,
}

/// A job's stored body when it is a sweep question.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuestionJob {
    pub sweep_question: Question,
}

impl SweepRequest {
    /// The grid (kept as three flat lists in the body, as the dashboard sends them).
    pub fn grid(&self) -> Grid {
        Grid {
            sea_points: self.sea_points.clone(),
            speeds_kn: self.speeds_kn.clone(),
            headings_deg: self.headings_deg.clone(),
        }
    }

    /// The grid's points, sea state slowest, heading fastest.
    pub fn points(&self) -> Vec<GridPoint> {
        self.grid().points()
    }

    /// Check the grid (the core's checks), the advice settings and the service's limits
    /// on the sweep's size; the base scenario is checked by the caller.
    pub fn validate(&self) -> Result<(), ApiError> {
        self.grid().validate()?;
        crate::sweep::check_base(&self.scenario)?;
        self.advice.check()?;
        self.scenario
            .replications
            .check()
            .map_err(|e| e.under("scenario"))?;
        let n = self.sea_points.len() * self.speeds_kn.len() * self.headings_deg.len();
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

    /// The questions, one per sea state in the order given: job `i` is question `i`.
    pub fn questions(&self) -> Vec<Question> {
        self.sea_points
            .iter()
            .map(|&sea_points| {
                let mut scenario = self.scenario.clone();
                scenario.name = format!(
                    "{} [{sea_points} pts]",
                    if self.name.is_empty() {
                        &self.scenario.name
                    } else {
                        &self.name
                    }
                );
                Question {
                    scenario,
                    sea_points,
                    speeds_kn: self.speeds_kn.clone(),
                    headings_deg: self.headings_deg.clone(),
                    advice: self.advice,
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
                let body =
                    serde_json::to_string(&QuestionJob { sweep_question: q }).unwrap_or_default();
                (name, body)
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
        }
    }

    /// Run it (the core's `run_question`), its result as JSON for the store.
    pub fn run(
        &self,
        ship: Ship,
        progress: &(dyn Fn(f64) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Value, EvalError> {
        let r = run_question(
            &self.scenario,
            &ship,
            self.sea_points,
            &self.grid(),
            &self.advice,
            &|done, most| progress(done as f64 / most.max(1) as f64),
            cancel,
        )?;
        serde_json::to_value(&r)
            .map_err(|e| EvalError::Internal(format!("sweep result does not serialise: {e}")))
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
    pub progress: f64,
    /// Runs of this option.
    pub replications: Option<u32>,
    /// 95th percentile of the evacuation time over replications [s], and its 95 %
    /// interval.
    pub p95_s: Option<f64>,
    pub p95_ci95: Option<Ci>,
    pub mean_s: Option<f64>,
}

/// Advice for one sea state: the core's advice (best option, every margin with its
/// paired interval and verdict, the paragraph for the crew) and the service's
/// additions.
#[derive(Clone, Debug, Serialize)]
pub struct SweepAdvice {
    #[serde(flatten)]
    pub advice: Map<String, Value>,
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
    pub tolerance_s: f64,
    pub points: Vec<PointResult>,
    pub advice: Vec<SweepAdvice>,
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
        let report: Option<Value> = sp
            .report
            .as_deref()
            .and_then(|r| serde_json::from_str(r).ok());
        let stats = |j: usize| report.as_ref().map(|r| &r["points"][j]);
        for (j, &at) in grid
            .iter()
            .skip(i * per_question)
            .take(per_question)
            .enumerate()
        {
            let p = stats(j);
            let t = p.map(|p| &p["evacuation_time_s"]);
            points.push(PointResult {
                at,
                job_id: sp.job.id.clone(),
                status: sp.job.status,
                progress: sp.job.progress,
                replications: p.and_then(|p| p["replications"].as_u64()).map(|n| n as u32),
                p95_s: t.and_then(|t| t["p95"].as_f64()),
                p95_ci95: t.and_then(|t| serde_json::from_value(t["p95_ci95"].clone()).ok()),
                mean_s: t.and_then(|t| t["mean"].as_f64()),
            });
        }
        if let Some(Value::Object(a)) = report.as_ref().map(|r| r["advice"].clone()) {
            let best = a.get("best_p95_s").and_then(Value::as_f64);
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
                gain_over_current_s: current.zip(best).map(|(c, b)| c - b),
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
        tolerance_s: req.advice.tolerance_s,
        points,
        advice,
    }
}
