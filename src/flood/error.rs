//! The one error type of the `flood` module.

use thiserror::Error;

/// Invalid input to the flooding code, or a time step that could not be controlled.
///
/// `InvalidInput` names the offending field, as [`crate::sea::SeaError`] does; its
/// message reads e.g. `compartments[0].permeability: must be > 0 and <= 1, got 1.2`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FloodError {
    /// An input field is out of range, inconsistent or not a number.
    #[error("{field}: {reason}, got {value}")]
    InvalidInput {
        /// The field, with its index where it is one of a list (`openings[2].width_m`).
        field: String,
        /// What the field must satisfy.
        reason: String,
        /// The value received, formatted.
        value: String,
    },
    /// The time step was halved to nothing without meeting its limits (a bug or an
    /// ill-posed case, e.g. two compartments connected by a huge opening).
    #[error("time step: no step of at least {min_dt_s} s meets the step limits at t = {t_s} s")]
    StepControl {
        /// Time at which the step failed [s].
        t_s: f64,
        /// The smallest step allowed [s].
        min_dt_s: f64,
    },
}

impl FloodError {
    /// The input field at fault, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            FloodError::InvalidInput { field, .. } => Some(field),
            FloodError::StepControl { .. } => None,
        }
    }

    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>, value: f64) -> Self {
        FloodError::InvalidInput {
            field: field.into(),
            reason: reason.into(),
            value: format!("{value}"),
        }
    }
}

/// Check `lo < v <= hi` (and finite); the error names `field`.
pub(crate) fn check_open_low(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), FloodError> {
    if v.is_finite() && v > lo && v <= hi {
        Ok(())
    } else {
        Err(FloodError::invalid(
            field,
            format!("must be > {lo} and <= {hi}"),
            v,
        ))
    }
}

/// Check `lo <= v <= hi` (and finite); the error names `field`.
pub(crate) fn check_closed(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), FloodError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(FloodError::invalid(
            field,
            format!("must be >= {lo} and <= {hi}"),
            v,
        ))
    }
}
