//! The ship routes: the built-in and uploaded ships, one ship with its decks' extents,
//! and upload (the full ship check, once per ship, in a validation slot).

use axum::Json;
use axum::extract::{Path, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde_json::{Value, json};

use crate::service::admission::{check_ship_once, new_id, validation_slot};
use crate::service::config::MAX_BODY_BYTES;
use crate::service::errors::ApiError;
use crate::service::extract::ApiJson;
use crate::service::extract::media_type;
use crate::service::state::AppState;
use crate::service::store::StoredShip;
use crate::ship::builtin;
use crate::ship::check;
use crate::ship::dxf;
use crate::ship::layout::Ship;
use crate::ship::routes::GridParams;
use crate::ship::validate::Problem;
use axum::body::Bytes;
use axum::extract::FromRequest;

#[derive(Serialize)]
struct ShipItem {
    id: String,
    name: String,
    source: &'static str,
}

pub(super) async fn list_ships(State(state): State<AppState>) -> Result<Json<Value>, ApiError> {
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

pub(super) async fn get_ship(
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

/// The media types of a DXF drawing: the registered one, and the one in common use.
const DXF_TYPES: [&str; 2] = ["image/vnd.dxf", "application/dxf"];

pub(super) async fn upload_ship(
    State(state): State<AppState>,
    req: axum::extract::Request,
) -> Result<Response, ApiError> {
    let ship = if media_type(&req).is_some_and(|t| DXF_TYPES.contains(&t.as_str())) {
        let bytes = Bytes::from_request(req, &()).await.map_err(|e| {
            if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::TooLarge(MAX_BODY_BYTES)
            } else {
                ApiError::Malformed {
                    message: e.body_text(),
                    field: None,
                }
            }
        })?;
        let slot = validation_slot(&state).await?;
        let st = state.clone();
        tokio::task::spawn_blocking(move || {
            let _slot = slot;
            import_dxf(&st, &bytes)
        })
        .await
        .map_err(|e| ApiError::Internal(e.to_string()))?
        .map_err(ApiError::InvalidShip)?
    } else {
        let ApiJson(ship) = ApiJson::<Ship>::from_request(req, &()).await?;
        let slot = validation_slot(&state).await?;
        let (st, checked) = (state.clone(), ship.clone());
        tokio::task::spawn_blocking(move || {
            let _slot = slot;
            check_ship_once(&st, &checked)
        })
        .await
        .map_err(|e| ApiError::Internal(e.to_string()))?
        .map_err(ApiError::InvalidShip)?;
        ship
    };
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

/// A ship from one DXF drawing (default layers, one deck at z = 0, `$INSUNITS` mm or m),
/// checked within the service's budget; each problem says its layer, handle and
/// drawing coordinates in its message, and its ship-file path when it has one.
fn import_dxf(state: &AppState, bytes: &[u8]) -> Result<Ship, Vec<Problem>> {
    let drawing = dxf::Drawing {
        name: "body",
        bytes,
    };
    let budget = &state.config.budgets.ship;
    dxf::import_checked(&[drawing], &dxf::Options::default(), |s| {
        check::check_within(s, GridParams::default(), budget)
    })
    .map(|done| done.ship)
    .map_err(|f| {
        f.problems
            .into_iter()
            .map(|p| Problem {
                path: p.path.clone().unwrap_or_else(|| "$".into()),
                message: p.to_string(),
            })
            .collect()
    })
}
