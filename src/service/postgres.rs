//! The PostgreSQL store, for one API and many worker processes on many machines:
//! claims with `FOR UPDATE SKIP LOCKED`, lease times on the database's clock
//! (`now_ms()` in the migration), and `LISTEN/NOTIFY` (`pg_notify.rs`) to wake workers in
//! other processes when a job is queued. Migrations from `migrations/postgres/` compiled
//! in.

use std::time::Duration;

use async_trait::async_trait;
use sqlx::postgres::{PgConnection, PgPool, PgPoolOptions};
use sqlx::{Connection, Row};
use tokio::sync::watch;

use super::pg_notify::{Listener, notify};
use super::store::lease::lease_ms;
use super::store::model::{
    Attempt, Claimed, Durations, HistoryEntry, HistoryQuery, Job, JobStatus, MotionRecordMeta,
    NewPart, NewScenario, Part, ReportParts, Store, StoreError, StoredMotionRecord, StoredPart,
    StoredShip, SweepPoint, now_ms,
};
use super::store::rows;
use super::store::shared::Sql;

/// Serialises submissions (queue-length check and idempotency key) without blocking claims.
const SUBMIT_LOCK: i64 = 0x5e1_7e7a;

/// The shared PostgreSQL store.
#[derive(Clone)]
pub struct PgStore {
    pool: PgPool,
    /// Wakes this process's idle workers when any process queues a job.
    listener: Listener,
}

impl PgStore {
    /// Connect, apply the migrations and start listening for queued jobs.
    pub async fn open(url: &str) -> Result<PgStore, sqlx::Error> {
        let pool = PgPoolOptions::new()
            .max_connections(8)
            .acquire_timeout(Duration::from_secs(30))
            .connect(url)
            .await?;
        sqlx::migrate!("./migrations/postgres").run(&pool).await?;
        let listener = Listener::start(&pool).await?;
        Ok(PgStore { pool, listener })
    }

    /// The statements both back-ends share.
    fn sql(&self) -> Sql<'_, sqlx::Postgres> {
        Sql(&self.pool)
    }

    /// Queued jobs that count against the queue limit (parts do not: their sweep was
    /// admitted whole).
    async fn queued(tx: &mut PgConnection) -> Result<i64, sqlx::Error> {
        sqlx::query("SELECT COUNT(*) FROM jobs WHERE status = 'queued' AND parent_id IS NULL")
            .fetch_one(&mut *tx)
            .await
            .map(|r| r.get(0))
    }

    async fn lock_submissions(tx: &mut PgConnection) -> Result<(), sqlx::Error> {
        sqlx::query("SELECT pg_advisory_xact_lock($1)")
            .bind(SUBMIT_LOCK)
            .execute(&mut *tx)
            .await?;
        Ok(())
    }

    async fn insert_job(
        tx: &mut PgConnection,
        id: &str,
        name: &str,
        body: &str,
        key: Option<&str>,
        sweep: Option<(&str, i64)>,
        now: i64,
    ) -> Result<(), sqlx::Error> {
        sqlx::query(
            "INSERT INTO scenarios (id, name, body, idempotency_key, sweep_id, sweep_index, \
                 created_ms) VALUES ($1, $2, $3, $4, $5, $6, $7)",
        )
        .bind(id)
        .bind(name)
        .bind(body)
        .bind(key)
        .bind(sweep.map(|s| s.0))
        .bind(sweep.map(|s| s.1))
        .bind(now)
        .execute(&mut *tx)
        .await?;
        sqlx::query("INSERT INTO jobs (id, status, created_ms) VALUES ($1, 'queued', $2)")
            .bind(id)
            .bind(now)
            .execute(&mut *tx)
            .await?;
        Ok(())
    }
}

/// Lock a part's question row before the part's own row is written. Two parts ending
/// at once then take turns, and the second, reading after the first committed (READ
/// COMMITTED: each statement sees what committed before it), sees that it is the last;
/// without the lock both could count the other as still open and neither would queue
/// the join. Always question before part (cancel too), so they cannot deadlock.
async fn lock_parent(tx: &mut PgConnection, parent: &str) -> Result<(), sqlx::Error> {
    sqlx::query("SELECT 1 FROM jobs WHERE id = $1 FOR UPDATE")
        .bind(parent)
        .execute(&mut *tx)
        .await?;
    Ok(())
}

