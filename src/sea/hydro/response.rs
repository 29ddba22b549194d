//! Motion of a hull with a database: natural periods, RAOs, the irregular-sea response by
//! superposition, and the seed's eq. 7 with the database's coefficients.

use super::model::{HullModel, HydroHull};
use crate::sea::error::SeaError;
use crate::sea::field::{FieldConfig, WaveField};
use crate::sea::hull::Hull;
use crate::sea::motion::{
    Excitation, InitialState, MotionRun, MotionSample, MotionSeries, NaturalFreqs, integrate,
    lloyd_mu, simulate_run, validate_run,
};
use crate::sea::sea_state::SeaSpec;
use nalgebra::{Complex, Matrix6, Vector6};
use serde::Serialize;
use std::f64::consts::PI;

/// Natural periods [s] (JSON: `{"heave", "roll", "pitch"}`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NaturalPeriods {
    /// Heave [s].
    pub heave: f64,
    /// Roll [s].
    pub roll: f64,
    /// Pitch [s].
    pub pitch: f64,
}

/// Complex RAOs at one frequency and heading: heave [m/m], roll and pitch [rad/m],
/// e^{−iωt}, phase relative to the wave crest at the ship-frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rao {
    /// Heave ζ / a.
    pub heave: Complex<f64>,
    /// Roll θ / a.
    pub roll: Complex<f64>,
    /// Pitch ψ / a.
    pub pitch: Complex<f64>,
}

/// The largest |RAO| of one mode on the scanned band.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RaoPeak {
    /// Wave period of the peak [s].
    pub period_s: f64,
    /// |RAO| there: heave m/m, roll and pitch deg/m.
    pub amplitude: f64,
}

/// RAO peaks at one heading (zero speed).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RaoPeaks {
    /// Heading off the bow [deg] (0 head, 90 beam from starboard).
    pub heading_deg: f64,
    /// Heave [m/m].
    pub heave: RaoPeak,
    /// Roll [deg/m].
    pub roll: RaoPeak,
    /// Pitch [deg/m].
    pub pitch: RaoPeak,
}

/// Wave frequencies scanned for RAO peaks [rad/s] (periods 3.1–42 s).
pub const RAO_SCAN_RAD_S: (f64, f64, usize) = (0.15, 2.0, 1851);

/// Natural periods of heave, roll and pitch.
///
/// Formulas: [`Hull::heave_period_s`], [`Hull::roll_period_s`] (IMO), [`Hull::pitch_period_s`].
/// Database: the fixed point T = 2π √((M_ii + A_ii(ω))/C_ii), ω = 2π/T, uncoupled, about G,
/// A linear in ω (the way `tools/box_barge_capytaine.py` computes Capytaine's own).
pub fn natural_periods(model: &HullModel) -> NaturalPeriods {
    match model {
        HullModel::Formulas(h) => NaturalPeriods {
            heave: h.heave_period_s(),
            roll: h.roll_period_s(),
            pitch: h.pitch_period_s(),
        },
        HullModel::Database(d) => {
            let w = natural_frequencies(d);
            NaturalPeriods {
                heave: 2.0 * PI / w[0],
                roll: 2.0 * PI / w[1],
                pitch: 2.0 * PI / w[2],
            }
        }
    }
}

/// Natural frequencies [rad/s] of heave, roll, pitch by the fixed point above.
fn natural_frequencies(d: &HydroHull) -> [f64; 3] {
    let (m, c) = (d.mass_matrix(), d.db.stiffness());
    let om = d.db.omegas();
    let mid = om[om.len() / 2];
    [2usize, 3, 4].map(|i| {
        // T = 2π √((M + A(ω))/C): undamped natural frequency with the added mass at itself
        let f = |w: f64| (c[(i, i)] / (m[(i, i)] + d.db.added_mass(w)[(i, i)])).sqrt();
        let mut w = f(mid);
        for _ in 0..200 {
            let next = f(w);
            if (next - w).abs() < 1e-12 {
                return next;
            }
            w = next;
        }
        w
    })
}

/// Viscous roll damping [N m s/rad]: B44v = 2 ζ_v √((I44 + A44(ω_θ)) C44) with the hull's
/// roll damping ratio ζ_v (+ its speed part), because potential flow gives a small part
/// of a ship's roll damping (sea.md; Ikeda's eddy, friction and bilge-keel components).
fn viscous_roll_damping(d: &HydroHull, w_roll: f64, speed_m_s: f64) -> f64 {
    let h = &d.hull;
    let zeta = h.roll_damping_ratio + h.roll_damping_speed_coeff * h.froude(speed_m_s);
    let i44 = d.mass_matrix()[(3, 3)] + d.db.added_mass(w_roll)[(3, 3)];
    2.0 * zeta * (i44 * d.db.stiffness()[(3, 3)]).sqrt()
}

