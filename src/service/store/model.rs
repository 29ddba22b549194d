//! What the store holds and says (jobs, attempts, parts, ships, sweeps, motion records,
//! the history) and the `Store` trait every back-end implements. Imports no back-end:
//! `sqlite.rs` and `postgres.rs` depend on this file, and `store::open` (in `mod.rs`)
//! on them.

use std::time::{Duration, SystemTime, UNIX_EPOCH};

use async_trait::async_trait;
use serde::Serialize;

/// Attempts lost with their worker (the process died mid-job: SIGKILL, OOM, power) after
/// which a job is failed rather than claimed again, so a job that crashes every process
/// that runs it does not crash-loop the service (attempts ended by a graceful shutdown
/// do not count).
pub const DEFAULT_MAX_ATTEMPTS: i64 = 3;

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
    /// The status a back-end stored with `as_str`; any other text is an error (a row
    /// written by a newer version, or by hand), never a status guessed.
    pub fn parse(s: &str) -> Result<JobStatus, UnknownStatus> {
        JobStatus::ALL
            .into_iter()
            .find(|j| j.as_str() == s)
            .ok_or_else(|| UnknownStatus(s.to_string()))
    }
    /// Done, failed or cancelled: nothing more will happen to the job.
    pub fn is_final(self) -> bool {
        matches!(
            self,
            JobStatus::Done | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

/// A stored status that is none of `JobStatus::ALL`.
#[derive(Debug, thiserror::Error)]
#[error("unknown job status {0:?} in the store")]
pub struct UnknownStatus(pub String);

/// A status column reads as a `JobStatus` in either back-end (`row.try_get`), failing
/// the query on unknown text.
impl<DB: sqlx::Database> sqlx::Type<DB> for JobStatus
where
    str: sqlx::Type<DB>,
{
    fn type_info() -> DB::TypeInfo {
        <str as sqlx::Type<DB>>::type_info()
    }
    fn compatible(ty: &DB::TypeInfo) -> bool {
        <str as sqlx::Type<DB>>::compatible(ty)
    }
}

impl<'r, DB: sqlx::Database> sqlx::Decode<'r, DB> for JobStatus
where
    &'r str: sqlx::Decode<'r, DB>,
{
    fn decode(value: DB::ValueRef<'r>) -> Result<JobStatus, sqlx::error::BoxDynError> {
        Ok(JobStatus::parse(<&str as sqlx::Decode<DB>>::decode(
            value,
        )?)?)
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

/// A job a worker has claimed: its id, scenario document and attempt number (1 for the
/// first claim), which every later write of this run must quote.
#[derive(Clone, Debug)]
pub struct Claimed {
    pub id: String,
    pub body: String,
    pub attempt: i64,
}

/// One claim of a job: who ran it and how it ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Attempt {
    pub attempt: i64,
    pub worker: String,
    pub started_ms: i64,
    pub finished_ms: Option<i64>,
    /// `done`, `failed`, `requeued`, `cancelled`, `parts`; `None` while running or when
    /// the worker was lost.
    pub outcome: Option<String>,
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

/// One point of a sweep (a sea state's question) with its job and, when done, its
/// report; and its parts so far.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    pub index: i64,
    pub job: Job,
    pub report: Option<String>,
    /// Part jobs queued so far (auto replications add rounds) and those done.
    pub parts_known: i64,
    pub parts_done: i64,
}

/// A part job to queue under its question's job.
#[derive(Clone, Debug, PartialEq)]
pub struct NewPart {
    pub id: String,
    pub name: String,
    pub body: String,
}

/// A part job as stored: its state and, when done, its result.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredPart {
    pub id: String,
    pub status: JobStatus,
    pub error: Option<String>,
    pub body: String,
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
    /// Store a sweep and queue one job per point, all or nothing. With an idempotency key
    /// seen before (and the same body), nothing is queued: returns the earlier sweep's id
    /// and `false`.
    async fn submit_sweep(
        &self,
        id: &str,
        body: &str,
        points: &[(String, String, String)],
        max_queue: i64,
        idempotency_key: Option<&str>,
    ) -> Result<(String, bool), StoreError>;
    async fn job(&self, id: &str) -> Result<Option<Job>, StoreError>;
    /// The scenario document of a job.
    async fn scenario(&self, id: &str) -> Result<Option<String>, StoreError>;
    /// Atomically take the oldest queued job (or running job whose lease ran out), mark it
    /// running under a new attempt held by `worker` for `lease`; with the default limit of
    /// lost attempts (`DEFAULT_MAX_ATTEMPTS`).
    async fn claim(&self, worker: &str, lease: Duration) -> Result<Option<Claimed>, StoreError> {
        self.claim_limited(worker, lease, DEFAULT_MAX_ATTEMPTS)
            .await
    }
    /// `claim`, failing instead of claiming a job that already lost its worker
    /// `max_attempts` times (a poison job: it crashed every process that ran it); such a
    /// job ends `failed` with the reason and the next one is claimed.
    async fn claim_limited(
        &self,
        worker: &str,
        lease: Duration,
        max_attempts: i64,
    ) -> Result<Option<Claimed>, StoreError>;
    /// Renew the lease of a running attempt for `lease` and record its progress; `false`
    /// when the attempt no longer holds the job (cancelled, or lease lost and reclaimed):
    /// the worker should stop.
    async fn heartbeat(
        &self,
        id: &str,
        attempt: i64,
        progress: f64,
        lease: Duration,
    ) -> Result<bool, StoreError>;
    /// Store the report and mark the job done, in one transaction; `false` if the job
    /// was no longer running under `attempt` (cancelled, or reclaimed after a lost
    /// lease), in which case nothing is written.
    async fn finish_done(
        &self,
        id: &str,
        attempt: i64,
        report: &ReportParts,
    ) -> Result<bool, StoreError>;
    /// Mark the attempt failed; `false` if it no longer held the job.
    async fn finish_failed(
        &self,
        id: &str,
        attempt: i64,
        message: &str,
    ) -> Result<bool, StoreError>;
    /// Queue `parts` under the job `parent` and park it (running, no lease) until the
    /// last of them ends, which queues it again; all in one transaction, ending the
    /// attempt as `parts`. `false` (nothing written) when `attempt` no longer holds the
    /// job. Parts do not count against the queue limit: their sweep was admitted whole.
    async fn enqueue_parts(
        &self,
        parent: &str,
        attempt: i64,
        parts: &[NewPart],
    ) -> Result<bool, StoreError>;
    /// Every part ever queued under `parent`, in the order queued.
    async fn parts(&self, parent: &str) -> Result<Vec<StoredPart>, StoreError>;
    /// The part jobs of `parent` as jobs (their state and progress, no results), by id.
    async fn part_jobs(&self, parent: &str) -> Result<Vec<Job>, StoreError>;
    /// Put a running attempt back in the queue (shutdown while it ran).
    async fn requeue(&self, id: &str, attempt: i64) -> Result<(), StoreError>;
    /// Cancel a queued or running job and its parts; returns the job as it was before.
    async fn cancel(&self, id: &str) -> Result<Option<Job>, StoreError>;
    /// Jobs whose worker died (lease ran out) go back to the queue; returns how many.
    /// `claim` takes such jobs anyway; this makes them show as queued sooner.
    async fn recover(&self) -> Result<u64, StoreError>;
    /// Every attempt of a job, first first.
    async fn attempts(&self, id: &str) -> Result<Vec<Attempt>, StoreError>;
    /// A counter raised whenever another process may have queued a job (PostgreSQL
    /// `LISTEN`); `None` for back-ends that cannot tell, whose workers poll. A watch, not
    /// an event: a rise while the worker was busy is still seen when it next waits.
    fn queue_signal(&self) -> Option<tokio::sync::watch::Receiver<u64>> {
        None
    }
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
    /// Store an uploaded motion record; `false` (nothing written) when its id is taken,
    /// i.e. the same name and CSV were uploaded before. Records are never updated.
    async fn insert_motion_record(&self, r: &StoredMotionRecord) -> Result<bool, StoreError>;
    /// A motion record with its CSV.
    async fn motion_record(&self, id: &str) -> Result<Option<StoredMotionRecord>, StoreError>;
    /// A motion record without its CSV.
    async fn motion_record_meta(&self, id: &str) -> Result<Option<MotionRecordMeta>, StoreError>;
    /// Every motion record without its CSV, oldest first.
    async fn motion_records(&self) -> Result<Vec<MotionRecordMeta>, StoreError>;
    /// A page of the history: stand-alone scenarios and whole sweeps, newest first
    /// (`created_ms`, then `id`, both descending), at most `q.limit` entries.
    async fn history(&self, q: &HistoryQuery) -> Result<Vec<HistoryEntry>, StoreError>;
}

/// An uploaded motion record: the CSV as sent and what the parser made of it.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredMotionRecord {
    pub meta: MotionRecordMeta,
    pub csv: String,
}

/// What is known of a motion record without reading its CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionRecordMeta {
    pub id: String,
    pub name: String,
    /// sha256 of the CSV text, lower-case hex.
    pub sha256: String,
    /// Length of the CSV text [bytes].
    pub bytes: i64,
    /// The parser's summary (`RecordInfo` as JSON).
    pub summary: String,
    pub created_ms: i64,
}

