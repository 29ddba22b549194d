//! Wave spectra: Pierson–Moskowitz / Bretschneider and JONSWAP, in frequency f [Hz]
//! and angular frequency ω [rad/s], plus spectral moments on a grid.
//!
//! Forms as in IEC TS 62600-2 Annex C.2, coded as in MHKiT 1.1.2
//! (`pierson_moskowitz_spectrum`, `jonswap_spectrum`); `tests/physics/sea_motion.rs`
//! checks point values against MHKiT to 1e-9 relative.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Default JONSWAP peak enhancement factor γ (Hasselmann et al. 1973).
pub const JONSWAP_GAMMA_DEFAULT: f64 = 3.3;
/// JONSWAP peak width σ for f ≤ fp (Hasselmann et al. 1973).
pub const JONSWAP_SIGMA_LOW: f64 = 0.07;
/// JONSWAP peak width σ for f > fp (Hasselmann et al. 1973).
pub const JONSWAP_SIGMA_HIGH: f64 = 0.09;

/// Which spectral shape a sea state uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumKind {
    /// Two-parameter Pierson–Moskowitz / Bretschneider (ITTC) spectrum.
    PiersonMoskowitz,
    /// JONSWAP: PM times a peak enhancement γ^r, normalised by (1 − 0.287 ln γ).
    #[default]
    Jonswap,
}

/// Pierson–Moskowitz / Bretschneider S(f) [m²/Hz] for Hs [m], Tp [s] at f [Hz].
///
/// IEC TS 62600-2 C.2: S(f) = 5/16 Hs² fp⁴ f⁻⁵ exp(−5/4 (fp/f)⁴), fp = 1/Tp.
/// Returns 0 for f ≤ 0 (the limit) and for Hs = 0.
pub fn pm_s_f(f_hz: f64, hs_m: f64, tp_s: f64) -> f64 {
    if f_hz <= 0.0 || hs_m == 0.0 {
        return 0.0;
    }
    let fp = 1.0 / tp_s;
    // IEC TS 62600-2 C.2 (MHKiT pierson_moskowitz_spectrum)
    5.0 / 16.0 * hs_m * hs_m * fp.powi(4) * f_hz.powi(-5) * (-1.25 * (fp / f_hz).powi(4)).exp()
}

/// JONSWAP S(f) [m²/Hz] for Hs [m], Tp [s], peak enhancement γ at f [Hz].
///
/// IEC TS 62600-2 C.2 / MHKiT `jonswap_spectrum`: S = (1 − 0.287 ln γ) S_PM γ^r,
/// r = exp(−(f − fp)² / (2 σ² fp²)), σ = 0.07 for f ≤ fp else 0.09.
/// The (1 − 0.287 ln γ) normalisation is approximate: Hm0 ≈ 1.0012 Hs at γ = 3.3.
pub fn jonswap_s_f(f_hz: f64, hs_m: f64, tp_s: f64, gamma: f64) -> f64 {
    if f_hz <= 0.0 || hs_m == 0.0 {
        return 0.0;
    }
    let fp = 1.0 / tp_s;
    let sigma = if f_hz <= fp {
        JONSWAP_SIGMA_LOW
    } else {
        JONSWAP_SIGMA_HIGH
    };
    // IEC TS 62600-2 C.2 (MHKiT jonswap_spectrum): peak-enhancement exponent r
    let r = (-(f_hz - fp).powi(2) / (2.0 * sigma * sigma * fp * fp)).exp();
    (1.0 - 0.287 * gamma.ln()) * pm_s_f(f_hz, hs_m, tp_s) * gamma.powf(r)
}

/// A one-dimensional (frequency) wave spectrum with its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spectrum {
    /// Shape.
    pub kind: SpectrumKind,
    /// Significant wave height Hs [m].
    pub hs_m: f64,
    /// Peak period Tp [s].
    pub tp_s: f64,
    /// JONSWAP γ (ignored for PM).
    pub gamma: f64,
}

impl Spectrum {
    /// Pierson–Moskowitz / Bretschneider spectrum.
    pub fn pierson_moskowitz(hs_m: f64, tp_s: f64) -> Self {
        Self {
            kind: SpectrumKind::PiersonMoskowitz,
            hs_m,
            tp_s,
            gamma: 1.0,
        }
    }

    /// JONSWAP spectrum with peak enhancement γ (3.3 is the usual default).
    pub fn jonswap(hs_m: f64, tp_s: f64, gamma: f64) -> Self {
        Self {
            kind: SpectrumKind::Jonswap,
            hs_m,
            tp_s,
            gamma,
        }
    }

