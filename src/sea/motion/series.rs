//! Sampled ship motion: one instant, the series the crowd interpolates, its statistics, CSV.

use serde::Serialize;
use std::f64::consts::PI;

/// Ship motion at one instant (rad, rad/s, rad/s², m, m/s, m/s²).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize)]
pub struct MotionSample {
    /// Time [s].
    pub t: f64,
    /// Roll θ [rad], > 0 = starboard down.
    pub roll: f64,
    /// dθ/dt [rad/s].
    pub roll_rate: f64,
    /// d²θ/dt² [rad/s²].
    pub roll_acc: f64,
    /// Pitch ψ [rad], > 0 = bow down.
    pub pitch: f64,
    /// dψ/dt [rad/s].
    pub pitch_rate: f64,
    /// d²ψ/dt² [rad/s²].
    pub pitch_acc: f64,
    /// Heave ζ [m], > 0 = up.
    pub heave: f64,
    /// dζ/dt [m/s].
    pub heave_rate: f64,
    /// d²ζ/dt² [m/s²].
    pub heave_acc: f64,
    /// Surge and sway accelerations of the origin along the ship's x and y [m/s²]. In a
    /// simulated sea surge is 0 and sway moves with the water (`excitation`); a measured
    /// record may have both.
    pub surge_acc: f64,
    pub sway_acc: f64,
}

impl MotionSample {
    fn lerp(a: &Self, b: &Self, w: f64) -> Self {
        let l = |x: f64, y: f64| x + (y - x) * w;
        Self {
            t: l(a.t, b.t),
            roll: l(a.roll, b.roll),
            roll_rate: l(a.roll_rate, b.roll_rate),
            roll_acc: l(a.roll_acc, b.roll_acc),
            pitch: l(a.pitch, b.pitch),
            pitch_rate: l(a.pitch_rate, b.pitch_rate),
            pitch_acc: l(a.pitch_acc, b.pitch_acc),
            heave: l(a.heave, b.heave),
            heave_rate: l(a.heave_rate, b.heave_rate),
            heave_acc: l(a.heave_acc, b.heave_acc),
            surge_acc: l(a.surge_acc, b.surge_acc),
            sway_acc: l(a.sway_acc, b.sway_acc),
        }
    }
}

/// A motion time series sampled every `dt` [s] from t = samples[0].t (0 for `simulate`).
#[derive(Clone, Debug, PartialEq, Default, Serialize)]
pub struct MotionSeries {
    /// Sample interval [s].
    pub dt: f64,
    /// Samples at t = t₀ + i·dt.
    pub samples: Vec<MotionSample>,
}

/// RMS and maximum absolute value of a record.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize)]
pub struct Stat {
    /// √(mean x²).
    pub rms: f64,
    /// max |x|.
    pub max: f64,
}

impl Stat {
    /// Statistics of `x` scaled by `scale` (e.g. rad → deg).
    pub fn of(x: impl Iterator<Item = f64>, scale: f64) -> Self {
        let (mut s2, mut mx, mut n) = (0.0, 0.0f64, 0usize);
        for v in x {
            s2 += v * v;
            mx = mx.max(v.abs());
            n += 1;
        }
        if n == 0 {
            return Self::default();
        }
        Self {
            rms: (s2 / n as f64).sqrt() * scale,
            max: mx * scale,
        }
    }
}

impl MotionSeries {
    /// All-zero motion over [0, duration] every dt (calm water, or motion switched off).
    pub fn zero(duration_s: f64, dt_s: f64) -> Self {
        let n = if dt_s > 0.0 && duration_s > 0.0 {
            (duration_s / dt_s).round() as usize
        } else {
            0
        };
        Self {
            dt: dt_s,
            samples: (0..=n)
                .map(|i| MotionSample {
                    t: i as f64 * dt_s,
                    ..Default::default()
                })
                .collect(),
        }
    }

    /// Motion at time t [s]: linear interpolation between samples, clamped to the first /
    /// last sample outside the record (and for NaN t). Empty series → all zero.
    pub fn at(&self, t: f64) -> MotionSample {
        let Some(first) = self.samples.first() else {
            return MotionSample::default();
        };
        let u = (t - first.t) / self.dt;
        if u.is_nan() || u <= 0.0 || self.samples.len() == 1 {
            return *first;
        }
        let i = u.floor() as usize;
        if i + 1 >= self.samples.len() {
            return *self.samples.last().unwrap_or(first);
        }
        let mut s = MotionSample::lerp(&self.samples[i], &self.samples[i + 1], u - i as f64);
        s.t = t;
        s
    }

    /// Duration covered [s].
    pub fn duration(&self) -> f64 {
        match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => b.t - a.t,
            _ => 0.0,
        }
    }

    /// Roll statistics [deg].
    pub fn roll_deg(&self) -> Stat {
        Stat::of(self.samples.iter().map(|s| s.roll), 180.0 / PI)
    }

    /// Pitch statistics [deg].
    pub fn pitch_deg(&self) -> Stat {
        Stat::of(self.samples.iter().map(|s| s.pitch), 180.0 / PI)
    }

    /// Heave statistics [m].
    pub fn heave_m(&self) -> Stat {
        Stat::of(self.samples.iter().map(|s| s.heave), 1.0)
    }

    /// CSV: a header line, then one row per sample (SI units, shortest round-trip floats).
    pub fn write_csv<W: std::io::Write>(&self, w: W) -> std::io::Result<()> {
        use std::io::Write;
        let mut w = std::io::BufWriter::new(w);
        writeln!(
            w,
            "t,roll,roll_rate,roll_acc,pitch,pitch_rate,pitch_acc,heave,heave_rate,heave_acc,surge_acc,sway_acc"
        )?;
        for s in &self.samples {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                s.t,
                s.roll,
                s.roll_rate,
                s.roll_acc,
                s.pitch,
                s.pitch_rate,
                s.pitch_acc,
                s.heave,
                s.heave_rate,
                s.heave_acc,
                s.surge_acc,
                s.sway_acc
            )?;
        }
        w.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_and_zero() {
        let z = MotionSeries::zero(10.0, 0.05);
        assert_eq!(z.samples.len(), 201);
        assert_eq!(z.at(3.3).roll, 0.0);
        let mut s = MotionSeries::zero(1.0, 0.5);
        s.samples[1].roll = 1.0;
        s.samples[2].roll = 3.0;
        assert!((s.at(0.25).roll - 0.5).abs() < 1e-15);
        assert!((s.at(0.75).roll - 2.0).abs() < 1e-15);
        assert_eq!(s.at(5.0).roll, 3.0);
        assert_eq!(s.at(-1.0).roll, 0.0);
        assert_eq!(s.at(f64::NAN).roll, 0.0);
        assert_eq!(MotionSeries::default().at(1.0), MotionSample::default());
    }

    #[test]
    fn csv_has_header_and_rows() {
        let s = MotionSeries::zero(0.1, 0.05);
        let mut out = Vec::new();
        s.write_csv(&mut out).unwrap();
        let txt = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = txt.lines().collect();
        assert_eq!(lines.len(), 4);
        assert!(lines[0].starts_with("t,roll,roll_rate"));
        assert_eq!(lines[1].split(',').count(), 12);
    }
}
