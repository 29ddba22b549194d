//! Turning replications into answers: statistics, densities of evacuation time, density
//! and bottleneck maps, the IMO assessment, advice on speed and heading.

pub mod abandonment;
pub mod adaptive;
pub mod advice;
pub mod ci;
pub mod damage;
pub mod damage_runs;
pub mod density;
pub mod digest;
pub mod figures;
pub mod fundamental;
pub mod hazard_map;
pub mod imo;
pub mod kde;
pub mod list_runs;
pub mod polar;
pub mod report;
pub mod stats;
pub mod summary;
pub mod trajectories;
