//! The embedded SQLite store: WAL journal, foreign keys on, migrations from
//! `migrations/sqlite/` compiled in.

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use async_trait::async_trait;
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use sqlx::{Row, SqlitePool as Pool};

use super::store::lease::lease_until;
use super::store::model::{
    Attempt, Claimed, Durations, HistoryEntry, HistoryQuery, Job, JobStatus, MotionRecordMeta,
    NewPart, NewScenario, Part, ReportParts, Store, StoreError, StoredMotionRecord, StoredPart,
    StoredShip, SweepPoint, now_ms,
};
use super::store::rows;
use super::store::shared::Sql;

/// The embedded SQLite store (WAL, foreign keys on).
#[derive(Clone)]
pub struct SqliteStore {
    pool: Pool,
}

impl SqliteStore {
    /// Open (creating if needed) the database file and apply the migrations.
    pub async fn open(path: &Path) -> Result<SqliteStore, sqlx::Error> {
        let opts = SqliteConnectOptions::from_str("sqlite:")?
            .filename(path)
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            // WAL + NORMAL is durable against process crashes (SIGKILL); only a power
            // loss may drop the last transactions.
            .synchronous(SqliteSynchronous::Normal);
        Self::connect(opts, SqlitePoolOptions::new()).await
    }

    /// A private database in memory (tests, demos): gone when the store is dropped.
    pub async fn open_in_memory() -> Result<SqliteStore, sqlx::Error> {
        let opts = SqliteConnectOptions::from_str("sqlite::memory:")?;
        // The database lives as long as one connection to it: keep one open for good.
        let pool = SqlitePoolOptions::new()
            .min_connections(1)
            .idle_timeout(None)
            .max_lifetime(None);
        Self::connect(opts, pool).await
    }

    async fn connect(
        opts: SqliteConnectOptions,
        pool: SqlitePoolOptions,
    ) -> Result<SqliteStore, sqlx::Error> {
        let opts = opts
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(10));
        let pool: SqlitePool = pool.max_connections(8).connect_with(opts).await?;
        sqlx::migrate!("./migrations/sqlite").run(&pool).await?;
        Ok(SqliteStore { pool })
    }

    /// The statements both back-ends share.
    fn sql(&self) -> Sql<'_, sqlx::Sqlite> {
        Sql(&self.pool)
    }

    /// Queued jobs that count against the queue limit (parts do not: their sweep was
    /// admitted whole).
    async fn queued(tx: &mut sqlx::SqliteConnection) -> Result<i64, sqlx::Error> {
        sqlx::query("SELECT COUNT(*) FROM jobs WHERE status = 'queued' AND parent_id IS NULL")
            .fetch_one(&mut *tx)
            .await
            .map(|r| r.get(0))
    }
}

async fn end_attempt(
    tx: &mut sqlx::SqliteConnection,
    id: &str,
    attempt: i64,
    outcome: &str,
    now: i64,
) -> Result<(), sqlx::Error> {
    sqlx::query(
        "UPDATE job_attempts SET outcome = ?, finished_ms = ? WHERE job_id = ? AND attempt = ?",
    )
    .bind(outcome)
    .bind(now)
    .bind(id)
    .bind(attempt)
    .execute(tx)
    .await?;
    Ok(())
}

/// After a part of `parent` ended (in the same transaction): record the parent's
/// progress (parts done / parts queued) and, if no part is open any more and the parent
/// is parked, queue it again so that one worker joins the round. SQLite runs one writer
/// at a time, so two parts ending together cannot both miss being the last.
async fn settle_parent(tx: &mut sqlx::SqliteConnection, parent: &str) -> Result<(), sqlx::Error> {
    sqlx::query(
        "UPDATE jobs SET progress = COALESCE((SELECT CAST(SUM(status = 'done') AS REAL) \
             / NULLIF(COUNT(*), 0) FROM jobs WHERE parent_id = ?1), progress) \
         WHERE id = ?1 AND status = 'running'",
    )
    .bind(parent)
    .execute(&mut *tx)
    .await?;
    sqlx::query(
        "UPDATE jobs SET status = 'queued', started_ms = NULL, worker = NULL \
         WHERE id = ?1 AND status = 'running' AND lease_until_ms IS NULL \
           AND NOT EXISTS (SELECT 1 FROM jobs WHERE parent_id = ?1 \
                           AND status IN ('queued', 'running'))",
    )
    .bind(parent)
    .execute(&mut *tx)
    .await?;
    Ok(())
}

