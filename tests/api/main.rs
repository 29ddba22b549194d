//! The service's tests, one binary: the HTTP API over real HTTP (each test starts the
//! service on port 0 with a fresh SQLite file, `support::spawn_app`, or the real binary
//! for the restart and signal tests), by resource, and the API's sweeps advising as the
//! CLI's do. One binary links the crate once, not once per file.

mod support;

mod access;
mod assessments;
mod health;
mod history;
mod jobs;
mod lifecycle;
mod records;
mod refusals;
mod scenarios;
mod ship_upload;
mod ships;
mod sweep_advice_same_by_both_doors;
mod sweeps;
