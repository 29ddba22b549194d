//! The motion-record routes: upload (`POST /api/v1/motion-records`, parsed by the core
//! in a validation slot before it is stored), the list, one record's metadata and its
//! CSV exactly as uploaded. What a record is and how a scenario reads it:
//! `service/records.rs`.

use std::time::Duration;

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, FromRequest, Path, Query, Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router, middleware};
use serde::Deserialize;
use serde_json::{Map, Value, json};
use tower_http::timeout::TimeoutLayer;

use super::located;
use crate::sea::{Extend, RecordError, record};
use crate::service::admission::validation_slot;
use crate::service::errors::ApiError;
use crate::service::extract::{media_type, parse, query_values, require_token};
use crate::service::records::{record_id, sha256_hex};
use crate::service::state::AppState;
use crate::service::store::{MotionRecordMeta, StoredMotionRecord, now_ms};

/// Largest motion record upload [bytes]: 32 MiB. An hour at 100 Hz (360,000 rows, under
/// the parser's `MAX_ROWS` of 400,000) of time, roll, pitch and heave with their rates at
/// an MRU's precision is about 60 B a row, 22 MB; an hour of `shipevac motion --csv` at
/// its default 20 Hz (12 columns at full precision) is about 17 MB. Larger than the 4 MiB
/// of every other body, so these routes carry their own limit.
pub const MAX_RECORD_BYTES: usize = 32 * 1024 * 1024;

/// Requests on these routes end after this long: 32 MiB takes 30 s at 9 Mbit/s, more
/// than a ship's satellite link may give.
pub const RECORD_TIMEOUT: Duration = Duration::from_secs(120);

/// Longest record name [characters].
pub const MAX_NAME_CHARS: usize = crate::scenario::MAX_NAME_CHARS;

/// The motion-record routes, with their own body limit, timeout and token check (they
/// are merged outside the router's 4 MiB limit).
pub fn router(state: AppState) -> Router<AppState> {
    Router::new()
        .route("/api/v1/motion-records", get(list).post(upload))
        .route("/api/v1/motion-records/{id}", get(metadata))
        .route("/api/v1/motion-records/{id}/csv", get(csv_text))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            RECORD_TIMEOUT,
        ))
        .layer(middleware::from_fn_with_state(state, require_token))
        .layer(DefaultBodyLimit::max(MAX_RECORD_BYTES))
}

/// The JSON form of an upload.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct UploadJson {
    #[serde(default)]
    name: Option<String>,
    csv: String,
}

/// A record the parser refused: `422` naming the line and the column as it reports them.
fn bad_record(e: &RecordError) -> Response {
    (
        StatusCode::UNPROCESSABLE_ENTITY,
        Json(json!({
            "error": "invalid",
            "message": e.to_string(),
            "field": "csv",
            "line": e.line,
            "column": e.column,
        })),
    )
        .into_response()
}

fn check_name(name: &str) -> Result<(), ApiError> {
    // A record is listed and chosen by its name: unlike a scenario's, it may not be empty.
    if name.is_empty() {
        return Err(ApiError::invalid(
            "name",
            format!("1 to {MAX_NAME_CHARS} characters without control characters, got none"),
        ));
    }
    Ok(crate::scenario::check_name("name", name)?)
}

