//! Record analysis: standard deviation, Welch periodogram (rustfft), spectral peak,
//! mean zero-up-crossing period. Used by the report and by the tests.

use rustfft::{FftPlanner, num_complex::Complex};
use std::f64::consts::PI;

/// Population standard deviation of a record (mean removed).
pub fn std_dev(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
}

/// One-sided Welch PSD [unit²/Hz] of a record sampled every `dt` [s]: Hann-windowed
/// segments of `seg_len` samples with 50 % overlap, averaged (Welch 1967).
/// Returns (f [Hz], S(f)). The PSD integrates (Σ S Δf) to the variance.
pub fn welch_psd(x: &[f64], dt: f64, seg_len: usize) -> (Vec<f64>, Vec<f64>) {
    let seg_len = seg_len.min(x.len()).max(2);
    let step = (seg_len / 2).max(1);
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    // Hann window (Welch 1967 uses a data window; Hann is the usual choice)
    let w: Vec<f64> = (0..seg_len)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg_len as f64).cos())
        .collect();
    let u: f64 = w.iter().map(|v| v * v).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(seg_len);
    let nf = seg_len / 2 + 1;
    let mut acc = vec![0.0; nf];
    let mut buf = vec![Complex::new(0.0, 0.0); seg_len];
    let mut nseg = 0usize;
    let mut start = 0;
    while start + seg_len <= x.len() {
        for i in 0..seg_len {
            buf[i] = Complex::new((x[start + i] - mean) * w[i], 0.0);
        }
        fft.process(&mut buf);
        for (k, a) in acc.iter_mut().enumerate() {
            // one-sided periodogram |X|² dt / Σw², doubled except at DC and Nyquist
            let scale = if k == 0 || (seg_len.is_multiple_of(2) && k == seg_len / 2) {
                1.0
            } else {
                2.0
            };
            *a += scale * buf[k].norm_sqr() * dt / u;
        }
        nseg += 1;
        start += step;
    }
    let nseg = nseg.max(1) as f64;
    let df = 1.0 / (seg_len as f64 * dt);
    let f = (0..nf).map(|k| k as f64 * df).collect();
    (f, acc.into_iter().map(|a| a / nseg).collect())
}

/// Frequency [Hz] of the largest PSD value after a centred moving average of
/// `2 * half_width + 1` bins (DC excluded).
pub fn peak_frequency(f: &[f64], s: &[f64], half_width: usize) -> f64 {
    let n = s.len();
    let mut best = (0.0, f64::NEG_INFINITY);
    for (k, &fk) in f.iter().enumerate().take(n).skip(1) {
        let lo = k.saturating_sub(half_width).max(1);
        let hi = (k + half_width).min(n - 1);
        let m = s[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64;
        if m > best.1 {
            best = (fk, m);
        }
    }
    best.0
}

/// Mean zero-up-crossing period [s] of a record sampled every `dt` [s] (mean removed);
/// `f64::INFINITY` with fewer than two up-crossings.
pub fn mean_upcrossing_period(x: &[f64], dt: f64) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let mut first = None;
    let mut last = 0.0;
    let mut count = 0usize;
    for i in 1..x.len() {
        let (a, b) = (x[i - 1] - mean, x[i] - mean);
        if a < 0.0 && b >= 0.0 {
            // linear interpolation of the crossing time
            let t = (i - 1) as f64 * dt + dt * (-a) / (b - a);
            if first.is_none() {
                first = Some(t);
            } else {
                count += 1;
            }
            last = t;
        }
    }
    match first {
        Some(t0) if count > 0 => (last - t0) / count as f64,
        _ => f64::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welch_of_sine() {
        let dt = 0.5;
        let x: Vec<f64> = (0..8192)
            .map(|i| 2.0 * (2.0 * PI * 0.1 * i as f64 * dt).cos())
            .collect();
        let (f, s) = welch_psd(&x, dt, 1024);
        let var: f64 = s.iter().sum::<f64>() * (f[1] - f[0]);
        assert!((var / 2.0 - 1.0).abs() < 0.01, "{var}");
        assert!((peak_frequency(&f, &s, 0) - 0.1).abs() < 0.002);
        assert!((mean_upcrossing_period(&x, dt) - 10.0).abs() < 1e-6);
        assert!((std_dev(&x) - 2f64.sqrt()).abs() < 1e-3);
    }
}
