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

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use super::motion::{MotionSample, MotionSeries, Stat};

/// Longest gap the spline bridges [s]; a longer one is refused.
pub const MAX_GAP_S: f64 = 2.0;
/// Most rows a record may have (an hour at 100 Hz, and some).
pub const MAX_ROWS: usize = 400_000;
/// Grid interval when the record is resampled, at most [s] (20 Hz: 4 samples per 0.2 s).
pub const RESAMPLE_DT_S: f64 = 0.05;
/// Slowest and fastest sample rates accepted [Hz] (MRUs log 1–100 Hz).
const RATE_HZ: (f64, f64) = (0.99, 101.0);
/// Shortest record [s].
const MIN_DURATION_S: f64 = 5.0;
/// Largest angles of a ship still afloat and upright enough to walk [rad]: larger values in
/// a radian column are taken for degrees and refused.
const MAX_ROLL_RAD: f64 = 60.0 * PI / 180.0;
const MAX_PITCH_RAD: f64 = 30.0 * PI / 180.0;
/// Half-width of the Hampel window [samples] and its threshold in robust σ (Hampel 1974;
/// Pearson 2002: k = 3, t = 3, σ ≈ 1.4826 MAD).
const HAMPEL_HALF: usize = 3;
const HAMPEL_T: f64 = 3.0;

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

/// The quantities a record may hold, in `MotionSample` order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Q {
    Roll,
    RollRate,
    RollAcc,
    Pitch,
    PitchRate,
    PitchAcc,
    Heave,
    HeaveRate,
    HeaveAcc,
    SurgeAcc,
    SwayAcc,
}

const QS: [Q; 11] = [
    Q::Roll,
    Q::RollRate,
    Q::RollAcc,
    Q::Pitch,
    Q::PitchRate,
    Q::PitchAcc,
    Q::Heave,
    Q::HeaveRate,
    Q::HeaveAcc,
    Q::SurgeAcc,
    Q::SwayAcc,
];

impl Q {
    fn name(self) -> &'static str {
        match self {
            Q::Roll => "roll",
            Q::RollRate => "roll_rate",
            Q::RollAcc => "roll_acc",
            Q::Pitch => "pitch",
            Q::PitchRate => "pitch_rate",
            Q::PitchAcc => "pitch_acc",
            Q::Heave => "heave",
            Q::HeaveRate => "heave_rate",
            Q::HeaveAcc => "heave_acc",
            Q::SurgeAcc => "surge_acc",
            Q::SwayAcc => "sway_acc",
        }
    }

    fn index(self) -> usize {
        QS.iter().position(|q| *q == self).unwrap_or(0)
    }

    /// Smallest change the spike filter acts on, SI (below an MRU's resolution, so a
    /// quantised steady record is not "spiky").
    fn spike_floor(self) -> f64 {
        match self {
            Q::Heave | Q::HeaveRate | Q::HeaveAcc | Q::SurgeAcc | Q::SwayAcc => 0.02,
            _ => 0.2 * PI / 180.0,
        }
    }

    /// Derivative of this quantity, and what it is the derivative of.
    fn rate(self) -> Option<Q> {
        match self {
            Q::Roll => Some(Q::RollRate),
            Q::Pitch => Some(Q::PitchRate),
            Q::Heave => Some(Q::HeaveRate),
            _ => None,
        }
    }

    fn acc(self) -> Option<Q> {
        match self {
            Q::Roll => Some(Q::RollAcc),
            Q::Pitch => Some(Q::PitchAcc),
            Q::Heave => Some(Q::HeaveAcc),
            _ => None,
        }
    }
}

/// A header cell: the quantity and its scale to SI, or the time column.
enum Column {
    Time,
    Value(Q, f64),
}

const DEG: f64 = PI / 180.0;

