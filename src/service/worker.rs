//! The worker: claim one job, run its simulation on the blocking pool, store the outcome.
//! `run_one` reports `Ran` or `Empty` so tests can drain the queue without sleeping;
//! `worker` loops over it and sleeps on the queue's `Notify` when there is nothing to do.

use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

use serde_json::Value;

use crate::budget::Budgets;
use crate::scenario::{EvalError, Scenario, ShipRef, evaluate_within};
use crate::ship::builtin;
use crate::ship::layout::Ship;

use super::assessments::{AssessmentJob, AssessmentPartRef};
use super::errors::ApiError;
use super::job_body::{BodyError, JobBody, PartRef, Question};
use super::records;
use super::state::{AppState, JobEvent, Runner};
use super::store::{JobStatus, NewPart, ReportParts, Store, StoreError, StoredPart};
use super::sweeps::Join;

/// The production runner within the default budgets.
pub fn evaluate_runner() -> Runner {
    budgeted_runner(Budgets::default())
}

/// The production runner: the full simulation within `budgets`, its report as JSON.
pub fn budgeted_runner(budgets: Budgets) -> Runner {
    Arc::new(move |sc, ship, progress, cancel| {
        let report = evaluate_within(sc, ship, &budgets, progress, cancel)?;
        serde_json::to_value(&report)
            .map_err(|e| EvalError::Internal(format!("report does not serialise: {e}")))
    })
}

/// How often progress is written to the store and sent to listeners (and the lease
/// renewed: at most a third of the lease, so two missed beats do not lose it).
pub const PROGRESS_INTERVAL: Duration = Duration::from_secs(1);

/// Split a report into what `GET …/result` serves and the parts served on their own.
pub fn split_report(mut report: Value) -> ReportParts {
    let mut take = |key: &str| {
        report
            .as_object_mut()
            .and_then(|o| o.remove(key))
            .filter(|v| !v.is_null())
            .map(|v| v.to_string())
    };
    let bottlenecks = take("bottlenecks");
    let trajectories = take("trajectories");
    ReportParts {
        report: report.to_string(),
        bottlenecks,
        trajectories,
    }
}

/// What a claimed job runs: its stored body with what it needs from other rows.
enum Task {
    Scenario(Scenario),
    /// A sweep question's join, over its parts stored so far.
    Question(Question, Vec<StoredPart>),
    /// A part of the question with this body.
    Part(PartRef, Box<Question>),
    /// An assessment's join, over its parts stored so far.
    Assessment(Box<AssessmentJob>, Vec<StoredPart>),
    /// A part of the assessment with this body.
    AssessmentPart(AssessmentPartRef, Box<AssessmentJob>),
}

/// What the blocking work of a job ended with.
enum Outcome {
    Report(Value),
    /// A join queued (to queue) the next round of its question.
    Parts(Vec<NewPart>),
    /// A join found a failed part: the question fails with this message.
    Failed(String),
}

impl From<Join> for Outcome {
    fn from(j: Join) -> Outcome {
        match j {
            Join::Parts(p) => Outcome::Parts(p),
            Join::Done(r) => Outcome::Report(r),
            Join::Failed(m) => Outcome::Failed(m),
        }
    }
}

/// What one call of `run_one` did.
#[derive(Clone, Debug, PartialEq)]
pub enum Ran {
    /// Ran a job; it ended in this state.
    Job(String, JobStatus),
    /// The queue was empty.
    Empty,
}

