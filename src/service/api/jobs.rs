//! The job routes: `GET` and `DELETE /api/v1/jobs/{id}` and the job's server-sent
//! events. A job's view (with its links) is also what a scenario's view embeds.

use std::convert::Infallible;
use std::time::Duration;

use axum::Json;
use axum::extract::{Path, State};
use axum::response::sse::{Event, KeepAlive, Sse};
use futures_util::Stream;
use serde::Serialize;
use tokio::sync::broadcast::error::RecvError;

use crate::service::errors::ApiError;
use crate::service::state::{AppState, JobEvent};
use crate::service::store::{Attempt, Job, JobStatus};
use crate::service::worker;

/// How often a job's event stream reads the store for work done by other processes.
const JOB_EVENTS_POLL: Duration = Duration::from_secs(1);

/// Links of a scenario's resources.
#[derive(Serialize)]
pub(super) struct Links {
    job: String,
    events: String,
    result: String,
    scenario: String,
}

pub(super) fn links(id: &str) -> Links {
    Links {
        job: format!("/api/v1/jobs/{id}"),
        events: format!("/api/v1/jobs/{id}/events"),
        result: format!("/api/v1/scenarios/{id}/result"),
        scenario: format!("/api/v1/scenarios/{id}"),
    }
}

#[derive(Serialize)]
pub(super) struct JobView {
    #[serde(flatten)]
    job: Job,
    /// Who ran each attempt and how it ended (only on `GET /jobs/{id}`).
    #[serde(skip_serializing_if = "Option::is_none")]
    attempt_log: Option<Vec<Attempt>>,
    links: Links,
}

pub(super) fn job_view(job: Job) -> JobView {
    let links = links(&job.id);
    JobView {
        job,
        attempt_log: None,
        links,
    }
}

pub(super) async fn find_job(state: &AppState, id: &str) -> Result<Job, ApiError> {
    state
        .store
        .job(id)
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no job {id:?}")))
}

pub(super) async fn get_job(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<JobView>, ApiError> {
    let mut view = job_view(find_job(&state, &id).await?);
    view.attempt_log = Some(state.store.attempts(&id).await?);
    Ok(Json(view))
}

pub(super) async fn cancel_job(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<JobView>, ApiError> {
    let before = state
        .store
        .cancel(&id)
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no job {id:?}")))?;
    if before.status.is_final() {
        return Err(ApiError::Conflict {
            code: "already_finished",
            message: format!("job {id} is already {}", before.status.as_str()),
        });
    }
    stop_here(&state, &id);
    worker::publish_job(&state, &id).await;
    Ok(Json(job_view(find_job(&state, &id).await?)))
}

/// Raise the cancel flag of a cancelled job and of its parts (`{id}.…`, a sweep
/// question's) where they run in this process; workers elsewhere learn it from their
/// next heartbeat, which the store refuses.
pub(super) fn stop_here(state: &AppState, id: &str) {
    let prefix = format!("{id}.");
    for (job, (_, flag)) in state.running.lock().expect("running map").iter() {
        if job == id || job.starts_with(&prefix) {
            flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }
}

/// Server-sent events: the job's state now, then every change, until it is final.
/// Each event's data is `{"id", "status", "progress", "error"?}`; the stream closes after
/// the final one (a browser's `EventSource` should then be closed by the page).
pub(super) async fn job_events(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    let rx = state.events.subscribe();
    let job = find_job(&state, &id).await?;
    struct S {
        rx: tokio::sync::broadcast::Receiver<JobEvent>,
        pending: Option<JobEvent>,
        state: AppState,
        id: String,
        /// Status and progress last sent.
        last: Option<(JobStatus, f64)>,
        poll: tokio::time::Interval,
    }
    fn event(ev: &JobEvent) -> Event {
        Event::default()
            .event(if ev.status.is_final() {
                "end"
            } else {
                "progress"
            })
            .json_data(ev)
            .unwrap_or_default()
    }
    let start = S {
        rx,
        pending: Some(JobEvent::from(&job)),
        state,
        id,
        last: None,
        poll: tokio::time::interval(JOB_EVENTS_POLL),
    };
    let stream = futures_util::stream::unfold(Some(start), |s| async move {
        let mut s = s?;
        let ev = match s.pending.take() {
            Some(ev) => ev,
            // This process's workers announce their changes; a worker in another process
            // (`serve --workers 0`) is seen by reading the store now and then.
            None => loop {
                tokio::select! {
                    r = s.rx.recv() => match r {
                        Ok(ev) if ev.id == s.id => break ev,
                        Ok(_) => continue,
                        Err(RecvError::Lagged(_)) => {}
                        Err(RecvError::Closed) => return None,
                    },
                    _ = s.poll.tick() => {}
                }
                match s.state.store.job(&s.id).await {
                    Ok(Some(j)) if s.last != Some((j.status, j.progress)) => {
                        break JobEvent::from(&j);
                    }
                    Ok(Some(_)) => {}
                    // A store hiccup: try again at the next poll.
                    Err(_) => {}
                    Ok(None) => return None,
                }
            },
        };
        s.last = Some((ev.status, ev.progress));
        let done = ev.status.is_final();
        Some((Ok(event(&ev)), (!done).then_some(s)))
    });
    Ok(Sse::new(stream).keep_alive(KeepAlive::new().interval(Duration::from_secs(15))))
}
