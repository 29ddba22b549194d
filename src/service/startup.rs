//! Starting and stopping: open the store and build the state, bind, serve the routes and
//! run the workers as peer tasks, and on a signal or `Server::stop` interrupt the
//! simulations, requeue what is left and drain the connections.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::{Notify, Semaphore, broadcast, watch};

use super::config::{Config, SHUTDOWN_GRACE};
use super::state::{AppState, Runner, Shared};
use super::{api, store, worker};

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
    let app = api::app(state.clone());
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
        .map(|n| tokio::spawn(worker::worker(state.clone(), n)))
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