/// The ship a reference names: built-in, uploaded (`ship:ID`) or inline. File paths are
/// never opened: the service is reachable from the network.
pub async fn resolve_ship(store: &dyn Store, r: &ShipRef) -> Result<Ship, ApiError> {
    match r {
        ShipRef::Inline(s) => Ok((**s).clone()),
        ShipRef::Named(n) => {
            if let Some(name) = n.strip_prefix("builtin:") {
                builtin::get(name).map_err(ApiError::from)
            } else if n.starts_with("ship:") {
                let stored = store
                    .ship(n)
                    .await?
                    .ok_or_else(|| ApiError::invalid("ship", format!("no uploaded ship {n:?}")))?;
                serde_json::from_str(&stored.body)
                    .map_err(|e| ApiError::Internal(format!("stored ship {n}: {e}")))
            } else {
                Err(ApiError::invalid(
                    "ship",
                    format!(
                        "unknown ship reference {n:?}: use \"builtin:NAME\", \"ship:ID\" \
                     (from POST /api/v1/ships) or an inline ship; file paths are not accepted"
                    ),
                ))
            }
        }
    }
}

fn publish(state: &AppState, ev: JobEvent) {
    // No listener is fine.
    let _ = state.events.send(ev);
}

/// Publish the job's current state (after a change made outside the worker).
pub async fn publish_job(state: &AppState, id: &str) {
    if let Ok(Some(job)) = state.store.job(id).await {
        publish(state, JobEvent::from(&job));
    }
}

/// Claim the oldest queued job and run it to its end.
pub async fn run_one(state: &AppState) -> Result<Ran, StoreError> {
    let (worker, lease) = (&state.config.worker_name, state.config.lease);
    let Some(claimed) = state
        .store
        .claim_limited(worker, lease, state.config.max_attempts)
        .await?
    else {
        return Ok(Ran::Empty);
    };
    let (id, attempt) = (claimed.id.clone(), claimed.attempt);
    let cancel = Arc::new(AtomicBool::new(false));
    state
        .running
        .lock()
        .expect("running map")
        .insert(id.clone(), (attempt, cancel.clone()));
    tracing::info!(job = %id, attempt, "job started");
    publish_job(state, &id).await;
    let status = run_claimed(state, &id, attempt, &claimed.body, cancel).await;
    state.running.lock().expect("running map").remove(&id);

    let status = match status {
        Ok(s) => s,
        Err(e) => {
            // The store failed mid-job: put it back rather than lose it.
            let _ = state.store.requeue(&id, attempt).await;
            return Err(e);
        }
    };
    let final_status = state.store.job(&id).await?.map_or(status, |j| j.status);
    tracing::info!(job = %id, status = final_status.as_str(), "job ended");
    publish_job(state, &id).await;
    Ok(Ran::Job(id, final_status))
}

