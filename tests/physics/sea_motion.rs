//! Integration tests of `shipevac::sea`: spectra against MHKiT, the wave field's
//! statistics, sign conventions, and the physics of the motion model.

use shipevac::sea::spectral::{mean_upcrossing_period, peak_frequency, std_dev, welch_psd};
use shipevac::sea::spectrum::{frequency_moment, trapezoid_moment, uniform_grid};
use shipevac::sea::*;
use std::f64::consts::PI;

fn reference() -> serde_json::Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/spectra_reference.json"
    );
    let text = std::fs::read_to_string(path).expect("read spectra_reference.json");
    serde_json::from_str(&text).expect("parse spectra_reference.json")
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn spectra_match_mhkit_points_and_moments() {
    let r = reference();
    let gamma = r["gamma"].as_f64().unwrap();
    let df = r["grid"]["df_hz"].as_f64().unwrap();
    let fmax = r["grid"]["f_max_hz"].as_f64().unwrap();
    let f = uniform_grid(df, fmax);
    assert_eq!(f.len(), 4000);
    for case in r["cases"].as_array().unwrap() {
        let hs = case["Hs_m"].as_f64().unwrap();
        let tp = case["Tp_s"].as_f64().unwrap();
        let js = Spectrum::jonswap(hs, tp, gamma);
        let pm = Spectrum::pierson_moskowitz(hs, tp);
        for p in case["points"].as_array().unwrap() {
            let fh = p["f_hz"].as_f64().unwrap();
            let w = p["omega_rad_s"].as_f64().unwrap();
            for (sp, key_f, key_w) in [
                (&js, "jonswap_S_f_m2_per_hz", "jonswap_S_omega_m2s_per_rad"),
                (&pm, "pm_S_f_m2_per_hz", "pm_S_omega_m2s_per_rad"),
            ] {
                let (ef, ew) = (p[key_f].as_f64().unwrap(), p[key_w].as_f64().unwrap());
                assert!(
                    rel(sp.s_f(fh), ef) < 1e-9,
                    "{key_f} at {fh}: {} vs {ef}",
                    sp.s_f(fh)
                );
                assert!(rel(sp.s_omega(w), ew) < 1e-9, "{key_w} at {w}");
            }
        }
        for (sp, name) in [(&js, "jonswap"), (&pm, "pm")] {
            let s: Vec<f64> = f.iter().map(|&x| sp.s_f(x)).collect();
            let ints = &case["integrals"][name];
            let m0 = frequency_moment(&f, &s, 0);
            assert!(rel(m0, ints["m0_m2"].as_f64().unwrap()) < 1e-6);
            // MHKiT's frequency_moment is a plain rectangle sum: it reproduces all three
            // moments to ~1e-14, while the trapezoid rule misses m2 by > 1e-7 relative.
            for (n, key) in [(0, "m0_m2"), (1, "m1_m2_hz"), (2, "m2_m2_hz2")] {
                let e = ints[key].as_f64().unwrap();
                assert!(rel(frequency_moment(&f, &s, n), e) < 1e-12, "{name} {key}");
            }
            let m2_ref = ints["m2_m2_hz2"].as_f64().unwrap();
            assert!(
                rel(trapezoid_moment(&f, &s, 2), m2_ref) > 1e-7,
                "{name}: trapezoid too close"
            );
            let hm0 = 4.0 * m0.sqrt();
            assert!(rel(hm0, ints["Hm0_m"].as_f64().unwrap()) < 1e-6);
            let tz = (m0 / frequency_moment(&f, &s, 2)).sqrt();
            assert!(rel(tz, ints["Tz_s"].as_f64().unwrap()) < 1e-9);
        }
    }
}