/// After the attempt of `id` ended with `outcome` (same transaction): record it, and
/// when `id` is a part, settle its question.
async fn end_run(
    tx: &mut sqlx::SqliteConnection,
    id: &str,
    attempt: i64,
    outcome: &str,
    now: i64,
    parent: Option<&str>,
) -> Result<(), sqlx::Error> {
    end_attempt(tx, id, attempt, outcome, now).await?;
    if let Some(p) = parent {
        settle_parent(tx, p).await?;
    }
    Ok(())
}

#[async_trait]
impl Store for SqliteStore {
    async fn submit(&self, s: NewScenario<'_>, max_queue: i64) -> Result<(Job, bool), StoreError> {
        // BEGIN IMMEDIATE: take the write lock first so the queue-length check and the
        // insert cannot interleave with another submission.
        let mut conn = self.pool.acquire().await?;
        sqlx::query("BEGIN IMMEDIATE").execute(&mut *conn).await?;
        let outcome = async {
            if let Some(key) = s.idempotency_key {
                let prior = sqlx::query("SELECT id, body FROM scenarios WHERE idempotency_key = ?")
                    .bind(key)
                    .fetch_optional(&mut *conn)
                    .await?;
                if let Some(r) = prior {
                    let (id, body): (String, String) = (r.get(0), r.get(1));
                    if body != s.body {
                        return Err(StoreError::IdempotencyMismatch(key.to_string()));
                    }
                    return Ok((id, false));
                }
            }
            let queued = Self::queued(&mut conn).await?;
            if queued >= max_queue {
                return Err(StoreError::QueueFull {
                    queued,
                    limit: max_queue,
                });
            }
            let now = now_ms();
            sqlx::query(
                "INSERT INTO scenarios (id, name, body, idempotency_key, created_ms) \
                 VALUES (?, ?, ?, ?, ?)",
            )
            .bind(s.id)
            .bind(s.name)
            .bind(s.body)
            .bind(s.idempotency_key)
            .bind(now)
            .execute(&mut *conn)
            .await?;
            sqlx::query("INSERT INTO jobs (id, status, created_ms) VALUES (?, 'queued', ?)")
                .bind(s.id)
                .bind(now)
                .execute(&mut *conn)
                .await?;
            Ok((s.id.to_string(), true))
        }
        .await;
        match outcome {
            Ok((id, created)) => {
                sqlx::query("COMMIT").execute(&mut *conn).await?;
                // Give the connection back before taking another: holding one while
                // waiting for a second can exhaust the pool under concurrent submissions.
                drop(conn);
                let job = self.sql().job(&id).await?.ok_or(sqlx::Error::RowNotFound)?;
                Ok((job, created))
            }
            Err(e) => {
                sqlx::query("ROLLBACK").execute(&mut *conn).await?;
                Err(e)
            }
        }
    }

