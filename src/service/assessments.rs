//! Assessments (`POST /api/v1/assessments`): the IMO assessment of a ship
//! (`crate::assessment`), queued like a sweep's question. Its job is the coordinator and
//! keeps nothing in memory: each time it is claimed it *joins*, reading the parts stored
//! so far. The first round is the two primary cases' runs, split into part jobs of at
//! most `part_runs` replications that any worker claims; the second, queued once the
//! first is done, the secondary cases' runs, without the stairway the primary runs say
//! they lose; then the report. Each replication is seeded as in `shipevac assess`, so
//! the report is the CLI's for the same request.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::assessment::{
    self, AssessmentReport, AssessmentRequest, Case, CaseRuns, case_result, case_ship, case_world,
    el_plan, lost_for, names_of, run_case,
};
use crate::scenario::{EvalError, ShipRef};
use crate::ship::layout::Ship;

use super::job_body::JobBody;
use super::store::{Job, JobStatus, NewPart, StoredPart};
use super::sweeps::{Join, PartState, part_state};

/// Most runs a part job runs: ten runs of the built-in ship's 1,512 people take about a
/// minute of one core, so a part never holds a worker long.
pub const PART_RUNS: u32 = 10;

/// The body of `POST /api/v1/assessments`: the ship and the request's fields.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssessmentSubmission {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub ship: ShipRef,
    #[serde(default = "default_runs")]
    pub runs: u32,
    #[serde(default = "default_seed")]
    pub seed: u64,
    #[serde(default)]
    pub heel_deg: f64,
    #[serde(default)]
    pub trim_deg: f64,
    #[serde(default)]
    pub embarkation_launching_s: Option<f64>,
    #[serde(default)]
    pub limit_min: Option<f64>,
    #[serde(default)]
    pub main_vertical_zones: Option<u32>,
}

fn default_runs() -> u32 {
    AssessmentRequest::default().runs
}

fn default_seed() -> u64 {
    AssessmentRequest::default().seed
}

impl AssessmentSubmission {
    pub fn request(&self) -> AssessmentRequest {
        AssessmentRequest {
            runs: self.runs,
            seed: self.seed,
            heel_deg: self.heel_deg,
            trim_deg: self.trim_deg,
            embarkation_launching_s: self.embarkation_launching_s,
            limit_min: self.limit_min,
            main_vertical_zones: self.main_vertical_zones,
        }
    }

    /// The job's stored body.
    pub fn job(&self) -> AssessmentJob {
        AssessmentJob {
            name: self.name.clone(),
            ship: self.ship.clone(),
            request: self.request(),
            part_runs: PART_RUNS,
        }
    }
}

/// An assessment's job: what was asked, and the part size fixed when it was queued so
/// that every join replays the same parts.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssessmentJob {
    pub name: String,
    pub ship: ShipRef,
    pub request: AssessmentRequest,
    pub part_runs: u32,
}

/// Some runs of one case of an assessment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssessmentPartRef {
    /// The assessment's job id (its body holds the ship and the request).
    pub assessment: String,
    pub case: Case,
    /// The stair flights a secondary case runs without (its primary runs decide them).
    pub lost: Vec<usize>,
    /// Replications `from..to`.
    pub from: u32,
    pub to: u32,
}

/// The cases of each round: the secondary cases need their primary's runs.
const ROUNDS: [[Case; 2]; 2] = [
    [Case::Night, Case::Day],
    [Case::NightSecondary, Case::DaySecondary],
];

impl AssessmentJob {
    /// The parts of one case, in replication order.
    fn parts(&self, id: &str, case: Case, lost: &[usize]) -> Vec<AssessmentPartRef> {
        let step = self.part_runs.max(1);
        (0..self.request.runs)
            .step_by(step as usize)
            .map(|from| AssessmentPartRef {
                assessment: id.to_string(),
                case,
                lost: lost.to_vec(),
                from,
                to: (from + step).min(self.request.runs),
            })
            .collect()
    }

