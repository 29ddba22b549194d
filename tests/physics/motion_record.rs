//! The ship's measured motion as the sea of a scenario: a record of a simulated sea gives
//! the crowd that sea's outcome, a steady roll is a list, and bad files are refused with
//! the line and the column (issue 17; docs/sea-and-motion.md, "Measured motion").

use std::process::Command;

use shipevac::crowd::deck_motion::motion_series;
use shipevac::crowd::outcome::Outcome;
use shipevac::files::{load_ship, parse_json};
use shipevac::scenario::{Scenario, replication_seed, run_replications};

const RUNS: u32 = 3;

fn scenario(extra: &str) -> Scenario {
    parse_json(&format!(
        r#"{{"ship": "builtin:costa-allegra", "population": {{"count": 200}},
            "seed": 11, "time_limit_s": 400 {extra}}}"#
    ))
    .unwrap()
}

fn run(sc: &Scenario) -> Vec<Outcome> {
    let world = sc
        .world(load_ship("builtin:costa-allegra").unwrap())
        .unwrap();
    run_replications(&world, sc.seed, RUNS)
}

fn times(runs: &[Outcome]) -> Vec<f64> {
    runs.iter()
        .map(|o| o.evacuation_time_s.expect("someone out"))
        .collect()
}

#[test]
fn a_record_of_a_simulated_sea_gives_that_seas_crowd_outcome() {
    let sea = scenario(r#", "sea": {"points": 8}, "speed_kn": 15, "heading_deg": 90"#);
    let world = sea
        .world(load_ship("builtin:costa-allegra").unwrap())
        .unwrap();
    let motion = world.motion.as_ref().unwrap();
    // The sea replication 0 feels, written as `shipevac motion --csv` writes it.
    let series = motion_series(motion, replication_seed(sea.seed, 0), 401.0);
    let mut csv = Vec::new();
    series.write_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let rec = scenario(&format!(
        r#", "sea": {{"record": {{"csv": {}, "name": "ss8"}}}}"#,
        serde_json::to_string(&csv).unwrap()
    ));
    let rworld = rec
        .world(load_ship("builtin:costa-allegra").unwrap())
        .unwrap();
    let r = rworld.motion.as_ref().unwrap().record.as_ref().unwrap();
    // Uniform at 20 Hz with every column: replayed sample for sample.
    assert!(!r.info.resampled, "{:?}", r.info);
    assert_eq!(r.series, series);

    let a = &run(&sea)[0];
    let b = &run_replications(&rworld, rec.seed, 1)[0];
    let (ta, tb) = (a.evacuation_time_s.unwrap(), b.evacuation_time_s.unwrap());
    assert_eq!(a.evacuated, b.evacuated);
    // The same motion; only the record's mean roll (its list estimate) is new.
    assert!(
        r.list_rad[0].to_degrees().abs() < 0.5,
        "list {:?}",
        r.info.list_deg
    );
    // One run each: the record's list estimate (0.12° here) is enough to move a crowd of
    // 200 onto neighbouring paths, a few per cent on one run.
    assert!(
        (tb / ta - 1.0).abs() < 0.05,
        "sea {ta:.1} s, record {tb:.1} s"
    );
    let (ma, mb) = (a.motion.unwrap(), b.motion.unwrap());
    assert!((ma.roll_deg.rms - mb.roll_deg.rms).abs() < 0.05 * ma.roll_deg.rms);
}

#[test]
fn a_steady_10_degree_roll_record_is_a_10_degree_list() {
    let rows: String = (0..=600)
        .map(|i| format!("{:.1},10,0,0\n", f64::from(i) * 0.1))
        .collect();
    let csv = format!("t,roll_deg,pitch_deg,heave\n{rows}");
    let rec = scenario(&format!(
        r#", "sea": {{"record": {{"csv": {}}}}}"#,
        serde_json::to_string(&csv).unwrap()
    ));
    let heel = scenario(r#", "heel_deg": 10"#);
    let (tr, th) = (times(&run(&rec)), times(&run(&heel)));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mr, mh) = (mean(&tr), mean(&th));
    assert!((mr / mh - 1.0).abs() < 0.03, "record {tr:?} vs heel {th:?}");
}

#[test]
fn malformed_records_are_refused_with_the_line_and_the_column() {
    let sc =
        scenario(r#", "sea": {"record": {"csv": "t,roll,pitch,heave\n0,0,0,0\n0.1,x,0,0\n"}}"#);
    let e = sc
        .parse(load_ship("builtin:costa-allegra").unwrap())
        .err()
        .unwrap();
    assert_eq!(e.path, "sea.record");
    assert!(e.message.contains("line 3: roll: not a number"), "{e}");

    // Degrees in a radian column, over the CLI.
    let dir = std::env::temp_dir().join(format!("shipevac-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rows: String = (0..100).map(|i| format!("{i},12.5,1,0.2\n")).collect();
    std::fs::write(dir.join("mru.csv"), format!("t,roll,pitch,heave\n{rows}")).unwrap();
    std::fs::write(
        dir.join("sc.json"),
        r#"{"population": {"count": 20}, "sea": {"record": "mru.csv"}}"#,
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .arg("run")
        .arg(dir.join("sc.json"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("sea.record: mru.csv: line 2: roll: 716.2° is beyond ±60° (in degrees? name the column roll_deg)"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_cli_runs_a_record_file_and_reports_it() {
    let dir = std::env::temp_dir().join(format!("shipevac-record-ok-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A 1 Hz log of a 14 s roll of ±6° about a 2° list, with one spike.
    let rows: String = (0..=120)
        .map(|i| {
            let t = f64::from(i);
            let roll = if i == 50 {
                40.0
            } else {
                2.0 + 6.0 * (2.0 * std::f64::consts::PI * t / 14.0).sin()
            };
            format!("{t};{roll};0.5;0\n")
        })
        .collect();
    std::fs::write(
        dir.join("mru.csv"),
        format!("time_s;roll_deg;pitch_deg;heave_m\n{rows}"),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args([
            "run",
            "examples/costa-allegra-500.json",
            "--replications",
            "1",
            "--json",
        ])
        .arg("--record")
        .arg(dir.join("mru.csv"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let r = &v["motion_record"];
    assert_eq!(r["spikes_replaced"], 1, "{r}");
    assert_eq!(r["rate_hz"], 1.0);
    assert_eq!(r["series_rate_hz"], 20.0);
    assert!(
        (r["list_deg"][0].as_f64().unwrap() - 2.0).abs() < 0.3,
        "{r}"
    );
    assert!(
        (r["roll_deg"]["max"].as_f64().unwrap() - 6.0).abs() < 0.4,
        "{r}"
    );
    assert_eq!(v["failed"], 0.0);
    std::fs::remove_dir_all(&dir).ok();
}
