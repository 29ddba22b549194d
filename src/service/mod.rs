//! The decision-support HTTP service: scenario API, durable job queue (SQLite by
//! default, behind the `Store` trait), worker pool, results, sweeps, metrics and the
//! dashboard's static files. The edge of the system: the core never imports this module.
//!
//! By feature: `api/` the routes, one file per resource; `admission` what a submission
//! must pass; `worker` claims and runs jobs; `sweeps`, `assessments` and `job_body` what
//! a sweep, an assessment and a job are; `records` the uploaded motion records; `store` (with `sqlite`, `postgres`)
//! the queue and results; `config`, `state` and `startup` how it all runs. Imports point
//! one way: `startup` → `api` → `admission` → `worker` → `state` → `config` → `store`;
//! no file imports this one (it only declares the modules and re-exports the entry
//! points).

pub mod admission;
pub mod api;
pub mod assessments;
pub mod config;
pub mod errors;
pub mod extract;
pub mod job_body;
pub mod metrics;
pub mod pg_notify;
pub mod postgres;
pub mod records;
pub mod sqlite;
pub mod startup;
pub mod state;
pub mod store;
pub mod sweeps;
pub mod worker;

pub use api::app;
pub use config::{
    Config, MAX_BODY_BYTES, MAX_SWEEP_POINTS, MAX_SWEEP_REPLICATIONS, REQUEST_TIMEOUT,
    SHUTDOWN_GRACE, TokenFileError, VALIDATION_WAIT, default_worker_name, read_tokens,
};
pub use startup::{Server, ServiceError, start, state, work};
pub use state::{AppState, Shared};
