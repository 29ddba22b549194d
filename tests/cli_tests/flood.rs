//! `shipevac flood` on the box barge of issue 32 (`tests/data/box-barge-flooding`)
//! against the lost-buoyancy solution of a wall-sided box
//! (`shared/reference/flooding-and-abandonment.md`), and its refusals.

use crate::shipevac;

const BARGE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/box-barge-flooding/ship.json"
);

/// The barge's damaged state by lost buoyancy, wall-sided: L 100, B 20, T 5, KG 6 m; a
/// wing compartment l 20 × b 10 m, μ 0.95, from the centreline to starboard.
struct LostBuoyancy {
    gm: f64,
    bm: f64,
    y_f: f64,
    sinkage: f64,
}

fn lost_buoyancy() -> LostBuoyancy {
    let (l, b, t, kg, cl, cb, mu) = (100.0_f64, 20.0_f64, 5.0, 6.0, 20.0, 10.0, 0.95);
    let lost = mu * cl * cb;
    let area = l * b - lost;
    let sinkage = lost * t / area;
    let t1 = t + sinkage;
    // the damaged waterplane's centroid moves to port, away from the lost area at y = −5
    let y_f = lost * 0.5 * cb / area;
    let i_cl = l * b.powi(3) / 12.0 - mu * (cl * cb.powi(3) / 12.0 + lost / mu * 25.0);
    let volume = l * b * t;
    let bm = (i_cl - area * y_f * y_f) / volume;
    let kb = area * t1 * t1 / 2.0 / volume;
    LostBuoyancy {
        gm: kb + bm - kg,
        bm,
        y_f,
        sinkage,
    }
}

impl LostBuoyancy {
    /// GZ(φ) = sin φ (GM' + ½ BM' tan² φ) − y_F cos φ.
    fn gz(&self, phi: f64) -> f64 {
        phi.sin() * (self.gm + 0.5 * self.bm * phi.tan().powi(2)) - self.y_f * phi.cos()
    }
    /// The heel where GZ = 0, by bisection.
    fn heel(&self) -> f64 {
        let (mut lo, mut hi) = (0.0, 0.5);
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if self.gz(m) < 0.0 { lo = m } else { hi = m }
        }
        0.5 * (lo + hi)
    }
}

