//! The store: ships, scenarios, the job queue, results and sweeps, behind one small
//! trait (`Store`) so that a PostgreSQL back-end (`FOR UPDATE SKIP LOCKED` claims) can
//! pass the same tests; `SqliteStore` is the embedded default.

use std::path::Path;
use std::str::FromStr;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use async_trait::async_trait;
use serde::Serialize;
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use sqlx::{Row, SqlitePool as Pool};

/// Failures of the store that handlers turn into responses.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("the queue is full ({queued} jobs waiting, limit {limit})")]
    QueueFull { queued: i64, limit: i64 },
    #[error("Idempotency-Key {0:?} was used before with a different body")]
    IdempotencyMismatch(String),
    #[error("database: {0}")]
    Db(#[from] sqlx::Error),
}

/// Where a job stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JobStatus {
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
}

impl JobStatus {
    pub const ALL: [JobStatus; 5] = [
        JobStatus::Queued,
        JobStatus::Running,
        JobStatus::Done,
        JobStatus::Failed,
        JobStatus::Cancelled,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Done => "done",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }
    fn parse(s: &str) -> JobStatus {
        match s {
            "queued" => JobStatus::Queued,
            "running" => JobStatus::Running,
            "done" => JobStatus::Done,
            "failed" => JobStatus::Failed,
            _ => JobStatus::Cancelled,
        }
    }
    /// Done, failed or cancelled: nothing more will happen to the job.
    pub fn is_final(self) -> bool {
        matches!(
            self,
            JobStatus::Done | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

/// A job as the API shows it. Times are Unix milliseconds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Job {
    pub id: String,
    pub name: String,
    pub status: JobStatus,
    pub progress: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// How many times a worker has started it (more than 1 after a crash).
    pub attempts: i64,
    pub created_ms: i64,
    pub started_ms: Option<i64>,
    pub finished_ms: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep_id: Option<String>,
}

/// A scenario to store with its job.
pub struct NewScenario<'a> {
    pub id: &'a str,
    pub name: &'a str,
    pub body: &'a str,
    pub idempotency_key: Option<&'a str>,
}

/// A job a worker has claimed: its id and scenario document.
#[derive(Clone, Debug)]
pub struct Claimed {
    pub id: String,
    pub body: String,
}

/// A report split for storage: the main part, and the two big keys served on their own.
#[derive(Clone, Debug, Default)]
pub struct ReportParts {
    pub report: String,
    pub bottlenecks: Option<String>,
    pub trajectories: Option<String>,
}

/// Which part of a stored report.
#[derive(Clone, Copy, Debug)]
pub enum Part {
    Report,
    Bottlenecks,
    Trajectories,
}

/// An uploaded ship.
#[derive(Clone, Debug)]
pub struct StoredShip {
    pub id: String,
    pub name: String,
    pub body: String,
}

/// One point of a sweep with its job and, when done, its report.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    pub index: i64,
    pub job: Job,
    pub report: Option<String>,
}

/// Run durations of finished jobs, for the metrics histogram.
#[derive(Clone, Debug, Default)]
pub struct Durations {
    /// (upper bound [s], cumulative count) per bucket.
    pub buckets: Vec<(f64, i64)>,
    pub count: i64,
    pub sum_s: f64,
}

/// Histogram bucket bounds of run durations [s].
pub const DURATION_BUCKETS: [f64; 10] =
    [0.1, 0.5, 1.0, 5.0, 10.0, 30.0, 60.0, 300.0, 900.0, 3600.0];

