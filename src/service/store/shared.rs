//! The statements both back-ends run alike, written once over any sqlx database whose
//! rows read as [`StoreRow`]: placeholders are `$N`, which PostgreSQL and SQLite (sqlx
//! binds `$N` by number there too) both take, and nothing in them is one dialect's.
//! What differs stays in `sqlite.rs` and `postgres.rs`: submission and claiming (locks,
//! `SKIP LOCKED`), leases on whose clock, the end of a sweep part, notification, and the
//! history's JSON functions.

use sqlx::{Database, Encode, Executor, IntoArguments, Pool, Type};

use super::model::{
    Attempt, DURATION_BUCKETS, Durations, HistoryEntry, HistoryQuery, Job, JobStatus,
    MotionRecordMeta, Part, StoredMotionRecord, StoredShip, SweepPoint, now_ms,
};
use super::rows::{self, StoreRow, job_columns, record_columns};

/// The shared statements on one back-end's pool.
pub struct Sql<'p, DB: Database>(pub &'p Pool<DB>);

impl<DB> Sql<'_, DB>
where
    DB: Database,
    DB::Row: StoreRow,
    DB::Arguments: IntoArguments<DB>,
    for<'c> &'c mut DB::Connection: Executor<'c, Database = DB>,
    for<'t> &'t str: Encode<'t, DB> + Type<DB>,
    for<'t> Option<&'t str>: Encode<'t, DB>,
    i64: for<'t> Encode<'t, DB> + Type<DB>,
    Option<i64>: for<'t> Encode<'t, DB>,
{
    pub async fn job(&self, id: &str) -> Result<Option<Job>, sqlx::Error> {
        sqlx::query::<DB>(concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs j JOIN scenarios s ON s.id = j.id WHERE j.id = $1"
        ))
        .bind(id)
        .fetch_optional(self.0)
        .await?
        .as_ref()
        .map(rows::job)
        .transpose()
    }

    /// The part jobs of a job, by id.
    pub async fn part_jobs(&self, parent: &str) -> Result<Vec<Job>, sqlx::Error> {
        sqlx::query::<DB>(concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs j JOIN scenarios s ON s.id = j.id WHERE j.parent_id = $1 ORDER BY j.id"
        ))
        .bind(parent)
        .fetch_all(self.0)
        .await?
        .iter()
        .map(rows::job)
        .collect()
    }

    /// The question a part job belongs to (never changes once queued, so it may be read
    /// outside the transaction that uses it).
    pub async fn parent_of(&self, id: &str) -> Result<Option<String>, sqlx::Error> {
        sqlx::query::<DB>("SELECT parent_id FROM jobs WHERE id = $1")
            .bind(id)
            .fetch_optional(self.0)
            .await?
            .map_or(Ok(None), |r| r.text_or_null(0))
    }

    pub async fn scenario(&self, id: &str) -> Result<Option<String>, sqlx::Error> {
        sqlx::query::<DB>("SELECT body FROM scenarios WHERE id = $1")
            .bind(id)
            .fetch_optional(self.0)
            .await?
            .map(|r| r.text(0))
            .transpose()
    }

    pub async fn attempts(&self, id: &str) -> Result<Vec<Attempt>, sqlx::Error> {
        sqlx::query::<DB>(
            "SELECT attempt, worker, started_ms, finished_ms, outcome FROM job_attempts \
             WHERE job_id = $1 ORDER BY attempt",
        )
        .bind(id)
        .fetch_all(self.0)
        .await?
        .iter()
        .map(rows::attempt)
        .collect()
    }

    pub async fn result(
        &self,
        id: &str,
        part: Part,
    ) -> Result<Option<Option<String>>, sqlx::Error> {
        let sql = match part {
            Part::Report => "SELECT report FROM results WHERE job_id = $1",
            Part::Bottlenecks => "SELECT bottlenecks FROM results WHERE job_id = $1",
            Part::Trajectories => "SELECT trajectories FROM results WHERE job_id = $1",
        };
        sqlx::query::<DB>(sql)
            .bind(id)
            .fetch_optional(self.0)
            .await?
            .map(|r| r.text_or_null(0))
            .transpose()
    }

    pub async fn insert_ship(&self, ship: &StoredShip) -> Result<(), sqlx::Error> {
        sqlx::query::<DB>("INSERT INTO ships (id, name, body, created_ms) VALUES ($1, $2, $3, $4)")
            .bind(ship.id.as_str())
            .bind(ship.name.as_str())
            .bind(ship.body.as_str())
            .bind(now_ms())
            .execute(self.0)
            .await?;
        Ok(())
    }

    pub async fn ship(&self, id: &str) -> Result<Option<StoredShip>, sqlx::Error> {
        sqlx::query::<DB>("SELECT id, name, body FROM ships WHERE id = $1")
            .bind(id)
            .fetch_optional(self.0)
            .await?
            .as_ref()
            .map(rows::ship)
            .transpose()
    }

    pub async fn ships(&self) -> Result<Vec<(String, String)>, sqlx::Error> {
        sqlx::query::<DB>("SELECT id, name FROM ships ORDER BY created_ms, id")
            .fetch_all(self.0)
            .await?
            .iter()
            .map(|r| Ok((r.text(0)?, r.text(1)?)))
            .collect()
    }

    /// A sweep's stored request and its points in order.
    pub async fn sweep(&self, id: &str) -> Result<Option<(String, Vec<SweepPoint>)>, sqlx::Error> {
        let Some(body) = sqlx::query::<DB>("SELECT body FROM sweeps WHERE id = $1")
            .bind(id)
            .fetch_optional(self.0)
            .await?
        else {
            return Ok(None);
        };
        let points = sqlx::query::<DB>(concat!(
            "SELECT ",
            job_columns!(),
            ", s.sweep_index, r.report, \
                 (SELECT COUNT(*) FROM jobs p WHERE p.parent_id = j.id), \
                 (SELECT COUNT(*) FROM jobs p WHERE p.parent_id = j.id AND p.status = 'done') \
             FROM scenarios s JOIN jobs j ON j.id = s.id LEFT JOIN results r ON r.job_id = j.id \
             WHERE s.sweep_id = $1 ORDER BY s.sweep_index"
        ))
        .bind(id)
        .fetch_all(self.0)
        .await?
        .iter()
        .map(rows::sweep_point)
        .collect::<Result<_, _>>()?;
        Ok(Some((body.text(0)?, points)))
    }

    /// Jobs in each state, every state listed.
    pub async fn counts(&self) -> Result<Vec<(JobStatus, i64)>, sqlx::Error> {
        let rows = sqlx::query::<DB>("SELECT status, COUNT(*) FROM jobs GROUP BY status")
            .fetch_all(self.0)
            .await?;
        let mut counts: Vec<(JobStatus, i64)> = JobStatus::ALL.iter().map(|&s| (s, 0)).collect();
        for r in &rows {
            let status = r.status(0)?;
            if let Some(c) = counts.iter_mut().find(|(s, _)| *s == status) {
                c.1 = r.int(1)?;
            }
        }
        Ok(counts)
    }

    /// The run time of every job done, as a histogram.
    pub async fn durations(&self) -> Result<Durations, sqlx::Error> {
        let d: Vec<f64> = sqlx::query::<DB>(
            "SELECT started_ms, finished_ms FROM jobs \
             WHERE status = 'done' AND started_ms IS NOT NULL AND finished_ms IS NOT NULL",
        )
        .fetch_all(self.0)
        .await?
        .iter()
        .map(|r| Ok((r.int(1)? - r.int(0)?) as f64 / 1000.0))
        .collect::<Result<_, sqlx::Error>>()?;
        Ok(Durations {
            buckets: DURATION_BUCKETS
                .iter()
                .map(|&b| (b, d.iter().filter(|&&x| x <= b).count() as i64))
                .collect(),
            count: d.len() as i64,
            sum_s: d.iter().sum(),
        })
    }

    /// Store a motion record unless its id is taken; whether it was stored.
    pub async fn insert_motion_record(&self, r: &StoredMotionRecord) -> Result<bool, sqlx::Error> {
        let m = &r.meta;
        // `RETURNING`: a row back when stored (sqlx has no generic rows-affected count).
        let stored = sqlx::query::<DB>(
            "INSERT INTO motion_records (id, name, sha256, bytes, summary, csv, created_ms) \
             VALUES ($1, $2, $3, $4, $5, $6, $7) ON CONFLICT (id) DO NOTHING RETURNING id",
        )
        .bind(m.id.as_str())
        .bind(m.name.as_str())
        .bind(m.sha256.as_str())
        .bind(m.bytes)
        .bind(m.summary.as_str())
        .bind(r.csv.as_str())
        .bind(m.created_ms)
        .fetch_optional(self.0)
        .await?;
        Ok(stored.is_some())
    }

    pub async fn motion_record(&self, id: &str) -> Result<Option<StoredMotionRecord>, sqlx::Error> {
        sqlx::query::<DB>(concat!(
            "SELECT ",
            record_columns!(),
            ", csv FROM motion_records WHERE id = $1"
        ))
        .bind(id)
        .fetch_optional(self.0)
        .await?
        .map(|r| {
            Ok(StoredMotionRecord {
                meta: rows::record_meta(&r)?,
                csv: r.text(6)?,
            })
        })
        .transpose()
    }

    pub async fn motion_record_meta(
        &self,
        id: &str,
    ) -> Result<Option<MotionRecordMeta>, sqlx::Error> {
        sqlx::query::<DB>(concat!(
            "SELECT ",
            record_columns!(),
            " FROM motion_records WHERE id = $1"
        ))
        .bind(id)
        .fetch_optional(self.0)
        .await?
        .as_ref()
        .map(rows::record_meta)
        .transpose()
    }

    pub async fn motion_records(&self) -> Result<Vec<MotionRecordMeta>, sqlx::Error> {
        sqlx::query::<DB>(concat!(
            "SELECT ",
            record_columns!(),
            " FROM motion_records ORDER BY created_ms, id"
        ))
        .fetch_all(self.0)
        .await?
        .iter()
        .map(rows::record_meta)
        .collect()
    }

    /// A history page by the back-end's `sql`, whose parameters are $1 $2 the cursor
    /// (`created_ms`, `id`), $3 ship, $4 status, $5 limit.
    pub async fn history(
        &self,
        sql: &'static str,
        q: &HistoryQuery,
    ) -> Result<Vec<HistoryEntry>, sqlx::Error> {
        let (before_ms, before_id) = match &q.before {
            Some((ms, id)) => (Some(*ms), Some(id.as_str())),
            None => (None, None),
        };
        sqlx::query::<DB>(sql)
            .bind(before_ms)
            .bind(before_id)
            .bind(q.ship.as_deref())
            .bind(q.status.map(JobStatus::as_str))
            .bind(q.limit)
            .fetch_all(self.0)
            .await?
            .iter()
            .map(rows::history_entry)
            .collect()
    }
}
