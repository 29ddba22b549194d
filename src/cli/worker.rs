//! `shipevac worker`: run queued jobs from a shared database without serving HTTP, on
//! any machine that reaches it. Many workers (and `serve --workers 0`) share one queue.

use std::process::ExitCode;

use shipevac::service;

use super::bad_input;
use super::serve::{LeaseArgs, LimitArgs, LogFormat, init_logging};

#[derive(clap::Args)]
pub struct Args {
    /// Database: postgres://USER@HOST/DB (or a SQLite file shared on this machine).
    #[arg(long)]
    db: String,
    /// Threads for the simulations' replications (default: number of cores). The
    /// worker runs one job at a time; start more workers for more jobs at once.
    #[arg(long)]
    threads: Option<usize>,
    /// This worker's name in the job records (default: host:pid).
    #[arg(long)]
    name: Option<String>,
    #[command(flatten)]
    lease: LeaseArgs,
    #[command(flatten)]
    limits: LimitArgs,
    /// Log format.
    #[arg(long, value_enum, default_value_t = LogFormat::Human)]
    log_format: LogFormat,
}

pub fn run(a: Args) -> ExitCode {
    init_logging(a.log_format);
    if let Some(n) = a.threads {
        if n == 0 {
            return bad_input("--threads: give at least 1");
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: thread pool: {e}");
            return ExitCode::FAILURE;
        }
    }
    // The address is never bound: no HTTP here.
    let mut config = service::Config::new(([127, 0, 0, 1], 0).into(), a.db);
    config.workers = 1;
    if let Some(n) = a.name {
        config.worker_name = n;
    }
    if let Err(e) = a.lease.apply(&mut config) {
        return bad_input(&e);
    }
    if let Err(e) = a.limits.apply(&mut config) {
        return bad_input(&e);
    }
    let Some(rt) = super::runtime() else {
        return ExitCode::FAILURE;
    };
    let outcome: Result<(), service::ServiceError> = rt.block_on(async move {
        let name = config.worker_name.clone();
        let state = service::state(
            config.clone(),
            service::worker::budgeted_runner(config.budgets),
        )
        .await?;
        // A line scripts (and the tests) can wait for.
        println!("shipevac: worker {name} ready");
        tracing::info!(worker = %name, "worker ready");
        service::work(state, true).await;
        Ok(())
    });
    rt.shutdown_timeout(std::time::Duration::from_millis(200));
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
