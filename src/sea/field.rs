//! Irregular short-crested wave field: the Longuet-Higgins (1969) sum, the seed's eq. 8,
//!
//! ξ(x, y, t) = Σₙ aₙ cos(kₙ cos βₙ x + kₙ sin βₙ y − ωₙ t + φₙ),  aₙ = √(2 S(ω, β) Δω Δβ).
//!
//! Earth frame (DESIGN.md): x along the principal wave direction (waves travel towards
//! +x when `principal_direction_rad` = 0), y to the left of it, z up; βₙ is the direction
//! each harmonic travels *towards*, counter-clockwise from +x. SI units.
//!
//! Discretisation (documented in `docs/sea-and-motion.md`): `n_frequencies` equal-energy
//! frequency bins over [0.6 ωp, 3.5 ωp] × `n_directions` equal-width direction bins over
//! ±90° about the principal direction, energy of each cell = bin energy × integral of the
//! cos-2s spreading over the direction bin; inside its cell each harmonic takes a random
//! frequency and a random direction (so the record does not repeat, as the seed paper
//! randomises wave numbers inside each interval) and a random phase, all from
//! `ChaCha8Rng::seed_from_u64(seed)`. Default 40 × 7 = 280 harmonics.

use super::error::{SeaError, check_range_open_low};
use super::sea_state::{G, SeaSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// One regular wave component.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Harmonic {
    /// Amplitude aₙ [m].
    pub amplitude_m: f64,
    /// Angular frequency ωₙ [rad/s] (earth-fixed).
    pub omega_rad_s: f64,
    /// Wave number kₙ [rad/m] from the dispersion relation.
    pub k_rad_m: f64,
    /// Direction of travel βₙ [rad], from earth +x, counter-clockwise seen from above.
    pub direction_rad: f64,
    /// Phase φₙ [rad].
    pub phase_rad: f64,
}

/// How the spectrum is cut into harmonics.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FieldConfig {
    /// Number of equal-energy frequency bins (≥ 1).
    pub n_frequencies: usize,
    /// Number of direction bins (1 = long-crested, all energy along the principal direction).
    pub n_directions: usize,
    /// Lower frequency cut as a multiple of ωp (PM holds exp(−1.25/0.6⁴) ≈ 7e-5 of m0 below).
    pub omega_min_over_peak: f64,
    /// Upper frequency cut as a multiple of ωp (PM holds 1 − exp(−1.25/3.5⁴) ≈ 0.8 % of m0 above).
    pub omega_max_over_peak: f64,
    /// Half-width of the direction range about the principal direction [rad]
    /// (cos-2s with s = 10 holds 0.1 % of its energy beyond ±90°).
    pub direction_half_width_rad: f64,
    /// Principal direction of travel in the earth frame [rad] (0 = along +x).
    pub principal_direction_rad: f64,
    /// Water depth [m]; `None` = deep water (ω² = g k).
    pub depth_m: Option<f64>,
}

impl Default for FieldConfig {
    fn default() -> Self {
        Self {
            n_frequencies: 40,
            n_directions: 7,
            omega_min_over_peak: 0.6,
            omega_max_over_peak: 3.5,
            direction_half_width_rad: PI / 2.0,
            principal_direction_rad: 0.0,
            depth_m: None,
        }
    }
}

/// Wave number k [rad/m] for ω [rad/s]: deep water ω² = g k, or ω² = g k tanh(k h).
pub fn wave_number(omega_rad_s: f64, depth_m: Option<f64>) -> f64 {
    // deep-water dispersion ω² = g k (Airy)
    let k_deep = omega_rad_s * omega_rad_s / G;
    match depth_m {
        None => k_deep,
        Some(h) => {
            // finite-depth dispersion ω² = g k tanh(k h), Newton from the deep-water root
            let mut k = k_deep.max(omega_rad_s / (G * h).sqrt());
            for _ in 0..50 {
                let t = (k * h).tanh();
                let f = G * k * t - omega_rad_s * omega_rad_s;
                let df = G * t + G * k * h * (1.0 - t * t);
                let dk = f / df;
                k -= dk;
                if dk.abs() < 1e-14 * k {
                    break;
                }
            }
            k
        }
    }
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9; Numerical Recipes 3rd ed. §6.1).
pub fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection formula Γ(x)Γ(1−x) = π / sin(πx)
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// cos-2s directional spreading D(Δβ) [1/rad], normalised over (−π, π]:
/// D = Γ(s+1) / (2√π Γ(s+½)) · cos²ˢ(Δβ/2) (Longuet-Higgins, Cartwright & Smith 1963).
pub fn cos2s_spreading(delta_rad: f64, s: f64) -> f64 {
    // Longuet-Higgins et al. (1963) cos-2s normalisation
    let norm = (ln_gamma(s + 1.0) - ln_gamma(s + 0.5)).exp() / (2.0 * PI.sqrt());
    norm * (delta_rad / 2.0).cos().abs().powf(2.0 * s)
}