/// Header names: the SI name as `shipevac motion --csv` writes it, with an optional unit
/// suffix (`roll_deg`, `roll_rate_deg_s`, `heave_m`, …).
fn column(name: &str) -> Option<Column> {
    let n = name.trim().to_ascii_lowercase();
    if matches!(n.as_str(), "t" | "t_s" | "time" | "time_s") {
        return Some(Column::Time);
    }
    for q in QS {
        let base = q.name();
        let Some(unit) = n.strip_prefix(base) else {
            continue;
        };
        let angle = matches!(q, Q::Roll | Q::Pitch | Q::RollRate | Q::PitchRate)
            || matches!(q, Q::RollAcc | Q::PitchAcc);
        let scale = match (unit, angle) {
            ("", _) => 1.0,
            ("_rad" | "_rad_s" | "_rad_s2", true) => 1.0,
            ("_deg" | "_deg_s" | "_deg_s2", true) => DEG,
            ("_m" | "_m_s" | "_m_s2", false) => 1.0,
            _ => continue,
        };
        // The unit must fit the quantity's order (deg for roll, deg_s for its rate, …).
        let order = match q {
            Q::Roll | Q::Pitch | Q::Heave => "",
            Q::RollRate | Q::PitchRate | Q::HeaveRate => "_s",
            _ => "_s2",
        };
        if !unit.is_empty() && !unit.ends_with(order) || (order.is_empty() && unit.contains("_s")) {
            continue;
        }
        return Some(Column::Value(q, scale));
    }
    None
}

const KNOWN: &str = "t (s), roll / pitch (rad, or roll_deg …), heave (m), their _rate and _acc, \
surge_acc, sway_acc (m/s²)";

/// Read and clean a record (`name` for the report). Errors name the line and the column.
pub fn parse_csv(name: &str, text: &str, extend: Extend) -> Result<MotionRecord, RecordError> {
    let delimiter = sniff_delimiter(text);
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(text.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| err(Some(1), None, format!("header: {e}")))?
        .clone();
    let mut time_col = None;
    let mut cols: Vec<Option<(Q, f64)>> = Vec::with_capacity(headers.len());
    let mut seen = [false; QS.len()];
    for (k, h) in headers.iter().enumerate() {
        match column(h) {
            Some(Column::Time) if time_col.is_none() => {
                time_col = Some(k);
                cols.push(None);
            }
            Some(Column::Value(q, s)) if !seen[q.index()] => {
                seen[q.index()] = true;
                cols.push(Some((q, s)));
            }
            Some(_) => return Err(err(Some(1), Some(h), "given twice")),
            None => {
                return Err(err(
                    Some(1),
                    Some(h),
                    format!("unknown column; known: {KNOWN}"),
                ));
            }
        }
    }
    let time_col = time_col.ok_or_else(|| err(Some(1), None, "no time column (t)"))?;
    for q in [Q::Roll, Q::Pitch, Q::Heave] {
        if !seen[q.index()] {
            return Err(err(Some(1), Some(q.name()), "missing column"));
        }
    }

    let mut t: Vec<f64> = Vec::new();
    let mut lines: Vec<u64> = Vec::new();
    let mut v: Vec<Vec<f64>> = vec![Vec::new(); QS.len()];
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line());
            err(line, None, e.to_string())
        })?;
        let line = rec.position().map_or(0, |p| p.line());
        if t.len() >= MAX_ROWS {
            return Err(err(Some(line), None, format!("more than {MAX_ROWS} rows")));
        }
        let cell = |k: usize| -> Result<Option<f64>, RecordError> {
            let s = rec.get(k).unwrap_or("");
            if s.is_empty() || s.eq_ignore_ascii_case("nan") {
                return Ok(None);
            }
            match s.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(err(
                    Some(line),
                    Some(&headers[k]),
                    format!("not a number: {s:?}"),
                )),
            }
        };
        let Some(tk) = cell(time_col)? else {
            return Err(err(Some(line), Some(&headers[time_col]), "no time"));
        };
        if let Some(&prev) = t.last()
            && tk <= prev
        {
            return Err(err(
                Some(line),
                Some(&headers[time_col]),
                format!("time must increase: {tk} after {prev}"),
            ));
        }
        // A row with an empty cell is dropped: the spline bridges it as a gap.
        let mut row = [0.0; QS.len()];
        let mut complete = true;
        for (k, c) in cols.iter().enumerate() {
            if let Some((q, scale)) = c {
                match cell(k)? {
                    Some(x) => row[q.index()] = x * scale,
                    None => complete = false,
                }
            }
        }
        if !complete {
            continue;
        }
        check_units(&row, &seen, line, &headers, &cols)?;
        t.push(tk);
        lines.push(line);
        for (q, vals) in v.iter_mut().enumerate() {
            if seen[q] {
                vals.push(row[q]);
            }
        }
    }
    clean(name, t, &lines, v, seen, extend)
}

