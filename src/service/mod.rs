//! The decision-support HTTP service: scenario API, durable job queue (SQLite by
//! default, behind the `Store` trait), worker pool, results, sweeps, metrics and the
//! dashboard's static files. The edge of the system: the core never imports this module.

pub mod errors;
pub mod extract;
pub mod job_body;
pub mod jobs;
pub mod metrics;
pub mod postgres;
pub mod records;
pub mod routes;
pub mod sqlite;
pub mod store;
pub mod sweeps;
pub mod web;

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::{Notify, Semaphore, broadcast, watch};

use crate::budget::Budgets;
use jobs::{JobEvent, Runner};
use store::Store;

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
    /// How long a claim holds a job without a heartbeat (`jobs::DEFAULT_LEASE`).
    pub lease: Duration,
    /// How often an idle worker polls the queue (`jobs::DEFAULT_POLL`).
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
            lease: jobs::DEFAULT_LEASE,
            poll: jobs::DEFAULT_POLL,
            worker_name: default_worker_name(),
            budgets: Budgets::default(),
            max_validations: std::thread::available_parallelism().map_or(1, |n| n.get()),
            max_attempts: store::DEFAULT_MAX_ATTEMPTS,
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

/// Why the service could not start, or stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error(transparent)]
    Open(#[from] store::OpenError),
    #[error(transparent)]
    Store(#[from] store::StoreError),
    #[error("{addr}: {source}")]
    Bind {
        addr: SocketAddr,
        source: std::io::Error,
    },
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The task serving the API panicked or was aborted.
    #[error(transparent)]
    Task(#[from] tokio::task::JoinError),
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

/// What handlers and workers share.
pub struct Shared {
    pub config: Config,
    pub store: Arc<dyn Store>,
    /// Woken once per enqueued job.
    pub queue: Notify,
    pub events: broadcast::Sender<JobEvent>,
    /// The jobs running in this process: attempt and cancel flag.
    pub running: Mutex<HashMap<String, (i64, Arc<AtomicBool>)>>,
    /// Slots for ship checks and scenario validations (`Config::max_validations`).
    pub validations: Arc<Semaphore>,
    /// Keys of `ship_checks` (random per process).
    pub ship_hasher: std::hash::RandomState,
    /// Ships checked already (by content hash): each ship is checked once.
    pub ship_checks: Mutex<HashMap<u64, Result<(), Vec<crate::ship::validate::Problem>>>>,
    pub runner: Runner,
    pub shutdown: watch::Sender<bool>,
}

pub type AppState = Arc<Shared>;

impl Shared {
    pub fn is_shutting_down(&self) -> bool {
        *self.shutdown.borrow()
    }
}

/// Open the store, put jobs whose worker died (lease ran out) back in the queue, and
/// build the state.
pub async fn state(config: Config, runner: Runner) -> Result<AppState, ServiceError> {
    let store = store::open(&config.db).await?;
    let recovered = store.recover().await?;
    if recovered > 0 {
        tracing::warn!(
            jobs = recovered,
            "requeued jobs whose worker's lease ran out"
        );
    }
    let permits = config.max_validations.max(1);
    Ok(Arc::new(Shared {
        config,
        store,
        queue: Notify::new(),
        events: broadcast::channel(1024).0,
        running: Mutex::new(HashMap::new()),
        validations: Arc::new(Semaphore::new(permits)),
        ship_hasher: std::hash::RandomState::new(),
        ship_checks: Mutex::new(HashMap::new()),
        runner,
        shutdown: watch::channel(false).0,
    }))
}

/// A running service: its address and the means to stop it.
pub struct Server {
    pub addr: SocketAddr,
    pub state: AppState,
    handle: tokio::task::JoinHandle<Result<(), ServiceError>>,
}

impl Server {
    /// Ask the service to stop and wait until it has.
    pub async fn stop(self) -> Result<(), ServiceError> {
        let _ = self.state.shutdown.send(true);
        self.handle.await?
    }

    /// Wait until the service stops by itself (a signal).
    pub async fn wait(self) -> Result<(), ServiceError> {
        self.handle.await?
    }
}

/// Bind the address, start the workers and serve until `shutdown` is sent (or, with
/// `signals`, until SIGINT / SIGTERM). Running jobs are interrupted and requeued.
pub async fn start(state: AppState, signals: bool) -> Result<Server, ServiceError> {
    let addr = state.config.addr;
    let listener = tokio::net::TcpListener::bind(addr)
        .await
        .map_err(|source| ServiceError::Bind { addr, source })?;
    let addr = listener.local_addr()?;
    let workers = spawn_workers(&state);
    let app = routes::app(state.clone());
    let st = state.clone();
    let handle = tokio::spawn(async move {
        let mut rx = st.shutdown.subscribe();
        let stop = {
            let st = st.clone();
            async move {
                tokio::select! {
                    _ = rx.wait_for(|&s| s) => {}
                    () = signal(signals) => { tracing::info!("signal received, shutting down"); }
                }
                // Interrupt the simulations now, while the connections drain.
                interrupt(&st);
            }
        };
        let served = serve(listener, app, &st.config, stop).await;
        stop_workers(&st, workers).await;
        tracing::info!("stopped");
        served
    });
    Ok(Server {
        addr,
        state,
        handle,
    })
}

/// Accept connections until `stop` resolves: at most `max_connections` at once (more wait
/// in the listen backlog), each with `header_timeout` to send its request headers (a
/// slow or half-open client is closed, not held). Then stop accepting and give open
/// requests (event streams included) `SHUTDOWN_GRACE` to finish.
async fn serve(
    listener: tokio::net::TcpListener,
    app: axum::Router,
    config: &Config,
    stop: impl std::future::Future<Output = ()>,
) -> Result<(), ServiceError> {
    use hyper_util::rt::{TokioIo, TokioTimer};
    let slots = Arc::new(Semaphore::new(config.max_connections.max(1)));
    let graceful = hyper_util::server::graceful::GracefulShutdown::new();
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(config.header_timeout);
    tokio::pin!(stop);
    loop {
        let slot = tokio::select! {
            () = &mut stop => break,
            slot = slots.clone().acquire_owned() => slot,
        };
        let Ok(slot) = slot else { break };
        let (tcp, _) = tokio::select! {
            () = &mut stop => break,
            accepted = listener.accept() => match accepted {
                Ok(a) => a,
                Err(e) => {
                    // Out of file descriptors and the like: wait, do not spin.
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
        };
        let _ = tcp.set_nodelay(true);
        let svc = hyper_util::service::TowerToHyperService::new(app.clone());
        let conn = http.serve_connection(TokioIo::new(tcp), svc);
        let conn = graceful.watch(conn);
        tokio::spawn(async move {
            let _ = conn.await;
            drop(slot);
        });
    }
    drop(listener);
    if tokio::time::timeout(SHUTDOWN_GRACE, graceful.shutdown())
        .await
        .is_err()
    {
        tracing::info!("open connections closed at shutdown");
    }
    Ok(())
}

fn spawn_workers(state: &AppState) -> Vec<tokio::task::JoinHandle<()>> {
    (0..state.config.workers)
        .map(|n| tokio::spawn(jobs::worker(state.clone(), n)))
        .collect()
}

/// Stop the workers: raise every running job's cancel flag (the simulation looks at it
/// every simulated second), wait `SHUTDOWN_GRACE` for them to requeue their jobs, then
/// requeue whatever is still running here, so no job is left `running` by a stop.
async fn stop_workers(state: &AppState, workers: Vec<tokio::task::JoinHandle<()>>) {
    interrupt(state);
    let all = futures_util::future::join_all(workers);
    if tokio::time::timeout(SHUTDOWN_GRACE, all).await.is_err() {
        let left: Vec<(String, i64)> = state
            .running
            .lock()
            .expect("running map")
            .iter()
            .map(|(id, (attempt, _))| (id.clone(), *attempt))
            .collect();
        for (id, attempt) in left {
            match state.store.requeue(&id, attempt).await {
                Ok(()) => tracing::warn!(job = %id, "requeued a job still running at shutdown"),
                Err(e) => tracing::error!(job = %id, error = %e, "could not requeue at shutdown"),
            }
        }
    }
}

/// Say the service is stopping and raise the cancel flag of every job running here.
fn interrupt(state: &AppState) {
    let _ = state.shutdown.send(true);
    for (_, flag) in state.running.lock().expect("running map").values() {
        flag.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// Run the workers without HTTP (`shipevac worker`) until `shutdown` is sent or, with
/// `signals`, SIGINT / SIGTERM; running jobs are interrupted and requeued.
pub async fn work(state: AppState, signals: bool) {
    let workers = spawn_workers(&state);
    let mut rx = state.shutdown.subscribe();
    tokio::select! {
        _ = rx.wait_for(|&s| s) => {}
        () = signal(signals) => { tracing::info!("signal received, shutting down"); }
    }
    stop_workers(&state, workers).await;
    tracing::info!("stopped");
}

async fn signal(enabled: bool) {
    if !enabled {
        return std::future::pending().await;
    }
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {}
        () = term => {}
    }
}
