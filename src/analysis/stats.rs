//! Descriptive statistics of a sample.

use serde::Serialize;

/// Min, mean, median, 90th / 95th percentile and max of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub min: f64,
    pub mean: f64,
    pub p50: f64,
    pub p90: f64,
    pub p95: f64,
    pub max: f64,
}

/// Percentile `q` in [0, 1] of sorted data, interpolating between order statistics
/// (Hyndman & Fan 1996, type 7, as numpy's default).
pub fn percentile_sorted(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len();
    if n == 1 {
        return sorted[0];
    }
    let h = (n - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Summary of a sample; `None` for an empty one. NaNs are ignored.
pub fn summarize(data: &[f64]) -> Option<Summary> {
    let mut v: Vec<f64> = data.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(Summary {
        min: v[0],
        mean: v.iter().sum::<f64>() / v.len() as f64,
        p50: percentile_sorted(&v, 0.5),
        p90: percentile_sorted(&v, 0.9),
        p95: percentile_sorted(&v, 0.95),
        max: v[v.len() - 1],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_match_numpy_type_7() {
        let d: Vec<f64> = (1..=10).map(f64::from).collect();
        let s = summarize(&d).unwrap();
        assert_eq!(s.p50, 5.5);
        assert!((s.p95 - 9.55).abs() < 1e-12);
        assert!((s.p90 - 9.1).abs() < 1e-12);
        assert_eq!((s.min, s.max, s.mean), (1.0, 10.0, 5.5));
    }
}
