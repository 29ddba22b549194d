//! What handlers and workers share: the state (`Shared`), the job events it broadcasts
//! and the runner it calls. Imports neither the routes nor the worker, which both import
//! it.

use std::collections::HashMap;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use serde::Serialize;
use serde_json::Value;
use tokio::sync::{Notify, Semaphore, broadcast, watch};

use super::config::Config;
use super::store::model::{Job, JobStatus, Store};
use crate::scenario::{EvalError, Scenario};
use crate::ship::layout::Ship;

/// Runs a scenario: `evaluate` in production, a stand-in in tests (to make a job panic).
pub type Runner = Arc<
    dyn Fn(&Scenario, Ship, &(dyn Fn(f64) + Sync), &AtomicBool) -> Result<Value, EvalError>
        + Send
        + Sync,
>;

/// A change of a job, sent to server-sent-event listeners.
#[derive(Clone, Debug, Serialize)]
pub struct JobEvent {
    pub id: String,
    pub status: JobStatus,
    pub progress: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl From<&Job> for JobEvent {
    fn from(j: &Job) -> JobEvent {
        JobEvent {
            id: j.id.clone(),
            status: j.status,
            progress: j.progress,
            error: j.error.clone(),
        }
    }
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
