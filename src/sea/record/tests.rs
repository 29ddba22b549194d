//! Tests of a record through `parse_csv`: derivatives, cleaning, bad files, continuation, list.

use std::f64::consts::PI;

use super::columns::DEG;
use super::*;

fn csv(rows: impl Iterator<Item = String>, header: &str) -> String {
    let mut s = String::from(header);
    s.push('\n');
    for r in rows {
        s.push_str(&r);
        s.push('\n');
    }
    s
}

fn sine(rate_hz: f64, secs: f64) -> String {
    let dt = 1.0 / rate_hz;
    let n = (secs / dt) as usize;
    csv(
        (0..=n).map(|i| {
            let t = i as f64 * dt;
            let w = 2.0 * PI / 12.0;
            format!(
                "{t},{},{},{}",
                5.0 * (w * t).sin(),
                0.0,
                0.5 * (w * t).cos()
            )
        }),
        "t,roll_deg,pitch_deg,heave",
    )
}

#[test]
fn derivatives_of_a_sine_at_1_hz() {
    // A 12 s roll of ±5° sampled at 1 Hz: the spline's rate and acceleration are the
    // sine's within a few per cent (Burden & Faires: error O(h⁴) in value).
    let r = parse_csv("s", &sine(1.0, 120.0), Extend::Mirror).unwrap();
    assert!(r.info.resampled);
    assert_eq!(r.series.dt, RESAMPLE_DT_S);
    let w = 2.0 * PI / 12.0;
    let a = 5.0 * DEG;
    for s in r
        .series
        .samples
        .iter()
        .filter(|s| s.t > 20.0 && s.t < 100.0)
    {
        assert!((s.roll - a * (w * s.t).sin()).abs() < 0.01 * a, "{s:?}");
        assert!((s.roll_rate - a * w * (w * s.t).cos()).abs() < 0.02 * a * w);
        assert!((s.roll_acc + a * w * w * (w * s.t).sin()).abs() < 0.06 * a * w * w);
    }
    assert!(r.info.derived.contains(&"roll_acc".to_string()));
}

#[test]
fn spike_replaced_and_gap_bridged() {
    let mut text = sine(10.0, 60.0);
    text = text.replace("\n30,", "\n30,40,0,-0.5\n#");
    let mut lines: Vec<&str> = text.lines().collect();
    // Drop 1 s of rows (a gap of 1.1 s).
    lines.retain(|l| !l.starts_with("40.") && !l.starts_with("40,"));
    let r = parse_csv("s", &lines.join("\n"), Extend::Mirror).unwrap();
    assert_eq!(r.info.spikes_replaced, 1, "{:?}", r.info);
    assert_eq!(r.info.gaps_bridged, 1);
    assert!(r.info.roll_deg.max < 5.2, "{:?}", r.info.roll_deg);
}

#[test]
fn bad_files_name_line_and_column() {
    let e = parse_csv(
        "x",
        "t,roll,pitch,heave\n0,0.1,0,0\n1,abc,0,0\n",
        Extend::Mirror,
    )
    .unwrap_err();
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(3), Some("roll")),
        "{e}"
    );
    let e = parse_csv("x", "t,roll,pitch,heave\n0,10,0,0\n", Extend::Mirror).unwrap_err();
    assert!(e.to_string().contains("roll_deg"), "{e}");
    assert_eq!(e.line, Some(2));
    let e = parse_csv("x", "t,roll,pitch\n0,0,0\n", Extend::Mirror).unwrap_err();
    assert_eq!(e.column.as_deref(), Some("heave"));
    let e = parse_csv("x", "t,roll,pitch,heave,yaw\n", Extend::Mirror).unwrap_err();
    assert_eq!(e.column.as_deref(), Some("yaw"));
    let e = parse_csv(
        "x",
        "t,roll,pitch,heave\n0,0,0,0\n2,0,0,0\n1,0,0,0\n",
        Extend::Mirror,
    )
    .unwrap_err();
    assert_eq!(e.line, Some(4), "{e}");
    let long_gap: String = sine(10.0, 60.0)
        .lines()
        .filter(|l| !l.starts_with("3") || l.starts_with("30,"))
        .collect::<Vec<_>>()
        .join("\n");
    let e = parse_csv("x", &long_gap, Extend::Mirror).unwrap_err();
    assert!(e.message.contains("gap"), "{e}");
    let e = parse_csv("x", &sine(200.0, 10.0), Extend::Mirror).unwrap_err();
    assert!(e.message.contains("Hz"), "{e}");
}

#[test]
fn mirror_is_continuous_and_repeat_periodic() {
    let r = parse_csv("s", &sine(20.0, 30.0), Extend::Mirror).unwrap();
    let s = r.over(100.0);
    assert!(s.duration() >= 100.0);
    for w in s.samples.windows(2) {
        assert!((w[1].roll - w[0].roll).abs() < 0.01, "{:?}", w);
    }
    let mut rep = r.clone();
    rep.info.extend = Extend::Repeat;
    let s = rep.over(100.0);
    let len = r.series.samples.len();
    assert_eq!(s.samples[len].roll, r.series.samples[0].roll);
}

#[test]
fn list_is_the_mean() {
    let text = csv(
        (0..=100).map(|i| format!("{},10,1,0", i as f64 * 0.1)),
        "t;roll_deg;pitch_deg;heave".replace(';', ",").as_str(),
    );
    let r = parse_csv("s", &text, Extend::Mirror).unwrap();
    assert!((r.list_rad[0] - 10.0 * DEG).abs() < 1e-12);
    assert!(r.info.roll_deg.max < 1e-9);
}