/// Six-mode RAO about G at wave frequency ω (zero speed), waves travelling at β (WAMIT's
/// angle from ship +x): [−ω²(M + A) − iωB + C] ξ = X (the linear seakeeping equations,
/// e^{−iωt}; Newman, Marine Hydrodynamics, 1977, ch. 6), viscous roll damping added to B44.
fn rao6(d: &HydroHull, omega: f64, beta: f64, b44v: f64) -> Vector6<Complex<f64>> {
    let (m, a, mut b) = (d.mass_matrix(), d.db.added_mass(omega), d.db.damping(omega));
    b[(3, 3)] += b44v;
    let c = d.db.stiffness();
    let z: Matrix6<Complex<f64>> = Matrix6::from_fn(|i, j| {
        Complex::new(
            -omega * omega * (m[(i, j)] + a[(i, j)]) + c[(i, j)],
            -omega * b[(i, j)],
        )
    });
    let x = d.db.excitation(omega, beta);
    z.lu().solve(&x).unwrap_or_else(Vector6::zeros)
}

/// RAOs at wave frequency ω [rad/s] for waves from `heading_off_bow_rad` (0 head, π/2
/// beam from starboard), zero speed.
///
/// Formulas: the eq. 7 oscillators with the default excitation (strip Froude–Krylov,
/// IMO effective slope), Y = C/(n² − ω² − 2iνω). Database: the coupled six-mode solve.
/// Both are the small-amplitude RAOs: the quadratic roll damping, which has no RAO of its
/// own, is left out (`linear_response` linearises it for a given sea).
pub fn rao(model: &HullModel, omega: f64, heading_off_bow_rad: f64) -> Rao {
    match model {
        HullModel::Formulas(h) => rao_formulas(h, omega, heading_off_bow_rad),
        HullModel::Database(d) => {
            let w = natural_frequencies(d);
            let x = rao6(
                d,
                omega,
                lloyd_mu(heading_off_bow_rad),
                viscous_roll_damping(d, w[1], 0.0),
            );
            Rao {
                heave: x[2],
                roll: x[3],
                pitch: x[4],
            }
        }
    }
}

fn rao_formulas(h: &Hull, omega: f64, chi: f64) -> Rao {
    let nat = NaturalFreqs::new(h, 0.0);
    // one harmonic of unit amplitude travelling along earth +x, the ship heading χ
    let field = WaveField::regular(1.0, omega, 0.0, 0.0);
    let ex = Excitation::new(h, &field, 0.0, chi, 0.05, &nat);
    let y = |ch: usize, n2: f64, nu: f64| {
        let c = Complex::new(ex.c[ch].0[0], ex.c[ch].1[0]);
        c / Complex::new(n2 - omega * omega, -2.0 * nu * omega)
    };
    Rao {
        roll: y(0, nat.roll2, nat.nu_roll),
        heave: y(1, nat.heave2, nat.nu_heave),
        pitch: y(2, nat.pitch2, nat.nu_pitch),
    }
}

/// The peaks of |RAO| over [`RAO_SCAN_RAD_S`] at one heading (zero speed).
pub fn rao_peaks(model: &HullModel, heading_off_bow_rad: f64) -> RaoPeaks {
    let (lo, hi, n) = RAO_SCAN_RAD_S;
    let mut best = [(0.0f64, 0.0f64); 3];
    for k in 0..n {
        let w = lo + (hi - lo) * k as f64 / (n - 1) as f64;
        let r = rao(model, w, heading_off_bow_rad);
        for (b, v) in best
            .iter_mut()
            .zip([r.heave.norm(), r.roll.norm(), r.pitch.norm()])
        {
            if v > b.1 {
                *b = (w, v);
            }
        }
    }
    let peak = |(w, v): (f64, f64), s: f64| RaoPeak {
        period_s: 2.0 * PI / w,
        amplitude: v * s,
    };
    RaoPeaks {
        heading_deg: heading_off_bow_rad.to_degrees(),
        heave: peak(best[0], 1.0),
        roll: peak(best[1], 180.0 / PI),
        pitch: peak(best[2], 180.0 / PI),
    }
}

