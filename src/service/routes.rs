//! The router and its handlers: API v1, metrics, OpenAPI, the dashboard.

use std::convert::Infallible;
use std::time::Duration;

use axum::extract::{DefaultBodyLimit, Path, Query, State};
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode, header};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router, middleware};
use futures_util::Stream;
use serde::Serialize;
use serde_json::{Value, json};
use tokio::sync::broadcast::error::RecvError;
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::{DefaultMakeSpan, DefaultOnResponse, TraceLayer};
use tracing::Level;

use crate::error::FieldError;
use crate::scenario::{Scenario, TrajectoryRequest};
use crate::ship::builtin;
use crate::ship::check;
use crate::ship::layout::Ship;
use crate::ship::routes::GridParams;
use crate::ship::validate::Problem;

use super::errors::{ApiError, json_errors};
use super::extract::{ApiJson, require_token};
use super::job_body::JobBody;
use super::jobs::{self, JobEvent, resolve_ship};
use super::store::{Attempt, Job, JobStatus, NewScenario, Part, StoredShip};
use super::sweeps::{self, SweepRequest};
use super::{AppState, MAX_BODY_BYTES, REQUEST_TIMEOUT, VALIDATION_WAIT, metrics, web};

/// The OpenAPI document, checked in at `openapi/openapi.json`.
pub const OPENAPI: &str = include_str!("../../openapi/openapi.json");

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
        // Motion records are larger than any other body: their own limit (records.rs).
        .merge(super::records::router(state.clone()))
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

fn new_id() -> String {
    format!("{:016x}", rand::random::<u64>())
}

/// Links of a scenario's resources.
#[derive(Serialize)]
struct Links {
    job: String,
    events: String,
    result: String,
    scenario: String,
}

fn links(id: &str) -> Links {
    Links {
        job: format!("/api/v1/jobs/{id}"),
        events: format!("/api/v1/jobs/{id}/events"),
        result: format!("/api/v1/scenarios/{id}/result"),
        scenario: format!("/api/v1/scenarios/{id}"),
    }
}

#[derive(Serialize)]
struct JobView {
    #[serde(flatten)]
    job: Job,
    /// Who ran each attempt and how it ended (only on `GET /jobs/{id}`).
    #[serde(skip_serializing_if = "Option::is_none")]
    attempt_log: Option<Vec<Attempt>>,
    links: Links,
}

fn job_view(job: Job) -> JobView {
    let links = links(&job.id);
    JobView {
        job,
        attempt_log: None,
        links,
    }
}

/// A slot for a validation (`Config::max_validations`), or `503` with `Retry-After` when
/// none frees up within `VALIDATION_WAIT`.
pub(super) async fn validation_slot(
    state: &AppState,
) -> Result<tokio::sync::OwnedSemaphorePermit, ApiError> {
    match tokio::time::timeout(VALIDATION_WAIT, state.validations.clone().acquire_owned()).await {
        Ok(Ok(p)) => Ok(p),
        Ok(Err(_)) => Err(ApiError::Busy("the service is stopping".into())),
        Err(_) => Err(ApiError::Busy(format!(
            "all {} validation slots are busy; retry shortly",
            state.config.max_validations
        ))),
    }
}

/// The full ship check (the one `shipevac ship validate` runs, within the ship budget),
/// once per ship: results are kept by the ship's content hash. Runs on the caller's
/// (blocking) thread.
fn check_ship_once(state: &AppState, ship: &Ship) -> Result<(), Vec<Problem>> {
    use std::hash::BuildHasher;
    let text = serde_json::to_string(ship).unwrap_or_default();
    let key = state.ship_hasher.hash_one(&text);
    if let Some(r) = state.ship_checks.lock().expect("ship checks").get(&key) {
        return r.clone();
    }
    let result = check::check_within(ship, GridParams::default(), &state.config.budgets.ship)
        .map(drop)
        .map_err(|p| p.0);
    let mut cache = state.ship_checks.lock().expect("ship checks");
    if cache.len() >= 1024 {
        cache.clear();
    }
    cache.insert(key, result.clone());
    result
}

