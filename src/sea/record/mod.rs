//! The ship's own motion, as her motion reference unit (MRU) logs it: a CSV of time, roll,
//! pitch, heave (and, where present, their rates and accelerations, and the surge and sway
//! accelerations), read into a [`MotionSeries`] the crowd feels instead of a simulated sea.
//!
//! Conventions (docs/sea-and-motion.md, "Measured motion"): the record is of the ship-frame
//! origin (midships, centreline, waterline; translate an MRU mounted elsewhere first);
//! roll > 0 starboard down, pitch > 0 bow down, heave > 0 up; accelerations without
//! gravity, heave along the vertical, surge and sway along the ship's x and y.
//!
//! Cleaning, in this order: spikes (Hampel filter) are replaced by their neighbours' median;
//! short gaps (≤ [`MAX_GAP_S`]) are bridged by the cubic spline that resamples the record
//! to a uniform grid of at least 20 Hz; rates and accelerations not in the file are the
//! spline's derivatives. A uniform record at ≥ 20 Hz with every column and nothing to
//! clean is kept sample for sample. The record's mean roll and pitch are its static list.
//!
//! By step: `columns` what a header may name, `parse` reading the rows, `clean` the
//! cleaning with `spline` its resampling; this file the record, its report and its
//! continuation past its end.

mod clean;
mod columns;
mod parse;
mod spline;
#[cfg(test)]
mod tests;

use serde::{Deserialize, Serialize};

use super::motion::{MotionSeries, Stat};

pub use parse::parse_csv;

/// Longest gap the spline bridges [s]; a longer one is refused.
pub const MAX_GAP_S: f64 = 2.0;
/// Most rows a record may have (an hour at 100 Hz, and some).
pub const MAX_ROWS: usize = 400_000;
/// Grid interval when the record is resampled, at most [s] (20 Hz: 4 samples per 0.2 s).
pub const RESAMPLE_DT_S: f64 = 0.05;

/// How a record shorter than the evacuation is continued.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Extend {
    /// Forward, then backward, then forward …: continuous angles (rates change sign).
    #[default]
    Mirror,
    /// From the start again: for a record that ends as it began.
    Repeat,
}

/// A bad record: the line (1-based, as an editor shows it), the column and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default(), column.as_ref().map(|c| format!("{c}: ")).unwrap_or_default())]
pub struct RecordError {
    pub line: Option<u64>,
    pub column: Option<String>,
    pub message: String,
}

fn err(line: Option<u64>, column: Option<&str>, message: impl Into<String>) -> RecordError {
    RecordError {
        line,
        column: column.map(str::to_string),
        message: message.into(),
    }
}

/// What was read and done to it, for the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordInfo {
    /// File name or the name given inline.
    pub name: String,
    /// The id of the uploaded record the service ran (`POST /api/v1/motion-records`);
    /// absent for a file or an inline CSV.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    pub rows: usize,
    /// Median sample rate of the file [Hz].
    pub rate_hz: f64,
    pub duration_s: f64,
    /// Rate of the series the crowd feels [Hz] (the file's when kept sample for sample).
    pub series_rate_hz: f64,
    pub resampled: bool,
    pub spikes_replaced: usize,
    pub gaps_bridged: usize,
    pub longest_gap_s: f64,
    /// Columns computed as the spline's derivatives (not in the file).
    pub derived: Vec<String>,
    /// Static list: mean roll and pitch [deg].
    pub list_deg: [f64; 2],
    /// Motion about the list [deg, deg, m].
    pub roll_deg: Stat,
    pub pitch_deg: Stat,
    pub heave_m: Stat,
    pub extend: Extend,
}

/// A measured motion, cleaned and uniform, starting at t = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionRecord {
    pub series: MotionSeries,
    /// Mean roll and pitch [rad] (the report's `list_deg`).
    pub list_rad: [f64; 2],
    /// The slow part of roll and pitch [rad] on a grid of `list_dt` from t = 0: the list
    /// the crowd walks on (`with_list`); empty until computed (the mean stands in).
    pub(super) list: Vec<[f64; 2]>,
    pub(super) list_dt: f64,
    pub info: RecordInfo,
}

impl MotionRecord {
    /// The record continued over [0, duration] (mirrored or repeated), on its own grid.
    pub fn over(&self, duration: f64) -> MotionSeries {
        let src = &self.series.samples;
        let len = src.len();
        let dt = self.series.dt;
        if len < 2 {
            return self.series.clone();
        }
        let n = (duration / dt).ceil() as usize + 1;
        let samples = (0..n)
            .map(|i| {
                let (k, backwards) = match self.info.extend {
                    // Period 2(len − 1): forward over 0..len−1, back over len−1..0.
                    Extend::Mirror => {
                        let p = 2 * (len - 1);
                        let u = i % p;
                        if u < len { (u, false) } else { (p - u, true) }
                    }
                    Extend::Repeat => (i % len, false),
                };
                let mut s = src[k];
                if backwards {
                    // Time reversed: angles and accelerations as they were, rates reversed.
                    s.roll_rate = -s.roll_rate;
                    s.pitch_rate = -s.pitch_rate;
                    s.heave_rate = -s.heave_rate;
                }
                s.t = i as f64 * dt;
                s
            })
            .collect();
        MotionSeries { dt, samples }
    }
}