/// After a part of `parent` ended (same transaction, parent locked): record the
/// parent's progress (parts done / parts queued) and, if no part is open any more and
/// the parent is parked, queue it again (and wake the workers) so that one worker joins
/// the round.
async fn settle_parent(tx: &mut PgConnection, parent: &str) -> Result<(), sqlx::Error> {
    sqlx::query(
        "UPDATE jobs SET progress = COALESCE((SELECT \
             (COUNT(*) FILTER (WHERE status = 'done'))::DOUBLE PRECISION \
             / NULLIF(COUNT(*), 0) FROM jobs WHERE parent_id = $1), progress) \
         WHERE id = $1 AND status = 'running'",
    )
    .bind(parent)
    .execute(&mut *tx)
    .await?;
    let n = sqlx::query(
        "UPDATE jobs SET status = 'queued', started_ms = NULL, worker = NULL \
         WHERE id = $1 AND status = 'running' AND lease_until_ms IS NULL \
           AND NOT EXISTS (SELECT 1 FROM jobs WHERE parent_id = $1 \
                           AND status IN ('queued', 'running'))",
    )
    .bind(parent)
    .execute(&mut *tx)
    .await?
    .rows_affected();
    if n == 1 {
        notify(tx).await?;
    }
    Ok(())
}

/// After the attempt of `id` ended with `outcome` (same transaction, its question
/// locked if it is a part): record it, and when `id` is a part, settle its question.
async fn end_run(
    tx: &mut PgConnection,
    id: &str,
    attempt: i64,
    outcome: &str,
    parent: Option<&str>,
) -> Result<(), sqlx::Error> {
    end_attempt(tx, id, attempt, outcome).await?;
    if let Some(p) = parent {
        settle_parent(tx, p).await?;
    }
    Ok(())
}

async fn end_attempt(
    tx: &mut PgConnection,
    id: &str,
    attempt: i64,
    outcome: &str,
) -> Result<(), sqlx::Error> {
    sqlx::query(
        "UPDATE job_attempts SET outcome = $1, finished_ms = now_ms() \
         WHERE job_id = $2 AND attempt = $3",
    )
    .bind(outcome)
    .bind(id)
    .bind(attempt)
    .execute(tx)
    .await?;
    Ok(())
}

#[async_trait]
impl Store for PgStore {
    async fn submit(&self, s: NewScenario<'_>, max_queue: i64) -> Result<(Job, bool), StoreError> {
        let mut tx = self.pool.begin().await?;
        Self::lock_submissions(&mut tx).await?;
        if let Some(key) = s.idempotency_key {
            let prior = sqlx::query("SELECT id, body FROM scenarios WHERE idempotency_key = $1")
                .bind(key)
                .fetch_optional(&mut *tx)
                .await?;
            if let Some(r) = prior {
                let (id, body): (String, String) = (r.get(0), r.get(1));
                tx.rollback().await?;
                if body != s.body {
                    return Err(StoreError::IdempotencyMismatch(key.to_string()));
                }
                let job = self.sql().job(&id).await?.ok_or(sqlx::Error::RowNotFound)?;
                return Ok((job, false));
            }
        }
        let queued = Self::queued(&mut tx).await?;
        if queued >= max_queue {
            tx.rollback().await?;
            return Err(StoreError::QueueFull {
                queued,
                limit: max_queue,
            });
        }
        let now = now_ms();
        Self::insert_job(&mut tx, s.id, s.name, s.body, s.idempotency_key, None, now).await?;
        notify(&mut tx).await?;
        tx.commit().await?;
        let job = self
            .sql()
            .job(s.id)
            .await?
            .ok_or(sqlx::Error::RowNotFound)?;
        Ok((job, true))
    }