/// `POST /api/v1/motion-records`: the CSV as `text/csv` (name in `?name=`), or JSON
/// `{"name", "csv"}`. Parsed and cleaned by the core before it is stored.
async fn upload(
    State(state): State<AppState>,
    Query(params): Query<Vec<(String, String)>>,
    req: Request,
) -> Result<Response, ApiError> {
    let [query_name] = query_values(&params, ["name"])?;
    let query_name = query_name.map(str::to_string);
    // `text/plain` and forms are what a page elsewhere can post without a preflight.
    let kind = media_type(&req);
    let json_body = match kind.as_deref() {
        Some("text/csv") => false,
        Some("application/json") => true,
        other => {
            return Err(ApiError::UnsupportedMediaType(format!(
                "send the record as Content-Type: text/csv (name in ?name=) or \
                 application/json {{\"name\", \"csv\"}} (got {})",
                other.map_or_else(|| "none".to_string(), |d| format!("{d:?}"))
            )));
        }
    };
    // Refuse by the announced length before reading anything.
    let announced = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if announced.is_some_and(|n| n > MAX_RECORD_BYTES as u64) {
        return Err(ApiError::TooLarge(MAX_RECORD_BYTES));
    }
    let bytes = Bytes::from_request(req, &state).await.map_err(|e| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::TooLarge(MAX_RECORD_BYTES)
        } else {
            ApiError::Malformed {
                message: e.body_text(),
                field: None,
            }
        }
    })?;
    let (name, csv) = if json_body {
        let u: UploadJson = parse(&bytes)?;
        (u.name.or(query_name), u.csv)
    } else {
        let csv = String::from_utf8(bytes.to_vec()).map_err(|e| {
            ApiError::invalid(
                "csv",
                format!(
                    "not UTF-8 text (at byte {}); export the record as UTF-8 or ASCII",
                    e.utf8_error().valid_up_to()
                ),
            )
        })?;
        (query_name, csv)
    };
    let name = name.unwrap_or_else(|| "record".to_string());
    check_name(&name)?;

    // Parsing an hour at 100 Hz takes a while: off the async threads, in a slot.
    let slot = validation_slot(&state).await?;
    let (name, csv, parsed) = tokio::task::spawn_blocking(move || {
        let _slot = slot;
        let parsed = record::parse_csv(&name, &csv, Extend::default()).map(|r| r.info);
        (name, csv, parsed)
    })
    .await
    .map_err(|e| ApiError::Internal(e.to_string()))?;
    let info = match parsed {
        Ok(info) => info,
        Err(e) => return Ok(bad_record(&e)),
    };
    let mut summary = serde_json::to_value(&info).map_err(|e| ApiError::Internal(e.to_string()))?;
    if let Some(o) = summary.as_object_mut() {
        // How a record continues is the scenario's choice, not the record's.
        for k in ["name", "id", "extend"] {
            o.remove(k);
        }
    }
    let stored = StoredMotionRecord {
        meta: MotionRecordMeta {
            id: record_id(&name, &csv),
            name,
            sha256: sha256_hex(csv.as_bytes()),
            bytes: csv.len() as i64,
            summary: summary.to_string(),
            created_ms: now_ms(),
        },
        csv,
    };
    let created = state.store.insert_motion_record(&stored).await?;
    let meta = if created {
        tracing::info!(record = %stored.meta.id, rows = info.rows, "motion record stored");
        stored.meta
    } else {
        // The same name and CSV were uploaded before: that record (the id is a digest).
        let earlier = state
            .store
            .motion_record(&stored.meta.id)
            .await?
            .ok_or_else(|| ApiError::Internal("motion record vanished".into()))?;
        if earlier.csv != stored.csv || earlier.meta.name != stored.meta.name {
            return Err(ApiError::Internal(format!(
                "motion record id {} collides with another record",
                stored.meta.id
            )));
        }
        earlier.meta
    };
    let url = format!("/api/v1/motion-records/{}", meta.id);
    let status = if created {
        StatusCode::CREATED
    } else {
        StatusCode::OK
    };
    Ok(located(status, view(&meta, created), &url))
}

/// A record as the API shows it: id, name, digests, then the parser's summary (rows,
/// rate_hz, duration_s, …), and links.
fn view(m: &MotionRecordMeta, created: bool) -> Value {
    let mut out = Map::new();
    out.insert("id".into(), json!(m.id));
    out.insert("name".into(), json!(m.name));
    out.insert("sha256".into(), json!(m.sha256));
    out.insert("bytes".into(), json!(m.bytes));
    out.insert("created_ms".into(), json!(m.created_ms));
    out.insert("replayed".into(), json!(!created));
    if let Ok(Value::Object(summary)) = serde_json::from_str::<Value>(&m.summary) {
        for (k, v) in summary {
            out.entry(k).or_insert(v);
        }
    }
    out.insert(
        "links".into(),
        json!({
            "record": format!("/api/v1/motion-records/{}", m.id),
            "csv": format!("/api/v1/motion-records/{}/csv", m.id),
        }),
    );
    Value::Object(out)
}

fn not_found(id: &str) -> ApiError {
    ApiError::NotFound(format!("no motion record {id:?}"))
}

async fn metadata(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let meta = state
        .store
        .motion_record_meta(&id)
        .await?
        .ok_or_else(|| not_found(&id))?;
    let mut v = view(&meta, true);
    if let Some(o) = v.as_object_mut() {
        o.remove("replayed");
    }
    Ok(Json(v))
}

/// The CSV exactly as it was uploaded.
async fn csv_text(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let r = state
        .store
        .motion_record(&id)
        .await?
        .ok_or_else(|| not_found(&id))?;
    Ok((
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/csv; charset=utf-8"),
        )],
        r.csv,
    )
        .into_response())
}

async fn list(State(state): State<AppState>) -> Result<Json<Value>, ApiError> {
    let items: Vec<Value> = state
        .store
        .motion_records()
        .await?
        .iter()
        .map(|m| {
            let mut v = view(m, true);
            if let Some(o) = v.as_object_mut() {
                o.remove("replayed");
            }
            v
        })
        .collect();
    Ok(Json(json!({ "motion_records": items })))
}