#[test]
fn field_record_has_hs_and_tp() {
    // 3-hour record at a fixed point, sampled every 0.5 s.
    let dt = 0.5;
    let n = (3.0 * 3600.0 / dt) as usize;
    for (points, seed) in [(5u8, 1u64), (7, 2), (9, 3), (7, 11)] {
        let sea = SeaSpec::from_points(points).unwrap();
        let field = WaveField::new(&sea, &FieldConfig::default(), seed).unwrap();
        assert!(field.harmonics().len() >= 200);
        let x: Vec<f64> = (0..n)
            .map(|i| field.elevation(10.0, -5.0, i as f64 * dt))
            .collect();
        let hs = 4.0 * std_dev(&x);
        eprintln!("field {points} pts seed {seed}: 4 std = {hs:.3}");
        assert!(rel(hs, sea.hs_m) < 0.05, "{points} pts: 4 std = {hs}");
        // Welch: 1024-sample (512 s) Hann segments, 50 % overlap, 5-bin smoothing
        let (f, s) = welch_psd(&x, dt, 1024);
        let tp = 1.0 / peak_frequency(&f, &s, 2);
        eprintln!("field {points} pts: Welch Tp = {tp:.3}");
        assert!(
            rel(tp, sea.tp_s) < 0.10,
            "{points} pts: Tp from Welch = {tp}"
        );
    }
}

#[test]
fn field_is_seeded_and_does_not_repeat() {
    let sea = SeaSpec::from_points(7).unwrap();
    let cfg = FieldConfig::default();
    let a = WaveField::new(&sea, &cfg, 5).unwrap();
    let b = WaveField::new(&sea, &cfg, 5).unwrap();
    let c = WaveField::new(&sea, &cfg, 6).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    // a uniform grid Δω would repeat after 2π/Δω; random in-bin frequencies are all distinct
    let mut w: Vec<f64> = a.harmonics().iter().map(|h| h.omega_rad_s).collect();
    w.sort_by(f64::total_cmp);
    assert!(w.windows(2).all(|p| p[1] > p[0]));
}

#[test]
fn encounter_conventions() {
    let v = 19.0 * KNOT_M_S;
    // reference example (sea.md): 6.15 s head, 26.7 s following, 10.0 s beam at Tp 10 s
    assert!((encounter_period_at_peak(10.0, v, 0.0) - 6.15).abs() < 0.01);
    assert!((encounter_period_at_peak(10.0, v, PI) - 26.7).abs() < 0.1);
    assert!((encounter_period_at_peak(10.0, v, PI / 2.0) - 10.0).abs() < 1e-9);
    // measured at the moving ship in a long-crested sea: head shorter than following
    let sea = SeaSpec::from_points(7).unwrap();
    let cfg = FieldConfig {
        n_directions: 1,
        ..FieldConfig::default()
    };
    let period = |chi: f64| {
        let run = simulate_run(&Hull::default(), &sea, &cfg, v, chi, 1800.0, 0.05, 4).unwrap();
        mean_upcrossing_period(&run.wave_at_ship_m, 0.05)
    };
    let (head, beam, follow) = (period(0.0), period(PI / 2.0), period(PI));
    eprintln!("encounter measured: head {head:.2} beam {beam:.2} following {follow:.2}");
    assert!(
        head < beam && beam < follow,
        "head {head} beam {beam} following {follow}"
    );
    // beam: no Doppler shift; head: close to the zero-crossing period shortened by Doppler
    let tz_over_tp = 0.778; // sea.md, JONSWAP γ = 3.3
    assert!(rel(beam, tz_over_tp * sea.tp_s) < 0.10, "beam Tz {beam}");
    assert!(head < 0.75 * beam);
}

/// Wave slope along the ship axes at the ship origin for a ship at rest, heading χ.
fn ship_frame_slopes(field: &WaveField, chi: f64, t: f64) -> (f64, f64, f64) {
    let (e, sx, sy) = field.elevation_and_slope(0.0, 0.0, t);
    let h = chi - PI; // ship course in the earth frame
    let (s, c) = h.sin_cos();
    (e, sx * c + sy * s, -sx * s + sy * c)
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma) * (x - ma)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb) * (y - mb)).sum();
    cov / (va * vb).sqrt()
}