/// `;` or tab when the header has them and no comma (European spreadsheets, MRU loggers).
fn sniff_delimiter(text: &str) -> u8 {
    let header = text
        .lines()
        .find(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .unwrap_or("");
    if header.contains(',') {
        b','
    } else if header.contains(';') {
        b';'
    } else if header.contains('\t') {
        b'\t'
    } else {
        b','
    }
}

/// Radian columns holding degrees (or a ship on her beam ends) are refused, naming the
/// unit to use.
fn check_units(
    row: &[f64; QS.len()],
    seen: &[bool; QS.len()],
    line: u64,
    headers: &csv::StringRecord,
    cols: &[Option<(Q, f64)>],
) -> Result<(), RecordError> {
    let header_of = |q: Q| {
        cols.iter()
            .position(|c| c.is_some_and(|(x, _)| x == q))
            .map_or(q.name(), |k| &headers[k])
    };
    for (q, limit) in [(Q::Roll, MAX_ROLL_RAD), (Q::Pitch, MAX_PITCH_RAD)] {
        let x = row[q.index()];
        if seen[q.index()] && x.abs() > limit {
            let h = header_of(q);
            let hint = if h.ends_with("_deg") {
                String::new()
            } else {
                format!(" (in degrees? name the column {}_deg)", q.name())
            };
            return Err(err(
                Some(line),
                Some(h),
                format!(
                    "{:.1}° is beyond ±{:.0}°{hint}",
                    x.to_degrees(),
                    limit.to_degrees()
                ),
            ));
        }
    }
    let x = row[Q::Heave.index()];
    if x.abs() > 30.0 {
        return Err(err(
            Some(line),
            Some(header_of(Q::Heave)),
            format!("{x} m of heave (in cm or mm? give metres)"),
        ));
    }
    Ok(())
}

/// Spikes, gaps, resampling, derived columns, list: the record as the crowd feels it.
fn clean(
    name: &str,
    t: Vec<f64>,
    lines: &[u64],
    mut v: Vec<Vec<f64>>,
    seen: [bool; QS.len()],
    extend: Extend,
) -> Result<MotionRecord, RecordError> {
    let n = t.len();
    if n < 4 {
        return Err(err(
            None,
            None,
            format!("{n} complete rows; need at least 4"),
        ));
    }
    let duration = t[n - 1] - t[0];
    if duration < MIN_DURATION_S {
        return Err(err(
            None,
            None,
            format!("{duration} s long; need at least {MIN_DURATION_S} s"),
        ));
    }
    let mut dts: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let median_dt = median(&mut dts.clone());
    let rate = 1.0 / median_dt;
    if !(RATE_HZ.0..=RATE_HZ.1).contains(&rate) {
        return Err(err(
            None,
            None,
            format!("sampled at {rate:.3} Hz; give 1 to 100 Hz"),
        ));
    }
    // Gaps: intervals over 2.5 × the median (missing rows), bridged up to MAX_GAP_S.
    let (mut gaps, mut longest) = (0usize, 0.0f64);
    for (k, &d) in dts.iter().enumerate() {
        if d > 2.5 * median_dt {
            if d > MAX_GAP_S {
                return Err(err(
                    Some(lines[k + 1]),
                    None,
                    format!(
                        "a gap of {d} s after t = {} (longest bridged: {MAX_GAP_S} s)",
                        t[k]
                    ),
                ));
            }
            gaps += 1;
            longest = longest.max(d);
        }
    }
    let spikes: usize = QS
        .iter()
        .filter(|q| seen[q.index()])
        .map(|q| hampel(&mut v[q.index()], q.spike_floor()))
        .sum();
    dts.iter_mut().for_each(|d| *d = (*d - median_dt).abs());
    let uniform = dts.iter().all(|d| *d <= 1e-9 * median_dt.max(1.0));
    let complete = QS.iter().all(|q| seen[q.index()] || is_lateral(*q));
    let keep = uniform
        && gaps == 0
        && spikes == 0
        && complete
        && median_dt <= RESAMPLE_DT_S * (1.0 + 1e-6);

    let t0 = t[0];
    let (grid, dt): (Vec<f64>, f64) = if keep {
        (
            t.iter().map(|x| x - t0).collect(),
            duration / (n - 1) as f64,
        )
    } else {
        let dt = median_dt.min(RESAMPLE_DT_S);
        let m = (duration / dt).floor() as usize;
        ((0..=m).map(|i| i as f64 * dt).collect(), dt)
    };
    let mut out = vec![vec![0.0; grid.len()]; QS.len()];
    let mut derived = Vec::new();
    let rel: Vec<f64> = t.iter().map(|x| x - t0).collect();
    let fill = |dst: &mut Vec<f64>, src: &[f64]| {
        if keep {
            dst.copy_from_slice(src);
        } else {
            let sp = Spline::natural(&rel, src);
            for (o, &x) in dst.iter_mut().zip(&grid) {
                *o = sp.eval(x)[0];
            }
        }
    };
    for q in [Q::Roll, Q::Pitch, Q::Heave] {
        // Built only when a derivative is missing (never for a record kept as it is).
        let mut spline = None;
        fill(&mut out[q.index()], &v[q.index()]);
        for (dq, order) in [(q.rate(), 1usize), (q.acc(), 2usize)] {
            let Some(dq) = dq else { continue };
            if seen[dq.index()] {
                fill(&mut out[dq.index()], &v[dq.index()]);
            } else {
                derived.push(dq.name().to_string());
                let s = spline.get_or_insert_with(|| Spline::natural(&rel, &v[q.index()]));
                for (o, &x) in out[dq.index()].iter_mut().zip(&grid) {
                    *o = s.eval(x)[order];
                }
            }
        }
    }
    for q in [Q::SurgeAcc, Q::SwayAcc] {
        if seen[q.index()] {
            fill(&mut out[q.index()], &v[q.index()]);
        }
    }
    let at = |q: Q, i: usize| out[q.index()][i];
    let samples: Vec<MotionSample> = grid
        .iter()
        .enumerate()
        .map(|(i, &ti)| MotionSample {
            t: ti,
            roll: at(Q::Roll, i),
            roll_rate: at(Q::RollRate, i),
            roll_acc: at(Q::RollAcc, i),
            pitch: at(Q::Pitch, i),
            pitch_rate: at(Q::PitchRate, i),
            pitch_acc: at(Q::PitchAcc, i),
            heave: at(Q::Heave, i),
            heave_rate: at(Q::HeaveRate, i),
            heave_acc: at(Q::HeaveAcc, i),
            surge_acc: at(Q::SurgeAcc, i),
            sway_acc: at(Q::SwayAcc, i),
        })
        .collect();
    let series = MotionSeries { dt, samples };
    let mean = |f: fn(&MotionSample) -> f64| {
        series.samples.iter().map(f).sum::<f64>() / series.samples.len() as f64
    };
    let list_rad = [mean(|s| s.roll), mean(|s| s.pitch)];
    let info = RecordInfo {
        name: name.to_string(),
        id: None,
        rows: n,
        rate_hz: rate,
        duration_s: duration,
        series_rate_hz: 1.0 / dt,
        resampled: !keep,
        spikes_replaced: spikes,
        gaps_bridged: gaps,
        longest_gap_s: longest,
        derived,
        list_deg: list_rad.map(f64::to_degrees),
        roll_deg: Stat::of(
            series.samples.iter().map(|s| s.roll - list_rad[0]),
            1.0 / DEG,
        ),
        pitch_deg: Stat::of(
            series.samples.iter().map(|s| s.pitch - list_rad[1]),
            1.0 / DEG,
        ),
        heave_m: Stat::of(series.samples.iter().map(|s| s.heave), 1.0),
        extend,
    };
    Ok(MotionRecord {
        series,
        list_rad,
        list: Vec::new(),
        list_dt: 0.0,
        info,
    })
}

fn is_lateral(q: Q) -> bool {
    matches!(q, Q::SurgeAcc | Q::SwayAcc)
}

fn median(x: &mut [f64]) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    }
}

