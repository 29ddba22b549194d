//! `shipevac run --trajectories FILE` writes PedPy / JuPedSim trajectory text that parses
//! back to the run: a framerate header, one `id frame x y z` row per person and frame.

use std::process::Command;

#[test]
fn run_writes_pedpy_trajectories() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("traj.txt");
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/verification/imo-04.json"
    );
    let status = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args(["run", scenario, "--trajectories"])
        .arg(&out)
        .args(["--frame-dt", "0.5"])
        .output()
        .expect("binary runs");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.lines().any(|l| l == "# framerate: 2"),
        "framerate header"
    );
    let rows: Vec<(u32, u32, f64, f64, f64)> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            assert_eq!(c.len(), 5, "id frame x y z: {l}");
            (
                c[0].parse().unwrap(),
                c[1].parse().unwrap(),
                c[2].parse().unwrap(),
                c[3].parse().unwrap(),
                c[4].parse().unwrap(),
            )
        })
        .collect();
    // Frame 0 has all 100 people of IMO test 4, inside the 8 m × 5 m room, on deck z = 0.
    let first: Vec<_> = rows.iter().filter(|r| r.1 == 0).collect();
    assert_eq!(first.len(), 100);
    assert!(rows.iter().all(|r| (0.0..=8.0).contains(&r.2)
        && (0.0..=5.0).contains(&r.3)
        && r.4 == 0.0
        && (1..=100).contains(&r.0)));
    // People leave: later frames hold fewer, and frames are consecutive.
    let last = rows.iter().map(|r| r.1).max().unwrap();
    assert!(last > 20, "a run of more than 10 s");
    assert!(rows.iter().filter(|r| r.1 == last).count() < 100);
    assert!((0..=last).all(|f| rows.iter().any(|r| r.1 == f)));
}
