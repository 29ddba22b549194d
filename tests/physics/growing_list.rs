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

/// A sea state 7 roll in beam seas at rest, as `shipevac motion --csv` logs it, over
/// `secs` at 20 Hz, with `ramp_deg` of list growing linearly over it added to the roll
/// [deg] (a flooding ship rolling in a storm, as her MRU would log it).
fn rolling_record(ramp_deg: f64, secs: f64) -> String {
    use shipevac::sea::{FieldConfig, HullModel, SeaSpec, simulate_model};
    let sea = SeaSpec::from_points(7).unwrap();
    let run = simulate_model(
        &HullModel::default(),
        &sea,
        &FieldConfig::default(),
        0.0,
        90f64.to_radians(),
        secs,
        0.05,
        7,
    )
    .unwrap();
    let mut csv = String::from("t,roll_deg,pitch_deg,heave\n");
    for m in &run.series.samples {
        csv.push_str(&format!(
            "{},{},{},{}\n",
            m.t,
            m.roll.to_degrees() + ramp_deg * m.t / secs,
            m.pitch.to_degrees(),
            m.heave
        ));
    }
    csv
}

/// The list of a record is its slow part, whatever rolls on top: the same sea state 7
/// roll with the ramp in the record, or as a `list` over the record of the roll alone,
/// gives the same evacuation (the same roll both times, so only the split differs).
#[test]
fn a_rolling_record_with_a_growing_list_gives_the_time_of_its_roll_plus_the_list() {
    let layout = "costa-allegra";
    let mean = |extra: String| {
        let sc = scenario(layout, 500, &extra);
        mean_all_out(&runs(&sc, layout), "rolling record")
    };
    let sea = |csv: String| {
        format!(
            r#", "sea": {{"record": {{"csv": {}}}}}"#,
            serde_json::to_string(&csv).unwrap()
        )
    };
    let in_record = mean(sea(rolling_record(25.0, 600.0)));
    let as_list = mean(
        sea(rolling_record(0.0, 600.0)) + r#", "list": {"points": [[0, 0, 0], [600, 25, 0]]}"#,
    );
    eprintln!("SS7 roll + ramp in the record {in_record:.1} s, as a list {as_list:.1} s");
    assert!(
        (in_record / as_list - 1.0).abs() < 0.05,
        "the ramp in the rolling record {in_record:.1} s, as a list over its roll {as_list:.1} s"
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
        // Every 5° to 30° is marked, also those the list passed after everyone was out:
        // nobody aboard there ("everyone out before"), not a mark missing.
        assert_eq!(
            list.marks.iter().map(|m| m.heel_deg).collect::<Vec<_>>(),
            [5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
        );
        let last = run.evacuation_time_s.unwrap();
        for m in list.marks.iter().filter(|m| m.t_s > last + 1.0) {
            assert_eq!(m.aboard, 0, "{marks:?} after the last exit at {last} s");
        }
        let heel = list.heel_at_last_exit_deg.unwrap();
        assert!(
            (heel - (last * 0.5).min(30.0)).abs() < 0.01,
            "{heel}° at {last} s"
        );
    }
}

#[test]
fn the_summary_answers_the_master_at_20_degrees() {
    let layout = "costa-allegra";
    // From 15° at 6°/min: 20° after 50 s, when a 500-person evacuation is still going.
    let sc = scenario(
        layout,
        500,
        r#", "list": {"initial_heel_deg": 15, "heel_rate_deg_per_min": 6, "final_heel_deg": 30}, "replications": 4"#,
    );
    let v = sc
        .parse(load_ship("builtin:costa-allegra").unwrap())
        .unwrap();
    let e = shipevac::scenario::run(&v, false, &|_| {}, &Default::default()).unwrap();
    let s = &e.report.summary;
    let list = s.list.as_ref().expect("a changing list is summarised");
    let at20 = list.marks.iter().find(|m| m.heel_deg == 20.0).unwrap();
    assert!((at20.t_s - 50.0).abs() <= 1.0, "{at20:?}");
    assert_eq!(at20.runs_reached, 4);
    // The counts are the runs' own.
    let aboard: Vec<usize> = s
        .runs
        .iter()
        .map(|r| r.list.as_ref().unwrap().marks[3].aboard)
        .collect();
    assert_eq!(at20.aboard_max, *aboard.iter().max().unwrap());
    assert_eq!(
        at20.runs_all_out,
        aboard.iter().filter(|&&a| a == 0).count()
    );
    let head = &list.headline;
    if at20.runs_all_out == 4 {
        assert!(
            head.starts_with("everyone out in every run (4) before the list reaches 20°"),
            "{head}"
        );
    } else {
        assert!(
            head.starts_with(&format!(
                "in 95 % of runs at most {} people aboard when the list reaches 20° (0:50",
                at20.aboard_p95
            )),
            "{head}"
        );
    }
    // The list curve the dashboard draws: 15° at the alarm, 6°/min, held at 30°.
    let c = &list.heel_curve;
    assert_eq!(c[0][0], 0.0);
    assert!(
        c.iter()
            .all(|&[t, h]| (h - (15.0 + t / 10.0).min(30.0)).abs() < 1e-6),
        "{c:?}"
    );
    // A steady list has none of it.
    let steady = scenario(layout, 50, r#", "heel_deg": 20"#)
        .parse(load_ship("builtin:costa-allegra").unwrap())
        .unwrap();
    let e = shipevac::scenario::run(&steady, false, &|_| {}, &Default::default()).unwrap();
    assert!(e.report.summary.list.is_none());
}

/// Kim, Kim & Han 2020's hazard map as a sweep: the evacuated share falls and the
/// isolated grow with the initial heel and with the heel rate.
#[test]
fn a_hazard_sweep_maps_the_share_out_over_initial_heel_and_heel_rate() {
    use shipevac::analysis::advice::AdviceSettings;
    use shipevac::sweep::{Grid, hazard};
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let mut base = scenario("costa-allegra", 200, r#", "replications": 4"#);
    base.time_limit_s = Some(300.0);
    let grid = Grid {
        initial_heels_deg: vec![0.0, 25.0],
        heel_rates_deg_per_min: vec![2.0, 20.0],
        ..Grid::new(vec![0], vec![0.0], vec![0.0])
    };
    let r =
        shipevac::sweep::run(&base, &ship, &grid, &AdviceSettings::default(), &|_, _| {}).unwrap();
    assert_eq!(r.grid.len(), 4);
    let cell = |h: f64, rate: f64| {
        let p = r
            .grid
            .iter()
            .find(|p| p.at.initial_heel_deg == Some(h) && p.at.heel_rate_deg_per_min == Some(rate))
            .unwrap();
        (p.evacuated_share.mean, p.isolated_mean)
    };
    // Upright and slow: 2°/min adds about 2° in a one-minute evacuation.
    assert_eq!(cell(0.0, 2.0), (1.0, 0.0));
    // 25° and 20°/min: past the walking and the crawling limits within a minute.
    let (share, isolated) = cell(25.0, 20.0);
    assert!(
        share < 0.5 && isolated > 100.0,
        "{share} out, {isolated} isolated"
    );
    for (a, b) in [
        ((0.0, 2.0), (0.0, 20.0)),
        ((25.0, 2.0), (25.0, 20.0)),
        ((0.0, 20.0), (25.0, 20.0)),
        ((0.0, 2.0), (25.0, 2.0)),
    ] {
        let (sa, ia) = cell(a.0, a.1);
        let (sb, ib) = cell(b.0, b.1);
        assert!(
            sb <= sa && ib >= ia,
            "{a:?}: {sa} out, {ia} isolated; {b:?}: {sb}, {ib}"
        );
    }
    let svg = hazard::map_svg(&r.grid, "the built-in ship").unwrap();
    assert_eq!(svg.matches("<rect x=").count(), 4);
    let csv = hazard::table_csv(&r.grid);
    assert_eq!(csv.lines().count(), 5);
    assert!(
        csv.lines()
            .nth(1)
            .unwrap()
            .starts_with("0,0,0,0,2,4,1.0000,1.0000,0.00"),
        "{csv}"
    );
}