/// [`crate::sea::simulate_run`] for any hull model. Formulas: exactly `simulate_run`
/// (bit-identical). Database: eq. 7 with the database's coefficients ([`simulate_in_field`]).
#[allow(clippy::too_many_arguments)]
pub fn simulate_model(
    model: &HullModel,
    sea: &SeaSpec,
    cfg: &FieldConfig,
    speed_m_s: f64,
    heading_off_bow_rad: f64,
    duration_s: f64,
    dt_s: f64,
    seed: u64,
) -> Result<MotionRun, SeaError> {
    match model {
        HullModel::Formulas(h) => simulate_run(
            h,
            sea,
            cfg,
            speed_m_s,
            heading_off_bow_rad,
            duration_s,
            dt_s,
            seed,
        ),
        HullModel::Database(d) => {
            validate_run(speed_m_s, heading_off_bow_rad, duration_s, dt_s)?;
            let field = WaveField::new(sea, cfg, seed)?;
            let (series, wave) = simulate_in_field(
                d,
                &field,
                speed_m_s,
                heading_off_bow_rad + cfg.principal_direction_rad,
                duration_s,
                dt_s,
                InitialState::default(),
            )?;
            Ok(MotionRun::new(
                sea,
                speed_m_s,
                heading_off_bow_rad,
                series,
                wave,
            ))
        }
    }
}

/// The seed's eq. 7 with the database's coefficients, by RK4 in `field` (heading relative
/// to the field's earth +x, as [`crate::sea::simulate_in_field`]):
/// - each mode i ∈ {heave, roll, pitch}: n_i² = C_ii/(M_ii + A_ii(ω_i)) and
///   2ν_i = B_ii(ω_i)/(M_ii + A_ii(ω_i)) at its natural frequency ω_i (the seed's
///   constant-coefficient oscillators, exact at resonance), roll with B44 + the viscous part;
/// - roll restoring with the hull's own GZ shape f(θ) (wall-sided, GM, BM) and ϑ;
/// - excitation per harmonic X_i(ω, β)/(M_ii + A_ii(ω_i)) from the database at the wave
///   frequency and the heading in ship axes; the encounter frequency comes from the
///   kinematics as in the formula path (the database is for zero speed: a moving ship
///   uses its zero-speed coefficients, the usual first approximation).
pub fn simulate_in_field(
    d: &HydroHull,
    field: &WaveField,
    speed_m_s: f64,
    heading_off_bow_rad: f64,
    duration_s: f64,
    dt_s: f64,
    initial: InitialState,
) -> Result<(MotionSeries, Vec<f64>), SeaError> {
    d.hull.validate()?;
    validate_run(speed_m_s, heading_off_bow_rad, duration_s, dt_s)?;
    let (nat, inertia) = natural_freqs(d, speed_m_s);
    let course = heading_off_bow_rad - PI;
    let nh = field.harmonics().len();
    let mut we = Vec::with_capacity(nh);
    let mut c: [(Vec<f64>, Vec<f64>); 5] = Default::default();
    let sway_mass = d.mass_matrix()[(1, 1)];
    for h in field.harmonics() {
        let beta_s = h.direction_rad - course; // travel direction in ship axes = WAMIT β
        we.push(h.omega_rad_s - h.k_rad_m * speed_m_s * beta_s.cos());
        let amp = Complex::from_polar(h.amplitude_m, h.phase_rad);
        let x = d.db.excitation(h.omega_rad_s, beta_s);
        // sway, free (no restoring), uncoupled: [−ω²(M + A22) − iωB22] η2 = X2, so its
        // acceleration −ω² η2 = X2 / (M + A22 + i B22/ω) (Newman 1977, ch. 6)
        let w = h.omega_rad_s;
        let sway = Complex::new(
            sway_mass + d.db.added_mass(w)[(1, 1)],
            d.db.damping(w)[(1, 1)] / w,
        );
        let ch = [
            x[3] / inertia[1],
            x[2] / inertia[0],
            x[4] / inertia[2],
            Complex::new(1.0, 0.0),
            x[1] / sway,
        ];
        for (slot, v) in c.iter_mut().zip(ch) {
            let v = v * amp;
            slot.0.push(v.re);
            slot.1.push(v.im);
        }
    }
    let mut ex = Excitation::from_transfers(we, c, dt_s);
    integrate(&nat, &mut ex, duration_s, dt_s, initial)
}

