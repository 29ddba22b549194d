//! Reading a record's CSV: header, rows, units; errors name the line and the column.

use std::f64::consts::PI;

use super::clean::clean;
use super::columns::{Column, KNOWN, Q, QS, column};
use super::{Extend, MAX_ROWS, MotionRecord, RecordError, err};

/// Largest angles of a ship still afloat and upright enough to walk [rad]: larger values in
/// a radian column are taken for degrees and refused.
const MAX_ROLL_RAD: f64 = 60.0 * PI / 180.0;
const MAX_PITCH_RAD: f64 = 30.0 * PI / 180.0;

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