#[test]
fn sign_conventions_quasi_static() {
    // A 60 s wave (λ ≈ 5.6 km) is quasi-static for all three modes: the ship follows the
    // surface. Roll θ > 0 = starboard down ⇒ θ ≈ r ∂ξ/∂y (y to port); pitch ψ > 0 = bow
    // down ⇒ ψ ≈ −∂ξ/∂x (x forward); heave ≈ ξ.
    let hull = Hull::default();
    let w = 2.0 * PI / 60.0;
    let dt = 0.05;
    for chi in [PI / 2.0, 0.0, PI / 4.0, 1.25 * PI] {
        let field = WaveField::regular(1.0, w, 0.0, 0.3);
        let (s, _) =
            simulate_in_field(&hull, &field, 0.0, chi, 600.0, dt, InitialState::default()).unwrap();
        let tail = &s.samples[4000..];
        let (mut roll, mut sy, mut pitch, mut sx, mut heave, mut el) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        let (mut sway, mut water) = (vec![], vec![]);
        for m in tail {
            let (e, slope_x, slope_y) = ship_frame_slopes(&field, chi, m.t);
            // the water's lateral acceleration ∂u/∂t = −g ∂ξ/∂y (deep water, ω² = g k)
            sway.push(m.sway_acc);
            water.push(-9.81 * slope_y);
            roll.push(m.roll);
            sy.push(hull.r_factor() * slope_y);
            pitch.push(m.pitch);
            sx.push(-slope_x);
            heave.push(m.heave);
            el.push(e);
        }
        assert!(correlation(&heave, &el) > 0.99, "heave χ={chi}");
        if chi.sin().abs() > 0.5 {
            assert!(correlation(&roll, &sy) > 0.99, "roll χ={chi}");
            let ratio = std_dev(&roll) / std_dev(&sy);
            eprintln!("quasi-static roll ratio {ratio:.4} chi {chi:.3}");
            assert!((0.95..1.15).contains(&ratio), "roll ratio {ratio}");
            // sway: the hull moves across with the water (Taylor 1928)
            assert!(correlation(&sway, &water) > 0.99, "sway χ={chi}");
            let ratio = std_dev(&sway) / std_dev(&water);
            assert!((0.95..1.02).contains(&ratio), "sway ratio {ratio}");
        } else {
            assert!(
                std_dev(&sway) < 1e-9 + 0.05 * std_dev(&water),
                "head seas sway"
            );
        }
        if chi.cos().abs() > 0.5 {
            assert!(correlation(&pitch, &sx) > 0.99, "pitch χ={chi}");
            let ratio = std_dev(&pitch) / std_dev(&sx);
            eprintln!("quasi-static pitch ratio {ratio:.4} chi {chi:.3}");
            assert!((0.95..1.1).contains(&ratio), "pitch ratio {ratio}");
        }
    }
}

/// Roll peaks of a free decay from `roll0_deg`, both signs, by parabolic interpolation:
/// (time [s], |amplitude| [rad]).
fn decay_peaks(hull: &Hull, roll0_deg: f64, duration_s: f64) -> Vec<(f64, f64)> {
    let init = InitialState {
        roll: roll0_deg.to_radians(),
        ..Default::default()
    };
    let dt = 0.02;
    let (s, _) =
        simulate_in_field(hull, &WaveField::default(), 0.0, 0.0, duration_s, dt, init).unwrap();
    // heave and pitch stay exactly at rest (no coupling into them without waves)
    assert!(s.samples.iter().all(|m| m.heave == 0.0 && m.pitch == 0.0));
    let x: Vec<f64> = s.samples.iter().map(|m| m.roll).collect();
    // released at rest: the start is the first peak
    let mut peaks = vec![(0.0, x[0].abs())];
    for i in 1..x.len() - 1 {
        let (a, b, c) = (x[i - 1].abs(), x[i].abs(), x[i + 1].abs());
        if b > a && b >= c && x[i - 1] * x[i + 1] > 0.0 {
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            peaks.push(((i as f64 + d) * dt, b - 0.25 * (a - c) * d));
        }
    }
    peaks
}

#[test]
fn roll_free_decay_period() {
    let hull = Hull::default();
    // 2°: small enough that the wall-sided GZ keeps the linear period
    let peaks = decay_peaks(&hull, 2.0, 120.0);
    assert!(peaks.len() >= 10, "{} peaks", peaks.len());
    let n = peaks.len() - 1;
    let period = 2.0 * (peaks[n].0 - peaks[1].0) / (n - 1) as f64;
    eprintln!(
        "free decay: period {period:.3} (T {:.3})",
        hull.roll_period_s()
    );
    assert!(rel(period, hull.roll_period_s()) < 0.02, "period {period}");
}

