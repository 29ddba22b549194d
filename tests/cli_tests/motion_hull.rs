//! `shipevac motion --hull FILE --json` reports the hull's natural periods from its
//! hydrodynamic database (the box barge computed with Capytaine, tests/data/box-barge).

use std::process::Command;

#[test]
fn motion_with_the_box_barge_hull_reports_capytaine_s_natural_periods() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/box-barge");
    let out = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args([
            "motion",
            "--sea-state",
            "7",
            "--heading-deg",
            "90",
            "--duration-s",
            "300",
        ])
        .args(["--json", "--hull", &format!("{dir}/hull.json")])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{dir}/capytaine_periods.json")).unwrap(),
    )
    .unwrap();
    for mode in ["heave", "roll", "pitch"] {
        let got = report["natural_periods_s"][mode].as_f64().unwrap();
        let want = reference[format!("{mode}_s")].as_f64().unwrap();
        assert!(
            (got / want - 1.0).abs() < 0.02,
            "{mode}: {got} s vs Capytaine {want} s"
        );
    }
    assert_eq!(report["rao_peaks"][1]["heading_deg"], 90.0);
    // A missing file is refused with exit status 2 and the path.
    let bad = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args([
            "motion",
            "--sea-state",
            "7",
            "--hull",
            "/nonexistent/hull.json",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("/nonexistent/hull.json"));
}
