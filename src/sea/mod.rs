//! Sea state, irregular waves and ship motion (GitHub issue 3).
//!
//! Pipeline: [`SeaSpec`] (Hs, Tp, spectrum, spreading) → [`WaveField`] (Longuet-Higgins
//! sum, seeded) → [`simulate`] (seed eq. 7: roll, heave, pitch by RK4 as the ship advances
//! through the field) → [`MotionSeries`] sampled by the crowd step via [`MotionSeries::at`].
//!
//! With a hydrodynamic database (WAMIT files from a panel code), [`hydro`] gives natural
//! periods, RAOs and eq. 7 with the database's coefficients ([`simulate_model`]).
//!
//! Pure code: no I/O except [`MotionSeries::write_csv`] into a caller's writer.
//! SI units; ship frame x forward, y to port, z up; roll > 0 starboard down, pitch > 0 bow
//! down, heave > 0 up; heading χ = direction the waves come from, off the bow
//! (0 head, π/2 beam from starboard, π following). See `docs/sea-and-motion.md`.

pub mod error;
pub mod field;
pub mod hull;
pub mod hydro;
pub mod motion;
pub mod record;
pub mod record_list;
pub mod sea_state;
pub mod spectral;
pub mod spectrum;

pub use error::SeaError;
pub use field::{FieldConfig, Harmonic, WaveField};
pub use hull::{Hull, KNOT_M_S};
pub use hydro::{HullModel, NaturalPeriods, RaoPeaks, natural_periods, rao_peaks, simulate_model};
pub use motion::{
    InitialState, MotionReport, MotionRun, MotionSample, MotionSeries, Stat, encounter_frequency,
    encounter_period_at_peak, lloyd_mu, simulate, simulate_in_field, simulate_run,
};
pub use record::{Extend, MotionRecord, RecordError, RecordInfo};
pub use sea_state::{G, SEA_STATE_TABLE, SeaSpec, SeaStateRow};
pub use spectrum::{Spectrum, SpectrumKind};
