//! Turning replications into answers: statistics over runs.

pub mod stats;