#[test]
fn flood_barge_matches_lost_buoyancy() {
    let (code, out, err) = shipevac(&["flood", BARGE, "--breach", "wing", "--json"]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = &r["final"];
    let lb = lost_buoyancy();
    let phi = lb.heel();
    let want_sinkage = lb.sinkage + lb.y_f * phi.tan();
    let (heel, sinkage) = (
        f["heel_deg"].as_f64().unwrap(),
        f["sinkage_m"].as_f64().unwrap(),
    );
    println!(
        "barge: heel {heel:.4}° (formula {:.4}°), sinkage {sinkage:.5} m (formula {want_sinkage:.5} m)",
        phi.to_degrees()
    );
    assert_eq!(r["outcome"], "equilibrium");
    assert!((heel / phi.to_degrees() - 1.0).abs() < 0.02);
    assert!((sinkage / want_sinkage - 1.0).abs() < 0.02);
    assert!(f["trim_deg"].as_f64().unwrap().abs() < 1e-6);
    // the damaged GM upright and the GZ curve while the box is wall-sided (to 30°)
    let s = &r["stability"];
    let gm = s["gm_m"].as_f64().unwrap();
    println!("barge: GM' {gm:.4} m (formula {:.4} m)", lb.gm);
    assert!((gm / lb.gm - 1.0).abs() < 0.01);
    for p in s["gz_curve"].as_array().unwrap() {
        let (deg, gz) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        if deg <= 25.0 {
            assert!((gz - lb.gz(deg.to_radians())).abs() < 1e-3, "{deg}°: {gz}");
        }
    }
    // 99 % of the water is in before the end, and the deck edge stays dry
    let t_eq = r["t_equilibrium_s"].as_f64().unwrap();
    let end = r["history"].as_array().unwrap().last().unwrap()["t_s"]
        .as_f64()
        .unwrap();
    assert!(t_eq > 0.0 && t_eq < end, "{t_eq} of {end}");
    assert!(r["critical"].is_null());
    assert!(r["bulkhead_deck"]["t_s"].is_null());
}

#[test]
fn flood_critical_heel_and_csv() {
    let csv = std::env::temp_dir().join(format!("shipevac-flood-{}.csv", std::process::id()));
    let (code, out, err) = shipevac(&[
        "flood",
        BARGE,
        "--breach",
        "wing",
        "--critical-heel-deg",
        "8",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("heel reaches 8° at"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,heel_deg,trim_deg,sinkage_m,wing_m3")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // the heel and the water grow together, from upright and dry
    assert_eq!(rows[0][1], 0.0);
    assert_eq!(rows[0][4], 0.0);
    assert!(
        rows.windows(2)
            .all(|w| w[1][0] > w[0][0] && w[1][4] >= w[0][4])
    );
    let (code, out, _) = shipevac(&[
        "flood",
        BARGE,
        "--breach",
        "wing",
        "--critical-heel-deg",
        "8",
        "--json",
    ]);
    assert_eq!(code, 0);
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t8 = r["critical"]["t_s"].as_f64().unwrap();
    assert!(t8 > 0.0 && t8 < r["t_equilibrium_s"].as_f64().unwrap());
    std::fs::remove_file(csv).ok();
}

#[test]
fn flood_refuses_what_it_cannot_flood() {
    let (code, _, err) = shipevac(&["flood", BARGE, "--breach", "bow"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("no breach \"bow\"") && err.contains("wing"),
        "{err}"
    );
    // the barge without its subdivision
    let mut intact: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(BARGE).unwrap()).unwrap();
    intact.as_object_mut().unwrap().remove("subdivision");
    let path = std::env::temp_dir().join(format!("shipevac-intact-{}.json", std::process::id()));
    std::fs::write(&path, intact.to_string()).unwrap();
    let (code, _, err) = shipevac(&["flood", path.to_str().unwrap(), "--breach", "wing"]);
    std::fs::remove_file(&path).ok();
    assert_eq!(code, 2);
    assert!(err.contains("no subdivision"), "{err}");
    // the built-in ship has one, with its own breach
    let (code, _, err) = shipevac(&["flood", "builtin:costa-allegra", "--breach", "wing"]);
    assert_eq!(code, 2);
    assert!(err.contains("two-compartments-amidships"), "{err}");
    let (code, _, err) = shipevac(&["flood", BARGE, "--breach", "wing", "--duration-s", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("--duration-s"), "{err}");
}

#[test]
fn a_broken_subdivision_reports_every_path() {
    let mut ship: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(BARGE).unwrap()).unwrap();
    let sub = &mut ship["subdivision"];
    sub["compartments"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({
            "id": "overlapping", "x": [0.0, 30.0], "y": [-10.0, 0.0], "z": [-5.0, 2.0],
            "permeability": 1.2
        }));
    sub["openings"][0]["from"] = "nowhere".into();
    sub["breaches"][0]["opens"] = serde_json::json!(["wing-bottom", "missing"]);
    sub["hydrostatics"]["displacement_t"] = 9000.0.into();
    let path =
        std::env::temp_dir().join(format!("shipevac-broken-sub-{}.json", std::process::id()));
    std::fs::write(&path, ship.to_string()).unwrap();
    let (code, out, err) = shipevac(&["ship", "validate", path.to_str().unwrap()]);
    std::fs::remove_file(&path).ok();
    assert_eq!(code, 2, "{out}");
    for want in [
        "subdivision.hydrostatics.displacement_t: floats the hull at a draught of 4.390 m",
        "subdivision.compartments[1].permeability: must be > 0 and <= 1, got 1.2",
        "subdivision.compartments[1]: overlaps compartment \"wing\"",
        "subdivision.openings[0].from: no compartment \"nowhere\"",
        "subdivision.breaches[0].opens[1]: no opening \"missing\"",
    ] {
        assert!(err.contains(want), "missing {want:?} in\n{err}");
    }
}