    async fn submit_sweep(
        &self,
        id: &str,
        body: &str,
        points: &[(String, String, String)],
        max_queue: i64,
        idempotency_key: Option<&str>,
    ) -> Result<(String, bool), StoreError> {
        let mut conn = self.pool.acquire().await?;
        sqlx::query("BEGIN IMMEDIATE").execute(&mut *conn).await?;
        let outcome = async {
            if let Some(key) = idempotency_key {
                let prior = sqlx::query("SELECT id, body FROM sweeps WHERE idempotency_key = ?")
                    .bind(key)
                    .fetch_optional(&mut *conn)
                    .await?;
                if let Some(r) = prior {
                    let (pid, pbody): (String, String) = (r.get(0), r.get(1));
                    if pbody != body {
                        return Err(StoreError::IdempotencyMismatch(key.to_string()));
                    }
                    return Ok((pid, false));
                }
            }
            let queued = Self::queued(&mut conn).await?;
            if queued + points.len() as i64 > max_queue {
                return Err(StoreError::QueueFull {
                    queued,
                    limit: max_queue,
                });
            }
            let now = now_ms();
            sqlx::query(
                "INSERT INTO sweeps (id, body, created_ms, idempotency_key) VALUES (?, ?, ?, ?)",
            )
            .bind(id)
            .bind(body)
            .bind(now)
            .bind(idempotency_key)
            .execute(&mut *conn)
            .await?;
            for (i, (pid, name, pbody)) in points.iter().enumerate() {
                sqlx::query(
                    "INSERT INTO scenarios (id, name, body, sweep_id, sweep_index, created_ms) \
                     VALUES (?, ?, ?, ?, ?, ?)",
                )
                .bind(pid)
                .bind(name)
                .bind(pbody)
                .bind(id)
                .bind(i as i64)
                .bind(now)
                .execute(&mut *conn)
                .await?;
                sqlx::query("INSERT INTO jobs (id, status, created_ms) VALUES (?, 'queued', ?)")
                    .bind(pid)
                    .bind(now)
                    .execute(&mut *conn)
                    .await?;
            }
            Ok((id.to_string(), true))
        }
        .await;
        match outcome {
            Ok(r) => {
                sqlx::query("COMMIT").execute(&mut *conn).await?;
                Ok(r)
            }
            Err(e) => {
                sqlx::query("ROLLBACK").execute(&mut *conn).await?;
                Err(e)
            }
        }
    }

    async fn job(&self, id: &str) -> Result<Option<Job>, StoreError> {
        Ok(self.sql().job(id).await?)
    }

    async fn part_jobs(&self, parent: &str) -> Result<Vec<Job>, StoreError> {
        Ok(self.sql().part_jobs(parent).await?)
    }

    async fn scenario(&self, id: &str) -> Result<Option<String>, StoreError> {
        Ok(self.sql().scenario(id).await?)
    }

    async fn claim_limited(
        &self,
        worker: &str,
        lease: Duration,
        max_attempts: i64,
    ) -> Result<Option<Claimed>, StoreError> {
        loop {
            let now = now_ms();
            let mut tx = self.pool.begin().await?;
            // One statement: two workers can never claim the same attempt. A running job
            // whose lease ran out lost its worker and is taken like a queued one.
            let row = sqlx::query(
                "UPDATE jobs SET status = 'running', started_ms = ?1, progress = 0, \
                 attempts = attempts + 1, worker = ?2, lease_until_ms = ?3 \
             WHERE id = (SELECT id FROM jobs WHERE status = 'queued' \
                 OR (status = 'running' AND lease_until_ms < ?1) ORDER BY rowid LIMIT 1) \
             RETURNING id, attempts",
            )
            .bind(now)
            .bind(worker)
            .bind(lease_until(now, lease))
            .fetch_optional(&mut *tx)
            .await?;
            let Some(row) = row else {
                tx.rollback().await?;
                return Ok(None);
            };
            let (id, attempt): (String, i64) = (row.get(0), row.get(1));
            sqlx::query(
            "INSERT INTO job_attempts (job_id, attempt, worker, started_ms) VALUES (?, ?, ?, ?)",
        )
        .bind(&id)
        .bind(attempt)
        .bind(worker)
        .bind(now)
        .execute(&mut *tx)
        .await?;
            // A job whose earlier attempts all lost their worker mid-run (the process was
            // killed or crashed: no outcome recorded) may be what kills them: after
            // `max_attempts` such losses it fails instead of running again.
            let lost: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM job_attempts WHERE job_id = ? AND attempt < ? AND outcome IS NULL")
            .bind(&id)
            .bind(attempt)
            .fetch_one(&mut *tx)
            .await?;
            if lost >= max_attempts {
                let msg = format!(
                    "gave up after {lost} attempts that lost their worker mid-run (killed or \
                 crashed; see the job's attempts): not run again"
                );
                sqlx::query("UPDATE jobs SET status = 'failed', error = ?, finished_ms = ?, lease_until_ms = NULL \
                 WHERE id = ? AND attempts = ?")
            .bind(&msg)
            .bind(now)
            .bind(&id)
            .bind(attempt)
            .execute(&mut *tx)
            .await?;
                let parent: Option<String> =
                    sqlx::query_scalar("SELECT parent_id FROM jobs WHERE id = ?")
                        .bind(&id)
                        .fetch_one(&mut *tx)
                        .await?;
                end_run(&mut tx, &id, attempt, "failed", now, parent.as_deref()).await?;
                tx.commit().await?;
                tracing::error!(job = %id, lost, "poison job failed");
                continue;
            }
            let body: String = sqlx::query("SELECT body FROM scenarios WHERE id = ?")
                .bind(&id)
                .fetch_one(&mut *tx)
                .await?
                .get(0);
            tx.commit().await?;
            return Ok(Some(Claimed { id, body, attempt }));
        }
    }

