//! Sea states: the documented points table (0–9) and the validated `SeaSpec`.
//!
//! Table (one scale, the Russian GUGMS "points" scale the seed paper uses). The scale's
//! heights are h3 %, the height exceeded by 3 % of the waves (Морской энциклопедический
//! словарь, vol. 1, "Интенсивность волнения"); the table's Hs is h3 % / 1.324 (Rayleigh).
//! The 5, 7, 9 rows keep the seed's Table 2 heights as h3 % and its periods (2–3.5 m /
//! 7 s; 6–8.5 m / 10 s; ≥ 11 m / 16 s); see `docs/sea-and-motion.md`.

use super::error::{SeaError, check_range};
use super::spectrum::{JONSWAP_GAMMA_DEFAULT, Spectrum, SpectrumKind};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Gravity [m/s²] (DESIGN.md: g = 9.81).
pub const G: f64 = 9.81;

/// Default cos-2s spreading exponent: s = 10 for wind seas (Mitsuyasu 1975; Goda's s_max = 10).
pub const SPREADING_S_DEFAULT: f64 = 10.0;

/// h3 % / Hs in a Rayleigh sea: √(ln(1/0.03)/2) = 1.324 (the height exceeded by 3 % of
/// the waves over H1/3; Longuet-Higgins 1952's Rayleigh law of wave heights).
pub const H3_PERCENT_OVER_HS: f64 = 1.324;

/// One row of the sea-state table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SeaStateRow {
    /// Sea state in points (GUGMS scale).
    pub points: u8,
    /// The scale's range of h3 % [m] (upper = `f64::INFINITY` for 9 points).
    pub h3_range_m: (f64, f64),
    /// Representative h3 % [m], within the range.
    pub h3_m: f64,
    /// Representative significant wave height Hs = h3 % / 1.324 [m].
    pub hs_m: f64,
    /// Peak period [s].
    pub tp_s: f64,
}

/// The points → (Hs, Tp) table. Representative h3 %: the middle of the GUGMS range, except
/// the seed's rows 5 (3.0 m, within 2–3.5, rounded up from 2.75 to the MHKiT reference
/// case), 7 (7.0 m, within 6–8.5) and 9 (12 m, just above the open lower bound 11 m).
/// Tp: the seed's 7, 10, 16 s for 5/7/9; 1–4 keep the 5-point row's steepness,
/// Tp = 4.04 √h3 (7/√3); 6 and 8 interpolate Tp linearly in h3 between seed rows.
/// Hs = h3 / 1.324 leaves the periods unchanged (both rules scale with the height).
/// Calm (0) has Hs = 0; its Tp is irrelevant (set to 1 s to pass validation).
pub const SEA_STATE_TABLE: [SeaStateRow; 10] = [
    row(0, 0.0, 0.0, 0.0, 1.0),
    row(1, 0.0, 0.25, 0.125, 1.4),
    row(2, 0.25, 0.75, 0.5, 2.9),
    row(3, 0.75, 1.25, 1.0, 4.0),
    row(4, 1.25, 2.0, 1.6, 5.1),
    row(5, 2.0, 3.5, 3.0, 7.0),
    row(6, 3.5, 6.0, 4.75, 8.3),
    row(7, 6.0, 8.5, 7.0, 10.0),
    row(8, 8.5, 11.0, 9.75, 13.3),
    row(9, 11.0, f64::INFINITY, 12.0, 16.0),
];

const fn row(points: u8, lo: f64, hi: f64, h3_m: f64, tp_s: f64) -> SeaStateRow {
    SeaStateRow {
        points,
        h3_range_m: (lo, hi),
        h3_m,
        hs_m: h3_m / H3_PERCENT_OVER_HS,
        tp_s,
    }
}

/// A sea state as the wave field needs it. The principal wave direction is not part of
/// it: the field puts it along earth x and the ship heading is given relative to it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeaSpec {
    /// Significant wave height Hs = 4√m0 [m], 0..=20.
    pub hs_m: f64,
    /// Peak period Tp [s], 1..=30.
    pub tp_s: f64,
    /// Spectral shape.
    pub spectrum: SpectrumKind,
    /// JONSWAP γ, 1..=10 (unused for PM).
    pub gamma: f64,
    /// cos-2s spreading exponent s, 0..=100 (larger = more long-crested).
    pub spreading_s: f64,
}

impl SeaSpec {
    /// The table row for `points` (0–9): JONSWAP γ = 3.3, s = 10 for all rows.
    pub fn from_points(points: u8) -> Result<Self, SeaError> {
        let row = SEA_STATE_TABLE.get(points as usize).ok_or_else(|| {
            SeaError::invalid("points", "must be an integer 0..=9", points as f64)
        })?;
        Self::new(
            row.hs_m,
            row.tp_s,
            SpectrumKind::Jonswap,
            JONSWAP_GAMMA_DEFAULT,
            SPREADING_S_DEFAULT,
        )
    }

    /// A validated sea state from its parameters.
    pub fn new(
        hs_m: f64,
        tp_s: f64,
        spectrum: SpectrumKind,
        gamma: f64,
        spreading_s: f64,
    ) -> Result<Self, SeaError> {
        let s = Self {
            hs_m,
            tp_s,
            spectrum,
            gamma,
            spreading_s,
        };
        s.validate()?;
        Ok(s)
    }

