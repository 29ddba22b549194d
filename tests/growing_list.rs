//! A list that grows, and footing to the limit (issue 31): no cliff between 20° and 30°
//! of heel, everyone out while interior floors still hold them, and a list given over
//! time (a `list` ramp, or the same ramp as a motion record) felt as it comes.
//! Anchors: `shared/reference/deck-motion.md`, `flooding-and-abandonment.md`.

use shipevac::crowd::Outcome;
use shipevac::files::{load_ship, parse_json};
use shipevac::scenario::{Scenario, run_replications};

/// The same seeds in every condition (common random numbers).
const RUNS: u32 = 4;

fn scenario(layout: &str, people: usize, extra: &str) -> Scenario {
    parse_json(&format!(
        r#"{{"ship": "builtin:{layout}", "population": {{"count": {people}, "response": "all_at_once"}},
            "seed": 11, "time_limit_s": 1800 {extra}}}"#
    ))
    .unwrap()
}

fn runs(sc: &Scenario, layout: &str) -> Vec<Outcome> {
    let world = sc
        .world(load_ship(&format!("builtin:{layout}")).unwrap())
        .unwrap();
    run_replications(&world, sc.seed, RUNS)
}

/// Mean evacuation time, every run with everyone out.
fn mean_all_out(runs: &[Outcome], what: &str) -> f64 {
    for o in runs {
        assert_eq!(o.failed, 0, "{what}: {} people never out", o.failed);
    }
    runs.iter()
        .map(|o| o.evacuation_time_s.unwrap())
        .sum::<f64>()
        / runs.len() as f64
}

fn heel_table(layout: &str, people: usize) {
    let mut last: Option<(f64, f64)> = None;
    for heel in [20.0, 22.0, 24.0, 26.0, 28.0, 30.0] {
        let sc = scenario(layout, people, &format!(r#", "heel_deg": {heel}"#));
        let o = runs(&sc, layout);
        if heel > 26.0 {
            // Beyond the acceptance of the issue: slower still, never a stop.
            let out: usize = o.iter().map(|o| o.evacuated).sum();
            assert!(
                out as f64 >= 0.95 * (people as u32 * RUNS) as f64,
                "{layout} {heel}°: {out} out"
            );
            continue;
        }
        let t = mean_all_out(&o, &format!("{layout} at {heel}°"));
        if let Some((h, prev)) = last {
            assert!(
                t >= 0.97 * prev,
                "{layout}: {t:.1} s at {heel}° after {prev:.1} s at {h}°"
            );
            assert!(
                t <= 1.5 * prev,
                "{layout}: a jump from {prev:.1} s at {h}° to {t:.1} s at {heel}°"
            );
        }
        last = Some((heel, t));
    }
}

#[test]
fn on_the_builtin_ship_the_time_grows_with_heel_from_20_to_26_degrees_without_a_jump_and_everyone_gets_out()
 {
    heel_table("costa-allegra", 500);
}

#[test]
fn on_the_embarkation_layout_the_climb_across_the_slope_grows_with_heel_without_a_jump() {
    heel_table("costa-allegra-embarkation", 150);
}

#[test]
fn a_trim_up_to_the_launching_limit_of_10_degrees_traps_nobody() {
    for trim in [5.0, 10.0] {
        let sc = scenario("costa-allegra", 500, &format!(r#", "trim_deg": {trim}"#));
        mean_all_out(&runs(&sc, "costa-allegra"), &format!("trim {trim}°"));
    }
}

/// A CSV record of the ramp 0 → `to_deg` over `secs` at 10 Hz, as an MRU would log it.
fn ramp_record(to_deg: f64, secs: f64) -> String {
    let mut csv = String::from("t,roll_deg,pitch_deg,heave\n");
    for i in 0..=(secs * 10.0) as usize {
        let t = i as f64 * 0.1;
        csv.push_str(&format!("{t},{},0,0\n", to_deg * t / secs));
    }
    csv
}

#[test]
fn a_list_ramp_is_felt_as_it_comes_and_a_record_of_it_gives_the_same_time() {
    let layout = "costa-allegra";
    let mean = |extra: &str| {
        let sc = scenario(layout, 500, extra);
        mean_all_out(&runs(&sc, layout), extra)
    };
    let ramp = mean(r#", "list": {"points": [[0, 0, 0], [600, 25, 0]]}"#);
    let record = mean(&format!(
        r#", "sea": {{"record": {{"csv": {}}}}}"#,
        serde_json::to_string(&ramp_record(25.0, 600.0)).unwrap()
    ));
    assert!(
        (record / ramp - 1.0).abs() < 0.05,
        "the ramp as a list {ramp:.1} s, as a record {record:.1} s"
    );
    // The crowd is out long before the list is large: no worse than a constant 5°.
    let five = mean(r#", "heel_deg": 5"#);
    assert!(
        ramp <= 1.1 * five,
        "ramp {ramp:.1} s vs a constant 5° {five:.1} s"
    );
    // A fast list lies between the level ship and the list it ends at.
    let fast = mean(
        r#", "list": {"initial_heel_deg": 0, "heel_rate_deg_per_min": 10, "final_heel_deg": 20}"#,
    );
    let (level, twenty) = (mean(""), mean(r#", "heel_deg": 20"#));
    assert!(
        level < fast && fast < twenty,
        "0° {level:.1} s < 0 → 20° in 120 s {fast:.1} s < 20° {twenty:.1} s"
    );
}

#[test]
fn a_run_reports_who_was_aboard_as_the_list_passed_each_5_degrees() {
    let layout = "costa-allegra";
    let sc = scenario(
        layout,
        500,
        r#", "list": {"initial_heel_deg": 0, "heel_rate_deg_per_min": 30, "final_heel_deg": 30}, "replications": 2"#,
    );
    let v = sc
        .parse(load_ship("builtin:costa-allegra").unwrap())
        .unwrap();
    let e = shipevac::scenario::run(&v, false, &|_| {}, &Default::default()).unwrap();
    for run in &e.report.summary.runs {
        let list = run.list.as_ref().expect("a changing list is reported");
        // 30°/min: 5° every 10 s.
        let marks: Vec<(f64, f64)> = list.marks.iter().map(|m| (m.heel_deg, m.t_s)).collect();
        assert!(marks.len() >= 2, "{marks:?}");
        for m in &list.marks {
            assert!((m.t_s - m.heel_deg / 0.5).abs() <= 1.0, "{marks:?}");
            assert!(m.aboard <= 500);
        }
        assert!(list.marks.windows(2).all(|w| w[1].aboard <= w[0].aboard));
        let last = run.evacuation_time_s.unwrap();
        let heel = list.heel_at_last_exit_deg.unwrap();
        assert!(
            (heel - (last * 0.5).min(30.0)).abs() < 0.01,
            "{heel}° at {last} s"
        );
    }
}
