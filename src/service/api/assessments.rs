//! The assessment routes: submit the IMO assessment of a ship (admitted here: the ship's
//! full check and the assessment's own, `crate::assessment::check`), and its view with
//! progress and, when done, the report. Cancel, state and events are the job's
//! (`/api/v1/jobs/{id}`), whose cancel takes the parts with it.

use axum::Json;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use serde_json::{Value, json};

use super::jobs::find_job;
use super::located;
use crate::service::admission::{check_ship_at, idempotency_key, queue, validation_slot};
use crate::service::assessments::{AssessmentSubmission, AssessmentView};
use crate::service::errors::ApiError;
use crate::service::extract::ApiJson;
use crate::service::job_body::JobBody;
use crate::service::state::AppState;
use crate::service::store::{JobStatus, Part};
use crate::service::worker::resolve_ship;

pub(super) async fn submit_assessment(
    State(state): State<AppState>,
    headers: HeaderMap,
    ApiJson(sub): ApiJson<AssessmentSubmission>,
) -> Result<Response, ApiError> {
    let key = idempotency_key(&headers)?;
    crate::scenario::check_name("name", &sub.name)?;
    let ship = resolve_ship(state.store.as_ref(), &sub.ship).await?;
    let req = sub.request();
    let slot = validation_slot(&state).await?;
    let st = state.clone();
    tokio::task::spawn_blocking(move || {
        let _slot = slot;
        check_ship_at(&st, &ship, "ship")?;
        crate::assessment::check(&ship, &req, &st.config.budgets).map_err(ApiError::Invalid)
    })
    .await
    .map_err(|e| ApiError::Internal(e.to_string()))??;
    let mut job = sub.job();
    if job.name.is_empty() {
        job.name = format!("IMO assessment of {}", job.ship_name());
    }
    let (name, runs) = (job.name.clone(), job.request.runs);
    let body = JobBody::Assessment(job).to_stored();
    let (job, created) = queue(&state, &name, &body, key.as_deref()).await?;
    if created {
        tracing::info!(job = %job.id, runs, "assessment queued");
    }
    let url = format!("/api/v1/assessments/{}", job.id);
    Ok(located(
        StatusCode::ACCEPTED,
        json!({
            "id": job.id,
            "status": job.status,
            "replayed": !created,
            "links": {
                "assessment": url,
                "job": format!("/api/v1/jobs/{}", job.id),
                "events": format!("/api/v1/jobs/{}/events", job.id),
            },
        }),
        &url,
    ))
}

pub(super) async fn get_assessment(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<AssessmentView>, ApiError> {
    let not_found = || ApiError::NotFound(format!("no assessment {id:?}"));
    let body = state.store.scenario(&id).await?.ok_or_else(not_found)?;
    let Ok(JobBody::Assessment(a)) = JobBody::parse(&body) else {
        return Err(not_found());
    };
    let job = find_job(&state, &id).await?;
    let parts = state.store.part_jobs(&id).await?;
    let report = if job.status == JobStatus::Done {
        state
            .store
            .result(&id, Part::Report)
            .await?
            .flatten()
            .map(|t| serde_json::from_str::<Value>(&t))
            .transpose()
            .map_err(|e| ApiError::Internal(format!("stored assessment report: {e}")))?
    } else {
        None
    };
    Ok(Json(a.view(&job, &parts, report)))
}
