//! Encounter frequency and period: the waves as the moving ship meets them (Lloyd 1989).

use crate::sea::sea_state::G;
use std::f64::consts::PI;

/// Lloyd's (1989) wave heading μ (0 following, π head) from the off-bow angle χ (0 head).
pub fn lloyd_mu(heading_off_bow_rad: f64) -> f64 {
    // χ = 0 (waves from ahead) ↔ μ = 180°
    PI - heading_off_bow_rad
}

/// Encounter frequency ω_e = ω − (ω²/g) V cos μ [rad/s], deep water (Lloyd 1989);
/// negative when a following sea overtakes the ship slower than it moves.
pub fn encounter_frequency(omega_rad_s: f64, speed_m_s: f64, heading_off_bow_rad: f64) -> f64 {
    // Lloyd (1989): ω_e = ω − ω² V cos μ / g
    omega_rad_s - omega_rad_s * omega_rad_s / G * speed_m_s * lloyd_mu(heading_off_bow_rad).cos()
}

/// Encounter period 2π/|ω_e| [s] at the spectral peak ωp = 2π/Tp (∞ when ω_e = 0).
pub fn encounter_period_at_peak(tp_s: f64, speed_m_s: f64, heading_off_bow_rad: f64) -> f64 {
    let we = encounter_frequency(2.0 * PI / tp_s, speed_m_s, heading_off_bow_rad);
    if we == 0.0 {
        f64::INFINITY
    } else {
        2.0 * PI / we.abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sea::hull::KNOT_M_S;

    #[test]
    fn encounter_reference_example() {
        // sea.md: 19 kn, Tp 10 s → 6.15 s head, 26.7 s following, 10.0 s beam
        let v = 19.0 * KNOT_M_S;
        assert!((encounter_period_at_peak(10.0, v, 0.0) - 6.15).abs() < 0.01);
        assert!((encounter_period_at_peak(10.0, v, PI) - 26.7).abs() < 0.1);
        assert!((encounter_period_at_peak(10.0, v, PI / 2.0) - 10.0).abs() < 1e-9);
        assert!((lloyd_mu(0.0) - PI).abs() < 1e-15);
    }
}