    /// JONSWAP γ = 3.3, s = 10 from Hs [m] and Tp [s].
    pub fn jonswap(hs_m: f64, tp_s: f64) -> Result<Self, SeaError> {
        Self::new(
            hs_m,
            tp_s,
            SpectrumKind::Jonswap,
            JONSWAP_GAMMA_DEFAULT,
            SPREADING_S_DEFAULT,
        )
    }

    /// Calm sea (Hs = 0): exactly zero motion.
    pub fn calm() -> Self {
        Self {
            hs_m: 0.0,
            tp_s: 1.0,
            spectrum: SpectrumKind::Jonswap,
            gamma: JONSWAP_GAMMA_DEFAULT,
            spreading_s: SPREADING_S_DEFAULT,
        }
    }

    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SeaError> {
        check_range("hs_m", self.hs_m, 0.0, 20.0)?;
        check_range("tp_s", self.tp_s, 1.0, 30.0)?;
        check_range("gamma", self.gamma, 1.0, 10.0)?;
        check_range("spreading_s", self.spreading_s, 0.0, 100.0)?;
        // Michell's limiting steepness H/λ = 1/7, λp = g Tp²/2π (deep water)
        let lambda_p = G * self.tp_s * self.tp_s / (2.0 * PI);
        if self.hs_m > lambda_p / 7.0 {
            return Err(SeaError::invalid(
                "hs_m",
                format!(
                    "must be <= 1/7 of the peak wavelength ({:.3} m for tp_s = {}) (breaking limit)",
                    lambda_p / 7.0,
                    self.tp_s
                ),
                self.hs_m,
            ));
        }
        Ok(())
    }

    /// The frequency spectrum of this sea state.
    pub fn spectrum(&self) -> Spectrum {
        match self.spectrum {
            SpectrumKind::PiersonMoskowitz => Spectrum::pierson_moskowitz(self.hs_m, self.tp_s),
            SpectrumKind::Jonswap => Spectrum::jonswap(self.hs_m, self.tp_s, self.gamma),
        }
    }

    /// True for a calm sea (Hs = 0).
    pub fn is_calm(&self) -> bool {
        self.hs_m == 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_rows_kept() {
        for (p, lo, hi, tp) in [
            (5u8, 2.0, 3.5, 7.0),
            (7, 6.0, 8.5, 10.0),
            (9, 11.0, 1e9, 16.0),
        ] {
            let s = SeaSpec::from_points(p).unwrap();
            let h3 = s.hs_m * H3_PERCENT_OVER_HS;
            assert!(h3 >= lo && h3 <= hi, "{p}: {}", s.hs_m);
            assert_eq!(s.tp_s, tp);
        }
        for p in 0..=9 {
            let r = SEA_STATE_TABLE[p as usize];
            assert_eq!(r.points, p);
            assert!(r.h3_m >= r.h3_range_m.0 && r.h3_m <= r.h3_range_m.1);
            assert!((r.hs_m * H3_PERCENT_OVER_HS - r.h3_m).abs() < 1e-12);
            SeaSpec::from_points(p).unwrap();
        }
        assert!(SeaSpec::from_points(0).unwrap().is_calm());
    }

    #[test]
    fn h3_over_hs_is_rayleighs() {
        // P(H > h) = e^{−2 h²/Hs²} = 0.03 (Rayleigh heights, Longuet-Higgins 1952)
        let rayleigh = ((1.0f64 / 0.03).ln() / 2.0).sqrt();
        assert!((H3_PERCENT_OVER_HS - rayleigh).abs() < 5e-4, "{rayleigh}");
        // 7 points: the scale's 6–8.5 m of h3 % is Hs 4.5–6.4 m
        let s7 = SeaSpec::from_points(7).unwrap();
        assert!((s7.hs_m - 5.29).abs() < 0.01, "{}", s7.hs_m);
    }

    #[test]
    fn validation_names_field() {
        let e = SeaSpec::jonswap(-1.0, 7.0).unwrap_err();
        assert_eq!(e.to_string(), "hs_m: must be >= 0 and <= 20, got -1");
        assert_eq!(e.field(), Some("hs_m"));
        assert_eq!(
            SeaSpec::jonswap(3.0, f64::NAN).unwrap_err().field(),
            Some("tp_s")
        );
        let e = SeaSpec::new(3.0, 7.0, SpectrumKind::Jonswap, 0.5, 10.0).unwrap_err();
        assert_eq!(e.field(), Some("gamma"));
        let e = SeaSpec::new(3.0, 7.0, SpectrumKind::Jonswap, 3.3, -2.0).unwrap_err();
        assert_eq!(e.field(), Some("spreading_s"));
        assert_eq!(
            SeaSpec::from_points(10).unwrap_err().field(),
            Some("points")
        );
        // too steep: Hs 10 m at Tp 4 s (λp = 25 m)
        assert_eq!(
            SeaSpec::jonswap(10.0, 4.0).unwrap_err().field(),
            Some("hs_m")
        );
    }
}