/// Hampel filter in place: a sample further than t · 1.4826 MAD (and than `floor`) from the
/// median of its ±k neighbours is replaced by that median. Returns how many were replaced.
fn hampel(x: &mut [f64], floor: f64) -> usize {
    let n = x.len();
    let src = x.to_vec();
    let mut window = Vec::with_capacity(2 * HAMPEL_HALF + 1);
    let mut replaced = 0;
    for i in 0..n {
        let (a, b) = (i.saturating_sub(HAMPEL_HALF), (i + HAMPEL_HALF + 1).min(n));
        window.clear();
        window.extend_from_slice(&src[a..b]);
        let med = median(&mut window);
        window.iter_mut().for_each(|w| *w = (*w - med).abs());
        let mad = median(&mut window);
        if (src[i] - med).abs() > (HAMPEL_T * 1.4826 * mad).max(floor) {
            x[i] = med;
            replaced += 1;
        }
    }
    replaced
}

/// Natural cubic spline through (x, y) (Burden & Faires, Numerical Analysis, alg. 3.4):
/// value, first and second derivative, continuous everywhere.
struct Spline<'a> {
    x: &'a [f64],
    y: &'a [f64],
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl<'a> Spline<'a> {
    fn natural(x: &'a [f64], y: &'a [f64]) -> Self {
        let n = x.len();
        let mut m = vec![0.0; n];
        if n >= 3 {
            // Tridiagonal system for the inner second derivatives (Thomas algorithm).
            let (mut c, mut d) = (vec![0.0; n], vec![0.0; n]);
            for i in 1..n - 1 {
                let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
                let rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
                let diag = 2.0 * (h0 + h1) - h0 * c[i - 1];
                c[i] = h1 / diag;
                d[i] = (rhs - h0 * d[i - 1]) / diag;
            }
            for i in (1..n - 1).rev() {
                m[i] = d[i] - c[i] * m[i + 1];
            }
        }
        Spline { x, y, m }
    }

    /// [s(t), s'(t), s''(t)], clamped to the knots' range.
    fn eval(&self, t: f64) -> [f64; 3] {
        let (x, y, m) = (self.x, self.y, &self.m);
        let n = x.len();
        let t = t.clamp(x[0], x[n - 1]);
        let i = match x.partition_point(|v| *v <= t) {
            0 => 0,
            k => (k - 1).min(n - 2),
        };
        let h = x[i + 1] - x[i];
        let (a, b) = ((x[i + 1] - t) / h, (t - x[i]) / h);
        let s = a * y[i]
            + b * y[i + 1]
            + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6.0;
        let ds = (y[i + 1] - y[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m[i]
            + (3.0 * b * b - 1.0) / 6.0 * h * m[i + 1];
        let dds = a * m[i] + b * m[i + 1];
        [s, ds, dds]
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(rows: impl Iterator<Item = String>, header: &str) -> String {
        let mut s = String::from(header);
        s.push('\n');
        for r in rows {
            s.push_str(&r);
            s.push('\n');
        }
        s
    }

    fn sine(rate_hz: f64, secs: f64) -> String {
        let dt = 1.0 / rate_hz;
        let n = (secs / dt) as usize;
        csv(
            (0..=n).map(|i| {
                let t = i as f64 * dt;
                let w = 2.0 * PI / 12.0;
                format!(
                    "{t},{},{},{}",
                    5.0 * (w * t).sin(),
                    0.0,
                    0.5 * (w * t).cos()
                )
            }),
            "t,roll_deg,pitch_deg,heave",
        )
    }

    #[test]
    fn derivatives_of_a_sine_at_1_hz() {
        // A 12 s roll of ±5° sampled at 1 Hz: the spline's rate and acceleration are the
        // sine's within a few per cent (Burden & Faires: error O(h⁴) in value).
        let r = parse_csv("s", &sine(1.0, 120.0), Extend::Mirror).unwrap();
        assert!(r.info.resampled);
        assert_eq!(r.series.dt, RESAMPLE_DT_S);
        let w = 2.0 * PI / 12.0;
        let a = 5.0 * DEG;
        for s in r
            .series
            .samples
            .iter()
            .filter(|s| s.t > 20.0 && s.t < 100.0)
        {
            assert!((s.roll - a * (w * s.t).sin()).abs() < 0.01 * a, "{s:?}");
            assert!((s.roll_rate - a * w * (w * s.t).cos()).abs() < 0.02 * a * w);
            assert!((s.roll_acc + a * w * w * (w * s.t).sin()).abs() < 0.06 * a * w * w);
        }
        assert!(r.info.derived.contains(&"roll_acc".to_string()));
    }

    #[test]
    fn spike_replaced_and_gap_bridged() {
        let mut text = sine(10.0, 60.0);
        text = text.replace("\n30,", "\n30,40,0,-0.5\n#");
        let mut lines: Vec<&str> = text.lines().collect();
        // Drop 1 s of rows (a gap of 1.1 s).
        lines.retain(|l| !l.starts_with("40.") && !l.starts_with("40,"));
        let r = parse_csv("s", &lines.join("\n"), Extend::Mirror).unwrap();
        assert_eq!(r.info.spikes_replaced, 1, "{:?}", r.info);
        assert_eq!(r.info.gaps_bridged, 1);
        assert!(r.info.roll_deg.max < 5.2, "{:?}", r.info.roll_deg);
    }

    #[test]
    fn bad_files_name_line_and_column() {
        let e = parse_csv(
            "x",
            "t,roll,pitch,heave\n0,0.1,0,0\n1,abc,0,0\n",
            Extend::Mirror,
        )
        .unwrap_err();
        assert_eq!(
            (e.line, e.column.as_deref()),
            (Some(3), Some("roll")),
            "{e}"
        );
        let e = parse_csv("x", "t,roll,pitch,heave\n0,10,0,0\n", Extend::Mirror).unwrap_err();
        assert!(e.to_string().contains("roll_deg"), "{e}");
        assert_eq!(e.line, Some(2));
        let e = parse_csv("x", "t,roll,pitch\n0,0,0\n", Extend::Mirror).unwrap_err();
        assert_eq!(e.column.as_deref(), Some("heave"));
        let e = parse_csv("x", "t,roll,pitch,heave,yaw\n", Extend::Mirror).unwrap_err();
        assert_eq!(e.column.as_deref(), Some("yaw"));
        let e = parse_csv(
            "x",
            "t,roll,pitch,heave\n0,0,0,0\n2,0,0,0\n1,0,0,0\n",
            Extend::Mirror,
        )
        .unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
        let long_gap: String = sine(10.0, 60.0)
            .lines()
            .filter(|l| !l.starts_with("3") || l.starts_with("30,"))
            .collect::<Vec<_>>()
            .join("\n");
        let e = parse_csv("x", &long_gap, Extend::Mirror).unwrap_err();
        assert!(e.message.contains("gap"), "{e}");
        let e = parse_csv("x", &sine(200.0, 10.0), Extend::Mirror).unwrap_err();
        assert!(e.message.contains("Hz"), "{e}");
    }

    #[test]
    fn mirror_is_continuous_and_repeat_periodic() {
        let r = parse_csv("s", &sine(20.0, 30.0), Extend::Mirror).unwrap();
        let s = r.over(100.0);
        assert!(s.duration() >= 100.0);
        for w in s.samples.windows(2) {
            assert!((w[1].roll - w[0].roll).abs() < 0.01, "{:?}", w);
        }
        let mut rep = r.clone();
        rep.info.extend = Extend::Repeat;
        let s = rep.over(100.0);
        let len = r.series.samples.len();
        assert_eq!(s.samples[len].roll, r.series.samples[0].roll);
    }

    #[test]
    fn list_is_the_mean() {
        let text = csv(
            (0..=100).map(|i| format!("{},10,1,0", i as f64 * 0.1)),
            "t;roll_deg;pitch_deg;heave".replace(';', ",").as_str(),
        );
        let r = parse_csv("s", &text, Extend::Mirror).unwrap();
        assert!((r.list_rad[0] - 10.0 * DEG).abs() < 1e-12);
        assert!(r.info.roll_deg.max < 1e-9);
    }
}
