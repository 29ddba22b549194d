//! The ship routes: the built-in and uploaded ships, one ship with its decks' extents,
//! and upload (the full ship check, once per ship, in a validation slot).

use axum::Json;
use axum::extract::{Path, Query, Request, State};
use axum::http::StatusCode;
use axum::response::Response;
use serde::Serialize;
use serde_json::{Value, json};

use super::located;
use super::ship_upload::{self, ImportOpts, ShipBody, Upload};
use crate::service::admission::{check_ship_once, new_id, validation_slot};
use crate::service::errors::ApiError;
use crate::service::state::AppState;
use crate::service::store::StoredShip;
use crate::ship::builtin;
use crate::ship::check;
use crate::ship::dxf;
use crate::ship::layout::Ship;
use crate::ship::routes::GridParams;
use crate::ship::validate::Problem;
use axum::body::Bytes;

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

/// `POST /api/v1/ships`: a ship file, or DXF drawings imported with the options given
/// (`ship_upload`); checked once in a validation slot, then stored.
pub(super) async fn upload_ship(
    State(state): State<AppState>,
    Query(params): Query<Vec<(String, String)>>,
    req: Request,
) -> Result<Response, ApiError> {
    let Upload { body, opts } = ship_upload::read(&state, &params, req).await?;
    let slot = validation_slot(&state).await?;
    let st = state.clone();
    let ship = tokio::task::spawn_blocking(move || {
        let _slot = slot;
        match body {
            ShipBody::Json(ship) => {
                let mut ship = *ship;
                if let Some(name) = opts.name {
                    ship.name = name;
                }
                check_ship_once(&st, &ship).map(|()| ship)
            }
            ShipBody::Dxf(drawings) => import_dxf(&st, &drawings, opts),
        }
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
    Ok(located(
        StatusCode::CREATED,
        json!({ "id": id, "name": ship.name, "links": { "ship": url } }),
        &url,
    ))
}

/// A ship from DXF drawings (the layer map given or the default layers; one deck per
/// drawing unless the map says otherwise, z = 0 for a single one), checked within the
/// service's budget. Each problem says its layer, handle and drawing coordinates in its
/// message; its path is the option that mends it (`units`, `deck_z`, `layers`), or the
/// ship-file path of the element made from the entity, or `$`.
fn import_dxf(
    state: &AppState,
    drawings: &[(String, Bytes)],
    opts: ImportOpts,
) -> Result<Ship, Vec<Problem>> {
    let mut map = opts.layers.unwrap_or_default();
    if opts.name.is_some() {
        map.name = opts.name;
    }
    let options = dxf::Options {
        map,
        units: opts.units,
        deck_z: opts.deck_z,
    };
    let drawings: Vec<dxf::Drawing> = drawings
        .iter()
        .map(|(name, bytes)| dxf::Drawing { name, bytes })
        .collect();
    let budget = &state.config.budgets.ship;
    dxf::import_checked(&drawings, &options, |s| {
        check::check_within(s, GridParams::default(), budget)
    })
    .map(|done| done.ship)
    .map_err(|f| {
        f.problems
            .into_iter()
            .map(|p| Problem {
                path: p
                    .option
                    .map(str::to_string)
                    .or_else(|| p.path.clone())
                    .unwrap_or_else(|| "$".into()),
                // The importer speaks of the CLI's flags; here they are the options.
                message: p
                    .to_string()
                    .replace("--units", "units")
                    .replace("--deck-z", "deck_z"),
            })
            .collect()
    })
}