/// The queue and store. Every method is one atomic step.
#[async_trait]
pub trait Store: Send + Sync {
    /// Store a scenario and queue its job, unless the queue holds `max_queue` jobs.
    /// With an idempotency key seen before, returns the earlier job and `false`.
    async fn submit(&self, s: NewScenario<'_>, max_queue: i64) -> Result<(Job, bool), StoreError>;
    /// Store a sweep and queue one job per point, all or nothing.
    async fn submit_sweep(
        &self,
        id: &str,
        body: &str,
        points: &[(String, String, String)],
        max_queue: i64,
    ) -> Result<(), StoreError>;
    async fn job(&self, id: &str) -> Result<Option<Job>, StoreError>;
    /// The scenario document of a job.
    async fn scenario(&self, id: &str) -> Result<Option<String>, StoreError>;
    /// Atomically take the oldest queued job and mark it running.
    async fn claim(&self) -> Result<Option<Claimed>, StoreError>;
    async fn set_progress(&self, id: &str, progress: f64) -> Result<(), StoreError>;
    /// Store the report and mark the job done, in one transaction; `false` if the job
    /// was no longer running (cancelled meanwhile), in which case nothing is written.
    async fn finish_done(&self, id: &str, report: &ReportParts) -> Result<bool, StoreError>;
    async fn finish_failed(&self, id: &str, message: &str) -> Result<(), StoreError>;
    /// Put a running job back in the queue (shutdown while it ran).
    async fn requeue(&self, id: &str) -> Result<(), StoreError>;
    /// Cancel a queued or running job; returns the job as it was before.
    async fn cancel(&self, id: &str) -> Result<Option<Job>, StoreError>;
    /// At start-up: jobs left running by a crash go back to the queue; returns how many.
    async fn recover(&self) -> Result<u64, StoreError>;
    /// One part of a job's stored report; `Some(None)` when the report lacks it.
    async fn result(&self, id: &str, part: Part) -> Result<Option<Option<String>>, StoreError>;
    async fn insert_ship(&self, ship: &StoredShip) -> Result<(), StoreError>;
    async fn ship(&self, id: &str) -> Result<Option<StoredShip>, StoreError>;
    async fn ships(&self) -> Result<Vec<(String, String)>, StoreError>;
    async fn sweep(&self, id: &str) -> Result<Option<(String, Vec<SweepPoint>)>, StoreError>;
    /// Number of jobs in each state.
    async fn counts(&self) -> Result<Vec<(JobStatus, i64)>, StoreError>;
    async fn durations(&self) -> Result<Durations, StoreError>;
    async fn ping(&self) -> Result<(), StoreError>;
}

/// The embedded SQLite store (WAL, foreign keys on).
#[derive(Clone)]
pub struct SqliteStore {
    pool: Pool,
}

pub fn now_ms() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as i64)
}

fn job_from_row(r: &sqlx::sqlite::SqliteRow) -> Job {
    Job {
        id: r.get(0),
        name: r.get(1),
        status: JobStatus::parse(r.get::<&str, _>(2)),
        progress: r.get(3),
        error: r.get(4),
        attempts: r.get(5),
        created_ms: r.get(6),
        started_ms: r.get(7),
        finished_ms: r.get(8),
        sweep_id: r.get(9),
    }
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
            .synchronous(SqliteSynchronous::Normal)
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(10));
        let pool: SqlitePool = SqlitePoolOptions::new()
            .max_connections(8)
            .connect_with(opts)
            .await?;
        sqlx::migrate!("./migrations").run(&pool).await?;
        Ok(SqliteStore { pool })
    }

    async fn queued(tx: &mut sqlx::SqliteConnection) -> Result<i64, sqlx::Error> {
        sqlx::query("SELECT COUNT(*) FROM jobs WHERE status = 'queued'")
            .fetch_one(&mut *tx)
            .await
            .map(|r| r.get(0))
    }
}