/// A frozen realisation of the sea surface (a list of harmonics).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct WaveField {
    harmonics: Vec<Harmonic>,
}

impl WaveField {
    /// Random-phase realisation of `sea`, cut as `cfg` says, from `seed`.
    /// A calm sea (Hs = 0) gives an empty field (exactly zero elevation).
    pub fn new(sea: &SeaSpec, cfg: &FieldConfig, seed: u64) -> Result<Self, SeaError> {
        sea.validate()?;
        validate_config(cfg)?;
        if sea.is_calm() {
            return Ok(Self::default());
        }
        let spec = sea.spectrum();
        let wp = spec.omega_peak();
        let (w_lo, w_hi) = (cfg.omega_min_over_peak * wp, cfg.omega_max_over_peak * wp);

        // Cumulative energy on a fine grid (trapezoid), then equal-energy bin edges.
        const NGRID: usize = 4000;
        let dw = (w_hi - w_lo) / NGRID as f64;
        let mut cum = vec![0.0; NGRID + 1];
        let mut prev = spec.s_omega(w_lo);
        for i in 1..=NGRID {
            let s = spec.s_omega(w_lo + i as f64 * dw);
            // trapezoid rule on the fine grid
            cum[i] = cum[i - 1] + 0.5 * (prev + s) * dw;
            prev = s;
        }
        let total = cum[NGRID];
        let nf = cfg.n_frequencies;
        let mut edges = Vec::with_capacity(nf + 1);
        edges.push(w_lo);
        let mut j = 0;
        for b in 1..nf {
            let target = total * b as f64 / nf as f64;
            while cum[j + 1] < target {
                j += 1;
            }
            let frac = (target - cum[j]) / (cum[j + 1] - cum[j]);
            edges.push(w_lo + (j as f64 + frac) * dw);
        }
        edges.push(w_hi);
        let bin_energy = total / nf as f64;

        // Direction bins and their share of the cos-2s spreading.
        let nd = cfg.n_directions;
        let half = cfg.direction_half_width_rad;
        let (dir_edges, weights) = if nd == 1 {
            (vec![0.0, 0.0], vec![1.0])
        } else {
            let width = 2.0 * half / nd as f64;
            let edges: Vec<f64> = (0..=nd).map(|i| -half + i as f64 * width).collect();
            let mut w: Vec<f64> = (0..nd)
                .map(|i| {
                    // Simpson's rule over the direction bin
                    let m = 32;
                    let h = width / m as f64;
                    let mut acc = 0.0;
                    for q in 0..=m {
                        let c = if q == 0 || q == m {
                            1.0
                        } else if q % 2 == 1 {
                            4.0
                        } else {
                            2.0
                        };
                        acc += c * cos2s_spreading(edges[i] + q as f64 * h, sea.spreading_s);
                    }
                    acc * h / 3.0
                })
                .collect();
            let sum: f64 = w.iter().sum();
            w.iter_mut().for_each(|x| *x /= sum);
            (edges, w)
        };

        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut harmonics = Vec::with_capacity(nf * nd);
        for i in 0..nf {
            for d in 0..nd {
                let w = edges[i] + rng.random::<f64>() * (edges[i + 1] - edges[i]);
                let du = rng.random::<f64>();
                let beta = dir_edges[d] + du * (dir_edges[d + 1] - dir_edges[d]);
                let phase = 2.0 * PI * rng.random::<f64>();
                // a = √(2 E) with E = S(ω,β) Δω Δβ the cell energy (Longuet-Higgins 1969)
                let amp = (2.0 * bin_energy * weights[d]).sqrt();
                harmonics.push(Harmonic {
                    amplitude_m: amp,
                    omega_rad_s: w,
                    k_rad_m: wave_number(w, cfg.depth_m),
                    direction_rad: cfg.principal_direction_rad + beta,
                    phase_rad: phase,
                });
            }
        }
        Ok(Self { harmonics })
    }

    /// A single regular (Airy) wave: amplitude [m], ω [rad/s], direction of travel [rad],
    /// phase [rad], deep water. Used for response sweeps.
    pub fn regular(amplitude_m: f64, omega_rad_s: f64, direction_rad: f64, phase_rad: f64) -> Self {
        Self::from_harmonics(vec![Harmonic {
            amplitude_m,
            omega_rad_s,
            k_rad_m: wave_number(omega_rad_s, None),
            direction_rad,
            phase_rad,
        }])
    }

    /// A field from explicit harmonics.
    pub fn from_harmonics(harmonics: Vec<Harmonic>) -> Self {
        Self { harmonics }
    }

    /// The harmonics.
    pub fn harmonics(&self) -> &[Harmonic] {
        &self.harmonics
    }

    /// Σ aₙ²/2 = m0 of the realisation [m²].
    pub fn variance(&self) -> f64 {
        self.harmonics
            .iter()
            .map(|h| 0.5 * h.amplitude_m * h.amplitude_m)
            .sum()
    }

