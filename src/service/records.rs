//! Motion records uploaded to the service (issue 17): `POST /api/v1/motion-records`
//! stores an MRU log after the core's parser (`sea::record`) has accepted it, and a
//! scenario names it by id, `{"sea": {"record": {"id": "…"}}}`. [`attach`] reads the
//! stored CSV into the scenario's `external` at submission (validation) and again in the
//! worker, so both see the very text that was validated at upload.
//!
//! Reproducibility: a record is immutable once stored. Its id is derived from its name and
//! CSV (the first 16 hex digits of sha256(name, NUL, csv)), the database refuses an
//! `UPDATE` of the table (a trigger in both back-ends), there is no route that changes or
//! deletes one, and [`attach`] recomputes the digests before a job runs: a scenario that
//! names a record always runs on exactly the motion it was validated with, or fails
//! saying why. Uploading the same name and CSV again returns the same record (`200`).
//! The routes are `api/records.rs`.

use sha2::{Digest, Sha256};

use super::errors::ApiError;
use super::store::Store;
use crate::scenario::{RecordSource, Scenario, SeaInput};

/// Fill in `sc.external.record` when the scenario's sea names an uploaded record:
/// `422` on `sea.record.id` when there is none, `500` when the stored text no longer
/// matches its digests (it is never run on then).
pub async fn attach(store: &dyn Store, sc: &mut Scenario) -> Result<(), ApiError> {
    let SeaInput::Record {
        record: RecordSource::Stored { id },
        ..
    } = &sc.sea
    else {
        return Ok(());
    };
    let stored = store.motion_record(id).await?.ok_or_else(|| {
        ApiError::invalid(
            "sea.record.id",
            format!("no motion record {id:?}; upload it with POST /api/v1/motion-records"),
        )
    })?;
    let m = &stored.meta;
    if m.id != record_id(&m.name, &stored.csv) || m.sha256 != sha256_hex(stored.csv.as_bytes()) {
        return Err(ApiError::Internal(format!(
            "stored motion record {id} does not match its digest; refusing to run on it"
        )));
    }
    sc.external.record = Some((stored.meta.name, stored.csv));
    Ok(())
}

/// The record's SHA-256, as lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The id of a record: 16 hex digits of sha256(name, NUL, csv).
pub fn record_id(name: &str, csv: &str) -> String {
    let mut h = Sha256::new();
    h.update(name.as_bytes());
    h.update([0u8]);
    h.update(csv.as_bytes());
    hex(&h.finalize()[..8])
}
