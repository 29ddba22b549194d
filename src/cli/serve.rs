//! `shipevac serve`: the decision-support HTTP service (API v1, job queue, dashboard).

use std::path::PathBuf;
use std::process::ExitCode;

use shipevac::service;

use super::bad_input;

#[derive(clap::Args)]
pub struct Args {
    /// Address to listen on (port 0: any free port; the chosen one is printed).
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: std::net::SocketAddr,
    /// Database: a SQLite file path (created if missing), sqlite://FILE, sqlite::memory:
    /// or postgres://USER@HOST/DB (shared with `shipevac worker` processes).
    #[arg(long, default_value = "shipevac.db")]
    db: String,
    /// Worker tasks (default: number of cores); 0 serves the API alone and leaves the
    /// jobs to `shipevac worker` processes.
    #[arg(long)]
    workers: Option<usize>,
    #[command(flatten)]
    lease: LeaseArgs,
    /// File of bearer tokens (one a line); mutating requests then need one.
    #[arg(long)]
    token_file: Option<PathBuf>,
    /// With --token-file: require the token for reads too (not for health / metrics).
    #[arg(long, requires = "token_file")]
    protect_reads: bool,
    /// Log format.
    #[arg(long, value_enum, default_value_t = LogFormat::Human)]
    log_format: LogFormat,
    /// Most jobs waiting in the queue; more submissions get 429.
    #[arg(long, default_value_t = 1000)]
    max_queue: i64,
    #[command(flatten)]
    limits: LimitArgs,
    /// An origin (scheme://host[:port]) whose pages may call the API (CORS); repeat for
    /// several. None by default: only the dashboard's own origin.
    #[arg(long = "cors-origin")]
    cors_origins: Vec<String>,
    /// Open connections at most; more wait in the listen backlog.
    #[arg(long, default_value_t = 1024)]
    max_connections: usize,
    /// Seconds a client has to send a request's headers.
    #[arg(long, default_value_t = 10.0)]
    header_timeout_secs: f64,
    /// Ship checks and scenario validations at once (default: number of cores).
    #[arg(long)]
    max_validations: Option<usize>,
}

/// Budgets and attempts, shared with `shipevac worker`.
#[derive(clap::Args)]
pub struct LimitArgs {
    /// JSON file of budget overrides (fields of `Budgets`, see docs/service.md), e.g.
    /// `{"agent_steps": 1e12, "ship": {"route_nodes": 20000000}}`.
    #[arg(long)]
    pub budgets: Option<PathBuf>,
    /// Attempts lost with their process (killed mid-job) before a job is failed.
    #[arg(long, default_value_t = service::store::DEFAULT_MAX_ATTEMPTS)]
    pub max_attempts: i64,
}

impl LimitArgs {
    pub fn apply(&self, config: &mut service::Config) -> Result<(), String> {
        if self.max_attempts < 1 {
            return Err(format!(
                "--max-attempts: give at least 1, got {}",
                self.max_attempts
            ));
        }
        config.max_attempts = self.max_attempts;
        if let Some(f) = &self.budgets {
            let text = std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
            config.budgets =
                serde_json::from_str(&text).map_err(|e| format!("{}: {e}", f.display()))?;
        }
        Ok(())
    }
}

/// Lease and polling, shared with `shipevac worker`.
#[derive(clap::Args)]
pub struct LeaseArgs {
    /// Seconds a claim holds a job without a heartbeat; a dead worker's job is taken
    /// again this long after its last beat. Use the same value in every process.
    #[arg(long, default_value_t = service::config::DEFAULT_LEASE.as_secs_f64())]
    pub lease_secs: f64,
    /// Seconds between looks at the queue by an idle worker that was not woken.
    #[arg(long, default_value_t = service::config::DEFAULT_POLL.as_secs_f64())]
    pub poll_secs: f64,
}

impl LeaseArgs {
    /// Put the lease and poll interval into `config`; an error names the bad flag.
    pub fn apply(&self, config: &mut service::Config) -> Result<(), String> {
        let secs = |v: f64, flag: &str| {
            std::time::Duration::try_from_secs_f64(v)
                .ok()
                .filter(|d| !d.is_zero())
                .ok_or_else(|| format!("{flag}: {v} is not a positive number of seconds"))
        };
        config.lease = secs(self.lease_secs, "--lease-secs")?;
        config.poll = secs(self.poll_secs, "--poll-secs")?;
        Ok(())
    }
}

/// Log to stderr, as text or JSON lines; in colour only when stderr is a terminal, so
/// a log piped to a file or a collector (systemd, docker) holds no ANSI escape codes.
pub fn init_logging(format: LogFormat) {
    use std::io::IsTerminal;
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| EnvFilter::new("info,sqlx=warn,tower_http=info"));
    let sub = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr);
    match format {
        LogFormat::Human => sub.init(),
        LogFormat::Json => sub.json().init(),
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum LogFormat {
    Human,
    Json,
}

pub fn run(a: Args) -> ExitCode {
    init_logging(a.log_format);
    let mut config = service::Config::new(a.addr, a.db);
    if let Some(n) = a.workers {
        config.workers = n;
    }
    if let Err(e) = a.lease.apply(&mut config) {
        return bad_input(&e);
    }
    if a.max_queue < 1 {
        return bad_input(format!("--max-queue: give at least 1, got {}", a.max_queue));
    }
    config.max_queue = a.max_queue;
    config.protect_reads = a.protect_reads;
    if let Err(e) = a.limits.apply(&mut config) {
        return bad_input(e);
    }
    for o in &a.cors_origins {
        if axum::http::HeaderValue::from_str(o).is_err() || !o.contains("://") {
            return bad_input(format!(
                "--cors-origin: {o:?} is not an origin (scheme://host[:port])"
            ));
        }
    }
    config.cors_origins = a.cors_origins.clone();
    config.max_connections = a.max_connections.max(1);
    match std::time::Duration::try_from_secs_f64(a.header_timeout_secs) {
        Ok(d) if !d.is_zero() => config.header_timeout = d,
        _ => {
            return bad_input(format!(
                "--header-timeout-secs: {} is not a positive number of seconds",
                a.header_timeout_secs
            ));
        }
    }
    if let Some(n) = a.max_validations {
        config.max_validations = n.max(1);
    }
    if config.workers == 0 {
        if matches!(
            service::store::Location::parse(&config.db),
            Ok(service::store::Location::SqliteMemory)
        ) {
            return bad_input(
                "--workers 0 with sqlite::memory:: no other process can reach this database, \
                 so its jobs would queue for ever; give a file or postgres:// URL, or workers",
            );
        }
        tracing::warn!(
            "--workers 0: this process runs no job; start `shipevac worker` processes on the same database"
        );
    }
    if let Some(f) = &a.token_file {
        match service::read_tokens(f) {
            Ok(t) => config.tokens = Some(t),
            Err(e) => return bad_input(e),
        }
    }
    let Some(rt) = super::runtime() else {
        return ExitCode::FAILURE;
    };
    let outcome: Result<(), service::ServiceError> = rt.block_on(async move {
        let runner = service::worker::budgeted_runner(config.budgets);
        let state = service::state(config, runner).await?;
        let server = service::start(state, true).await?;
        // A line scripts (and the restart test) can wait for.
        println!("shipevac: listening on http://{}", server.addr);
        tracing::info!(addr = %server.addr, "listening");
        server.wait().await
    });
    // Simulations still running on the blocking pool were interrupted and their jobs
    // requeued: do not wait for them.
    rt.shutdown_timeout(std::time::Duration::from_millis(200));
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
