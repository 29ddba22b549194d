//! The history: `GET /api/v1/scenarios`, past scenarios and sweeps a page at a time,
//! newest first, with the query read by hand so that every refusal names its parameter.

use axum::Json;
use axum::extract::{Query, State};
use serde_json::{Value, json};

use crate::service::errors::ApiError;
use crate::service::extract::query_values;
use crate::service::state::AppState;
use crate::service::store::{HistoryEntry, HistoryKind, HistoryQuery, JobStatus};

/// Most entries on one page of the history, and the default.
pub const HISTORY_MAX_LIMIT: i64 = 200;
pub const HISTORY_DEFAULT_LIMIT: i64 = 50;

/// The history's query, read by hand so that every refusal names its parameter.
fn history_query(params: &[(String, String)]) -> Result<HistoryQuery, ApiError> {
    let mut q = HistoryQuery {
        limit: HISTORY_DEFAULT_LIMIT,
        ..Default::default()
    };
    let [limit, before, ship, status] =
        query_values(params, ["limit", "before", "ship", "status"])?;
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
    // At most 18 digits, as the documented pattern says: always an i64.
    if ms.is_empty() || ms.len() > 18 || !ms.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    let ms: i64 = ms.parse().map_err(|_| bad())?;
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
fn history_item(e: &HistoryEntry) -> Value {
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
        HistoryKind::Assessment => {
            item["links"] = json!({
                "assessment": format!("/api/v1/assessments/{}", e.id),
                "job": format!("/api/v1/jobs/{}", e.id),
                "page": format!("/?assessment={}", e.id),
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
pub(super) async fn list_history(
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
