//! Cleaning a read record: spikes, gaps, resampling, derived columns and its list.

use super::columns::{DEG, Q, QS};
use super::spline::Spline;
use super::{Extend, MAX_GAP_S, MotionRecord, RESAMPLE_DT_S, RecordError, RecordInfo, err};
use crate::sea::motion::{MotionSample, MotionSeries, Stat};

/// Slowest and fastest sample rates accepted [Hz] (MRUs log 1–100 Hz).
const RATE_HZ: (f64, f64) = (0.99, 101.0);
/// Shortest record [s].
const MIN_DURATION_S: f64 = 5.0;
/// Half-width of the Hampel window [samples] and its threshold in robust σ (Hampel 1974;
/// Pearson 2002: k = 3, t = 3, σ ≈ 1.4826 MAD).
const HAMPEL_HALF: usize = 3;
const HAMPEL_T: f64 = 3.0;

/// Spikes, gaps, resampling, derived columns, list: the record as the crowd feels it.
pub(super) fn clean(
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
