//! Hydrodynamic database import (issue 17): the Capytaine box barge of
//! `tools/box_barge_capytaine.py` read back through `files::load_hull`, its natural periods
//! against Capytaine's own, the default formulas on the same box, and refused files.

use shipevac::files::load_hull;
use shipevac::sea::hydro::{HullModel, HydroError, NamedText, WamitScales, linear_response, rao};
use shipevac::sea::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/box-barge")
}

fn box_barge() -> HullModel {
    load_hull(&data().join("hull.json")).expect("load the box barge")
}

fn capytaine() -> serde_json::Value {
    let text = std::fs::read_to_string(data().join("capytaine_periods.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The default formulas of `Hull` run as the same box (Cb = Cwp = 1, k_yy 42.66 m).
fn box_formulas() -> Hull {
    Hull {
        loa_m: 170.64,
        block_coefficient: 1.0,
        waterplane_coefficient: 1.0,
        pitch_gyradius_m: 42.66,
        ..Hull::default()
    }
}

#[test]
fn imported_periods_match_capytaine_within_2_percent() {
    let m = box_barge();
    assert!(matches!(m, HullModel::Database(_)));
    let p = natural_periods(&m);
    let c = capytaine();
    for (name, got) in [("heave", p.heave), ("roll", p.roll), ("pitch", p.pitch)] {
        let want = c[format!("{name}_s")].as_f64().unwrap();
        eprintln!("{name}: import {got:.3} s, Capytaine {want:.3} s");
        assert!(rel(got, want) < 0.02, "{name}: {got} vs {want}");
        // same data, same fixed point: only the files' 7 digits differ
        assert!(rel(got, want) < 1e-4, "{name}: {got} vs {want}");
    }
}

#[test]
fn default_formulas_on_the_same_box() {
    let (db, f) = (
        natural_periods(&box_barge()),
        natural_periods(&box_formulas().into()),
    );
    eprintln!("| mode | Capytaine / import [s] | default formulas [s] | difference |");
    for (name, a, b) in [
        ("heave", db.heave, f.heave),
        ("roll", db.roll, f.roll),
        ("pitch", db.pitch, f.pitch),
    ] {
        eprintln!(
            "| {name} | {a:.2} | {b:.2} | {:+.1} % |",
            100.0 * (b / a - 1.0)
        );
    }
    for (label, m) in [("import", box_barge()), ("formulas", box_formulas().into())] {
        for chi in [0.0, 90.0] {
            eprintln!(
                "RAO peaks {label} {chi} deg: {:?}",
                rao_peaks(&m, f64::to_radians(chi))
            );
        }
    }
    // stated in docs/sea-and-motion.md: the formulas are short of the box's periods by
    // 3–4 % in heave (A33 = m is low for a box), ~10 % in pitch and ~11 % in roll (the IMO
    // coefficient C is fitted to ship-shaped hulls, with more added inertia than 9.01 m dry)
    assert!(f.heave < db.heave && rel(f.heave, db.heave) < 0.06);
    assert!(f.pitch < db.pitch && rel(f.pitch, db.pitch) < 0.15);
    assert!(f.roll < db.roll && rel(f.roll, db.roll) < 0.15);
}

#[test]
fn long_waves_quasi_static_and_roll_peak_at_roll_period() {
    let m = box_barge();
    // 0.15 rad/s: λ = 2.7 km, the box follows the surface: heave ≈ wave, roll ≈ slope k a
    let w = 0.15;
    let k = w * w / 9.81;
    let head = rao(&m, w, 0.0);
    let beam = rao(&m, w, PI / 2.0);
    assert!((head.heave.norm() - 1.0).abs() < 0.05, "{}", head.heave);
    assert!(head.roll.norm() < 1e-6, "head seas roll {}", head.roll);
    assert!(
        rel(beam.roll.norm(), k) < 0.15,
        "{} vs {k}",
        beam.roll.norm()
    );
    // beam seas from starboard (χ = 90°) roll her to port first? sign as the formula path
    let f = rao(&box_formulas().into(), w, PI / 2.0);
    assert!(
        (beam.roll / f.roll).re > 0.0,
        "roll sign {} vs {}",
        beam.roll,
        f.roll
    );
    assert!((head.heave / rao(&box_formulas().into(), w, 0.0).heave).re > 0.0);
    let p = rao_peaks(&m, PI / 2.0);
    let t = natural_periods(&m);
    eprintln!("beam-sea RAO peaks: {p:?}, natural {t:?}");
    assert!(
        rel(p.roll.period_s, t.roll) < 0.05,
        "{} vs {}",
        p.roll.period_s,
        t.roll
    );
}

#[test]
fn sway_acceleration_of_the_imported_box_is_the_waters_in_long_waves() {
    // A 25 s beam wave (λ ≈ 975 m, 5.7 × the box): the database's free sway,
    // X₂ / (M + A₂₂ + i B₂₂/ω), against the formula path's "moves with the water"
    // (Taylor 1928), both from the same field, in phase and within 10 % in size.
    let HullModel::Database(d) = box_barge() else {
        unreachable!()
    };
    let field = WaveField::regular(1.0, 2.0 * PI / 25.0, 0.0, 0.4);
    let run = |db: bool| {
        let init = InitialState::default();
        let (s, _) = if db {
            shipevac::sea::hydro::simulate_in_field(&d, &field, 0.0, PI / 2.0, 400.0, 0.05, init)
        } else {
            simulate_in_field(&box_formulas(), &field, 0.0, PI / 2.0, 400.0, 0.05, init)
        }
        .unwrap();
        s.samples[2000..]
            .iter()
            .map(|m| m.sway_acc)
            .collect::<Vec<_>>()
    };
    let (db, formulas) = (run(true), run(false));
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let corr = dot(&db, &formulas) / (dot(&db, &db) * dot(&formulas, &formulas)).sqrt();
    let ratio = (dot(&db, &db) / dot(&formulas, &formulas)).sqrt();
    eprintln!("long-wave sway: correlation {corr:.4}, database / formulas {ratio:.3}");
    assert!(corr > 0.98, "correlation {corr}");
    assert!((0.9..1.1).contains(&ratio), "ratio {ratio}");
}

fn roll_rms(model: &HullModel, points: u8) -> f64 {
    let sea = SeaSpec::from_points(points).unwrap();
    let r = simulate_model(
        model,
        &sea,
        &FieldConfig::default(),
        0.0,
        PI / 2.0,
        1200.0,
        0.05,
        9,
    )
    .unwrap();
    r.report.roll_deg.rms
}

#[test]
fn roll_rms_sea_state_7_beam_seas() {
    let (allegra, boxed) = (HullModel::default(), box_barge());
    let (ra, rb, rf) = (
        roll_rms(&allegra, 7),
        roll_rms(&boxed, 7),
        roll_rms(&box_formulas().into(), 7),
    );
    // the linear coupled superposition in the same sea (same seed) for the imported box
    let HullModel::Database(d) = &boxed else {
        unreachable!()
    };
    let sea = SeaSpec::from_points(7).unwrap();
    let field = WaveField::new(&sea, &FieldConfig::default(), 9).unwrap();
    let lin = linear_response(d, &field, PI / 2.0, 1200.0, 0.05).unwrap();
    let rl = lin.roll_deg().rms;
    eprintln!(
        "roll rms, 7 points, beam seas, 0 kn: default hull {ra:.2} deg, box formulas {rf:.2} deg, \
         imported box eq. 7 {rb:.2} deg, imported box linear superposition {rl:.2} deg"
    );
    assert!(rb.is_finite() && rb > 0.5 && rb < 30.0);
    // eq. 7 with the database's coefficients at ω_θ against the frequency-dependent,
    // sway-coupled linear response: same order
    assert!(rel(rb, rl) < 0.35, "eq. 7 {rb} vs linear {rl}");
}

#[test]
fn hull_file_without_database_is_the_formula_path_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("hull.json");
    std::fs::write(
        &p,
        r#"{"lpp_m": 170.64, "beam_m": 25.75, "draught_m": 8.2, "gm_m": 2.0, "loa_m": 187.69}"#,
    )
    .unwrap();
    let m = load_hull(&p).unwrap();
    assert_eq!(m, HullModel::Formulas(Hull::default()));
    let sea = SeaSpec::from_points(5).unwrap();
    let a = simulate(&Hull::default(), &sea, 5.0, 1.0, 60.0, 0.05, 3).unwrap();
    let b = simulate_model(&m, &sea, &FieldConfig::default(), 5.0, 1.0, 60.0, 0.05, 3).unwrap();
    assert_eq!(a, b.series);
}

fn texts() -> [String; 3] {
    ["box.1", "box.3", "box.hst"].map(|f| std::fs::read_to_string(data().join(f)).unwrap())
}

fn import(one: &str, three: &str, hst: &str) -> Result<HydroDb, HydroError> {
    let nt = |name, text| NamedText { name, text };
    HydroDb::from_wamit(
        nt("box.1", one),
        nt("box.3", three),
        nt("box.hst", hst),
        WamitScales::default(),
    )
}

use shipevac::sea::hydro::HydroDb;

fn replace_line(text: &str, n: usize, with: &str) -> String {
    text.lines()
        .enumerate()
        .map(|(k, l)| if k + 1 == n { with } else { l })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn malformed_files_are_refused_with_file_and_line() {
    let [one, three, hst] = texts();
    assert!(import(&one, &three, &hst).is_ok());
    let cut = |s: &str, n: usize| {
        let l = s.lines().nth(n - 1).unwrap();
        let k = l.rfind(char::is_whitespace).unwrap();
        replace_line(s, n, &l[..k])
    };
    let cases = [
        (
            import(&cut(&one, 40), &three, &hst),
            "box.1 line 40: expected 5 numbers `PER I J A B`",
        ),
        (
            import(
                &replace_line(&one, 7, "6.283185e+00 2 1 abc 0.0"),
                &three,
                &hst,
            ),
            "box.1 line 7: expected 5 numbers",
        ),
        (
            import(&one, &cut(&three, 12), &hst),
            "box.3 line 12: expected 7 numbers `PER BETA I MOD PHASE RE IM`",
        ),
        (
            import(
                &one,
                &replace_line(&three, 3, "6.283185e+00 0.0 9 1 0 1 0"),
                &hst,
            ),
            "box.3 line 3: expected 7 numbers",
        ),
        (
            import(&one, &three, &replace_line(&hst, 2, "1 2")),
            "box.hst line 2: expected 3 numbers `I J C`",
        ),
        (
            import(&one, &three, &replace_line(&hst, 15, "3 3 0.0")),
            "box.hst: C(3,3) must be > 0",
        ),
        (
            import(&one, &replace_line(&three, 1, "6.3 0.0 1 0 0 0 0"), &hst),
            "box.3: line 1: period 6.3 s is not in the .1 file",
        ),
    ];
    for (r, want) in cases {
        let e = r.unwrap_err().to_string();
        assert!(e.starts_with(want), "{e}\n  does not start with\n{want}");
    }
    // at the edge, through a hull file: the path of the offending file is named
    let dir = tempfile::tempdir().unwrap();
    for f in ["hull.json", "box.3", "box.hst"] {
        std::fs::copy(data().join(f), dir.path().join(f)).unwrap();
    }
    std::fs::write(dir.path().join("box.1"), cut(&one, 40)).unwrap();
    let e = load_hull(&dir.path().join("hull.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("box.1 line 40: expected"), "{e}");
    std::fs::remove_file(dir.path().join("box.1")).unwrap();
    let e = load_hull(&dir.path().join("hull.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("box.1"), "{e}");
}

#[test]
fn database_path_is_seeded_and_sensible_at_speed() {
    let m = box_barge();
    let sea = SeaSpec::from_points(6).unwrap();
    let cfg = FieldConfig::default();
    let run = |chi: f64, seed| {
        simulate_model(&m, &sea, &cfg, 19.0 * KNOT_M_S, chi, 600.0, 0.05, seed).unwrap()
    };
    let (a, b) = (run(PI / 2.0, 4), run(PI / 2.0, 4));
    assert_eq!(a, b, "same seed, bit-identical");
    let head = run(0.0, 4);
    let (rb, rh) = (a.report.roll_deg.rms, head.report.roll_deg.rms);
    assert!(rb > 3.0 * rh, "beam roll {rb} vs head roll {rh}");
    // head seas at speed: pitch well above beam-sea pitch
    assert!(head.report.pitch_deg.rms > a.report.pitch_deg.rms);
}

#[test]
fn short_form_names_the_folder_and_finds_the_stem() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("hull.json");
    let hull = format!(
        r#"{{"lpp_m": 170.64, "beam_m": 25.75, "draught_m": 8.2, "gm_m": 2.0,
            "block_coefficient": 1.0, "waterplane_coefficient": 1.0, "mass_kg": 3.6931e7,
            "centre_of_gravity_m": [0, 0, 0.638], "gyradii_m": [9.01, 42.66, 42.66],
            "hydrodynamics": "{}"}}"#,
        data().display()
    );
    std::fs::write(&p, hull).unwrap();
    // coefficients taken about the origin (the short form's default) and moved to G
    let m = load_hull(&p).unwrap();
    assert!(matches!(m, HullModel::Database(_)));
    // missing mass properties are named
    std::fs::write(
        &p,
        format!(
            r#"{{"lpp_m": 170.64, "beam_m": 25.75, "draught_m": 8.2, "gm_m": 2.0,
                "hydrodynamics": "{}"}}"#,
            data().display()
        ),
    )
    .unwrap();
    let e = load_hull(&p).unwrap_err().to_string();
    assert!(e.contains("hull: mass_kg: required"), "{e}");
}

/// A scenario's `"hull"` block names the database (read by the CLI, relative to the
/// scenario file); the crowd then rides the imported box. Over the API (no files) it is
/// refused naming `hull.hydrodynamics`.
#[test]
fn a_scenario_rides_the_imported_hull() {
    let hull: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data().join("hull.json")).unwrap()).unwrap();
    let dir = std::env::temp_dir().join(format!("shipevac-hullsc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut hull_abs = hull.clone();
    hull_abs["hydrodynamics"]["dir"] = data().display().to_string().into();
    let scenario = |hull: Option<&serde_json::Value>| {
        let mut sc = serde_json::json!({
            "population": {"count": 30}, "sea": {"points": 7}, "heading_deg": 90,
            "seed": 3, "replications": 1
        });
        if let Some(h) = hull {
            sc["hull"] = h.clone();
        }
        sc
    };
    let run = |name: &str, sc: serde_json::Value| {
        let path = dir.join(name);
        std::fs::write(&path, sc.to_string()).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_shipevac"))
            .args(["run", "--json"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["motion"]["roll_deg"]["rms"].as_f64().unwrap()
    };
    let default = run("default.json", scenario(None));
    let imported = run("box.json", scenario(Some(&hull_abs)));
    // The box rolls less in these seas (roll period 15.1 s against 13.5 s, and the
    // database's excitation): see roll_rms_sea_state_7_beam_seas.
    assert!(
        imported < 0.7 * default,
        "box {imported:.2}° vs default {default:.2}°"
    );

    let sc: shipevac::scenario::Scenario = serde_json::from_value(scenario(Some(&hull))).unwrap();
    let e = sc
        .parse(shipevac::files::load_ship("builtin:costa-allegra").unwrap())
        .err()
        .unwrap();
    assert_eq!(e.path, "hull.hydrodynamics", "{e}");
    let mut bad = hull.clone();
    bad.as_object_mut().unwrap().remove("hydrodynamics");
    bad["gm_m"] = (-1.0).into();
    let sc: shipevac::scenario::Scenario = serde_json::from_value(scenario(Some(&bad))).unwrap();
    let e = sc
        .parse(shipevac::files::load_ship("builtin:costa-allegra").unwrap())
        .err()
        .unwrap();
    assert!(e.path.starts_with("hull."), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