/// ζ_eq of each half swing, ln(θ_i/θ_i+1)/π, at the swing's mean amplitude [deg],
/// interpolated at an amplitude.
fn swing_damping(peaks: &[(f64, f64)]) -> impl Fn(f64) -> f64 + use<> {
    let swings: Vec<(f64, f64)> = peaks
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0].1, w[1].1);
            ((0.5 * (a + b)).to_degrees(), (a / b).ln() / PI)
        })
        .collect();
    move |deg: f64| {
        let i = swings
            .windows(2)
            .position(|w| w[0].0 >= deg && w[1].0 <= deg)
            .unwrap_or_else(|| panic!("no swing across {deg}°: {swings:?}"));
        let ((a0, z0), (a1, z1)) = (swings[i], swings[i + 1]);
        z0 + (z1 - z0) * (deg - a0) / (a1 - a0)
    }
}

#[test]
fn roll_decay_damping_grows_with_amplitude_as_ikeda_estimates() {
    // A decay from 30°: the damping of each half swing, ζ_eq = ln(θ_i/θ_i+1)/π at the
    // swing's mean amplitude, against (a) the simplified Ikeda estimate for this hull with
    // bilge keels 0.4 m × 0.25 Lpp (Kawahara, Maekawa & Ikeda 2011; docs/sea-and-motion.md):
    // 0.025 / 0.037 / 0.051 / 0.066 at 5 / 10 / 15 / 20°, and (b) the extinction of the
    // ship in IMO MSC.1/Circ.1200's explanatory notes, Bertin's N = 0.0122 at 10° and
    // 0.0106 at 25° (Δθ = N θ² per swing in degrees, so ζ_eq = N θ/π).
    let hull = Hull::default();
    let at = swing_damping(&decay_peaks(&hull, 30.0, 200.0));
    let mut rows = vec![];
    for (deg, ikeda) in [(5.0, 0.025), (10.0, 0.037), (15.0, 0.051), (20.0, 0.066)] {
        let z = at(deg);
        rows.push(format!("{deg}°: {z:.4} (Ikeda {ikeda})"));
        assert!(rel(z, ikeda) < 0.10, "{deg}°: ζ_eq {z} vs Ikeda {ikeda}");
    }
    for (deg, n) in [(10.0, 0.0122), (22.0, 0.0106)] {
        let (z, bertin) = (at(deg), n * deg / PI);
        rows.push(format!("{deg}°: {z:.4} (Bertin {bertin:.4})"));
        assert!(rel(z, bertin) < 0.15, "{deg}°: ζ_eq {z} vs Bertin {bertin}");
    }
    eprintln!("roll decay ζ_eq: {}", rows.join("; "));
    // and the quadratic part is what grows: with linear damping alone it stays flat
    let linear = Hull {
        roll_damping_quadratic: 0.0,
        roll_damping_ratio: 0.05,
        ..hull
    };
    let flat = swing_damping(&decay_peaks(&linear, 30.0, 200.0));
    for deg in [5.0, 10.0] {
        assert!(
            rel(flat(deg), 0.05) < 0.05,
            "linear at {deg}°: {}",
            flat(deg)
        );
    }
    assert!(at(20.0) > 2.0 * at(5.0));
}

#[test]
fn regular_wave_roll_response_peaks_at_natural_frequency() {
    let hull = Hull::default();
    let wn = 2.0 * PI / hull.roll_period_s();
    let dt = 0.05;
    let mut best = (0.0, 0.0);
    let mut w = 0.80 * wn;
    while w <= 1.20 * wn {
        // beam sea from starboard, 0.2 m amplitude (small roll, near-linear)
        let field = WaveField::regular(0.2, w, 0.0, 0.0);
        let (s, _) = simulate_in_field(
            &hull,
            &field,
            0.0,
            PI / 2.0,
            600.0,
            dt,
            InitialState::default(),
        )
        .unwrap();
        let amp = s.samples[8000..]
            .iter()
            .map(|m| m.roll.abs())
            .fold(0.0, f64::max);
        // response per unit wave slope k a (roll RAO per slope)
        let rao = amp / (field.harmonics()[0].k_rad_m * 0.2);
        if rao > best.1 {
            best = (w, rao);
        }
        w += 0.005 * wn;
    }
    eprintln!(
        "RAO peak at {:.4} (wn {wn:.4}), value {:.3}",
        best.0, best.1
    );
    assert!(rel(best.0, wn) < 0.02, "peak at {} vs ωn {wn}", best.0);
    // dynamic amplification ≈ r / (2ζ_eq) at resonance, ζ_eq the linear part plus the
    // quadratic part's equivalent (4/3π) β₂ θa at the amplitude reached (harmonic balance,
    // ITTC 7.5-02-07-04.5 §3.2)
    let amp = best.1 * field_slope(best.0, 0.2);
    let zeta = hull.roll_damping_ratio + 4.0 / (3.0 * PI) * hull.roll_damping_quadratic * amp;
    let expect = hull.r_factor() / (2.0 * zeta);
    assert!(
        rel(best.1, expect) < 0.15,
        "RAO peak {} vs {expect}",
        best.1
    );
}

