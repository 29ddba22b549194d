//! The forcing of eq. 7: per-harmonic Froude–Krylov and wave-slope transfers, advanced by phasors.

use super::rk4::NaturalFreqs;
use crate::sea::field::WaveField;
use crate::sea::hull::Hull;
use std::f64::consts::PI;

/// Strips along the waterplane for the Froude–Krylov integrals.
pub const N_STRIPS: usize = 80;
/// Phasors are recomputed exactly every this many half steps (drift control).
pub const RENORM_HALF_STEPS: usize = 256;

/// Per-harmonic complex transfers and phasors, structure of arrays.
pub(crate) struct Excitation {
    /// ω_e per harmonic [rad/s].
    we: Vec<f64>,
    /// Channel transfers (re, im): roll [rad/s²], heave [m/s²], pitch [rad/s²], elevation
    /// [m], sway acceleration [m/s²].
    pub(crate) c: [(Vec<f64>, Vec<f64>); 5],
    /// Phasor e^(−iω_e t) (re, im) at the current half step.
    p_re: Vec<f64>,
    p_im: Vec<f64>,
    /// Half-step rotator e^(−iω_e dt/2).
    r_re: Vec<f64>,
    r_im: Vec<f64>,
    half_dt: f64,
}

/// Forcing at one instant.
#[derive(Clone, Copy, Default)]
pub(crate) struct Forcing {
    pub(super) roll: f64,
    pub(super) heave: f64,
    pub(super) pitch: f64,
    pub(super) elev: f64,
    /// Sway acceleration of the origin along ship y [m/s²] (not a state of eq. 7).
    pub(super) sway: f64,
}

impl Excitation {
    /// From per-harmonic encounter frequencies `we` [rad/s] and channel transfers
    /// (roll [rad/s²], heave [m/s²], pitch [rad/s²], elevation [m], sway [m/s²]; re, im).
    pub(crate) fn from_transfers(we: Vec<f64>, c: [(Vec<f64>, Vec<f64>); 5], dt: f64) -> Self {
        let nh = we.len();
        let (r_re, r_im) = we
            .iter()
            .map(|w| (w * 0.5 * dt).sin_cos())
            .map(|(s, c)| (c, -s))
            .unzip();
        Self {
            we,
            c,
            p_re: vec![1.0; nh],
            p_im: vec![0.0; nh],
            r_re,
            r_im,
            half_dt: 0.5 * dt,
        }
    }

    pub(crate) fn new(
        hull: &Hull,
        field: &WaveField,
        speed: f64,
        chi: f64,
        dt: f64,
        n: &NaturalFreqs,
    ) -> Self {
        let nh = field.harmonics().len();
        let l = hull.lpp_m;
        let dx = l / N_STRIPS as f64;
        let strips: Vec<(f64, f64)> = (0..N_STRIPS)
            .map(|j| {
                let x = -l / 2.0 + (j as f64 + 0.5) * dx;
                (x, hull.breadth_at(x))
            })
            .collect();
        // strip sums of the waterplane area and longitudinal inertia (normalisation)
        let a_s: f64 = strips.iter().map(|(_, b)| b * dx).sum();
        let i_s: f64 = strips.iter().map(|(x, b)| x * x * b * dx).sum();
        let r = hull.r_factor();
        // ship course in the earth frame: h = χ − π (earth x = principal wave direction)
        let course = chi - PI;
        let mut ex = Self {
            we: Vec::with_capacity(nh),
            c: Default::default(),
            p_re: vec![1.0; nh],
            p_im: vec![0.0; nh],
            r_re: Vec::with_capacity(nh),
            r_im: Vec::with_capacity(nh),
            half_dt: 0.5 * dt,
        };
        for h in field.harmonics() {
            let beta_s = h.direction_rad - course; // direction of travel in the ship frame
            let (sb, cb) = beta_s.sin_cos();
            let (kx, ky) = (h.k_rad_m * cb, h.k_rad_m * sb);
            // kinematics: phase at the ship origin moving at V along ship x → ω_e = ω − k V cos β_s
            let we = h.omega_rad_s - h.k_rad_m * speed * cb;
            let (mut s0r, mut s0i, mut s1r, mut s1i) = (0.0, 0.0, 0.0, 0.0);
            for &(x, b) in &strips {
                let u = 0.5 * ky * b;
                // ∫ e^{i ky y} dy over the breadth = b sinc(ky b/2)
                let sinc = if u.abs() < 1e-12 { 1.0 } else { u.sin() / u };
                let (s, c) = (kx * x).sin_cos();
                let w = b * sinc * dx;
                s0r += w * c;
                s0i += w * s;
                s1r += x * w * c;
                s1i += x * w * s;
            }
            let (ps, pc) = h.phase_rad.sin_cos();
            let (ar, ai) = (h.amplitude_m * pc, h.amplitude_m * ps);
            let cmul = |xr: f64, xi: f64| (xr * ar - xi * ai, xr * ai + xi * ar);
            // Froude–Krylov depth attenuation e^(−k d/2) (sea.md; pressure at half draught)
            let att = (-h.k_rad_m * hull.draught_m / 2.0).exp();
            // heave: F/(m+A33) = n_ζ² · mean wave elevation over the waterplane
            let (hr, hi) = cmul(n.heave2 * att * s0r / a_s, n.heave2 * att * s0i / a_s);
            // pitch (bow down +): M/(I+A55) = −n_ψ² ∫x ξ dA / I_L
            let (pr, pi) = cmul(-n.pitch2 * att * s1r / i_s, -n.pitch2 * att * s1i / i_s);
            // roll: n_θ² r · mean slope ∂ξ/∂y (IMO effective wave slope); i ky S0
            let (rr, ri) = cmul(-n.roll2 * r * ky * s0i / a_s, n.roll2 * r * ky * s0r / a_s);
            // sway: the hull moves across with the water, as a body small beside the wave
            // does (G. I. Taylor 1928: F = (ρV + A) Du/Dt, so its acceleration is the
            // water's). The water's lateral velocity ω ξ ky/k at half draught, seen from
            // the moving ship (d/dt = −iω_e), averaged over the waterplane: −i ω_e ω ξ̄ (ky/k).
            let sw = we * h.omega_rad_s * att * (ky / h.k_rad_m) / a_s;
            let (sr, si) = cmul(sw * s0i, -sw * s0r);
            for (ch, (re, im)) in
                ex.c.iter_mut()
                    .zip([(rr, ri), (hr, hi), (pr, pi), (ar, ai), (sr, si)])
            {
                ch.0.push(re);
                ch.1.push(im);
            }
            let (s, c) = (we * 0.5 * dt).sin_cos();
            ex.we.push(we);
            ex.r_re.push(c);
            ex.r_im.push(-s);
        }
        ex
    }

