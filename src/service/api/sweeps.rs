//! The sweep routes: submit a grid of sea states, speeds and headings (its base scenario
//! admitted once), its view, cancel, and its server-sent events (read from the store,
//! since its parts run in any worker process).

use std::convert::Infallible;
use std::time::Duration;

use axum::Json;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use axum::response::sse::{Event, KeepAlive, Sse};
use futures_util::Stream;
use serde_json::json;

use super::jobs::stop_here;
use super::located;
use crate::service::admission::{idempotency_key, new_id, validate};
use crate::service::errors::ApiError;
use crate::service::extract::ApiJson;
use crate::service::state::AppState;
use crate::service::sweeps::{self, SweepRequest};
use crate::service::worker;

/// How often a sweep's event stream reads the sweep's counts from the store. Its parts
/// run in any worker process, whose progress only the database sees, so the stream
/// polls it rather than listening to this process's own workers; twice a second is
/// quicker than a part (seconds to minutes) and costs one small query.
const SWEEP_EVENTS_POLL: Duration = Duration::from_millis(500);
pub(super) async fn submit_sweep(
    State(state): State<AppState>,
    headers: HeaderMap,
    ApiJson(req): ApiJson<SweepRequest>,
) -> Result<Response, ApiError> {
    let key = idempotency_key(&headers)?;
    req.validate()?;
    let grid = req.points();
    // The base scenario once (the world does not depend on sea, speed or heading), then
    // each point's sea, speed and heading (checked by `validate`).
    let first = crate::sweep::point_scenario(&req.scenario, &req.grid(), grid[0]);
    validate(&state, &first, "scenario").await?;
    let id = new_id();
    // One job per question (sea state, and list on a hazard sweep): a question's
    // options share random numbers and runs.
    let points: Vec<(String, String, String)> = req
        .job_bodies()
        .into_iter()
        .map(|(name, body)| (new_id(), name, body))
        .collect();
    // A sweep of more jobs than the whole queue can never be accepted: waiting does not help.
    if points.len() as i64 > state.config.max_queue {
        return Err(ApiError::invalid(
            "sea_points",
            format!(
                "the sweep needs {} jobs (one per sea state and list) but the queue holds at most {} \
                 (--max-queue); split the sweep",
                points.len(),
                state.config.max_queue
            ),
        ));
    }
    let body = serde_json::to_string(&req).map_err(|e| ApiError::Internal(e.to_string()))?;
    let (id, created) = state
        .store
        .submit_sweep(&id, &body, &points, state.config.max_queue, key.as_deref())
        .await?;
    let jobs: Vec<String> = if created {
        worker::wake(&state, points.len());
        tracing::info!(sweep = %id, points = grid.len(), jobs = points.len(), "sweep queued");
        points.into_iter().map(|p| p.0).collect()
    } else {
        let (_, stored) = state
            .store
            .sweep(&id)
            .await?
            .ok_or_else(|| ApiError::Internal(format!("sweep {id} vanished")))?;
        stored.into_iter().map(|p| p.job.id).collect()
    };
    let url = format!("/api/v1/sweeps/{id}");
    Ok(located(
        StatusCode::ACCEPTED,
        json!({
            "id": id,
            "points": grid.len(),
            "jobs": jobs,
            "replayed": !created,
            "links": { "sweep": url },
        }),
        &url,
    ))
}

async fn sweep_view(state: &AppState, id: &str) -> Result<sweeps::SweepView, ApiError> {
    let (body, points) = state
        .store
        .sweep(id)
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no sweep {id:?}")))?;
    let req: SweepRequest =
        serde_json::from_str(&body).map_err(|e| ApiError::Internal(e.to_string()))?;
    Ok(sweeps::view(id, &req, &points))
}

pub(super) async fn get_sweep(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<sweeps::SweepView>, ApiError> {
    Ok(Json(sweep_view(&state, &id).await?))
}

/// Cancel every sea state of a sweep that is not final yet, and with each its parts
/// (queued ones are never claimed, running ones stop at their next heartbeat).
pub(super) async fn cancel_sweep(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<sweeps::SweepView>, ApiError> {
    let (_, points) = state
        .store
        .sweep(&id)
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no sweep {id:?}")))?;
    let open: Vec<String> = points
        .iter()
        .filter(|p| !p.job.status.is_final())
        .map(|p| p.job.id.clone())
        .collect();
    if open.is_empty() {
        return Err(ApiError::Conflict {
            code: "already_finished",
            message: format!("every sea state of sweep {id} is already final"),
        });
    }
    for job in &open {
        state.store.cancel(job).await?;
        stop_here(&state, job);
        worker::publish_job(&state, job).await;
    }
    tracing::info!(sweep = %id, questions = open.len(), "sweep cancelled");
    Ok(Json(sweep_view(&state, &id).await?))
}

/// Server-sent events of a sweep: its counts now (`points_done` of `points_total` sea
/// states, `parts_done` of `parts_known` parts), then every change, `end` when every
/// sea state is final.
pub(super) async fn sweep_events(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    let first = sweeps::SweepEvent::from(&sweep_view(&state, &id).await?);
    struct S {
        state: AppState,
        id: String,
        last: Option<sweeps::SweepEvent>,
        pending: Option<sweeps::SweepEvent>,
    }
    let start = S {
        state,
        id,
        last: None,
        pending: Some(first),
    };
    let stream = futures_util::stream::unfold(Some(start), |s| async move {
        let mut s = s?;
        let ev = match s.pending.take() {
            Some(ev) => ev,
            None => loop {
                tokio::time::sleep(SWEEP_EVENTS_POLL).await;
                match sweep_view(&s.state, &s.id).await {
                    Ok(v) => {
                        let ev = sweeps::SweepEvent::from(&v);
                        if s.last.as_ref() != Some(&ev) {
                            break ev;
                        }
                    }
                    // A store hiccup: try again at the next poll.
                    Err(ApiError::Internal(_)) => continue,
                    Err(_) => return None,
                }
            },
        };
        let done = ev.status == "done";
        let event = Event::default()
            .event(if done { "end" } else { "progress" })
            .json_data(&ev)
            .unwrap_or_default();
        s.last = Some(ev);
        Some((Ok(event), (!done).then_some(s)))
    });
    Ok(Sse::new(stream).keep_alive(KeepAlive::new().interval(Duration::from_secs(15))))
}