async fn job_by_id(pool: &Pool, id: &str) -> Result<Option<Job>, sqlx::Error> {
    sqlx::query(
        "SELECT j.id, s.name, j.status, j.progress, j.error, j.attempts, \
         j.created_ms, j.started_ms, j.finished_ms, s.sweep_id \
         FROM jobs j JOIN scenarios s ON s.id = j.id WHERE j.id = ?",
    )
    .bind(id)
    .fetch_optional(pool)
    .await
    .map(|r| r.as_ref().map(job_from_row))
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
                let job = job_by_id(&self.pool, &id)
                    .await?
                    .ok_or(sqlx::Error::RowNotFound)?;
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
    ) -> Result<(), StoreError> {
        let mut conn = self.pool.acquire().await?;
        sqlx::query("BEGIN IMMEDIATE").execute(&mut *conn).await?;
        let outcome = async {
            let queued = Self::queued(&mut conn).await?;
            if queued + points.len() as i64 > max_queue {
                return Err(StoreError::QueueFull {
                    queued,
                    limit: max_queue,
                });
            }
            let now = now_ms();
            sqlx::query("INSERT INTO sweeps (id, body, created_ms) VALUES (?, ?, ?)")
                .bind(id)
                .bind(body)
                .bind(now)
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
            Ok(())
        }
        .await;
        match outcome {
            Ok(()) => {
                sqlx::query("COMMIT").execute(&mut *conn).await?;
                Ok(())
            }
            Err(e) => {
                sqlx::query("ROLLBACK").execute(&mut *conn).await?;
                Err(e)
            }
        }
    }

    async fn job(&self, id: &str) -> Result<Option<Job>, StoreError> {
        Ok(job_by_id(&self.pool, id).await?)
    }

    async fn scenario(&self, id: &str) -> Result<Option<String>, StoreError> {
        Ok(sqlx::query("SELECT body FROM scenarios WHERE id = ?")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(|r| r.get(0)))
    }

    async fn claim(&self) -> Result<Option<Claimed>, StoreError> {
        // One statement: two workers can never claim the same job.
        let row = sqlx::query(
            "UPDATE jobs SET status = 'running', started_ms = ?, progress = 0, \
                 attempts = attempts + 1 \
             WHERE id = (SELECT id FROM jobs WHERE status = 'queued' ORDER BY rowid LIMIT 1) \
             RETURNING id",
        )
        .bind(now_ms())
        .fetch_optional(&self.pool)
        .await?;
        let Some(row) = row else { return Ok(None) };
        let id: String = row.get(0);
        let body = self.scenario(&id).await?.ok_or(sqlx::Error::RowNotFound)?;
        Ok(Some(Claimed { id, body }))
    }

    async fn set_progress(&self, id: &str, progress: f64) -> Result<(), StoreError> {
        sqlx::query("UPDATE jobs SET progress = ? WHERE id = ? AND status = 'running'")
            .bind(progress)
            .bind(id)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    async fn finish_done(&self, id: &str, report: &ReportParts) -> Result<bool, StoreError> {
        let mut tx = self.pool.begin().await?;
        let now = now_ms();
        let n = sqlx::query(
            "UPDATE jobs SET status = 'done', progress = 1, finished_ms = ? \
             WHERE id = ? AND status = 'running'",
        )
        .bind(now)
        .bind(id)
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
        tx.commit().await?;
        Ok(true)
    }

    async fn finish_failed(&self, id: &str, message: &str) -> Result<(), StoreError> {
        sqlx::query(
            "UPDATE jobs SET status = 'failed', error = ?, finished_ms = ? \
             WHERE id = ? AND status = 'running'",
        )
        .bind(message)
        .bind(now_ms())
        .bind(id)
        .execute(&self.pool)
        .await?;
        Ok(())
    }

    async fn requeue(&self, id: &str) -> Result<(), StoreError> {
        sqlx::query(
            "UPDATE jobs SET status = 'queued', started_ms = NULL, progress = 0 \
             WHERE id = ? AND status = 'running'",
        )
        .bind(id)
        .execute(&self.pool)
        .await?;
        Ok(())
    }

    async fn cancel(&self, id: &str) -> Result<Option<Job>, StoreError> {
        let Some(before) = job_by_id(&self.pool, id).await? else {
            return Ok(None);
        };
        sqlx::query(
            "UPDATE jobs SET status = 'cancelled', finished_ms = ? \
             WHERE id = ? AND status IN ('queued', 'running')",
        )
        .bind(now_ms())
        .bind(id)
        .execute(&self.pool)
        .await?;
        Ok(Some(before))
    }

    async fn recover(&self) -> Result<u64, StoreError> {
        Ok(sqlx::query(
            "UPDATE jobs SET status = 'queued', started_ms = NULL, progress = 0 \
             WHERE status = 'running'",
        )
        .execute(&self.pool)
        .await?
        .rows_affected())
    }

    async fn result(&self, id: &str, part: Part) -> Result<Option<Option<String>>, StoreError> {
        let sql = match part {
            Part::Report => "SELECT report FROM results WHERE job_id = ?",
            Part::Bottlenecks => "SELECT bottlenecks FROM results WHERE job_id = ?",
            Part::Trajectories => "SELECT trajectories FROM results WHERE job_id = ?",
        };
        Ok(sqlx::query(sql)
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(|r| r.get(0)))
    }

    async fn insert_ship(&self, ship: &StoredShip) -> Result<(), StoreError> {
        sqlx::query("INSERT INTO ships (id, name, body, created_ms) VALUES (?, ?, ?, ?)")
            .bind(&ship.id)
            .bind(&ship.name)
            .bind(&ship.body)
            .bind(now_ms())
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    async fn ship(&self, id: &str) -> Result<Option<StoredShip>, StoreError> {
        Ok(sqlx::query("SELECT id, name, body FROM ships WHERE id = ?")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(|r| StoredShip {
                id: r.get(0),
                name: r.get(1),
                body: r.get(2),
            }))
    }

    async fn ships(&self) -> Result<Vec<(String, String)>, StoreError> {
        Ok(
            sqlx::query("SELECT id, name FROM ships ORDER BY created_ms, id")
                .fetch_all(&self.pool)
                .await?
                .iter()
                .map(|r| (r.get(0), r.get(1)))
                .collect(),
        )
    }

    async fn sweep(&self, id: &str) -> Result<Option<(String, Vec<SweepPoint>)>, StoreError> {
        let Some(body) = sqlx::query("SELECT body FROM sweeps WHERE id = ?")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
            .map(|r| r.get::<String, _>(0))
        else {
            return Ok(None);
        };
        let rows = sqlx::query(
            "SELECT j.id, s.name, j.status, j.progress, j.error, j.attempts, \
                 j.created_ms, j.started_ms, j.finished_ms, s.sweep_id, s.sweep_index, r.report \
             FROM scenarios s JOIN jobs j ON j.id = s.id LEFT JOIN results r ON r.job_id = j.id \
             WHERE s.sweep_id = ? ORDER BY s.sweep_index",
        )
        .bind(id)
        .fetch_all(&self.pool)
        .await?;
        let points = rows
            .iter()
            .map(|r| SweepPoint {
                index: r.get(10),
                job: job_from_row(r),
                report: r.get(11),
            })
            .collect();
        Ok(Some((body, points)))
    }

    async fn counts(&self) -> Result<Vec<(JobStatus, i64)>, StoreError> {
        let rows = sqlx::query("SELECT status, COUNT(*) FROM jobs GROUP BY status")
            .fetch_all(&self.pool)
            .await?;
        Ok(JobStatus::ALL
            .iter()
            .map(|&s| {
                let n = rows
                    .iter()
                    .find(|r| r.get::<&str, _>(0) == s.as_str())
                    .map_or(0, |r| r.get(1));
                (s, n)
            })
            .collect())
    }

    async fn durations(&self) -> Result<Durations, StoreError> {
        let rows = sqlx::query(
            "SELECT (finished_ms - started_ms) / 1000.0 FROM jobs \
             WHERE status = 'done' AND started_ms IS NOT NULL AND finished_ms IS NOT NULL",
        )
        .fetch_all(&self.pool)
        .await?;
        let d: Vec<f64> = rows.iter().map(|r| r.get(0)).collect();
        Ok(Durations {
            buckets: DURATION_BUCKETS
                .iter()
                .map(|&b| (b, d.iter().filter(|&&x| x <= b).count() as i64))
                .collect(),
            count: d.len() as i64,
            sum_s: d.iter().sum(),
        })
    }

    async fn ping(&self) -> Result<(), StoreError> {
        sqlx::query("SELECT 1").execute(&self.pool).await?;
        Ok(())
    }
}