/// Wave slope k a of a regular wave of frequency `w` and amplitude `a`.
fn field_slope(w: f64, a: f64) -> f64 {
    WaveField::regular(a, w, 0.0, 0.0).harmonics()[0].k_rad_m * a
}

fn roll_rms(points: u8, chi_deg: f64, kn: f64) -> f64 {
    let sea = SeaSpec::from_points(points).unwrap();
    let s = simulate(
        &Hull::default(),
        &sea,
        kn * KNOT_M_S,
        chi_deg.to_radians(),
        1200.0,
        0.05,
        9,
    )
    .unwrap();
    s.roll_deg().rms
}

#[test]
fn roll_grows_with_sea_state_and_beam_exceeds_head() {
    let (r5, r7, r9) = (
        roll_rms(5, 90.0, 0.0),
        roll_rms(7, 90.0, 0.0),
        roll_rms(9, 90.0, 0.0),
    );
    assert!(r5 < r7 && r7 < r9, "beam roll rms {r5} {r7} {r9}");
    for kn in [0.0, 15.0] {
        let (beam, head) = (roll_rms(7, 90.0, kn), roll_rms(7, 0.0, kn));
        assert!(beam > 2.0 * head, "{kn} kn: beam {beam} head {head}");
    }
}

#[test]
fn calm_sea_gives_exactly_zero_motion() {
    let sea = SeaSpec::from_points(0).unwrap();
    let run = simulate_run(
        &Hull::default(),
        &sea,
        &FieldConfig::default(),
        8.0,
        0.7,
        600.0,
        0.05,
        1,
    )
    .unwrap();
    assert_eq!(run.series.samples.len(), 12001);
    assert!(run.series.samples.iter().all(|m| {
        let t = m.t;
        *m == MotionSample {
            t,
            ..Default::default()
        }
    }));
    assert_eq!(run.report.hs_measured_m, 0.0);
    assert_eq!(run.report.roll_deg, Stat::default());
    assert_eq!(run.series, MotionSeries::zero(600.0, 0.05));
}

