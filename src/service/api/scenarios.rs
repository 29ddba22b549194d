//! The scenario routes: submit (`POST /api/v1/scenarios`, admitted by `admission`), the
//! stored document with its job, and the finished report and its parts (`result`,
//! `bottlenecks`, `trajectories`). The history (`GET /api/v1/scenarios`) is `history.rs`.

use axum::Json;
use axum::extract::{Path, Query, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde_json::{Value, json};

use super::jobs::{find_job, job_view, links};
use super::located;
use crate::scenario::{Scenario, TrajectoryRequest};
use crate::service::admission::{idempotency_key, queue, validate};
use crate::service::errors::ApiError;
use crate::service::extract::{ApiJson, query_values};
use crate::service::job_body::JobBody;
use crate::service::state::AppState;
use crate::service::store::{JobStatus, Part};

pub(super) async fn submit_scenario(
    State(state): State<AppState>,
    headers: HeaderMap,
    ApiJson(sc): ApiJson<Scenario>,
) -> Result<Response, ApiError> {
    let key = idempotency_key(&headers)?;
    crate::scenario::check_name("name", &sc.name)?;
    validate(&state, &sc, "").await?;
    let (name, runs) = (sc.name.clone(), sc.replications.max_runs());
    let body = JobBody::Scenario(sc).to_stored();
    let (job, created) = queue(&state, &name, &body, key.as_deref()).await?;
    if created {
        tracing::info!(job = %job.id, replications = runs, "scenario queued");
    }
    Ok(located(
        StatusCode::ACCEPTED,
        json!({
            "id": job.id,
            "status": job.status,
            "replayed": !created,
            "links": links(&job.id),
        }),
        &format!("/api/v1/jobs/{}", job.id),
    ))
}

pub(super) async fn get_scenario(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let body = state
        .store
        .scenario(&id)
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no scenario {id:?}")))?;
    not_an_assessment(&id, &body)?;
    let body = JobBody::parse(&body).map_err(|e| ApiError::Internal(e.to_string()))?;
    let job = find_job(&state, &id).await?;
    let scenario = body.document();
    Ok(Json(
        json!({ "id": id, "scenario": scenario, "job": job_view(job) }),
    ))
}

/// An assessment and its parts are served at `/api/v1/assessments/{id}`, in their own
/// shape: not as a scenario.
fn not_an_assessment(id: &str, stored_body: &str) -> Result<(), ApiError> {
    if JobBody::is_assessment(stored_body) {
        return Err(ApiError::NotFound(format!(
            "{id} is an assessment's job, not a scenario: GET /api/v1/assessments/{}",
            id.split('.').next().unwrap_or(id)
        )));
    }
    Ok(())
}

/// The stored part of a finished job's report, as JSON text.
async fn report_part(state: &AppState, id: &str, part: Part) -> Result<Option<String>, ApiError> {
    if let Some(body) = state.store.scenario(id).await? {
        not_an_assessment(id, &body)?;
    }
    let job = find_job(state, id).await?;
    if job.status != JobStatus::Done {
        // A failed or cancelled job will never have one: not "not yet".
        return Err(match job.status {
            JobStatus::Failed => ApiError::Conflict {
                code: "no_result",
                message: format!(
                    "job {id} failed: {}",
                    job.error.as_deref().unwrap_or("no message")
                ),
            },
            JobStatus::Cancelled => ApiError::Conflict {
                code: "no_result",
                message: format!("job {id} was cancelled and has no result; submit it again"),
            },
            s => ApiError::Conflict {
                code: "not_ready",
                message: format!(
                    "job {id} is {} (progress {:.2}); no result yet",
                    s.as_str(),
                    job.progress
                ),
            },
        });
    }
    state
        .store
        .result(id, part)
        .await?
        .ok_or_else(|| ApiError::Internal(format!("job {id} is done but has no result")))
}

fn json_text(text: String) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        text,
    )
        .into_response()
}

pub(super) async fn get_result(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let text = report_part(&state, &id, Part::Report)
        .await?
        .ok_or_else(|| ApiError::Internal("result without report".into()))?;
    Ok(json_text(text))
}

pub(super) async fn get_bottlenecks(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    match report_part(&state, &id, Part::Bottlenecks).await? {
        Some(t) => Ok(json_text(t)),
        None => Err(ApiError::NotFound(format!(
            "the result of {id} has no bottleneck maps (this build's analysis does not make them)"
        ))),
    }
}

pub(super) async fn get_trajectories(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Query(params): Query<Vec<(String, String)>>,
) -> Result<Response, ApiError> {
    let [replication] = query_values(&params, ["replication"])?;
    let replication = replication
        .map(|v| {
            v.parse::<u32>().map_err(|_| {
                ApiError::invalid(
                    "replication",
                    format!("must be a whole number from 0 (a replication's index), got {v:?}"),
                )
            })
        })
        .transpose()?;
    let text = report_part(&state, &id, Part::Trajectories).await?;
    let asked: Option<TrajectoryRequest> =
        state
            .store
            .scenario(&id)
            .await?
            .and_then(|b| match JobBody::parse(&b) {
                Ok(JobBody::Scenario(sc)) => sc.trajectories,
                _ => None,
            });
    let Some(asked) = asked else {
        return Err(ApiError::NotFound(format!(
            "scenario {id} did not ask for trajectories; submit it with \
             \"trajectories\": {{\"replication\": K}}"
        )));
    };
    if let Some(k) = replication
        && k != asked.replication
    {
        return Err(ApiError::NotFound(format!(
            "trajectories were kept for replication {} only, not {k}",
            asked.replication
        )));
    }
    match text {
        Some(t) => Ok(json_text(t)),
        None => Err(ApiError::NotFound(format!(
            "the result of {id} has no trajectories (this build's simulation does not record them)"
        ))),
    }
}