/// Validate a scenario off the async threads, in a validation slot: its cost against the
/// budgets first (nothing is built for a request over them), then the full ship check
/// (once per ship), then every check of the scenario itself. The route graph is built by
/// the worker, not here.
async fn validate(state: &AppState, sc: &Scenario, prefix: &str) -> Result<(), ApiError> {
    let prefix = prefix.to_string();
    let under = move |e: FieldError| {
        if prefix.is_empty() {
            e
        } else {
            e.under(&prefix)
        }
    };
    let ship = resolve_ship(state.store.as_ref(), &sc.ship)
        .await
        .map_err(|e| match e {
            ApiError::Invalid(e) => ApiError::Invalid(under.clone()(e)),
            e => e,
        })?;
    // An uploaded motion record is read here as the worker will read it (records.rs).
    let mut sc2 = sc.clone();
    super::records::attach(state.store.as_ref(), &mut sc2)
        .await
        .map_err(|e| match e {
            ApiError::Invalid(e) => ApiError::Invalid(under.clone()(e)),
            e => e,
        })?;
    let slot = validation_slot(state).await?;
    let st = state.clone();
    let ship_path = under(FieldError::new("ship", "")).path;
    tokio::task::spawn_blocking(move || {
        let _slot = slot;
        let budgets = st.config.budgets;
        sc2.cost(&ship, &budgets)
            .map_err(|e| ApiError::Invalid(under(e)))?;
        check_ship_once(&st, &ship).map_err(|ps| {
            ApiError::InvalidShip(
                ps.into_iter()
                    .map(|p| Problem {
                        path: FieldError::new(p.path, "").under(&ship_path).path,
                        message: p.message,
                    })
                    .collect(),
            )
        })?;
        sc2.check_within(&ship, &budgets)
            .map(drop)
            .map_err(|e| ApiError::Invalid(under(e)))
    })
    .await
    .map_err(|e| ApiError::Internal(e.to_string()))?
}

/// The `Idempotency-Key` header, if any.
fn idempotency_key(headers: &HeaderMap) -> Result<Option<String>, ApiError> {
    match headers.get("idempotency-key") {
        Some(v) => Ok(Some(
            v.to_str()
                .ok()
                .filter(|k| !k.is_empty() && k.len() <= 200)
                .ok_or_else(|| ApiError::Malformed {
                    message: "Idempotency-Key: must be 1–200 visible ASCII characters".into(),
                    field: None,
                })?
                .to_string(),
        )),
        None => Ok(None),
    }
}

async fn submit_scenario(
    State(state): State<AppState>,
    headers: HeaderMap,
    ApiJson(sc): ApiJson<Scenario>,
) -> Result<Response, ApiError> {
    let key = idempotency_key(&headers)?;
    crate::scenario::check_name("name", &sc.name)?;
    validate(&state, &sc, "").await?;
    let (name, runs) = (sc.name.clone(), sc.replications.max_runs());
    let body = JobBody::Scenario(sc).to_stored();
    let id = new_id();
    let (job, created) = state
        .store
        .submit(
            NewScenario {
                id: &id,
                name: &name,
                body: &body,
                idempotency_key: key.as_deref(),
            },
            state.config.max_queue,
        )
        .await?;
    if created {
        jobs::wake(&state, 1);
        tracing::info!(job = %job.id, replications = runs, "scenario queued");
    }
    let location = format!("/api/v1/jobs/{}", job.id);
    let mut resp = (
        StatusCode::ACCEPTED,
        Json(json!({
            "id": job.id,
            "status": job.status,
            "replayed": !created,
            "links": links(&job.id),
        })),
    )
        .into_response();
    if let Ok(v) = HeaderValue::from_str(&location) {
        resp.headers_mut().insert(header::LOCATION, v);
    }
    Ok(resp)
}

async fn find_job(state: &AppState, id: &str) -> Result<Job, ApiError> {
    state
        .store
        .job(id)
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no job {id:?}")))
}

async fn get_scenario(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let body = state
        .store
        .scenario(&id)
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no scenario {id:?}")))?;
    let job = find_job(&state, &id).await?;
    let scenario = JobBody::parse(&body)
        .map_err(|e| ApiError::Internal(e.to_string()))?
        .document();
    Ok(Json(
        json!({ "id": id, "scenario": scenario, "job": job_view(job) }),
    ))
}

