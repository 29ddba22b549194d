//! `GET /metrics`: Prometheus text exposition (queue length, jobs by state, run durations).

use std::fmt::Write;

use super::state::AppState;
use super::store::{JobStatus, StoreError};

/// The metrics document, read from the store so it survives restarts.
pub async fn render(state: &AppState) -> Result<String, StoreError> {
    let counts = state.store.counts().await?;
    let durations = state.store.durations().await?;
    let running_here = state.running.lock().expect("running map").len();
    let mut out = String::new();
    let queued = counts
        .iter()
        .find(|(s, _)| *s == JobStatus::Queued)
        .map_or(0, |c| c.1);
    // Writing to a String cannot fail.
    let _ = writeln!(
        out,
        "# HELP shipevac_queue_length Jobs waiting for a worker.\n\
         # TYPE shipevac_queue_length gauge\n\
         shipevac_queue_length {queued}"
    );
    let _ = writeln!(
        out,
        "# HELP shipevac_queue_limit Most jobs the queue accepts.\n\
         # TYPE shipevac_queue_limit gauge\n\
         shipevac_queue_limit {}",
        state.config.max_queue
    );
    let _ = writeln!(
        out,
        "# HELP shipevac_jobs Jobs by state.\n# TYPE shipevac_jobs gauge"
    );
    for (s, n) in &counts {
        let _ = writeln!(out, "shipevac_jobs{{state=\"{}\"}} {n}", s.as_str());
    }
    let _ = writeln!(
        out,
        "# HELP shipevac_workers Worker tasks of this process.\n\
         # TYPE shipevac_workers gauge\n\
         shipevac_workers {}\n\
         # HELP shipevac_jobs_running_here Jobs running in this process.\n\
         # TYPE shipevac_jobs_running_here gauge\n\
         shipevac_jobs_running_here {running_here}",
        state.config.workers
    );
    let _ = writeln!(
        out,
        "# HELP shipevac_job_run_seconds Wall time of finished (done) jobs.\n\
         # TYPE shipevac_job_run_seconds histogram"
    );
    for (le, n) in &durations.buckets {
        let _ = writeln!(out, "shipevac_job_run_seconds_bucket{{le=\"{le}\"}} {n}");
    }
    let _ = writeln!(
        out,
        "shipevac_job_run_seconds_bucket{{le=\"+Inf\"}} {c}\n\
         shipevac_job_run_seconds_sum {s}\n\
         shipevac_job_run_seconds_count {c}",
        c = durations.count,
        s = durations.sum_s
    );
    Ok(out)
}
