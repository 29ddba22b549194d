//! Rows to records, for both back-ends: the columns of each query in the order its SQL
//! selects them (`JOB_COLUMNS` and friends), read through [`StoreRow`], which any sqlx
//! row whose database decodes text, integers and reals implements.

use sqlx::{ColumnIndex, Decode, Row, Type};

use super::model::{
    Attempt, HistoryEntry, HistoryKind, Job, JobStatus, MotionRecordMeta, StoredPart, StoredShip,
    SweepPoint,
};

/// What the row mapping reads of a row: the column types the store's tables use. A
/// column of the wrong type, or a status none of `JobStatus::ALL`, fails the query.
pub trait StoreRow {
    fn text(&self, i: usize) -> Result<String, sqlx::Error>;
    fn text_or_null(&self, i: usize) -> Result<Option<String>, sqlx::Error>;
    fn int(&self, i: usize) -> Result<i64, sqlx::Error>;
    fn int_or_null(&self, i: usize) -> Result<Option<i64>, sqlx::Error>;
    fn real(&self, i: usize) -> Result<f64, sqlx::Error>;
    fn real_or_null(&self, i: usize) -> Result<Option<f64>, sqlx::Error>;
    fn status(&self, i: usize) -> Result<JobStatus, sqlx::Error>;
}

impl<R> StoreRow for R
where
    R: Row,
    usize: ColumnIndex<R>,
    str: Type<R::Database>,
    String: Type<R::Database> + for<'r> Decode<'r, R::Database>,
    i64: Type<R::Database> + for<'r> Decode<'r, R::Database>,
    f64: Type<R::Database> + for<'r> Decode<'r, R::Database>,
    for<'r> &'r str: Decode<'r, R::Database>,
{
    fn text(&self, i: usize) -> Result<String, sqlx::Error> {
        self.try_get(i)
    }
    fn text_or_null(&self, i: usize) -> Result<Option<String>, sqlx::Error> {
        self.try_get(i)
    }
    fn int(&self, i: usize) -> Result<i64, sqlx::Error> {
        self.try_get(i)
    }
    fn int_or_null(&self, i: usize) -> Result<Option<i64>, sqlx::Error> {
        self.try_get(i)
    }
    fn real(&self, i: usize) -> Result<f64, sqlx::Error> {
        self.try_get(i)
    }
    fn real_or_null(&self, i: usize) -> Result<Option<f64>, sqlx::Error> {
        self.try_get(i)
    }
    fn status(&self, i: usize) -> Result<JobStatus, sqlx::Error> {
        self.try_get(i)
    }
}

/// The columns [`job`] reads (a macro so that `concat!` keeps queries static).
macro_rules! job_columns {
    () => {
        "j.id, s.name, j.status, j.progress, j.error, j.attempts, \
         j.created_ms, j.started_ms, j.finished_ms, s.sweep_id"
    };
}
pub(crate) use job_columns;

/// A job from `job_columns!()`.
pub fn job(r: &impl StoreRow) -> Result<Job, sqlx::Error> {
    Ok(Job {
        id: r.text(0)?,
        name: r.text(1)?,
        status: r.status(2)?,
        progress: r.real(3)?,
        error: r.text_or_null(4)?,
        attempts: r.int(5)?,
        created_ms: r.int(6)?,
        started_ms: r.int_or_null(7)?,
        finished_ms: r.int_or_null(8)?,
        sweep_id: r.text_or_null(9)?,
    })
}

/// A sweep's point: `job_columns!()`, then `sweep_index, report, parts queued, parts
/// done`.
pub fn sweep_point(r: &impl StoreRow) -> Result<SweepPoint, sqlx::Error> {
    Ok(SweepPoint {
        index: r.int(10)?,
        job: job(r)?,
        report: r.text_or_null(11)?,
        parts_known: r.int(12)?,
        parts_done: r.int(13)?,
    })
}

/// `id, status, error, body, report`.
pub fn stored_part(r: &impl StoreRow) -> Result<StoredPart, sqlx::Error> {
    Ok(StoredPart {
        id: r.text(0)?,
        status: r.status(1)?,
        error: r.text_or_null(2)?,
        body: r.text(3)?,
        report: r.text_or_null(4)?,
    })
}

/// `attempt, worker, started_ms, finished_ms, outcome`.
pub fn attempt(r: &impl StoreRow) -> Result<Attempt, sqlx::Error> {
    Ok(Attempt {
        attempt: r.int(0)?,
        worker: r.text(1)?,
        started_ms: r.int(2)?,
        finished_ms: r.int_or_null(3)?,
        outcome: r.text_or_null(4)?,
    })
}

/// `id, name, body`.
pub fn ship(r: &impl StoreRow) -> Result<StoredShip, sqlx::Error> {
    Ok(StoredShip {
        id: r.text(0)?,
        name: r.text(1)?,
        body: r.text(2)?,
    })
}

/// A `motion_records` row's columns but the CSV: `record_columns!()` (the CSV, when
/// selected, comes after).
pub fn record_meta(r: &impl StoreRow) -> Result<MotionRecordMeta, sqlx::Error> {
    Ok(MotionRecordMeta {
        id: r.text(0)?,
        name: r.text(1)?,
        sha256: r.text(2)?,
        bytes: r.int(3)?,
        summary: r.text(4)?,
        created_ms: r.int(5)?,
    })
}

/// The columns [`record_meta`] reads.
macro_rules! record_columns {
    () => {
        "id, name, sha256, bytes, summary, created_ms"
    };
}
pub(crate) use record_columns;

/// A history entry, in the column order both back-ends' `HISTORY_SQL` select.
pub fn history_entry(r: &impl StoreRow) -> Result<HistoryEntry, sqlx::Error> {
    Ok(HistoryEntry {
        kind: match r.text(0)?.as_str() {
            "sweep" => HistoryKind::Sweep,
            "assessment" => HistoryKind::Assessment,
            _ => HistoryKind::Scenario,
        },
        id: r.text(1)?,
        name: r.text(2)?,
        status: r.status(3)?,
        progress: r.real(4)?,
        created_ms: r.int(5)?,
        finished_ms: r.int_or_null(6)?,
        ship: r.text_or_null(7)?,
        ship_name: r.text_or_null(8)?,
        sea_points: r.real_or_null(9)?,
        hs_m: r.real_or_null(10)?,
        tp_s: r.real_or_null(11)?,
        record: r.text_or_null(12)?,
        speed_kn: r.real_or_null(13)?,
        heading_deg: r.real_or_null(14)?,
        sea_list: r.text_or_null(15)?,
        speed_list: r.text_or_null(16)?,
        heading_list: r.text_or_null(17)?,
        p95_s: r.real_or_null(18)?,
        jobs: r.int(19)?,
        jobs_final: r.int(20)?,
    })
}