    /// S(f) [m²/Hz] at f [Hz].
    pub fn s_f(&self, f_hz: f64) -> f64 {
        match self.kind {
            SpectrumKind::PiersonMoskowitz => pm_s_f(f_hz, self.hs_m, self.tp_s),
            SpectrumKind::Jonswap => jonswap_s_f(f_hz, self.hs_m, self.tp_s, self.gamma),
        }
    }

    /// S(ω) [m²·s/rad] at ω [rad/s]: S(ω) = S(f)/2π with f = ω/2π (energy conserved).
    pub fn s_omega(&self, omega_rad_s: f64) -> f64 {
        // change of variable f = ω/2π, S(ω) dω = S(f) df
        self.s_f(omega_rad_s / (2.0 * PI)) / (2.0 * PI)
    }

    /// Peak angular frequency ωp = 2π/Tp [rad/s].
    pub fn omega_peak(&self) -> f64 {
        2.0 * PI / self.tp_s
    }
}

/// Spectral moment m_n = Σ fᵢⁿ S(fᵢ) Δfᵢ [m²·Hzⁿ] with MHKiT's rule.
///
/// MHKiT 1.1.2 `frequency_moment` is a plain (rectangle) sum, not a trapezoid:
/// Δfᵢ = fᵢ − fᵢ₋₁ and Δf₀ = f₁ − f₀, every point weighted fully. The test in
/// `tests/physics/sea_motion.rs` shows this reproduces MHKiT's m0, m1, m2 to ~1e-14 where a
/// trapezoid is off by ~1e-6 in m2. `f` and `s` must have the same length ≥ 2.
pub fn frequency_moment(f_hz: &[f64], s: &[f64], n: i32) -> f64 {
    assert_eq!(
        f_hz.len(),
        s.len(),
        "frequency_moment: f and S lengths differ"
    );
    assert!(
        f_hz.len() >= 2,
        "frequency_moment: need at least two points"
    );
    let mut m = 0.0;
    for i in 0..f_hz.len() {
        // MHKiT frequency_moment: delta_f = diff(f), with delta_f[0] = f[1] - f[0]
        let df = if i == 0 {
            f_hz[1] - f_hz[0]
        } else {
            f_hz[i] - f_hz[i - 1]
        };
        m += f_hz[i].powi(n) * s[i] * df;
    }
    m
}

/// Trapezoid-rule moment, only to show (in the tests) that MHKiT does *not* use it.
pub fn trapezoid_moment(f_hz: &[f64], s: &[f64], n: i32) -> f64 {
    assert_eq!(
        f_hz.len(),
        s.len(),
        "trapezoid_moment: f and S lengths differ"
    );
    let mut m = 0.0;
    for i in 1..f_hz.len() {
        // trapezoid rule on each interval
        m += 0.5
            * (f_hz[i].powi(n) * s[i] + f_hz[i - 1].powi(n) * s[i - 1])
            * (f_hz[i] - f_hz[i - 1]);
    }
    m
}

/// The MHKiT reference grid f = Δf, 2Δf, …, f_max [Hz] (numpy `arange(0, f_max+Δf/2, Δf)`
/// with f = 0 dropped, values computed as i·Δf like numpy does).
pub fn uniform_grid(df_hz: f64, f_max_hz: f64) -> Vec<f64> {
    let n = (f_max_hz / df_hz + 0.5).floor() as usize;
    (1..=n).map(|i| i as f64 * df_hz).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pm_area_is_hs2_over_16() {
        // PM integrates to Hs²/16 over (0, ∞) (closed form); check the grid sum.
        let f = uniform_grid(0.0005, 5.0);
        let sp = Spectrum::pierson_moskowitz(4.0, 9.0);
        let s: Vec<f64> = f.iter().map(|&x| sp.s_f(x)).collect();
        let m0 = frequency_moment(&f, &s, 0);
        assert!((m0 / 1.0 - 1.0).abs() < 1e-4, "m0 = {m0}");
    }

    #[test]
    fn omega_form_conserves_energy() {
        let sp = Spectrum::jonswap(3.0, 7.0, 3.3);
        let w = 0.9;
        assert!((sp.s_omega(w) * 2.0 * PI - sp.s_f(w / (2.0 * PI))).abs() < 1e-15);
        assert_eq!(sp.s_f(0.0), 0.0);
        assert_eq!(Spectrum::jonswap(0.0, 7.0, 3.3).s_f(0.1), 0.0);
    }
}