/// Unix time [ms], as the records keep it.
pub fn now_ms() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as i64)
}

/// What `Store::history` lists: a page of past runs, newest first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HistoryQuery {
    /// Most entries to return (the handler keeps it to 1..=200 and asks one more to know
    /// whether there is a next page).
    pub limit: i64,
    /// Only entries older than this one (`created_ms`, `id`): the last entry of the page
    /// before, so pages do not shift when new runs are submitted meanwhile.
    pub before: Option<(i64, String)>,
    /// Only runs on this ship reference (`builtin:NAME`, `ship:ID`).
    pub ship: Option<String>,
    /// Only runs in this state (a sweep's state is that of its jobs together).
    pub status: Option<JobStatus>,
}

/// Whether a history entry is one scenario, a sweep (all its sea states' jobs) or an
/// assessment (its parts' job).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HistoryKind {
    Scenario,
    Sweep,
    Assessment,
}

/// One past run as the history lists it: what was asked (read from the stored document
/// by the database, so a big inline ship or motion record is never sent back) and how it
/// stands.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HistoryEntry {
    pub kind: HistoryKind,
    pub id: String,
    pub name: String,
    /// A sweep: `queued` while every job is, `running` while any is not final, then
    /// `done` when all are done, else `failed` if any failed, else `cancelled`.
    pub status: JobStatus,
    /// Mean progress of the jobs, 0–1.
    pub progress: f64,
    pub created_ms: i64,
    /// When the last job ended (`None` until every job is final).
    pub finished_ms: Option<i64>,
    /// The ship reference; `None` for an inline ship (then `ship_name`).
    pub ship: Option<String>,
    pub ship_name: Option<String>,
    /// The sea: points, or Hs / Tp, or a motion record's name (`inline` when unnamed).
    pub sea_points: Option<f64>,
    pub hs_m: Option<f64>,
    pub tp_s: Option<f64>,
    pub record: Option<String>,
    /// Speed [kn] and wave heading [deg off the bow]; a sweep's base scenario's.
    pub speed_kn: Option<f64>,
    pub heading_deg: Option<f64>,
    /// A sweep's grid as JSON arrays (`None` for a scenario).
    pub sea_list: Option<String>,
    pub speed_list: Option<String>,
    pub heading_list: Option<String>,
    /// p95 of the evacuation time [s]: the scenario's, or a sweep's best option's (the
    /// lowest of its finished sea states' advice).
    pub p95_s: Option<f64>,
    /// Jobs (a sweep: one per sea state) and how many are final.
    pub jobs: i64,
    pub jobs_final: i64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_status_reads_back_and_unknown_text_is_an_error() {
        for s in JobStatus::ALL {
            assert_eq!(JobStatus::parse(s.as_str()).ok(), Some(s));
        }
        for text in ["", "Done", "canceled", "paused"] {
            let e = JobStatus::parse(text).unwrap_err();
            assert!(e.to_string().contains(&format!("{text:?}")), "{e}");
        }
    }
}
