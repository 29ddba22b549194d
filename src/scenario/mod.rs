//! The scenario: the document a user writes (`document`, `sea_input`), every check of it
//! in one list (`checks`, with the ranges of ship handling in `handling` and the limits
//! on cost in `budget`), and the one run path of its replications (`run`).
//!
//! The submit path (the API's `POST`s) and the worker both call `Scenario::check_within`:
//! whatever submission accepts, the worker builds (a property test in `checks` holds it).

pub mod budget;
mod checks;
mod document;
pub mod handling;
mod run;
mod sea_input;

pub use crate::analysis::adaptive::{AutoReplications, MAX_REPLICATIONS, Replications};
pub use crate::analysis::report::ScenarioReport;
pub use crate::analysis::summary::RunSummary;
pub use checks::{Checked, ValidScenario};
pub use document::{
    DamageInput, ListInput, MAX_NAME_CHARS, PopulationSpec, ResponseInput, ResponsePreset,
    Scenario, ShipRef, TrajectoryRequest, check_name, replication_seed,
};
pub use run::{EvalError, Evaluation, evaluate, evaluate_within, run, run_replications};
pub use sea_input::{External, RecordSource, SeaInput};
