//! PostgreSQL's wake-up of workers in other processes: a submission `NOTIFY`s on one
//! channel inside its transaction (delivered at commit, so a woken worker finds the job),
//! and each store `LISTEN`s there and counts what it hears; idle workers wait on that
//! count (`Store::queue_signal`). Polling covers what a lost connection misses.

use std::sync::Arc;
use std::time::Duration;

use sqlx::postgres::{PgConnection, PgListener, PgPool};
use tokio::sync::watch;

/// The channel submissions `NOTIFY` and workers `LISTEN` on.
const CHANNEL: &str = "shipevac_jobs";

/// The `LISTEN` task of one store and its count of notifications (from any process).
#[derive(Clone)]
pub struct Listener {
    /// Counts `NOTIFY`s on `CHANNEL`.
    notified: watch::Sender<u64>,
    task: Arc<tokio::task::JoinHandle<()>>,
}

impl Drop for Listener {
    fn drop(&mut self) {
        // The last clone stops the listener, which would otherwise keep a connection.
        if Arc::strong_count(&self.task) == 1 {
            self.task.abort();
        }
    }
}

impl Listener {
    /// Connect a listening connection from `pool` and count what it hears.
    pub async fn start(pool: &PgPool) -> Result<Listener, sqlx::Error> {
        let notified = watch::Sender::new(0u64);
        let mut listener = PgListener::connect_with(pool).await?;
        listener.listen(CHANNEL).await?;
        let task = {
            let notified = notified.clone();
            tokio::spawn(async move {
                loop {
                    match listener.recv().await {
                        Ok(_) => notified.send_modify(|n| *n = n.wrapping_add(1)),
                        Err(e) => {
                            // recv reconnects on the next call; polling covers the gap.
                            tracing::warn!(error = %e, "LISTEN connection lost; retrying");
                            tokio::time::sleep(Duration::from_secs(1)).await;
                        }
                    }
                }
            })
        };
        Ok(Listener {
            notified,
            task: Arc::new(task),
        })
    }

    /// Changes each time a job is queued by any process.
    pub fn subscribe(&self) -> watch::Receiver<u64> {
        self.notified.subscribe()
    }
}

/// Wake the listening workers when `tx` commits.
pub async fn notify(tx: &mut PgConnection) -> Result<(), sqlx::Error> {
    // Delivered at commit, so a woken worker finds the job.
    sqlx::query("SELECT pg_notify($1, '')")
        .bind(CHANNEL)
        .execute(&mut *tx)
        .await?;
    Ok(())
}