    /// Elevation ξ [m] at earth-frame (x, y) [m], time t [s].
    pub fn elevation(&self, x: f64, y: f64, t: f64) -> f64 {
        self.elevation_and_slope(x, y, t).0
    }

    /// (ξ [m], ∂ξ/∂x, ∂ξ/∂y [-]) at earth-frame (x, y), time t.
    pub fn elevation_and_slope(&self, x: f64, y: f64, t: f64) -> (f64, f64, f64) {
        let (mut e, mut sx, mut sy) = (0.0, 0.0, 0.0);
        for h in &self.harmonics {
            let (sb, cb) = h.direction_rad.sin_cos();
            // Longuet-Higgins phase k·x − ωt + φ (seed eq. 8)
            let ph = h.k_rad_m * (cb * x + sb * y) - h.omega_rad_s * t + h.phase_rad;
            let (s, c) = ph.sin_cos();
            e += h.amplitude_m * c;
            sx -= h.amplitude_m * h.k_rad_m * cb * s;
            sy -= h.amplitude_m * h.k_rad_m * sb * s;
        }
        (e, sx, sy)
    }
}

fn validate_config(cfg: &FieldConfig) -> Result<(), SeaError> {
    if cfg.n_frequencies == 0 || cfg.n_frequencies > 2000 {
        return Err(SeaError::invalid(
            "n_frequencies",
            "must be >= 1 and <= 2000",
            cfg.n_frequencies as f64,
        ));
    }
    if cfg.n_directions == 0 || cfg.n_directions > 360 {
        return Err(SeaError::invalid(
            "n_directions",
            "must be >= 1 and <= 360",
            cfg.n_directions as f64,
        ));
    }
    check_range_open_low("omega_min_over_peak", cfg.omega_min_over_peak, 0.0, 1.0)?;
    if !(cfg.omega_max_over_peak.is_finite()
        && cfg.omega_max_over_peak > 1.0
        && cfg.omega_max_over_peak <= 10.0)
    {
        return Err(SeaError::invalid(
            "omega_max_over_peak",
            "must be > 1 and <= 10",
            cfg.omega_max_over_peak,
        ));
    }
    check_range_open_low(
        "direction_half_width_rad",
        cfg.direction_half_width_rad,
        0.0,
        PI,
    )?;
    if !cfg.principal_direction_rad.is_finite() {
        return Err(SeaError::invalid(
            "principal_direction_rad",
            "must be finite",
            cfg.principal_direction_rad,
        ));
    }
    if let Some(h) = cfg.depth_m {
        check_range_open_low("depth_m", h, 0.0, 1.0e4)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreading_is_normalised() {
        for s in [1.0, 10.0, 25.0] {
            let n = 20000;
            let h = 2.0 * PI / n as f64;
            let sum: f64 = (0..n)
                .map(|i| cos2s_spreading(-PI + (i as f64 + 0.5) * h, s) * h)
                .sum();
            assert!((sum - 1.0).abs() < 1e-9, "s={s}: {sum}");
        }
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(0.5) - PI.sqrt().ln()).abs() < 1e-12);
    }

    #[test]
    fn dispersion() {
        let w = 2.0 * PI / 10.0;
        // λ = g T²/2π ≈ 1.56 T² in deep water
        assert!((2.0 * PI / wave_number(w, None) - 156.1).abs() < 0.1);
        let k = wave_number(w, Some(20.0));
        assert!((G * k * (k * 20.0).tanh() - w * w).abs() < 1e-12);
        assert!(k > wave_number(w, None));
    }

    #[test]
    fn energy_is_conserved_and_calm_is_empty() {
        let sea = SeaSpec::jonswap(7.0, 10.0).unwrap();
        let f = WaveField::new(&sea, &FieldConfig::default(), 1).unwrap();
        assert_eq!(f.harmonics().len(), 280);
        let m0 = f.variance();
        // 4√m0 within 1 % of Hs (JONSWAP +0.12 %, truncation −0.4 %)
        assert!(
            (4.0 * m0.sqrt() / 7.0 - 1.0).abs() < 0.01,
            "{}",
            4.0 * m0.sqrt()
        );
        let calm = WaveField::new(&SeaSpec::calm(), &FieldConfig::default(), 1).unwrap();
        assert!(calm.harmonics().is_empty());
        assert_eq!(calm.elevation(3.0, 4.0, 5.0), 0.0);
    }

    #[test]
    fn slopes_match_finite_differences() {
        let sea = SeaSpec::jonswap(3.0, 7.0).unwrap();
        let f = WaveField::new(&sea, &FieldConfig::default(), 7).unwrap();
        let (x, y, t, h) = (12.0, -30.0, 100.0, 1e-4);
        let (_, sx, sy) = f.elevation_and_slope(x, y, t);
        let fx = (f.elevation(x + h, y, t) - f.elevation(x - h, y, t)) / (2.0 * h);
        let fy = (f.elevation(x, y + h, t) - f.elevation(x, y - h, t)) / (2.0 * h);
        assert!((sx - fx).abs() < 1e-6 && (sy - fy).abs() < 1e-6);
    }
}