    /// Set the phasors exactly for half step `m` (t = m dt/2).
    pub(super) fn set_exact(&mut self, m: usize) {
        let t = m as f64 * self.half_dt;
        for i in 0..self.we.len() {
            let (s, c) = (self.we[i] * t).sin_cos();
            self.p_re[i] = c;
            self.p_im[i] = -s;
        }
    }

    /// Move the phasors to half step `m` (from `m − 1`) and return the forcing there.
    pub(super) fn advance_to(&mut self, m: usize) -> Forcing {
        if m.is_multiple_of(RENORM_HALF_STEPS) {
            self.set_exact(m);
            return self.forcing();
        }
        // fused: rotate each phasor by e^(−iω_e dt/2) and accumulate Σ Re(C p) per channel
        let n = self.we.len();
        let [(c0r, c0i), (c1r, c1i), (c2r, c2i), (c3r, c3i), (c4r, c4i)] = &self.c;
        let (c0r, c0i, c1r, c1i) = (&c0r[..n], &c0i[..n], &c1r[..n], &c1i[..n]);
        let (c2r, c2i, c3r, c3i) = (&c2r[..n], &c2i[..n], &c3r[..n], &c3i[..n]);
        let (c4r, c4i) = (&c4r[..n], &c4i[..n]);
        let (rr, ri) = (&self.r_re[..n], &self.r_im[..n]);
        let (pr, pi) = (&mut self.p_re[..n], &mut self.p_im[..n]);
        let mut acc = [0.0f64; 5];
        for i in 0..n {
            let (a, b) = (pr[i], pi[i]);
            let (x, y) = (a * rr[i] - b * ri[i], a * ri[i] + b * rr[i]);
            pr[i] = x;
            pi[i] = y;
            acc[0] += c0r[i] * x - c0i[i] * y;
            acc[1] += c1r[i] * x - c1i[i] * y;
            acc[2] += c2r[i] * x - c2i[i] * y;
            acc[3] += c3r[i] * x - c3i[i] * y;
            acc[4] += c4r[i] * x - c4i[i] * y;
        }
        Forcing {
            roll: acc[0],
            heave: acc[1],
            pitch: acc[2],
            elev: acc[3],
            sway: acc[4],
        }
    }

    /// Σ Re(Cₙ pₙ) per channel at the current phasors.
    pub(super) fn forcing(&self) -> Forcing {
        let n = self.we.len();
        let mut acc = [0.0f64; 5];
        for i in 0..n {
            let (x, y) = (self.p_re[i], self.p_im[i]);
            for (a, ch) in acc.iter_mut().zip(&self.c) {
                *a += ch.0[i] * x - ch.1[i] * y;
            }
        }
        Forcing {
            roll: acc[0],
            heave: acc[1],
            pitch: acc[2],
            elev: acc[3],
            sway: acc[4],
        }
    }
}