    async fn heartbeat(
        &self,
        id: &str,
        attempt: i64,
        progress: f64,
        lease: Duration,
    ) -> Result<bool, StoreError> {
        let n = sqlx::query(
            "UPDATE jobs SET lease_until_ms = ?, progress = MAX(progress, ?) \
             WHERE id = ? AND attempts = ? AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
        .bind(lease_until(now_ms(), lease))
        .bind(progress)
        .bind(id)
        .bind(attempt)
        .execute(&self.pool)
        .await?
        .rows_affected();
        Ok(n == 1)
    }

    async fn finish_done(
        &self,
        id: &str,
        attempt: i64,
        report: &ReportParts,
    ) -> Result<bool, StoreError> {
        let parent = self.sql().parent_of(id).await?;
        let mut tx = self.pool.begin().await?;
        let now = now_ms();
        let n = sqlx::query(
            "UPDATE jobs SET status = 'done', progress = 1, finished_ms = ?, lease_until_ms = NULL \
             WHERE id = ? AND attempts = ? AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
        .bind(now)
        .bind(id)
        .bind(attempt)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if n == 0 {
            tx.rollback().await?;
            return Ok(false);
        }
        sqlx::query(
            "INSERT INTO results (job_id, report, bottlenecks, trajectories, created_ms) \
             VALUES (?, ?, ?, ?, ?)",
        )
        .bind(id)
        .bind(&report.report)
        .bind(&report.bottlenecks)
        .bind(&report.trajectories)
        .bind(now)
        .execute(&mut *tx)
        .await?;
        end_run(&mut tx, id, attempt, "done", now, parent.as_deref()).await?;
        tx.commit().await?;
        Ok(true)
    }

    async fn finish_failed(
        &self,
        id: &str,
        attempt: i64,
        message: &str,
    ) -> Result<bool, StoreError> {
        let parent = self.sql().parent_of(id).await?;
        let mut tx = self.pool.begin().await?;
        let now = now_ms();
        let n = sqlx::query(
            "UPDATE jobs SET status = 'failed', error = ?, finished_ms = ?, lease_until_ms = NULL \
             WHERE id = ? AND attempts = ? AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
        .bind(message)
        .bind(now)
        .bind(id)
        .bind(attempt)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if n == 1 {
            end_run(&mut tx, id, attempt, "failed", now, parent.as_deref()).await?;
        }
        tx.commit().await?;
        Ok(n == 1)
    }

    async fn enqueue_parts(
        &self,
        parent: &str,
        attempt: i64,
        parts: &[NewPart],
    ) -> Result<bool, StoreError> {
        let mut tx = self.pool.begin().await?;
        let now = now_ms();
        // Park first (this takes the write lock): only the attempt holding the job may.
        let n = sqlx::query(
            "UPDATE jobs SET lease_until_ms = NULL, worker = NULL \
             WHERE id = ? AND attempts = ? AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
        .bind(parent)
        .bind(attempt)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if n == 0 {
            tx.rollback().await?;
            return Ok(false);
        }
        for part in parts {
            sqlx::query("INSERT INTO scenarios (id, name, body, created_ms) VALUES (?, ?, ?, ?)")
                .bind(&part.id)
                .bind(&part.name)
                .bind(&part.body)
                .bind(now)
                .execute(&mut *tx)
                .await?;
            sqlx::query(
                "INSERT INTO jobs (id, status, created_ms, parent_id) VALUES (?, 'queued', ?, ?)",
            )
            .bind(&part.id)
            .bind(now)
            .bind(parent)
            .execute(&mut *tx)
            .await?;
        }
        end_attempt(&mut tx, parent, attempt, "parts", now).await?;
        // Records the progress; queues the parent again only if `parts` was empty.
        settle_parent(&mut tx, parent).await?;
        tx.commit().await?;
        Ok(true)
    }

    async fn parts(&self, parent: &str) -> Result<Vec<StoredPart>, StoreError> {
        Ok(sqlx::query(
            "SELECT j.id, j.status, j.error, s.body, r.report FROM jobs j \
             JOIN scenarios s ON s.id = j.id LEFT JOIN results r ON r.job_id = j.id \
             WHERE j.parent_id = ? ORDER BY j.rowid",
        )
        .bind(parent)
        .fetch_all(&self.pool)
        .await?
        .iter()
        .map(rows::stored_part)
        .collect::<Result<_, _>>()?)
    }

    async fn requeue(&self, id: &str, attempt: i64) -> Result<(), StoreError> {
        let mut tx = self.pool.begin().await?;
        let n = sqlx::query(
            "UPDATE jobs SET status = 'queued', started_ms = NULL, progress = 0, \
                 lease_until_ms = NULL, worker = NULL \
             WHERE id = ? AND attempts = ? AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
        .bind(id)
        .bind(attempt)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if n == 1 {
            end_attempt(&mut tx, id, attempt, "requeued", now_ms()).await?;
        }
        tx.commit().await?;
        Ok(())
    }

    async fn cancel(&self, id: &str) -> Result<Option<Job>, StoreError> {
        let Some(before) = self.sql().job(id).await? else {
            return Ok(None);
        };
        let parent = self.sql().parent_of(id).await?;
        let mut tx = self.pool.begin().await?;
        // The attempts that were running end as cancelled (not as a lost worker's).
        sqlx::query(
            "UPDATE job_attempts SET outcome = 'cancelled', finished_ms = ?1 \
             WHERE outcome IS NULL AND (job_id, attempt) IN \
               (SELECT id, attempts FROM jobs \
                WHERE (id = ?2 OR parent_id = ?2) AND status = 'running')",
        )
        .bind(now_ms())
        .bind(id)
        .execute(&mut *tx)
        .await?;
        // The job and its parts (a sweep question's), in one transaction: a part can
        // never be claimed after its question was cancelled.
        sqlx::query(
            "UPDATE jobs SET status = 'cancelled', finished_ms = ?1, lease_until_ms = NULL \
             WHERE (id = ?2 OR parent_id = ?2) AND status IN ('queued', 'running')",
        )
        .bind(now_ms())
        .bind(id)
        .execute(&mut *tx)
        .await?;
        if let Some(p) = &parent {
            settle_parent(&mut tx, p).await?;
        }
        tx.commit().await?;
        Ok(Some(before))
    }

    async fn recover(&self) -> Result<u64, StoreError> {
        Ok(sqlx::query(
            "UPDATE jobs SET status = 'queued', started_ms = NULL, progress = 0, \
                 lease_until_ms = NULL, worker = NULL \
             WHERE status = 'running' AND lease_until_ms < ?",
        )
        .bind(now_ms())
        .execute(&self.pool)
        .await?
        .rows_affected())
    }

    async fn attempts(&self, id: &str) -> Result<Vec<Attempt>, StoreError> {
        Ok(self.sql().attempts(id).await?)
    }

    async fn result(&self, id: &str, part: Part) -> Result<Option<Option<String>>, StoreError> {
        Ok(self.sql().result(id, part).await?)
    }

    async fn insert_ship(&self, ship: &StoredShip) -> Result<(), StoreError> {
        Ok(self.sql().insert_ship(ship).await?)
    }

    async fn ship(&self, id: &str) -> Result<Option<StoredShip>, StoreError> {
        Ok(self.sql().ship(id).await?)
    }

    async fn ships(&self) -> Result<Vec<(String, String)>, StoreError> {
        Ok(self.sql().ships().await?)
    }

    async fn sweep(&self, id: &str) -> Result<Option<(String, Vec<SweepPoint>)>, StoreError> {
        Ok(self.sql().sweep(id).await?)
    }

    async fn counts(&self) -> Result<Vec<(JobStatus, i64)>, StoreError> {
        Ok(self.sql().counts().await?)
    }

    async fn durations(&self) -> Result<Durations, StoreError> {
        Ok(self.sql().durations().await?)
    }

    async fn ping(&self) -> Result<(), StoreError> {
        sqlx::query("SELECT 1").execute(&self.pool).await?;
        Ok(())
    }

    async fn insert_motion_record(&self, r: &StoredMotionRecord) -> Result<bool, StoreError> {
        Ok(self.sql().insert_motion_record(r).await?)
    }

    async fn motion_record(&self, id: &str) -> Result<Option<StoredMotionRecord>, StoreError> {
        Ok(self.sql().motion_record(id).await?)
    }

    async fn motion_record_meta(&self, id: &str) -> Result<Option<MotionRecordMeta>, StoreError> {
        Ok(self.sql().motion_record_meta(id).await?)
    }

    async fn motion_records(&self) -> Result<Vec<MotionRecordMeta>, StoreError> {
        Ok(self.sql().motion_records().await?)
    }

    async fn history(&self, q: &HistoryQuery) -> Result<Vec<HistoryEntry>, StoreError> {
        Ok(self.sql().history(HISTORY_SQL, q).await?)
    }
}

/// The history page (`Store::history`): stand-alone scenarios and sweeps (their jobs
/// aggregated), each branch limited and ordered on its own (indexes
/// `scenarios_history`, `sweeps_history`), then merged. Parameters: ?1 ?2 the cursor
/// (`created_ms`, `id`), ?3 ship, ?4 status, ?5 limit. Stored documents that are not
/// JSON read as `{}` rather than failing the page.
const HISTORY_SQL: &str = include_str!("sqlite_history.sql");

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn an_unknown_status_in_a_row_fails_the_read() {
        let dir = tempfile::tempdir().unwrap();
        let store = SqliteStore::open(&dir.path().join("t.db")).await.unwrap();
        store
            .submit(
                NewScenario {
                    id: "j1",
                    name: "n",
                    body: "{}",
                    idempotency_key: None,
                },
                10,
            )
            .await
            .unwrap();
        // The schema's CHECK refuses it: written as a newer version, or by hand, might.
        let mut conn = store.pool.acquire().await.unwrap();
        for sql in [
            "PRAGMA ignore_check_constraints = ON",
            "UPDATE jobs SET status = 'paused' WHERE id = 'j1'",
            "PRAGMA ignore_check_constraints = OFF",
        ] {
            sqlx::query(sql).execute(&mut *conn).await.unwrap();
        }
        drop(conn);
        let e = store.job("j1").await.unwrap_err().to_string();
        assert!(e.contains("\"paused\""), "{e}");
    }
}