async fn get_job(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<JobView>, ApiError> {
    let mut view = job_view(find_job(&state, &id).await?);
    view.attempt_log = Some(state.store.attempts(&id).await?);
    Ok(Json(view))
}

async fn cancel_job(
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
    jobs::publish_job(&state, &id).await;
    Ok(Json(job_view(find_job(&state, &id).await?)))
}

/// Raise the cancel flag of a cancelled job and of its parts (`{id}.…`, a sweep
/// question's) where they run in this process; workers elsewhere learn it from their
/// next heartbeat, which the store refuses.
fn stop_here(state: &AppState, id: &str) {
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
async fn job_events(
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

/// The stored part of a finished job's report, as JSON text.
async fn report_part(state: &AppState, id: &str, part: Part) -> Result<Option<String>, ApiError> {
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

async fn get_result(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let text = report_part(&state, &id, Part::Report)
        .await?
        .ok_or_else(|| ApiError::Internal("result without report".into()))?;
    Ok(json_text(text))
}

async fn get_bottlenecks(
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

async fn get_trajectories(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Query(params): Query<Vec<(String, String)>>,
) -> Result<Response, ApiError> {
    let [replication] = super::extract::query_values(&params, ["replication"])?;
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

async fn submit_sweep(
    State(state): State<AppState>,
    headers: HeaderMap,
    ApiJson(req): ApiJson<SweepRequest>,
) -> Result<Response, ApiError> {
    let key = idempotency_key(&headers)?;
    req.validate()?;
    let grid = req.points();
    // The base scenario once (the world does not depend on sea, speed or heading), then
    // each point's sea, speed and heading (checked by `validate`).
    let first = crate::sweep::point_scenario(&req.scenario, grid[0]);
    validate(&state, &first, "scenario").await?;
    let id = new_id();
    // One job per sea state (a question's options share random numbers and runs).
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
                "the sweep needs {} jobs (one per sea state) but the queue holds at most {} \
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
        jobs::wake(&state, points.len());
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
    let mut resp = (
        StatusCode::ACCEPTED,
        Json(json!({
            "id": id,
            "points": grid.len(),
            "jobs": jobs,
            "replayed": !created,
            "links": { "sweep": format!("/api/v1/sweeps/{id}") },
        })),
    )
        .into_response();
    if let Ok(v) = HeaderValue::from_str(&format!("/api/v1/sweeps/{id}")) {
        resp.headers_mut().insert(header::LOCATION, v);
    }
    Ok(resp)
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

async fn get_sweep(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<sweeps::SweepView>, ApiError> {
    Ok(Json(sweep_view(&state, &id).await?))
}

/// Cancel every sea state of a sweep that is not final yet, and with each its parts
/// (queued ones are never claimed, running ones stop at their next heartbeat).
async fn cancel_sweep(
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
        jobs::publish_job(&state, job).await;
    }
    tracing::info!(sweep = %id, questions = open.len(), "sweep cancelled");
    Ok(Json(sweep_view(&state, &id).await?))
}

/// How often a sweep's event stream reads the sweep's counts from the store. Its parts
/// run in any worker process, whose progress only the database sees, so the stream
/// polls it rather than listening to this process's own workers; twice a second is
/// quicker than a part (seconds to minutes) and costs one small query.
const SWEEP_EVENTS_POLL: Duration = Duration::from_millis(500);
/// How often a job's event stream reads the store for work done by other processes.
const JOB_EVENTS_POLL: Duration = Duration::from_secs(1);

/// Server-sent events of a sweep: its counts now (`points_done` of `points_total` sea
/// states, `parts_done` of `parts_known` parts), then every change, `end` when every
/// sea state is final.
async fn sweep_events(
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

#[derive(Serialize)]
struct ShipItem {
    id: String,
    name: String,
    source: &'static str,
}

async fn list_ships(State(state): State<AppState>) -> Result<Json<Value>, ApiError> {
    let mut ships: Vec<ShipItem> = builtin::NAMES
        .iter()
        .map(|n| ShipItem {
            id: format!("builtin:{n}"),
            name: builtin::get(n).map_or_else(|_| n.to_string(), |s| s.name),
            source: "builtin",
        })
        .collect();
    ships.extend(
        state
            .store
            .ships()
            .await?
            .into_iter()
            .map(|(id, name)| ShipItem {
                id,
                name,
                source: "uploaded",
            }),
    );
    Ok(Json(json!({ "ships": ships })))
}

/// A deck's extent, for scaling a drawing.
fn deck_summary(ship: &Ship) -> Vec<Value> {
    ship.decks
        .iter()
        .map(|d| {
            let pts = d.walkable.iter().flat_map(|a| a.outer.iter());
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in pts {
                lo = [lo[0].min(p.x), lo[1].min(p.y)];
                hi = [hi[0].max(p.x), hi[1].max(p.y)];
            }
            json!({
                "id": d.id, "name": d.name, "z": d.z,
                "bbox": { "min": lo, "max": hi },
                "exits": d.exits.len(), "obstacles": d.obstacles.len(),
            })
        })
        .collect()
}

async fn get_ship(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let (ship, source) = if let Some(name) = id.strip_prefix("builtin:") {
        let ship = builtin::get(name).map_err(|_| ApiError::NotFound(format!("no ship {id:?}")))?;
        (ship, "builtin")
    } else {
        let stored = state
            .store
            .ship(&id)
            .await?
            .ok_or_else(|| ApiError::NotFound(format!("no ship {id:?}")))?;
        let ship: Ship =
            serde_json::from_str(&stored.body).map_err(|e| ApiError::Internal(e.to_string()))?;
        (ship, "uploaded")
    };
    Ok(Json(json!({
        "id": id,
        "name": ship.name,
        "source": source,
        "decks": deck_summary(&ship),
        "stairs": ship.stairs.len(),
        "ship": ship,
    })))
}

async fn upload_ship(
    State(state): State<AppState>,
    ApiJson(ship): ApiJson<Ship>,
) -> Result<Response, ApiError> {
    let slot = validation_slot(&state).await?;
    let (st, checked) = (state.clone(), ship.clone());
    tokio::task::spawn_blocking(move || {
        let _slot = slot;
        check_ship_once(&st, &checked)
    })
    .await
    .map_err(|e| ApiError::Internal(e.to_string()))?
    .map_err(ApiError::InvalidShip)?;
    let id = format!("ship:{}", new_id());
    let body = serde_json::to_string(&ship).map_err(|e| ApiError::Internal(e.to_string()))?;
    state
        .store
        .insert_ship(&StoredShip {
            id: id.clone(),
            name: ship.name.clone(),
            body,
        })
        .await?;
    let url = format!("/api/v1/ships/{id}");
    let mut resp = (
        StatusCode::CREATED,
        Json(json!({ "id": id, "name": ship.name, "links": { "ship": url } })),
    )
        .into_response();
    if let Ok(v) = HeaderValue::from_str(&url) {
        resp.headers_mut().insert(header::LOCATION, v);
    }
    Ok(resp)
}

async fn health(State(state): State<AppState>) -> Response {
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

async fn openapi() -> Response {
    json_text(OPENAPI.to_string())
}

async fn get_metrics(State(state): State<AppState>) -> Result<Response, ApiError> {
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

/// Most entries on one page of the history, and the default.
pub const HISTORY_MAX_LIMIT: i64 = 200;
pub const HISTORY_DEFAULT_LIMIT: i64 = 50;

/// The history's query, read by hand so that every refusal names its parameter.
fn history_query(params: &[(String, String)]) -> Result<super::store::HistoryQuery, ApiError> {
    let mut q = super::store::HistoryQuery {
        limit: HISTORY_DEFAULT_LIMIT,
        ..Default::default()
    };
    let [limit, before, ship, status] =
        super::extract::query_values(params, ["limit", "before", "ship", "status"])?;
    if let Some(v) = limit {
        q.limit = v
            .parse::<i64>()
            .ok()
            .filter(|n| (1..=HISTORY_MAX_LIMIT).contains(n))
            .ok_or_else(|| {
                ApiError::invalid(
                    "limit",
                    format!("must be a whole number between 1 and {HISTORY_MAX_LIMIT}, got {v:?}"),
                )
            })?;
    }
    if let Some(v) = before {
        q.before = Some(parse_cursor(v)?);
    }
    if let Some(v) = ship {
        if v.is_empty() || v.len() > 200 {
            return Err(ApiError::invalid(
                "ship",
                "must be a ship reference (builtin:NAME or ship:ID), 1–200 characters",
            ));
        }
        q.ship = Some(v.to_string());
    }
    if let Some(v) = status {
        q.status = Some(
            JobStatus::ALL
                .into_iter()
                .find(|s| s.as_str() == v)
                .ok_or_else(|| {
                    ApiError::invalid(
                        "status",
                        format!(
                            "must be one of queued, running, done, failed, cancelled, got {v:?}"
                        ),
                    )
                })?,
        );
    }
    Ok(q)
}

/// A history cursor: `CREATED_MS.ID` of the last entry of the page before.
fn parse_cursor(v: &str) -> Result<(i64, String), ApiError> {
    let bad = || {
        ApiError::invalid(
            "before",
            format!(
                "not a cursor from this list (give the `next` of the page before), \
                 got {v:?}"
            ),
        )
    };
    let (ms, id) = v.split_once('.').ok_or_else(bad)?;
    let ms: i64 = ms.parse().ok().filter(|&m| m >= 0).ok_or_else(bad)?;
    if id.is_empty()
        || id.len() > 64
        || !id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return Err(bad());
    }
    Ok((ms, id.to_string()))
}

/// Percent-encode a query value (RFC 3986 unreserved characters and `:` stay).
fn query_value(v: &str) -> String {
    let mut out = String::with_capacity(v.len());
    for b in v.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~:".contains(&b) {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// One history entry as the API shows it.
fn history_item(e: &super::store::HistoryEntry) -> Value {
    use super::store::HistoryKind;
    let list = |t: &Option<String>| -> Value {
        t.as_deref()
            .and_then(|t| serde_json::from_str::<Value>(t).ok())
            .unwrap_or(Value::Null)
    };
    let mut item = json!({
        "kind": e.kind,
        "id": e.id,
        "name": e.name,
        "status": e.status,
        "progress": e.progress,
        "created_ms": e.created_ms,
        "finished_ms": e.finished_ms,
        "ship": e.ship,
        "speed_kn": e.speed_kn,
        "heading_deg": e.heading_deg,
        "p95_s": e.p95_s,
    });
    if let Some(n) = &e.ship_name {
        item["ship_name"] = json!(n);
    }
    match e.kind {
        HistoryKind::Scenario => {
            item["sea"] = if let Some(r) = &e.record {
                json!({ "record": r })
            } else if let Some(p) = e.sea_points {
                json!({ "points": p })
            } else if e.hs_m.is_some() {
                json!({ "hs_m": e.hs_m, "tp_s": e.tp_s })
            } else {
                Value::Null
            };
            item["links"] = json!({
                "scenario": format!("/api/v1/scenarios/{}", e.id),
                "job": format!("/api/v1/jobs/{}", e.id),
                "result": format!("/api/v1/scenarios/{}/result", e.id),
                "page": format!("/?scenario={}", e.id),
            });
        }
        HistoryKind::Sweep => {
            item["sea_points"] = list(&e.sea_list);
            item["speeds_kn"] = list(&e.speed_list);
            item["headings_deg"] = list(&e.heading_list);
            item["jobs"] = json!(e.jobs);
            item["jobs_final"] = json!(e.jobs_final);
            item["links"] = json!({
                "sweep": format!("/api/v1/sweeps/{}", e.id),
                "page": format!("/?sweep={}", e.id),
            });
        }
    }
    item
}

/// `GET /api/v1/scenarios`: the history, newest first, a page at a time. Stand-alone
/// scenarios and whole sweeps (`kind`); `next` is the cursor of the page after (or
/// null), `links.next` the URL with the same filters.
async fn list_history(
    State(state): State<AppState>,
    Query(params): Query<Vec<(String, String)>>,
) -> Result<Json<Value>, ApiError> {
    let mut q = history_query(&params)?;
    let limit = q.limit;
    q.limit = limit + 1;
    let mut rows = state.store.history(&q).await?;
    let more = rows.len() as i64 > limit;
    rows.truncate(usize::try_from(limit).unwrap_or(0));
    let next = if more {
        rows.last().map(|e| format!("{}.{}", e.created_ms, e.id))
    } else {
        None
    };
    let next_link = next.as_ref().map(|c| {
        let mut url = format!("/api/v1/scenarios?limit={limit}&before={}", query_value(c));
        if let Some(s) = &q.ship {
            url.push_str(&format!("&ship={}", query_value(s)));
        }
        if let Some(s) = q.status {
            url.push_str(&format!("&status={}", s.as_str()));
        }
        url
    });
    Ok(Json(json!({
        "items": rows.iter().map(history_item).collect::<Vec<_>>(),
        "next": next,
        "links": { "next": next_link },
    })))
}