#[test]
fn same_seed_is_bit_identical() {
    let sea = SeaSpec::from_points(7).unwrap();
    let hull = Hull::default();
    let a = simulate(&hull, &sea, 7.0, 0.5, 300.0, 0.05, 42).unwrap();
    let b = simulate(&hull, &sea, 7.0, 0.5, 300.0, 0.05, 42).unwrap();
    let c = simulate(&hull, &sea, 7.0, 0.5, 300.0, 0.05, 43).unwrap();
    let bits = |s: &MotionSeries| -> Vec<u64> {
        s.samples
            .iter()
            .flat_map(|m| {
                [
                    m.t,
                    m.roll,
                    m.roll_rate,
                    m.roll_acc,
                    m.pitch,
                    m.pitch_rate,
                    m.pitch_acc,
                    m.heave,
                    m.heave_rate,
                    m.heave_acc,
                ]
            })
            .map(f64::to_bits)
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
    let mut csv_a = Vec::new();
    let mut csv_b = Vec::new();
    a.write_csv(&mut csv_a).unwrap();
    b.write_csv(&mut csv_b).unwrap();
    assert_eq!(csv_a, csv_b);
}

#[test]
fn interpolation_for_the_crowd_step() {
    let sea = SeaSpec::from_points(5).unwrap();
    let s = simulate(&Hull::default(), &sea, 5.0, 1.0, 60.0, 0.05, 1).unwrap();
    let (a, b) = (s.samples[100], s.samples[101]);
    let m = s.at(0.5 * (a.t + b.t));
    assert!((m.roll - 0.5 * (a.roll + b.roll)).abs() < 1e-15);
    assert_eq!(s.at(1e9), *s.samples.last().unwrap());
    assert_eq!(s.at(-3.0), s.samples[0]);
}

#[test]
fn simulate_validates_and_names_fields() {
    let (h, sea) = (Hull::default(), SeaSpec::from_points(5).unwrap());
    let field = |r: Result<MotionSeries, SeaError>| r.unwrap_err().field();
    assert_eq!(
        field(simulate(&h, &sea, -1.0, 0.0, 60.0, 0.05, 1)),
        Some("speed_m_s")
    );
    assert_eq!(
        field(simulate(&h, &sea, 5.0, f64::NAN, 60.0, 0.05, 1)),
        Some("heading_off_bow_rad")
    );
    assert_eq!(
        field(simulate(&h, &sea, 5.0, 0.0, 5.0 * 3600.0, 0.05, 1)),
        Some("duration_s")
    );
    assert_eq!(
        field(simulate(&h, &sea, 5.0, 0.0, 60.0, 0.1, 1)),
        Some("dt_s")
    );
    let e = simulate(&h, &sea, 5.0, 0.0, 60.0, 0.1, 1).unwrap_err();
    assert_eq!(e.to_string(), "dt_s: must be >= 0.001 and <= 0.05, got 0.1");
    let bad_hull = Hull { gm_m: -0.5, ..h };
    assert_eq!(
        field(simulate(&bad_hull, &sea, 5.0, 0.0, 60.0, 0.05, 1)),
        Some("gm_m")
    );
}

#[test]
fn report_json_field_names() {
    let sea = SeaSpec::from_points(7).unwrap();
    let run = simulate_run(
        &Hull::default(),
        &sea,
        &FieldConfig::default(),
        5.0,
        0.3,
        120.0,
        0.05,
        1,
    )
    .unwrap();
    let v = serde_json::to_value(run.report).unwrap();
    for k in [
        "hs_m",
        "tp_s",
        "hs_measured_m",
        "encounter_period_s",
        "roll_deg",
        "pitch_deg",
        "heave_m",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!(v["roll_deg"]["rms"].is_number() && v["roll_deg"]["max"].is_number());
    let s = serde_json::to_value(run.series.samples[3]).unwrap();
    assert!(s["heave_acc"].is_number());
}

/// Release timing: `cargo test --release -- --ignored --nocapture timing`.
#[test]
#[ignore]
fn timing_one_hour_release() {
    let sea = SeaSpec::from_points(7).unwrap();
    let hull = Hull::default();
    let t0 = std::time::Instant::now();
    let s = simulate(&hull, &sea, 10.0, 0.5, 3600.0, 0.05, 1).unwrap();
    let el = t0.elapsed().as_secs_f64();
    println!(
        "simulate 1 h, dt 0.05, 280 harmonics: {el:.3} s ({} samples)",
        s.samples.len()
    );
    assert!(el < 0.5);
}

#[test]
fn a_calm_sea_has_no_encounter_period() {
    // Sea state 0 has no waves to meet: no period (it read 0.2 s), where sea state 7 at
    // 15 kn in head seas meets its 10 s peak every ≈ 6.2 s (Lloyd 1989).
    let run = |points: u8, speed_kn: f64| {
        simulate_run(
            &Hull::default(),
            &SeaSpec::from_points(points).unwrap(),
            &FieldConfig::default(),
            speed_kn * shipevac::sea::hull::KNOT_M_S,
            0.0,
            30.0,
            0.05,
            1,
        )
        .unwrap()
        .report
    };
    assert_eq!(run(0, 15.0).encounter_period_s, None);
    let t = run(7, 15.0).encounter_period_s.unwrap();
    let tp = SeaSpec::from_points(7).unwrap().tp_s;
    assert!(t < tp && t > 0.4 * tp, "{t} s against Tp {tp} s");
}
