//! Admission: what a submission must pass before it is queued, off the async threads and
//! within a bounded number of validation slots. The ship check is done once per ship
//! (kept by the ship's content hash); the scenario's own checks are the one list the
//! worker runs again (`Scenario::check_within`). Also the submission's id and its
//! `Idempotency-Key`.

use axum::http::HeaderMap;

use super::config::VALIDATION_WAIT;
use super::errors::ApiError;
use super::records;
use super::state::AppState;
use super::store::{Job, NewScenario};
use super::worker::resolve_ship;
use crate::error::FieldError;
use crate::scenario::Scenario;
use crate::ship::check;
use crate::ship::layout::Ship;
use crate::ship::routes::GridParams;
use crate::ship::validate::Problem;

/// A new id: 16 hex digits.
pub fn new_id() -> String {
    format!("{:016x}", rand::random::<u64>())
}

/// A slot for a validation (`Config::max_validations`), or `503` with `Retry-After` when
/// none frees up within `VALIDATION_WAIT`.
pub async fn validation_slot(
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
pub fn check_ship_once(state: &AppState, ship: &Ship) -> Result<(), Vec<Problem>> {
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

/// `check_ship_once`, its problems named under `ship_path` (where the request holds the
/// ship).
pub fn check_ship_at(state: &AppState, ship: &Ship, ship_path: &str) -> Result<(), ApiError> {
    check_ship_once(state, ship).map_err(|ps| {
        ApiError::InvalidShip(
            ps.into_iter()
                .map(|p| Problem {
                    path: FieldError::new(p.path, "").under(ship_path).path,
                    message: p.message,
                })
                .collect(),
        )
    })
}

/// Validate a scenario off the async threads, in a validation slot: its cost against the
/// budgets first (nothing is built for a request over them), then the full ship check
/// (once per ship), then every check of the scenario itself. The route graph is built by
/// the worker, not here.
pub async fn validate(state: &AppState, sc: &Scenario, prefix: &str) -> Result<(), ApiError> {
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
    records::attach(state.store.as_ref(), &mut sc2)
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
        check_ship_at(&st, &ship, &ship_path)?;
        sc2.check_within(&ship, &budgets)
            .map(drop)
            .map_err(|e| ApiError::Invalid(under(e)))
    })
    .await
    .map_err(|e| ApiError::Internal(e.to_string()))?
}

/// Store and queue one job with a new id (or find the one stored with the same
/// `Idempotency-Key` and body: `false`), waking a worker for a new one.
pub async fn queue(
    state: &AppState,
    name: &str,
    body: &str,
    key: Option<&str>,
) -> Result<(Job, bool), ApiError> {
    let id = new_id();
    let (job, created) = state
        .store
        .submit(
            NewScenario {
                id: &id,
                name,
                body,
                idempotency_key: key,
            },
            state.config.max_queue,
        )
        .await?;
    if created {
        super::worker::wake(state, 1);
    }
    Ok((job, created))
}

/// The `Idempotency-Key` header, if any.
pub fn idempotency_key(headers: &HeaderMap) -> Result<Option<String>, ApiError> {
    match headers.get("idempotency-key") {
        Some(v) => Ok(Some(
            v.to_str()
                .ok()
                // Visible ASCII with spaces only inside, as the documented pattern says.
                .filter(|k| {
                    (1..=200).contains(&k.len())
                        && k.bytes().all(|b| (b' '..=b'~').contains(&b))
                        && !k.starts_with(' ')
                        && !k.ends_with(' ')
                })
                .ok_or_else(|| ApiError::Malformed {
                    message: "Idempotency-Key: must be 1–200 visible ASCII characters".into(),
                    field: None,
                })?
                .to_string(),
        )),
        None => Ok(None),
    }
}
