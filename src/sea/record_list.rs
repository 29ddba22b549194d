//! A measured record's list: the slow part of its roll and pitch, which the crowd walks
//! on, with the rest of the record as motion about it. A sinking ship's MRU log then
//! gives her growing list, and a rolling ship's log keeps its roll.

use crate::sea::record::{Extend, MotionRecord};

/// Width of the smoothing that takes a record's list, in roll periods: a Gaussian of
/// σ = T_φ / 2 passes 0.7 % of the motion at the roll frequency (H(f) = exp(−2π²σ²f²))
/// and has its half-power cut-off at 0.27 / T_φ, a quarter of the roll frequency: a
/// sinking ship's list passes, her roll does not.
pub const LIST_SIGMA_ROLL_PERIODS: f64 = 0.5;

impl MotionRecord {
    /// The record with its list: the slow part of roll and pitch, by a zero-phase
    /// low-pass tied to the roll period `roll_period_s` (`LIST_SIGMA_ROLL_PERIODS`): a
    /// Gaussian-weighted mean about each instant (symmetric, so no phase lag, and a ramp
    /// is kept as it is). Within 3σ (1.5 roll periods) of the record's ends the window is
    /// cut and renormalised: a ramp's list there lags by up to 0.8 σ of its growth, and up
    /// to 30 % of a roll amplitude leaks in at the very first and last instants.
    pub fn with_list(mut self, roll_period_s: f64) -> Self {
        let sigma = LIST_SIGMA_ROLL_PERIODS * roll_period_s;
        let src = &self.series.samples;
        let dt = self.series.dt;
        if src.len() < 2 || !sigma.is_finite() || sigma <= 0.0 {
            return self;
        }
        let duration = (src.len() - 1) as f64 * dt;
        // The list is slow: computed every σ/10 and read between by straight lines.
        let h = (sigma / 10.0).max(dt);
        let reach = (4.0 * sigma / dt).ceil() as isize;
        let n = (duration / h).floor() as usize + 1;
        self.list = (0..n)
            .map(|k| {
                let t = k as f64 * h;
                let c = (t / dt).round() as isize;
                let lo = (c - reach).max(0) as usize;
                let hi = ((c + reach) as usize).min(src.len() - 1);
                let (mut w_sum, mut roll, mut pitch) = (0.0, 0.0, 0.0);
                for s in &src[lo..=hi] {
                    let u = (s.t - t) / sigma;
                    let w = (-0.5 * u * u).exp();
                    w_sum += w;
                    roll += w * s.roll;
                    pitch += w * s.pitch;
                }
                [roll / w_sum, pitch / w_sum]
            })
            .collect();
        self.list_dt = h;
        self
    }

    /// The list at time t [rad]: the slow part of roll and pitch (`with_list`), continued
    /// past the record's end as `over` continues the record; the mean until computed.
    pub fn list_at(&self, t: f64) -> [f64; 2] {
        if self.list.is_empty() {
            return self.list_rad;
        }
        let len = self.series.samples.len();
        let duration = (len - 1) as f64 * self.series.dt;
        let u = match self.info.extend {
            Extend::Mirror => {
                let u = t.rem_euclid(2.0 * duration);
                if u > duration { 2.0 * duration - u } else { u }
            }
            Extend::Repeat => t.rem_euclid(len as f64 * self.series.dt).min(duration),
        };
        let x = u / self.list_dt;
        let k = (x.floor() as usize).min(self.list.len() - 1);
        let (a, b) = (self.list[k], self.list[(k + 1).min(self.list.len() - 1)]);
        let f = (x - k as f64).clamp(0.0, 1.0);
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sea::record::parse_csv;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    /// A record at 10 Hz over `secs`: roll = ramp(t) + a sine of period 12 s.
    fn record(secs: f64, ramp_deg_per_s: f64, roll_amp_deg: f64) -> MotionRecord {
        let mut text = String::from("t,roll_deg,pitch_deg,heave\n");
        let w = 2.0 * std::f64::consts::PI / 12.0;
        for i in 0..=(secs * 10.0) as usize {
            let t = i as f64 * 0.1;
            let roll = ramp_deg_per_s * t + roll_amp_deg * (w * t).sin();
            text.push_str(&format!("{t},{roll},0.5,0\n"));
        }
        parse_csv("r", &text, Extend::Mirror)
            .unwrap()
            .with_list(12.0)
    }

    #[test]
    fn a_sinking_ship_s_list_is_her_ramp_without_her_roll() {
        // 0 → 25° over 600 s with ±5° of roll on top; σ = 6 s. Inside, the ramp itself;
        // within one roll period of the ends it lags by at most 0.8 σ of its growth
        // (0.2°) and the roll leaks in by at most 30 % of its amplitude; from 3σ on it is
        // clean.
        let r = record(600.0, 25.0 / 600.0, 5.0);
        for k in 0..=600 {
            let t = k as f64;
            let [roll, pitch] = r.list_at(t);
            let want = 25.0 / 600.0 * t * DEG;
            let tol = if (18.0..=582.0).contains(&t) {
                0.05
            } else {
                0.2 + 0.3 * 5.0
            };
            let err = (roll - want).abs() / DEG;
            assert!(err < tol, "{t} s: {}° for {}°", roll / DEG, want / DEG);
            assert!((pitch - 0.5 * DEG).abs() < 1e-9);
        }
        // The mean (12.5°) is not the list.
        assert!((r.list_rad[0] / DEG - 12.5).abs() < 0.2);
    }

    #[test]
    fn a_rolling_ship_s_list_is_level() {
        let r = record(300.0, 0.0, 10.0);
        for k in 0..=300 {
            let t = k as f64;
            let tol = if (18.0..=282.0).contains(&t) {
                0.1
            } else {
                3.0
            };
            let list = r.list_at(t)[0] / DEG;
            assert!(list.abs() < tol, "{t} s: {list}°");
        }
    }

    #[test]
    fn past_its_end_the_list_follows_the_record_s_extension() {
        let r = record(100.0, 0.1, 0.0);
        // Mirrored: at 150 s the record reads as at 50 s.
        assert!((r.list_at(150.0)[0] - r.list_at(50.0)[0]).abs() < 1e-9);
        assert!((r.list_at(150.0)[0] - 5.0 * DEG).abs() < 0.05 * DEG);
    }
}