    async fn submit_sweep(
        &self,
        id: &str,
        body: &str,
        points: &[(String, String, String)],
        max_queue: i64,
        idempotency_key: Option<&str>,
    ) -> Result<(String, bool), StoreError> {
        let mut tx = self.pool.begin().await?;
        Self::lock_submissions(&mut tx).await?;
        if let Some(key) = idempotency_key {
            let prior = sqlx::query("SELECT id, body FROM sweeps WHERE idempotency_key = $1")
                .bind(key)
                .fetch_optional(&mut *tx)
                .await?;
            if let Some(r) = prior {
                tx.rollback().await?;
                let (pid, pbody): (String, String) = (r.get(0), r.get(1));
                if pbody != body {
                    return Err(StoreError::IdempotencyMismatch(key.to_string()));
                }
                return Ok((pid, false));
            }
        }
        let queued = Self::queued(&mut tx).await?;
        if queued + points.len() as i64 > max_queue {
            tx.rollback().await?;
            return Err(StoreError::QueueFull {
                queued,
                limit: max_queue,
            });
        }
        let now = now_ms();
        sqlx::query(
            "INSERT INTO sweeps (id, body, created_ms, idempotency_key) VALUES ($1, $2, $3, $4)",
        )
        .bind(id)
        .bind(body)
        .bind(now)
        .bind(idempotency_key)
        .execute(&mut *tx)
        .await?;
        for (i, (pid, name, pbody)) in points.iter().enumerate() {
            Self::insert_job(&mut tx, pid, name, pbody, None, Some((id, i as i64)), now).await?;
        }
        notify(&mut tx).await?;
        tx.commit().await?;
        Ok((id.to_string(), true))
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
            let mut tx = self.pool.begin().await?;
            // SKIP LOCKED: concurrent claimers each take a different row instead of queueing
            // behind one another; the row lock makes the claim one worker's.
            let row = sqlx::query(
                "UPDATE jobs SET status = 'running', started_ms = now_ms(), progress = 0, \
                 attempts = attempts + 1, worker = $1, lease_until_ms = now_ms() + $2 \
             WHERE id = (SELECT id FROM jobs WHERE status = 'queued' \
                 OR (status = 'running' AND lease_until_ms < now_ms()) \
                 ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED) \
             RETURNING id, attempts, started_ms",
            )
            .bind(worker)
            .bind(lease_ms(lease))
            .fetch_optional(&mut *tx)
            .await?;
            let Some(row) = row else {
                tx.rollback().await?;
                return Ok(None);
            };
            let (id, attempt, started): (String, i64, i64) = (row.get(0), row.get(1), row.get(2));
            sqlx::query(
                "INSERT INTO job_attempts (job_id, attempt, worker, started_ms) \
             VALUES ($1, $2, $3, $4)",
            )
            .bind(&id)
            .bind(attempt)
            .bind(worker)
            .bind(started)
            .execute(&mut *tx)
            .await?;
            // A job whose earlier attempts all lost their worker mid-run (the process was
            // killed or crashed: no outcome recorded) may be what kills them: after
            // `max_attempts` such losses it fails instead of running again.
            let lost: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM job_attempts WHERE job_id = $1 AND attempt < $2 AND outcome IS NULL")
            .bind(&id)
            .bind(attempt)
            .fetch_one(&mut *tx)
            .await?;
            if lost >= max_attempts {
                let msg = format!(
                    "gave up after {lost} attempts that lost their worker mid-run (killed or \
                 crashed; see the job's attempts): not run again"
                );
                sqlx::query("UPDATE jobs SET status = 'failed', error = $1, finished_ms = now_ms(), lease_until_ms = NULL \
                 WHERE id = $2 AND attempts = $3")
            .bind(&msg)
            .bind(&id)
            .bind(attempt)
            .execute(&mut *tx)
            .await?;
                let parent: Option<String> =
                    sqlx::query_scalar("SELECT parent_id FROM jobs WHERE id = $1")
                        .bind(&id)
                        .fetch_one(&mut *tx)
                        .await?;
                if let Some(p) = &parent {
                    // Part before question here, against the rule of `lock_parent`: a
                    // deadlock with a cancel of the question at this very moment is
                    // broken by PostgreSQL (one transaction fails and is retried).
                    lock_parent(&mut tx, p).await?;
                }
                end_run(&mut tx, &id, attempt, "failed", parent.as_deref()).await?;
                tx.commit().await?;
                tracing::error!(job = %id, lost, "poison job failed");
                continue;
            }
            let body: String = sqlx::query("SELECT body FROM scenarios WHERE id = $1")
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
            "UPDATE jobs SET lease_until_ms = now_ms() + $1, progress = GREATEST(progress, $2) \
             WHERE id = $3 AND attempts = $4 AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
        .bind(lease_ms(lease))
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
        if let Some(p) = &parent {
            lock_parent(&mut tx, p).await?;
        }
        let now = now_ms();
        // The row lock this takes makes a concurrent second writer wait, then find the
        // status changed and write nothing.
        let n = sqlx::query(
            "UPDATE jobs SET status = 'done', progress = 1, finished_ms = now_ms(), \
                 lease_until_ms = NULL \
             WHERE id = $1 AND attempts = $2 AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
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
             VALUES ($1, $2, $3, $4, $5)",
        )
        .bind(id)
        .bind(&report.report)
        .bind(&report.bottlenecks)
        .bind(&report.trajectories)
        .bind(now)
        .execute(&mut *tx)
        .await?;
        end_run(&mut tx, id, attempt, "done", parent.as_deref()).await?;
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
        if let Some(p) = &parent {
            lock_parent(&mut tx, p).await?;
        }
        let n = sqlx::query(
            "UPDATE jobs SET status = 'failed', error = $1, finished_ms = now_ms(), \
                 lease_until_ms = NULL \
             WHERE id = $2 AND attempts = $3 AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
        .bind(message)
        .bind(id)
        .bind(attempt)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if n == 1 {
            end_run(&mut tx, id, attempt, "failed", parent.as_deref()).await?;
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
        // Park first: the row lock and the attempt check make this one attempt's.
        let n = sqlx::query(
            "UPDATE jobs SET lease_until_ms = NULL, worker = NULL \
             WHERE id = $1 AND attempts = $2 AND status = 'running' \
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
        let now = now_ms();
        for part in parts {
            sqlx::query(
                "INSERT INTO scenarios (id, name, body, created_ms) VALUES ($1, $2, $3, $4)",
            )
            .bind(&part.id)
            .bind(&part.name)
            .bind(&part.body)
            .bind(now)
            .execute(&mut *tx)
            .await?;
            sqlx::query(
                "INSERT INTO jobs (id, status, created_ms, parent_id) \
                 VALUES ($1, 'queued', $2, $3)",
            )
            .bind(&part.id)
            .bind(now)
            .bind(parent)
            .execute(&mut *tx)
            .await?;
        }
        end_attempt(&mut tx, parent, attempt, "parts").await?;
        // Records the progress; queues the parent again only if `parts` was empty.
        settle_parent(&mut tx, parent).await?;
        notify(&mut tx).await?;
        tx.commit().await?;
        Ok(true)
    }

    async fn parts(&self, parent: &str) -> Result<Vec<StoredPart>, StoreError> {
        Ok(sqlx::query(
            "SELECT j.id, j.status, j.error, s.body, r.report FROM jobs j \
             JOIN scenarios s ON s.id = j.id LEFT JOIN results r ON r.job_id = j.id \
             WHERE j.parent_id = $1 ORDER BY j.seq",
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
             WHERE id = $1 AND attempts = $2 AND status = 'running' \
               AND lease_until_ms IS NOT NULL",
        )
        .bind(id)
        .bind(attempt)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if n == 1 {
            end_attempt(&mut tx, id, attempt, "requeued").await?;
            notify(&mut tx).await?;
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
        if let Some(p) = &parent {
            lock_parent(&mut tx, p).await?;
        }
        // The job first (its row lock orders this against its parts' ends), then its
        // parts: a part can never be claimed after its question was cancelled. The rows
        // are locked before they change, and the attempts that were running end as
        // cancelled after (jobs before attempts, as a worker's finish takes them).
        let mut running: Vec<(String, i64)> = Vec::new();
        for (lock, cancel) in [
            (
                "SELECT id, attempts FROM jobs WHERE id = $1 AND status = 'running' FOR UPDATE",
                "UPDATE jobs SET status = 'cancelled', finished_ms = now_ms(), \
                 lease_until_ms = NULL WHERE id = $1 AND status IN ('queued', 'running')",
            ),
            (
                "SELECT id, attempts FROM jobs WHERE parent_id = $1 AND status = 'running' \
                 ORDER BY id FOR UPDATE",
                "UPDATE jobs SET status = 'cancelled', finished_ms = now_ms(), \
                 lease_until_ms = NULL WHERE parent_id = $1 AND status IN ('queued', 'running')",
            ),
        ] {
            running.extend(
                sqlx::query_as::<_, (String, i64)>(lock)
                    .bind(id)
                    .fetch_all(&mut *tx)
                    .await?,
            );
            sqlx::query(cancel).bind(id).execute(&mut *tx).await?;
        }
        for (job, attempt) in &running {
            sqlx::query(
                "UPDATE job_attempts SET outcome = 'cancelled', finished_ms = now_ms() \
                 WHERE job_id = $1 AND attempt = $2 AND outcome IS NULL",
            )
            .bind(job)
            .bind(attempt)
            .execute(&mut *tx)
            .await?;
        }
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
             WHERE status = 'running' AND lease_until_ms < now_ms()",
        )
        .execute(&self.pool)
        .await?
        .rows_affected())
    }

    async fn attempts(&self, id: &str) -> Result<Vec<Attempt>, StoreError> {
        Ok(self.sql().attempts(id).await?)
    }

    fn queue_signal(&self) -> Option<watch::Receiver<u64>> {
        Some(self.listener.subscribe())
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
        let mut conn = self.pool.acquire().await?;
        conn.ping().await?;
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

/// The history page (`Store::history`), as `sqlite.rs` has it: stand-alone scenarios
/// and sweeps (their jobs aggregated), each branch ordered and limited on its own, then
/// merged. `shipevac_jsonb`, `shipevac_num`, `shipevac_str` (migration `…_history`) read
/// a document that is not JSON, or a value of another type, as NULL instead of failing
/// the page. Parameters: $1 $2 the cursor (`created_ms`, `id`), $3 ship, $4 status,
/// $5 limit.
const HISTORY_SQL: &str = include_str!("postgres_history.sql");
