//! How the service runs: `Config` with its defaults (each says why), the service's
//! limits, and the token file.

use std::net::SocketAddr;
use std::time::Duration;

use super::store::model::DEFAULT_MAX_ATTEMPTS;
use crate::budget::Budgets;

/// Largest request body [bytes]: a big inline ship fits, a flood does not.
pub const MAX_BODY_BYTES: usize = 4 * 1024 * 1024;
/// Most points in one sweep.
pub const MAX_SWEEP_POINTS: usize = 100;
/// Most replications over all points of one sweep.
pub const MAX_SWEEP_REPLICATIONS: u64 = 20_000;
/// Requests other than event streams end after this long.
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(30);
/// How long a stopping service waits for its workers to interrupt their simulations
/// (they look at the cancel flag every simulated second) before it puts their jobs back
/// in the queue itself and exits.
pub const SHUTDOWN_GRACE: Duration = Duration::from_millis(2500);
/// How long a validation waits for one of the `max_validations` slots before the request
/// gets `503` with `Retry-After`.
pub const VALIDATION_WAIT: Duration = Duration::from_secs(10);

/// How long a claim holds a job without a heartbeat: a worker that dies (SIGKILL, power,
/// network) loses its job this long after its last beat, and another worker takes it.
/// Long enough that a busy database or a GC-free but loaded machine does not lose
/// leases spuriously; short enough that a lost machine costs half a minute.
pub const DEFAULT_LEASE: Duration = Duration::from_secs(30);

/// How often an idle worker looks at the queue without being woken: covers jobs queued
/// by processes that cannot wake it (SQLite, a lost `LISTEN` connection) and leases that
/// run out.
pub const DEFAULT_POLL: Duration = Duration::from_secs(2);

/// How the service runs.
#[derive(Clone, Debug)]
pub struct Config {
    pub addr: SocketAddr,
    /// Database URL (`sqlite://FILE`, `sqlite::memory:`) or SQLite file path; see
    /// `store::open`.
    pub db: String,
    /// Worker tasks; each runs one job at a time (its replications in parallel).
    pub workers: usize,
    /// Bearer tokens accepted for mutating requests; `None`: no access control.
    pub tokens: Option<Vec<String>>,
    /// Require the token for reads as well.
    pub protect_reads: bool,
    /// Most jobs waiting in the queue before submissions get 429.
    pub max_queue: i64,
    /// How long a claim holds a job without a heartbeat (`DEFAULT_LEASE`).
    pub lease: Duration,
    /// How often an idle worker polls the queue (`DEFAULT_POLL`).
    pub poll: Duration,
    /// This process's name in the job records (`host:pid` unless given).
    pub worker_name: String,
    /// What one scenario or ship may cost (`crate::budget`).
    pub budgets: Budgets,
    /// Ship checks and scenario validations running at once (each on the blocking pool).
    pub max_validations: usize,
    /// Attempts lost with their worker (killed mid-job) after which a job is `failed`
    /// instead of claimed again: a job that crashes its process does not crash-loop.
    pub max_attempts: i64,
    /// Origins allowed to call the API from a browser page (CORS); empty: only the
    /// dashboard's own origin (no CORS headers at all).
    pub cors_origins: Vec<String>,
    /// Open connections at most; more wait to be accepted.
    pub max_connections: usize,
    /// A client has this long to send a request's headers.
    pub header_timeout: Duration,
}

impl Config {
    /// `db` is a database URL or a file path (a `Path` works as well as a `str`).
    pub fn new(addr: SocketAddr, db: impl AsRef<std::ffi::OsStr>) -> Config {
        Config {
            addr,
            db: db.as_ref().to_string_lossy().into_owned(),
            workers: std::thread::available_parallelism().map_or(1, |n| n.get()),
            tokens: None,
            protect_reads: false,
            max_queue: 1000,
            lease: DEFAULT_LEASE,
            poll: DEFAULT_POLL,
            worker_name: default_worker_name(),
            budgets: Budgets::default(),
            max_validations: std::thread::available_parallelism().map_or(1, |n| n.get()),
            max_attempts: DEFAULT_MAX_ATTEMPTS,
            cors_origins: Vec::new(),
            max_connections: 1024,
            header_timeout: Duration::from_secs(10),
        }
    }
}

/// `host:pid`: unique among live processes, and says where to look when one vanished.
pub fn default_worker_name() -> String {
    let host = std::fs::read_to_string("/etc/hostname")
        .ok()
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "localhost".into());
    format!("{host}:{}", std::process::id())
}

/// Why a token file gave no tokens.
#[derive(Debug, thiserror::Error)]
pub enum TokenFileError {
    #[error("{}: {source}", path.display())]
    Read {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{}: no token in the file", path.display())]
    Empty { path: std::path::PathBuf },
}

/// Read a token file: one token per line; blank lines and `#` comments ignored.
pub fn read_tokens(path: &std::path::Path) -> Result<Vec<String>, TokenFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| TokenFileError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let tokens: Vec<String> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(String::from)
        .collect();
    if tokens.is_empty() {
        return Err(TokenFileError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(tokens)
}