/// Eq. 7 coefficients from the database, and the inertias M_ii + A_ii(ω_i) of heave, roll, pitch.
fn natural_freqs(d: &HydroHull, speed_m_s: f64) -> (NaturalFreqs, [f64; 3]) {
    let w = natural_frequencies(d);
    let (m, c, h) = (d.mass_matrix(), d.db.stiffness(), &d.hull);
    let b44v = viscous_roll_damping(d, w[1], speed_m_s);
    let mode = |k: usize, i: usize, extra: f64| {
        let inertia = m[(i, i)] + d.db.added_mass(w[k])[(i, i)];
        let n2 = c[(i, i)] / inertia;
        // ν = B/(2(M + A)) at the natural frequency
        let nu = (d.db.damping(w[k])[(i, i)] + extra) / (2.0 * inertia);
        (inertia, n2, nu)
    };
    let (ih, h2, nuh) = mode(0, 2, 0.0);
    let (ir, r2, nur) = mode(1, 3, b44v);
    let (ip, p2, nup) = mode(2, 4, 0.0);
    let a33 = d.db.added_mass(w[0])[(2, 2)];
    let nat = NaturalFreqs {
        roll2: r2,
        heave2: h2,
        pitch2: p2,
        nu_roll: nur,
        // the viscous damping's quadratic part (eddies, bilge keels), as without a database
        roll_quadratic: h.roll_damping_quadratic,
        nu_heave: nuh,
        nu_pitch: nup,
        // the hull's own GZ: wall-sided, GZ/GM = sin θ (1 + ½ BM/GM tan²θ)
        half_bm_over_gm: 0.5 * h.bm_m() / h.gm_m,
        vartheta: h.vartheta_per_m(),
        // seed's a33 = A33/(m + A33) with the database's A33 (STF 1970 B35 ∋ U A33)
        coupling: (a33 / (d.mass_kg + a33) + h.a35) * speed_m_s,
    };
    (nat, [ih, ir, ip])
}

/// Linear response by superposition of the coupled six-mode RAOs over the harmonics of
/// `field` (zero speed: the database's frequencies are wave frequencies), sampled every
/// `dt_s` for `duration_s`; heading as in [`simulate_in_field`]. Rates and accelerations
/// are exact derivatives of the sum. The quadratic roll damping enters by its stochastic
/// linearisation, B_eq = B₁ + √(8/π) σ_θ̇ B₂ (Roberts & Spanos 1990, ch. 5), solved for the
/// σ_θ̇ of the response it gives.
pub fn linear_response(
    d: &HydroHull,
    field: &WaveField,
    heading_off_bow_rad: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<MotionSeries, SeaError> {
    validate_run(0.0, heading_off_bow_rad, duration_s, dt_s)?;
    let w_n = natural_frequencies(d);
    let course = heading_off_bow_rad - PI;
    let roll_rate_std = |b44v: f64| {
        let var: f64 = field
            .harmonics()
            .iter()
            .map(|h| {
                let x = rao6(d, h.omega_rad_s, h.direction_rad - course, b44v)[3];
                0.5 * (h.omega_rad_s * h.amplitude_m * x.norm()).powi(2)
            })
            .sum();
        var.sqrt()
    };
    let b44_linear = viscous_roll_damping(d, w_n[1], 0.0);
    // B₂ per unit roll inertia is the hull's β₂ (eq. 7 is divided by I44 + A44)
    let b2 =
        d.hull.roll_damping_quadratic * (d.mass_matrix()[(3, 3)] + d.db.added_mass(w_n[1])[(3, 3)]);
    let mut b44v = b44_linear;
    if b2 > 0.0 {
        // more damping, less rate: a decreasing map, iterated with half steps so that it
        // cannot oscillate about its fixed point
        for _ in 0..100 {
            let next = 0.5 * (b44v + b44_linear + (8.0 / PI).sqrt() * roll_rate_std(b44v) * b2);
            let done = (next - b44v).abs() <= 1e-9 * next;
            b44v = next;
            if done {
                break;
            }
        }
    }
    let terms: Vec<(f64, [Complex<f64>; 3])> = field
        .harmonics()
        .iter()
        .map(|h| {
            let x = rao6(d, h.omega_rad_s, h.direction_rad - course, b44v);
            let a = Complex::from_polar(h.amplitude_m, h.phase_rad);
            (h.omega_rad_s, [x[2] * a, x[3] * a, x[4] * a])
        })
        .collect();
    let n = (duration_s / dt_s).round() as usize;
    let samples = (0..=n)
        .map(|k| {
            let t = k as f64 * dt_s;
            let mut v = [[0.0f64; 3]; 3]; // [mode][value, rate, acc]
            for (w, y) in &terms {
                let p = Complex::from_polar(1.0, -w * t);
                for (m, ym) in y.iter().enumerate() {
                    let z = ym * p;
                    // d/dt e^{−iωt} = −iω e^{−iωt}
                    v[m][0] += z.re;
                    v[m][1] += (z * Complex::new(0.0, -w)).re;
                    v[m][2] -= w * w * z.re;
                }
            }
            MotionSample {
                t,
                heave: v[0][0],
                heave_rate: v[0][1],
                heave_acc: v[0][2],
                roll: v[1][0],
                roll_rate: v[1][1],
                roll_acc: v[1][2],
                pitch: v[2][0],
                pitch_rate: v[2][1],
                pitch_acc: v[2][2],
                ..Default::default()
            }
        })
        .collect();
    Ok(MotionSeries { dt: dt_s, samples })
}