    /// Join the assessment's job `id` from its stored parts: queue the first round that
    /// has none (`Join::Parts`), or, when both rounds are done, the report
    /// (`Join::Done`). A failed or cancelled part fails the assessment, naming it.
    pub fn join(&self, id: &str, ship: &Ship, stored: &[StoredPart]) -> Result<Join, EvalError> {
        let by_id: HashMap<&str, &StoredPart> = stored.iter().map(|p| (p.id.as_str(), p)).collect();
        let mut runs: HashMap<Case, (Vec<usize>, CaseRuns)> = HashMap::new();
        for round in ROUNDS {
            let want: Vec<(Case, Vec<usize>)> = round
                .iter()
                .map(|&c| {
                    let lost = match runs.get(&c.primary()) {
                        Some((_, primary)) if c.is_secondary() => lost_for(ship, &primary.runs),
                        _ => Vec::new(),
                    };
                    (c, lost)
                })
                .collect();
            let parts: Vec<AssessmentPartRef> = want
                .iter()
                .flat_map(|(c, lost)| self.parts(id, *c, lost))
                .collect();
            if parts.iter().all(|p| !by_id.contains_key(p.id().as_str())) {
                return Ok(Join::Parts(self.new_parts(&parts)));
            }
            for (case, lost) in want {
                let mut figures = CaseRuns::default();
                for p in parts.iter().filter(|p| p.case == case) {
                    let pid = p.id();
                    match part_state(by_id.get(pid.as_str()).copied(), &pid)? {
                        PartState::Done(text) => {
                            let r: CaseRuns = serde_json::from_str(text).map_err(|e| {
                                EvalError::Internal(format!("stored result of part {pid}: {e}"))
                            })?;
                            figures.extend(r);
                        }
                        PartState::Failed(m) => return Ok(Join::Failed(m)),
                    }
                }
                runs.insert(case, (lost, figures));
            }
        }
        let req = &self.request;
        let el = el_plan(ship, req)?;
        let results = Case::ALL
            .iter()
            .map(|c| {
                let (lost, figures) = &runs[c];
                let on = case_ship(ship, lost);
                case_result(*c, &on, figures, req, &el, names_of(ship, lost))
            })
            .collect();
        let report: AssessmentReport = assessment::report(self.ship_name(), req, el, results);
        serde_json::to_value(&report)
            .map(Join::Done)
            .map_err(|e| EvalError::Internal(format!("assessment report does not serialise: {e}")))
    }

    /// How the report names the ship: its reference, or an inline ship's name.
    pub fn ship_name(&self) -> &str {
        match &self.ship {
            ShipRef::Named(n) => n,
            ShipRef::Inline(s) => &s.name,
        }
    }

    fn new_parts(&self, parts: &[AssessmentPartRef]) -> Vec<NewPart> {
        parts
            .iter()
            .map(|p| NewPart {
                id: p.id(),
                name: format!(
                    "{} · {} · runs {}–{}",
                    self.name,
                    p.case.name(),
                    p.from,
                    p.to - 1
                ),
                body: JobBody::AssessmentPart(p.clone()).to_stored(),
            })
            .collect()
    }
}

impl AssessmentPartRef {
    /// The job id of a part: the assessment's, the case and the first replication, the
    /// same in every replay, so a second insert of the same part is refused.
    pub fn id(&self) -> String {
        let case = Case::ALL.iter().position(|&c| c == self.case).unwrap_or(0);
        format!("{}.{case}.{}", self.assessment, self.from)
    }

