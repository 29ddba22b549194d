//! The seed's eq. 7 (roll, heave, pitch): its coefficients, right-hand side and RK4 steps.

use super::excitation::{Excitation, Forcing};
use super::{InitialState, MotionSample, MotionSeries, ROLL_LIMIT_RAD};
use crate::sea::error::SeaError;
use crate::sea::hull::Hull;
use std::f64::consts::PI;

/// Squared natural frequencies and damping terms of eq. 7.
pub(crate) struct NaturalFreqs {
    /// n_θ² [1/s²].
    pub(crate) roll2: f64,
    /// n_ζ² [1/s²].
    pub(crate) heave2: f64,
    /// n_ψ² [1/s²].
    pub(crate) pitch2: f64,
    /// ν_θ [1/s].
    pub(crate) nu_roll: f64,
    /// Quadratic roll damping β₂ [1/rad] (θ̈ ∋ −β₂ θ̇|θ̇|).
    pub(crate) roll_quadratic: f64,
    /// ν_ζ [1/s].
    pub(crate) nu_heave: f64,
    /// ν_ψ [1/s].
    pub(crate) nu_pitch: f64,
    /// ½ BM / GM for the wall-sided GZ.
    pub(crate) half_bm_over_gm: f64,
    /// ϑ [1/m].
    pub(crate) vartheta: f64,
    /// (a33 + a35) V [m/s].
    pub(crate) coupling: f64,
}

impl NaturalFreqs {
    pub(crate) fn new(hull: &Hull, speed: f64) -> Self {
        let fnum = hull.froude(speed);
        let (wr, wh, wp) = (
            2.0 * PI / hull.roll_period_s(),
            2.0 * PI / hull.heave_period_s(),
            2.0 * PI / hull.pitch_period_s(),
        );
        Self {
            roll2: wr * wr,
            heave2: wh * wh,
            pitch2: wp * wp,
            // seed eq. 7: ν_θ(V) = ν1 + ν2(V), ν = ζ n; ν2 ∝ Fn (lift damping, Ikeda)
            nu_roll: wr * (hull.roll_damping_ratio + hull.roll_damping_speed_coeff * fnum),
            roll_quadratic: hull.roll_damping_quadratic,
            nu_heave: wh * hull.heave_damping_ratio,
            nu_pitch: wp * (hull.pitch_damping_ratio + hull.pitch_damping_speed_coeff * fnum),
            half_bm_over_gm: 0.5 * hull.bm_m() / hull.gm_m,
            vartheta: hull.vartheta_per_m(),
            coupling: (hull.a33() + hull.a35) * speed,
        }
    }

    /// d/dt of [θ, θ', ζ, ζ', ψ, ψ'] under forcing `f` (seed eq. 7).
    #[inline]
    fn rhs(&self, y: &[f64; 6], f: &Forcing) -> [f64; 6] {
        let (th, thd, ze, zed, ps, psd) = (y[0], y[1], y[2], y[3], y[4], y[5]);
        let tn = th.tan();
        // wall-sided GZ/GM = sin θ (1 + ½ BM/GM tan²θ) = θ f(θ)
        let gz_over_gm = th.sin() * (1.0 + self.half_bm_over_gm * tn * tn);
        // relative emergence ζ − ξ̄ (ξ̄ = heave forcing / n_ζ²) drives the (1 + ϑζ) term
        let emergence = ze - f.heave / self.heave2;
        let roll_acc = f.roll
            - 2.0 * self.nu_roll * thd
            - self.roll_quadratic * thd * thd.abs()
            - self.roll2 * gz_over_gm * (1.0 + self.vartheta * emergence);
        // heave with the speed coupling (STF 1970 B35 ∋ V·A33; seed's a33 V ψ', a35 V ψ')
        let heave_acc =
            f.heave - 2.0 * self.nu_heave * zed - self.heave2 * ze - self.coupling * psd;
        let pitch_acc = f.pitch - 2.0 * self.nu_pitch * psd - self.pitch2 * ps;
        [thd, roll_acc, zed, heave_acc, psd, pitch_acc]
    }
}

/// RK4 of eq. 7 with coefficients `nat` under the forcing `ex` (inputs already validated).
pub(crate) fn integrate(
    nat: &NaturalFreqs,
    ex: &mut Excitation,
    duration_s: f64,
    dt_s: f64,
    initial: InitialState,
) -> Result<(MotionSeries, Vec<f64>), SeaError> {
    let n_steps = (duration_s / dt_s).round() as usize;
    let mut samples = Vec::with_capacity(n_steps + 1);
    let mut wave = Vec::with_capacity(n_steps + 1);
    let mut y = [
        initial.roll,
        initial.roll_rate,
        initial.heave,
        initial.heave_rate,
        initial.pitch,
        initial.pitch_rate,
    ];
    ex.set_exact(0);
    let mut f0 = ex.forcing();
    let h = dt_s;
    for k in 0..=n_steps {
        let k1 = nat.rhs(&y, &f0);
        let t = k as f64 * h;
        samples.push(MotionSample {
            t,
            roll: y[0],
            roll_rate: y[1],
            roll_acc: k1[1],
            heave: y[2],
            heave_rate: y[3],
            heave_acc: k1[3],
            pitch: y[4],
            pitch_rate: y[5],
            pitch_acc: k1[5],
            sway_acc: f0.sway,
            ..Default::default()
        });
        wave.push(f0.elev);
        if y[0].abs() > ROLL_LIMIT_RAD || !y[0].is_finite() {
            return Err(SeaError::RollLimitExceeded {
                t_s: t,
                limit_deg: ROLL_LIMIT_RAD.to_degrees(),
            });
        }
        if k == n_steps {
            break;
        }
        // classical RK4; forcing at t, t + h/2 (shared by k2, k3), t + h
        let fm = ex.advance_to(2 * k + 1);
        let f1 = ex.advance_to(2 * k + 2);
        let k2 = nat.rhs(&axpy(&y, 0.5 * h, &k1), &fm);
        let k3 = nat.rhs(&axpy(&y, 0.5 * h, &k2), &fm);
        let k4 = nat.rhs(&axpy(&y, h, &k3), &f1);
        for i in 0..6 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        f0 = f1;
    }
    Ok((MotionSeries { dt: dt_s, samples }, wave))
}

#[inline]
fn axpy(y: &[f64; 6], a: f64, k: &[f64; 6]) -> [f64; 6] {
    let mut o = *y;
    for i in 0..6 {
        o[i] += a * k[i];
    }
    o
}
