//! The HTTP API, one file per resource: `scenarios`, `jobs`, `sweeps`, `assessments`,
//! `ships` (with `ship_upload`, what an upload takes), `history`, `records` (motion
//! records) and `health` (health, metrics, OpenAPI), plus the dashboard's static files
//! (`web`). This file is the router: the route table, the
//! layers (timeouts, body limits, tokens, CORS, compression, errors as JSON, tracing).

pub mod assessments;
pub mod health;
pub mod history;
pub mod jobs;
pub mod records;
pub mod scenarios;
pub mod ship_upload;
pub mod ships;
pub mod sweeps;
pub mod web;

use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Router, middleware};
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::{DefaultMakeSpan, DefaultOnResponse, TraceLayer};
use tracing::Level;

use super::config::{MAX_BODY_BYTES, REQUEST_TIMEOUT};
use super::errors::json_errors;
use super::extract::require_token;
use super::state::AppState;
use assessments::{get_assessment, submit_assessment};
use health::{get_metrics, health, openapi};
use history::list_history;
use jobs::{cancel_job, get_job, job_events};
use scenarios::{get_bottlenecks, get_result, get_scenario, get_trajectories, submit_scenario};
use ships::{get_ship, list_ships, upload_ship};
use sweeps::{cancel_sweep, get_sweep, submit_sweep, sweep_events};

pub use health::OPENAPI;

/// Every route (method, path template); a test checks each is in the OpenAPI document.
pub const ROUTES: &[(&str, &str)] = &[
    ("POST", "/api/v1/scenarios"),
    ("GET", "/api/v1/scenarios"),
    ("GET", "/api/v1/scenarios/{id}"),
    ("GET", "/api/v1/scenarios/{id}/result"),
    ("GET", "/api/v1/scenarios/{id}/bottlenecks"),
    ("GET", "/api/v1/scenarios/{id}/trajectories"),
    ("GET", "/api/v1/jobs/{id}"),
    ("DELETE", "/api/v1/jobs/{id}"),
    ("GET", "/api/v1/jobs/{id}/events"),
    ("POST", "/api/v1/sweeps"),
    ("GET", "/api/v1/sweeps/{id}"),
    ("DELETE", "/api/v1/sweeps/{id}"),
    ("GET", "/api/v1/sweeps/{id}/events"),
    ("POST", "/api/v1/assessments"),
    ("GET", "/api/v1/assessments/{id}"),
    ("GET", "/api/v1/ships"),
    ("POST", "/api/v1/ships"),
    ("GET", "/api/v1/ships/{id}"),
    ("GET", "/api/v1/motion-records"),
    ("POST", "/api/v1/motion-records"),
    ("GET", "/api/v1/motion-records/{id}"),
    ("GET", "/api/v1/motion-records/{id}/csv"),
    ("GET", "/api/v1/health"),
    ("GET", "/api/v1/openapi.json"),
    ("GET", "/metrics"),
];

/// A response whose `Location` header is `url` (left out if `url` is not a header value,
/// which no id the service makes is).
pub(super) fn located(status: StatusCode, body: serde_json::Value, url: &str) -> Response {
    let mut resp = (status, axum::Json(body)).into_response();
    if let Ok(v) = HeaderValue::from_str(url) {
        resp.headers_mut().insert(header::LOCATION, v);
    }
    resp
}

/// The whole application.
pub fn app(state: AppState) -> Router {
    let api = Router::new()
        .route(
            "/api/v1/scenarios",
            axum::routing::post(submit_scenario).get(list_history),
        )
        .route("/api/v1/scenarios/{id}", get(get_scenario))
        .route("/api/v1/scenarios/{id}/result", get(get_result))
        .route("/api/v1/scenarios/{id}/bottlenecks", get(get_bottlenecks))
        .route("/api/v1/scenarios/{id}/trajectories", get(get_trajectories))
        .route("/api/v1/jobs/{id}", get(get_job).delete(cancel_job))
        .route("/api/v1/sweeps", axum::routing::post(submit_sweep))
        .route("/api/v1/sweeps/{id}", get(get_sweep).delete(cancel_sweep))
        .route(
            "/api/v1/assessments",
            axum::routing::post(submit_assessment),
        )
        .route("/api/v1/assessments/{id}", get(get_assessment))
        .route("/api/v1/ships", get(list_ships).post(upload_ship))
        .route("/api/v1/ships/{id}", get(get_ship))
        .route("/api/v1/health", get(health))
        .route("/api/v1/openapi.json", get(openapi))
        .route("/metrics", get(get_metrics))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            REQUEST_TIMEOUT,
        ));
    // Event streams live long: no timeout on them.
    let streams = Router::new()
        .route("/api/v1/jobs/{id}/events", get(job_events))
        .route("/api/v1/sweeps/{id}/events", get(sweep_events));
    // No CORS headers by default: the dashboard is served from the same origin and needs
    // none, and a page elsewhere in a crew member's browser gets nothing it could read.
    // Mutating requests need `application/json`, which a page on another origin cannot
    // send without a preflight that is refused.
    let origins: Vec<HeaderValue> = state
        .config
        .cors_origins
        .iter()
        .filter_map(|o| HeaderValue::from_str(o).ok())
        .collect();
    let cors = (!origins.is_empty()).then(|| {
        CorsLayer::new()
            .allow_origin(AllowOrigin::list(origins))
            .allow_methods([Method::GET, Method::POST, Method::DELETE])
            .allow_headers([
                header::CONTENT_TYPE,
                header::AUTHORIZATION,
                header::HeaderName::from_static("idempotency-key"),
            ])
    });
    Router::new()
        .merge(api)
        .merge(streams)
        .fallback(web::serve)
        .layer(middleware::from_fn_with_state(state.clone(), require_token))
        .layer(DefaultBodyLimit::max(MAX_BODY_BYTES))
        .layer(RequestBodyLimitLayer::new(MAX_BODY_BYTES))
        // Motion records are larger than any other body: their own limit (`records.rs`).
        .merge(records::router(state.clone()))
        .layer(CompressionLayer::new())
        .layer(tower::util::option_layer(cors))
        .layer(middleware::map_response(json_errors))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(DefaultMakeSpan::new().level(Level::INFO))
                .on_response(DefaultOnResponse::new().level(Level::INFO)),
        )
        .with_state(state)
}