    /// Run the part on `ship` (the assessment's): its runs' figures as JSON for the
    /// store. `progress` from 0 to 1 over the part's runs.
    pub fn run(
        &self,
        job: &AssessmentJob,
        ship: &Ship,
        progress: &(dyn Fn(f64) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Value, EvalError> {
        let valid = case_world(ship, self.case, &self.lost, &job.request)?;
        let total = f64::from(self.to.saturating_sub(self.from).max(1));
        let done = AtomicU64::new(0);
        let on_run = || progress((done.fetch_add(1, Ordering::Relaxed) + 1) as f64 / total);
        let figures =
            run_case(&valid, self.from..self.to, &on_run, cancel).ok_or(EvalError::Cancelled)?;
        serde_json::to_value(&figures)
            .map_err(|e| EvalError::Internal(format!("part result does not serialise: {e}")))
    }
}

/// What `GET /api/v1/assessments/{id}` serves.
#[derive(Clone, Debug, Serialize)]
pub struct AssessmentView {
    pub id: String,
    pub name: String,
    pub status: JobStatus,
    /// Runs done over the assessment's runs (four cases × `runs`), 1 when done.
    pub progress: f64,
    pub runs_done: u32,
    pub runs_total: u32,
    pub ship: String,
    pub request: AssessmentRequest,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The report, once done (`null` before).
    pub report: Option<Value>,
}

impl AssessmentJob {
    /// The view of this assessment's job from its state, its part jobs and its report.
    pub fn view(&self, job: &Job, parts: &[Job], report: Option<Value>) -> AssessmentView {
        let runs_total = 4 * self.request.runs;
        let by_id: HashMap<&str, &Job> = parts.iter().map(|p| (p.id.as_str(), p)).collect();
        // Every part either round may have (a secondary part's id does not depend on the
        // stairs it loses), each counted by its share done.
        let runs_done: f64 = Case::ALL
            .iter()
            .flat_map(|&c| self.parts(&job.id, c, &[]))
            .filter_map(|p| {
                let j = by_id.get(p.id().as_str())?;
                let share = if j.status == JobStatus::Done {
                    1.0
                } else {
                    j.progress
                };
                Some(share * f64::from(p.to - p.from))
            })
            .sum();
        let done = job.status == JobStatus::Done;
        AssessmentView {
            id: job.id.clone(),
            name: job.name.clone(),
            status: job.status,
            progress: if done {
                1.0
            } else {
                (runs_done / f64::from(runs_total.max(1))).clamp(0.0, 1.0)
            },
            runs_done: if done {
                runs_total
            } else {
                runs_done.floor() as u32
            },
            runs_total,
            ship: self.ship_name().to_string(),
            request: self.request.clone(),
            error: job.error.clone(),
            report,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corridor() -> Ship {
        serde_json::from_str(include_str!("../../tests/data/muster-corridor/ship.json")).unwrap()
    }

    fn job(runs: u32) -> AssessmentJob {
        AssessmentSubmission {
            name: "a".into(),
            ship: ShipRef::Inline(Box::new(corridor())),
            runs,
            seed: 1,
            heel_deg: 0.0,
            trim_deg: 0.0,
            embarkation_launching_s: None,
            limit_min: None,
            main_vertical_zones: None,
        }
        .job()
    }

    /// A stored part: done with its runs (run here), or ended otherwise.
    fn stored(p: &NewPart, a: &AssessmentJob, status: JobStatus) -> StoredPart {
        let JobBody::AssessmentPart(r) = JobBody::parse(&p.body).unwrap() else {
            panic!("{}", p.body)
        };
        let report = (status == JobStatus::Done).then(|| {
            let never = AtomicBool::new(false);
            r.run(a, &corridor(), &|_| {}, &never).unwrap().to_string()
        });
        StoredPart {
            id: p.id.clone(),
            status,
            error: (status == JobStatus::Failed).then(|| "out of memory".into()),
            body: p.body.clone(),
            report,
        }
    }

    fn parts(j: Join) -> Vec<NewPart> {
        match j {
            Join::Parts(p) => p,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_join_queues_the_primary_round_then_the_secondary_then_reports() {
        let a = job(12);
        let ship = corridor();
        let first = parts(a.join("x", &ship, &[]).unwrap());
        let ids: Vec<&str> = first.iter().map(|p| p.id.as_str()).collect();
        assert_eq!(ids, ["x.0.0", "x.0.10", "x.1.0", "x.1.10"]);
        assert_eq!(first[1].name, "a · night · runs 10–11");
        let mut done: Vec<StoredPart> = first
            .iter()
            .map(|p| stored(p, &a, JobStatus::Done))
            .collect();
        let second = parts(a.join("x", &ship, &done).unwrap());
        let ids: Vec<&str> = second.iter().map(|p| p.id.as_str()).collect();
        assert_eq!(ids, ["x.2.0", "x.2.10", "x.3.0", "x.3.10"]);
        done.extend(second.iter().map(|p| stored(p, &a, JobStatus::Done)));
        let Join::Done(report) = a.join("x", &ship, &done).unwrap() else {
            panic!("a report")
        };
        assert_eq!(report["cases"].as_array().unwrap().len(), 4);
        assert_eq!(report["cases"][3]["runs"], 12);
        // A replay of the join over the same rows decides the same.
        let Join::Done(again) = a.join("x", &ship, &done).unwrap() else {
            panic!("a report")
        };
        assert_eq!(again, report);
    }

    #[test]
    fn a_failed_or_cancelled_part_fails_the_assessment_naming_it() {
        let a = job(12);
        let ship = corridor();
        let first = parts(a.join("x", &ship, &[]).unwrap());
        for (status, says) in [
            (JobStatus::Failed, "out of memory (part x.1.0)"),
            (JobStatus::Cancelled, "part x.1.0 was cancelled"),
        ] {
            let rows: Vec<StoredPart> = first
                .iter()
                .map(|p| {
                    let s = if p.id == "x.1.0" {
                        status
                    } else {
                        JobStatus::Done
                    };
                    stored(p, &a, s)
                })
                .collect();
            assert_eq!(
                a.join("x", &ship, &rows).unwrap(),
                Join::Failed(says.into())
            );
        }
        // A round with a part missing is the store's bug, not the user's: an error.
        let rows: Vec<StoredPart> = first[1..]
            .iter()
            .map(|p| stored(p, &a, JobStatus::Done))
            .collect();
        let e = a.join("x", &ship, &rows).unwrap_err().to_string();
        assert!(e.contains("x.0.0 is missing"), "{e}");
    }
}
