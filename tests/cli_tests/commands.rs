//! The command line at its edges: bad input exits with status 2 and names the field;
//! nothing panics.

use crate::shipevac;

fn write(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("shipevac-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn a_scenario_with_a_wrong_type_names_the_field_and_exits_2() {
    let p = write(
        "bad-type.json",
        r#"{"ship": "builtin:costa-allegra", "population": {"count": "many"}}"#,
    );
    let (code, _, err) = shipevac(&["run", &p]);
    assert_eq!(code, 2);
    assert!(err.contains("population.count"), "{err}");
    assert!(!err.contains("panicked"));
}

#[test]
fn a_scenario_with_an_out_of_range_value_names_the_field_and_exits_2() {
    let p = write(
        "bad-value.json",
        r#"{"ship": "builtin:costa-allegra", "population": {"count": 10}, "replications": 0}"#,
    );
    let (code, _, err) = shipevac(&["run", &p]);
    assert_eq!(code, 2);
    assert!(err.contains("replications"), "{err}");
}

#[test]
fn a_broken_ship_reports_the_path_of_the_bad_element() {
    let p = write(
        "bad-ship.json",
        r#"{"ship": {"name": "x", "decks": [{"id": "d", "z": 0, "walkable": [{"outer": [[0,0],[1,1],[1,0],[0,1]]}]}]},
            "population": {"count": 1}}"#,
    );
    let (code, _, err) = shipevac(&["run", &p]);
    assert_eq!(code, 2);
    assert!(
        err.contains("decks[0].walkable[0].outer: polygon intersects itself"),
        "{err}"
    );
}

#[test]
fn a_missing_file_and_malformed_json_exit_2() {
    let (code, _, err) = shipevac(&["run", "/nonexistent/scenario.json"]);
    assert_eq!(code, 2, "{err}");
    let p = write("malformed.json", "{ not json");
    let (code, _, err) = shipevac(&["run", &p]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn motion_rejects_negative_wave_height_and_long_durations() {
    let (code, _, err) = shipevac(&["motion", "--hs", "-1", "--tp", "8"]);
    assert_eq!(code, 2);
    assert!(err.contains("hs_m"), "{err}");
    let (code, _, err) = shipevac(&["motion", "--sea-state", "5", "--duration-s", "100000"]);
    assert_eq!(code, 2);
    assert!(err.contains("duration_s"), "{err}");
}

#[test]
fn motion_json_has_the_documented_fields() {
    let (code, out, err) = shipevac(&[
        "motion",
        "--sea-state",
        "7",
        "--speed-kn",
        "15",
        "--heading-deg",
        "30",
        "--duration-s",
        "600",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "hs_m",
        "tp_s",
        "hs_measured_m",
        "encounter_period_s",
        "roll_deg",
        "pitch_deg",
        "heave_m",
    ] {
        assert!(v.get(k).is_some(), "missing {k} in {out}");
    }
    assert!(v["roll_deg"]["rms"].as_f64().unwrap() > 0.0);
}

#[test]
fn run_json_has_the_documented_fields() {
    let (code, out, err) = shipevac(&[
        "run",
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/verification/imo-01.json"
        ),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "scenario",
        "agents",
        "replications",
        "evacuation_time_s",
        "evacuated",
        "failed",
        "runs",
        "holding",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    for k in [
        "runs",
        "incomplete_runs",
        "all_out",
        "p50",
        "p95",
        "complete",
    ] {
        assert!(v["evacuation_time_s"].get(k).is_some(), "missing {k}");
    }
    for k in ["min", "mean", "p50", "p95", "max"] {
        assert!(v["evacuation_time_s"]["complete"].get(k).is_some());
    }
    assert!(v["runs"][0].get("seed").is_some());
}

#[test]
fn bench_scaling_measures_every_crowd_size_and_every_ship_size() {
    let (code, out, err) = shipevac(&["bench", "--scaling"]);
    assert_eq!(code, 0, "{err}");
    // Four room sizes and four ship sizes, each with a measured, positive rate.
    let rows: Vec<Vec<f64>> = out
        .lines()
        .map(|l| {
            l.split_whitespace()
                .map_while(|w| w.trim_end_matches('%').parse().ok())
                .collect()
        })
        .filter(|r: &Vec<f64>| r.len() >= 4)
        .collect();
    assert_eq!(rows.len(), 8, "{out}");
    let people: Vec<f64> = rows[..4].iter().map(|r| r[0]).collect();
    assert_eq!(people, [250.0, 1000.0, 4000.0, 10_000.0]);
    assert!(rows[..4].iter().all(|r| r[1] > 0.0), "{out}");
    let decks: Vec<f64> = rows[4..].iter().map(|r| r[0]).collect();
    assert_eq!(decks, [2.0, 4.0, 8.0, 16.0]);
    // Deck area grows with the decks; every build and run took time.
    assert!(rows[4..].windows(2).all(|w| w[1][1] > w[0][1]), "{out}");
    assert!(rows[4..].iter().all(|r| r[2] > 0.0 && r[3] > 0.0), "{out}");
}

#[test]
fn ship_muster_json_has_the_documented_fields_and_a_list_loses_the_high_side() {
    let (code, out, err) = shipevac(&["ship", "muster", "builtin:costa-allegra", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "per_station",
        "craft",
        "persons",
        "places",
        "places_left",
        "places_short",
        "lost_craft",
        "e_s",
        "l_s",
        "total_s",
        "limit_s",
        "within_limit",
    ] {
        assert!(v.get(k).is_some(), "missing {k} in {out}");
    }
    assert_eq!(v["within_limit"], true);
    let (code, out, err) = shipevac(&[
        "ship",
        "muster",
        "builtin:costa-allegra",
        "--heel-deg",
        "-22",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let lost = v["lost_craft"].as_array().unwrap();
    assert!(!lost.is_empty() && lost.iter().all(|c| c.as_str().unwrap().ends_with("-s")));
    assert_eq!(
        v["places_left"].as_u64().unwrap() * 2,
        v["places"].as_u64().unwrap()
    );
    // a ship without a muster list, and a list beyond 90°, exit 2 with the reason
    let p = write(
        "no-muster.json",
        r#"{"name": "x", "decks": [{"id": "d", "z": 0, "walkable": [{"outer": [[0,0],[4,0],[4,4],[0,4]]}]}]}"#,
    );
    let (code, _, err) = shipevac(&["ship", "muster", &p]);
    assert_eq!(code, 2);
    assert!(err.contains("no muster list"), "{err}");
    let (code, _, err) = shipevac(&[
        "ship",
        "muster",
        "builtin:costa-allegra",
        "--heel-deg",
        "95",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--heel-deg"), "{err}");
}

#[test]
fn assess_refuses_what_it_cannot_assess_naming_the_flag() {
    let p = write(
        "assess-no-muster.json",
        r#"{"name": "x", "decks": [{"id": "d", "z": 0, "walkable": [{"outer": [[0,0],[4,0],[4,4],[0,4]]}]}]}"#,
    );
    let (code, _, err) = shipevac(&["assess", &p]);
    assert_eq!(code, 2);
    assert!(err.contains("muster list"), "{err}");
    for (flag, value) in [
        ("--runs", "0"),
        ("--heel-deg", "60"),
        ("--embarkation-launching-min", "-5"),
    ] {
        let (code, _, err) = shipevac(&["assess", "builtin:costa-allegra", flag, value]);
        assert_eq!(code, 2, "{flag} {value}: {err}");
        assert!(err.contains(flag), "{flag}: {err}");
    }
}
