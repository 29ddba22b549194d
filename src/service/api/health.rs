//! Health, metrics and the OpenAPI document.

use axum::Json;
use axum::extract::State;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde_json::json;

use crate::service::errors::ApiError;
use crate::service::metrics;
use crate::service::state::AppState;
use crate::service::store::JobStatus;
use crate::ship::builtin;

/// The OpenAPI document, checked in at `openapi/openapi.json`.
pub const OPENAPI: &str = include_str!("../../../openapi/openapi.json");

pub(super) async fn health(State(state): State<AppState>) -> Response {
    let db = state.store.ping().await;
    let queued = state
        .store
        .counts()
        .await
        .ok()
        .and_then(|c| c.into_iter().find(|(s, _)| *s == JobStatus::Queued))
        .map_or(0, |c| c.1);
    let ok = db.is_ok();
    (
        if ok {
            StatusCode::OK
        } else {
            StatusCode::SERVICE_UNAVAILABLE
        },
        Json(json!({
            "status": if ok { "ok" } else { "unavailable" },
            "version": env!("CARGO_PKG_VERSION"),
            "database": if ok { "ok".to_string() } else { format!("{:?}", db.err()) },
            "workers": state.config.workers,
            "queued": queued,
            "builtin_ships": builtin::NAMES,
        })),
    )
        .into_response()
}

pub(super) async fn openapi() -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        OPENAPI,
    )
        .into_response()
}

pub(super) async fn get_metrics(State(state): State<AppState>) -> Result<Response, ApiError> {
    let text = metrics::render(&state).await?;
    Ok((
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/plain; version=0.0.4"),
        )],
        text,
    )
        .into_response())
}
