//! shipevac: evacuation of a passenger ship moving in a storm.
//!
//! One pipeline, each stage a pure function of the one before and a seed:
//! sea → ship motion → crowd on moving decks → analysis. The service, CLI and files
//! live at the edges (`files`, `service`, the binary's `main.rs` and `cli/`); the core
//! does no I/O.

pub mod analysis;
pub mod assessment;
pub mod benchmarks;
pub mod crowd;
pub mod error;
pub mod files;
pub mod flood;
pub mod geometry;
pub mod scenario;
pub mod sea;
pub mod service;
pub mod ship;
pub mod sweep;
pub mod verification;

// The scenario's own limits, at the paths the edges have always used.
pub use scenario::{budget, handling};