/// Why a claimed job's rows do not make a task.
#[derive(Debug, thiserror::Error)]
enum TaskError {
    #[error(transparent)]
    Body(#[from] BodyError),
    #[error("no job {0:?} for this part")]
    NoQuestion(String),
    #[error("job {0:?} is not what its part belongs to")]
    NotAQuestion(String),
    #[error("job {id}: {source}")]
    Question { id: String, source: BodyError },
    /// Not the job's fault: it goes back to the queue.
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// What the job `id` with the stored `body` runs.
async fn task(state: &AppState, id: &str, body: &str) -> Result<Task, TaskError> {
    Ok(match JobBody::parse(body)? {
        JobBody::Scenario(sc) => Task::Scenario(sc),
        JobBody::SweepQuestion(q) => Task::Question(q, state.store.parts(id).await?),
        JobBody::SweepPart(p) => match parent(state, &p.question).await? {
            JobBody::SweepQuestion(q) => Task::Part(p, Box::new(q)),
            _ => return Err(TaskError::NotAQuestion(p.question)),
        },
        JobBody::Assessment(a) => Task::Assessment(Box::new(a), state.store.parts(id).await?),
        JobBody::AssessmentPart(p) => match parent(state, &p.assessment).await? {
            JobBody::Assessment(a) => Task::AssessmentPart(p, Box::new(a)),
            _ => return Err(TaskError::NotAQuestion(p.assessment)),
        },
    })
}

/// The body of the job `id` a part belongs to.
async fn parent(state: &AppState, id: &str) -> Result<JobBody, TaskError> {
    let text = (state.store.scenario(id).await?).ok_or_else(|| TaskError::NoQuestion(id.into()))?;
    JobBody::parse(&text).map_err(|source| TaskError::Question {
        id: id.to_string(),
        source,
    })
}

async fn run_claimed(
    state: &AppState,
    id: &str,
    attempt: i64,
    body: &str,
    cancel: Arc<AtomicBool>,
) -> Result<JobStatus, StoreError> {
    let mut job = match task(state, id, body).await {
        Ok(t) => t,
        Err(TaskError::Store(e)) => return Err(e),
        Err(e) => {
            state
                .store
                .finish_failed(id, attempt, &e.to_string())
                .await?;
            return Ok(JobStatus::Failed);
        }
    };
    // A motion record named by id: exactly the stored text, checked against its digest.
    if let Task::Scenario(sc) = &mut job
        && let Err(e) = records::attach(state.store.as_ref(), sc).await
    {
        state
            .store
            .finish_failed(id, attempt, &e.to_string())
            .await?;
        return Ok(JobStatus::Failed);
    }
    // A sweep's join simulates nothing: it needs no ship (an assessment's reads its
    // muster list and stairs).
    let ship_ref = match &job {
        Task::Scenario(sc) => Some(&sc.ship),
        Task::Part(_, q) => Some(&q.scenario.ship),
        Task::Question(..) => None,
        Task::Assessment(a, _) | Task::AssessmentPart(_, a) => Some(&a.ship),
    };
    let ship = match ship_ref {
        None => None,
        Some(r) => match resolve_ship(state.store.as_ref(), r).await {
            Ok(s) => Some(s),
            Err(e) => {
                state
                    .store
                    .finish_failed(id, attempt, &e.to_string())
                    .await?;
                return Ok(JobStatus::Failed);
            }
        },
    };

    // Heartbeat: the simulation's threads raise an atomic; a ticker renews the lease and
    // writes progress out together. A beat the store refuses means this attempt no
    // longer holds the job (cancelled by any process, or the lease ran out and another
    // worker took it): stop. The ticker also stops the run when the service is stopping,
    // in case the request came before this job's flag was registered.
    let progress = Arc::new(AtomicU64::new(0f64.to_bits()));
    let ticker = {
        let (state, id, progress) = (state.clone(), id.to_string(), progress.clone());
        let cancel = cancel.clone();
        let lease = state.config.lease;
        tokio::spawn(async move {
            let mut last = 0.0;
            let mut tick = tokio::time::interval(PROGRESS_INTERVAL.min(lease / 3));
            tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
            tick.tick().await;
            loop {
                tick.tick().await;
                let p = f64::from_bits(progress.load(Ordering::Relaxed));
                match state.store.heartbeat(&id, attempt, p, lease).await {
                    Ok(true) => {}
                    Ok(false) => cancel.store(true, Ordering::Relaxed),
                    // A store hiccup: the lease has two more beats to survive it.
                    Err(e) => tracing::warn!(job = %id, error = %e, "heartbeat failed"),
                }
                if state.is_shutting_down() {
                    cancel.store(true, Ordering::Relaxed);
                }
                if p > last {
                    last = p;
                    publish(
                        &state,
                        JobEvent {
                            id: id.clone(),
                            status: JobStatus::Running,
                            progress: p,
                            error: None,
                        },
                    );
                }
            }
        })
    };

    let runner = state.runner.clone();
    let flag = cancel.clone();
    let job_id = id.to_string();
    let outcome = tokio::task::spawn_blocking(move || {
        let report = |p: f64| {
            // Positive floats order like their bit patterns.
            progress.fetch_max(p.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
        };
        std::panic::catch_unwind(AssertUnwindSafe(|| match (&job, ship) {
            (Task::Scenario(sc), Some(ship)) => {
                runner(sc, ship, &report, &flag).map(Outcome::Report)
            }
            (Task::Part(p, q), Some(ship)) => p.run(q, &ship, &report, &flag).map(Outcome::Report),
            (Task::Question(q, parts), _) => q.join(&job_id, parts).map(Outcome::from),
            (Task::Assessment(a, parts), Some(ship)) => {
                a.join(&job_id, &ship, parts).map(Outcome::from)
            }
            (Task::AssessmentPart(p, a), Some(ship)) => {
                p.run(a, &ship, &report, &flag).map(Outcome::Report)
            }
            (_, None) => Err(EvalError::Internal("no ship resolved".into())),
        }))
    })
    .await;
    ticker.abort();

    match outcome {
        Ok(Ok(Ok(Outcome::Parts(parts)))) => {
            let n = parts.len();
            if state.store.enqueue_parts(id, attempt, &parts).await? {
                tracing::info!(job = %id, parts = n, "parts queued");
                wake(state, n);
                Ok(JobStatus::Running)
            } else {
                Ok(JobStatus::Cancelled)
            }
        }
        Ok(Ok(Ok(Outcome::Failed(message)))) => {
            state.store.finish_failed(id, attempt, &message).await?;
            Ok(JobStatus::Failed)
        }
        Ok(Ok(Ok(Outcome::Report(report)))) => {
            if state
                .store
                .finish_done(id, attempt, &split_report(report))
                .await?
            {
                Ok(JobStatus::Done)
            } else {
                Ok(JobStatus::Cancelled)
            }
        }
        Ok(Ok(Err(EvalError::Cancelled))) => {
            if state.is_shutting_down() {
                // Not the user's cancel: run it again after the restart.
                state.store.requeue(id, attempt).await?;
                Ok(JobStatus::Queued)
            } else {
                Ok(JobStatus::Cancelled)
            }
        }
        Ok(Ok(Err(e @ (EvalError::Invalid(_) | EvalError::Internal(_))))) => {
            state
                .store
                .finish_failed(id, attempt, &e.to_string())
                .await?;
            Ok(JobStatus::Failed)
        }
        Ok(Err(panic)) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            tracing::error!(job = %id, panic = %msg, "simulation panicked");
            state
                .store
                .finish_failed(id, attempt, &format!("simulation panicked: {msg}"))
                .await?;
            Ok(JobStatus::Failed)
        }
        Err(join) => {
            state
                .store
                .finish_failed(id, attempt, &format!("simulation task failed: {join}"))
                .await?;
            Ok(JobStatus::Failed)
        }
    }
}

/// A worker: run jobs while there are any, then sleep until a job is enqueued or the
/// service shuts down.
pub async fn worker(state: AppState, n: usize) {
    let mut shutdown = state.shutdown.subscribe();
    let mut elsewhere = state.store.queue_signal();
    loop {
        if *shutdown.borrow() {
            break;
        }
        match run_one(&state).await {
            Ok(Ran::Job(..)) => continue,
            Ok(Ran::Empty) => {
                tokio::select! {
                    () = state.queue.notified() => {}
                    () = queued_elsewhere(&mut elsewhere) => {}
                    () = tokio::time::sleep(state.config.poll) => {}
                    _ = shutdown.changed() => {}
                }
            }
            Err(e) => {
                tracing::error!(worker = n, error = %e, "store error; retrying in 1 s");
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        }
    }
    tracing::debug!(worker = n, "worker stopped");
}

/// Resolves when the store signals a job queued by another process; never without one.
async fn queued_elsewhere(signal: &mut Option<tokio::sync::watch::Receiver<u64>>) {
    match signal {
        Some(rx) => {
            if rx.changed().await.is_err() {
                // The store dropped its sender: fall back to polling alone.
                *signal = None;
            }
        }
        None => std::future::pending().await,
    }
}

/// Wake workers for `n` new jobs.
pub fn wake(state: &AppState, n: usize) {
    for _ in 0..n.min(64) {
        state.queue.notify_one();
    }
}
