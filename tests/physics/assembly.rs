//! People go where the muster list says (issue 33, item 2): with `sim.evacuate_to:
//! "assembly_stations"`, passengers walk to the station their cabin or public space is
//! assigned to, past a nearer exit and a nearer station; crew to their duty station;
//! someone whose station cannot be reached goes to the nearest that can, counted as
//! reassigned. Walkers at exactly 1 m/s, so each arrival is checked against the walk's
//! length by hand.

use shipevac::crowd::{Outcome, World};
use shipevac::files::parse_json;
use shipevac::scenario::{Scenario, ShipRef};

/// A 60 m × 4 m corridor deck (y from −2 to 2) with an exit at its west end (x = 0), a
/// lounge at each end, station "W" (x 10–14) for the east lounge and station "E" (x 46–50)
/// for the west lounge: the nearest exit and the nearest station are never one's own.
/// A duty station "bridge" at x = 30 for two crew. `east_station_cut_off` moves station
/// E to a separate space (x 70–80) no walk reaches.
fn ship(east_station_cut_off: bool) -> String {
    let (annex, east, east_x) = if east_station_cut_off {
        (
            r#", {"outer": [[70, -2], [80, -2], [80, 2], [70, 2]]}"#,
            "[[72, -2], [76, -2], [76, 2], [72, 2]]",
            74,
        )
    } else {
        ("", "[[46, -2], [50, -2], [50, 2], [46, 2]]", 48)
    };
    format!(
        r#"{{ "name": "two stations", "decks": [{{ "id": "d", "z": 10,
    "walkable": [{{ "outer": [[0, -2], [60, -2], [60, 2], [0, 2]] }}{annex}],
    "exits": [{{ "id": "west-door", "segment": [[0, -1], [0, 1]] }}],
    "pois": [
      {{ "id": "west-lounge", "kind": "public", "polygon": [[2, -2], [8, -2], [8, 2], [2, 2]], "capacity": 20 }},
      {{ "id": "east-lounge", "kind": "public", "polygon": [[52, -2], [58, -2], [58, 2], [52, 2]], "capacity": 20 }}
    ] }}],
  "muster": {{
    "stations": [
      {{ "id": "W", "deck": "d", "polygon": [[10, -2], [14, -2], [14, 2], [10, 2]], "assigned": ["east-lounge"] }},
      {{ "id": "E", "deck": "d", "polygon": {east}, "assigned": ["west-lounge"] }}
    ],
    "craft": [
      {{ "id": "mes-w", "kind": "mes", "capacity": 30, "station": "W", "deck": "d", "at": [12, -2], "davit_z": 10, "rate_per_min": 30 }},
      {{ "id": "mes-e", "kind": "mes", "capacity": 30, "station": "E", "deck": "d", "at": [{east_x}, -2], "davit_z": 10, "rate_per_min": 30 }}
    ],
    "crew_stations": [{{ "id": "bridge", "deck": "d", "at": [30, 0], "crew": 2 }}]
  }} }}"#
    )
}

/// Five passengers at 1 m/s in each lounge (x = 5 and x = 55) and `crew` crew at x = 54,
/// evacuating to `to`.
fn scenario(to: &str, east_station_cut_off: bool, crew: usize) -> Scenario {
    let at = |x: f64| -> Vec<String> {
        (0..5)
            .map(|k| format!(r#"{{"deck": "d", "at": [{x}, {}]}}"#, -1.2 + 0.6 * k as f64))
            .collect()
    };
    let walkers = |x: f64| {
        format!(
            r#"{{"count": 5, "demographic": {{"custom": {{"flat": [1.0, 1.0],
              "stairs_down": [0.8, 0.8], "stairs_up": [0.6, 0.6]}}}},
              "placement": {{"points": [{}]}}}}"#,
            at(x).join(",")
        )
    };
    let crew_group = if crew > 0 {
        let pts: Vec<String> = (0..crew)
            .map(|k| format!(r#"{{"deck": "d", "at": [54, {}]}}"#, -0.6 + 1.2 * k as f64))
            .collect();
        format!(
            r#", {{"count": {crew}, "demographic": "crew", "placement": {{"points": [{}]}}}}"#,
            pts.join(",")
        )
    } else {
        String::new()
    };
    parse_json(&format!(
        r#"{{"ship": {}, "population": {{"groups": [{}, {}{crew_group}]}},
            "sim": {{"evacuate_to": "{to}"}}, "seed": 3, "time_limit_s": 300}}"#,
        ship(east_station_cut_off),
        walkers(5.0),
        walkers(55.0)
    ))
    .expect("scenario parses")
}

fn world(sc: &Scenario) -> World {
    let ShipRef::Inline(ship) = &sc.ship else {
        unreachable!("inline ship")
    };
    sc.world((**ship).clone()).expect("valid scenario")
}

/// (where, when) of each person who got there, by group.
fn arrivals(o: &Outcome, group: usize) -> Vec<(String, f64)> {
    o.agents
        .iter()
        .filter(|a| a.group == group)
        .map(|a| {
            (
                a.exit.clone().expect("got there"),
                a.exit_time_s.expect("got there"),
            )
        })
        .collect()
}

#[test]
fn passengers_walk_past_the_nearer_exit_and_station_to_their_own() {
    let to_exits = world(&scenario("exits", false, 0)).run(1);
    let mustered = world(&scenario("assembly_stations", false, 0)).run(1);
    assert_eq!(to_exits.evacuated, 10);
    assert_eq!(mustered.evacuated, 10);
    // To the exits, the west lounge is out through the west door within 5 m of walking.
    for (id, t) in arrivals(&to_exits, 0) {
        assert_eq!(id, "west-door");
        assert!(t < 10.0, "west lounge out in {t:.1} s");
    }
    // To their stations, each lounge crosses the other's stream to the far station: the
    // west lounge from x = 5 to station E's edge at x = 46 (41 m), the east lounge from
    // x = 55 to station W's at x = 14 (41 m), at 1 m/s, with up to 25 % lost in the
    // counterflow.
    for (group, station) in [(0, "E"), (1, "W")] {
        let times: Vec<f64> = arrivals(&mustered, group).iter().map(|a| a.1).collect();
        println!("group {group} at {station}: {times:.1?} s");
        for (id, t) in arrivals(&mustered, group) {
            assert_eq!(id, station, "group {group} musters at {station}");
            assert!(
                (41.0..=51.5).contains(&t),
                "group {group} at {station} in {t:.1} s"
            );
        }
    }
    assert!(mustered.agents.iter().all(|a| !a.reassigned));
    // Each station's arrivals are counted beside the (unused) exit.
    let count = |id: &str| mustered.exits.iter().find(|e| e.id == id).map(|e| e.count);
    assert_eq!(
        (count("W"), count("E"), count("west-door")),
        (Some(5), Some(5), Some(0))
    );
}

#[test]
fn crew_go_to_their_duty_station_against_the_flow() {
    let o = world(&scenario("assembly_stations", false, 2)).run(2);
    assert_eq!(o.evacuated, 12);
    // From x = 54 to within 1 m of the bridge at x = 30: 23 m, at crew speeds of at least
    // 0.93 m/s (IMO: as passengers under 30), with the passengers' stream to pass.
    for (id, t) in arrivals(&o, 2) {
        assert_eq!(id, "bridge");
        assert!(
            t > 23.0 / 1.85 && t < 23.0 / 0.93 * 1.3,
            "crew at the bridge in {t:.1} s"
        );
    }
}

#[test]
fn someone_whose_station_cannot_be_reached_goes_to_the_nearest_that_can() {
    let o = world(&scenario("assembly_stations", true, 0)).run(1);
    assert_eq!(o.evacuated, 10, "everyone reaches a station");
    for a in o.agents.iter().filter(|a| a.group == 0) {
        // The west lounge's own station E is in a space no walk reaches: station W
        // (x = 10, 5 m from x = 5) instead, counted as reassigned.
        assert_eq!(a.exit.as_deref(), Some("W"));
        assert!(a.reassigned);
        assert!(a.exit_time_s.unwrap() < 10.0);
    }
    assert!(
        o.agents
            .iter()
            .filter(|a| a.group == 1)
            .all(|a| !a.reassigned)
    );
    // The report counts them: five a run.
    let sc = scenario("assembly_stations", true, 0);
    let ShipRef::Inline(ship) = &sc.ship else {
        unreachable!()
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let r = shipevac::scenario::evaluate(&sc, (**ship).clone(), &|_| {}, &never).unwrap();
    assert_eq!(r.summary.reassigned, Some(5.0));
}

#[test]
fn assembly_stations_need_a_muster_list() {
    let mut sc = scenario("assembly_stations", false, 0);
    let ShipRef::Inline(ship) = &mut sc.ship else {
        unreachable!()
    };
    ship.muster = None;
    let ship = (**ship).clone();
    let e = sc.world(ship).err().expect("refused");
    assert_eq!(e.path, "sim.evacuate_to");
    assert!(e.message.contains("muster list"), "{}", e.message);
}

/// The built-in ship's four cases end to end, 3 runs each: the terms add up, the
/// response term is the case's, the secondary cases lose one whole stairway, and 3 runs
/// give no verdict. (`the_built_in_ship_at_50_runs_a_case` runs the full 50.)
#[test]
fn the_four_cases_of_the_built_in_ship() {
    use shipevac::analysis::imo::ImoVerdict;
    use shipevac::assessment::{AssessmentRequest, Case, assess};
    let ship = shipevac::ship::builtin::get("costa-allegra").unwrap();
    let req = AssessmentRequest {
        runs: 3,
        ..Default::default()
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let r = assess(&ship, "builtin:costa-allegra", &req, &|_| {}, &never)
        .expect("valid")
        .expect("not cancelled");
    assert_eq!(r.cases.len(), 4);
    assert_eq!(r.verdict, ImoVerdict::NotAssessed);
    let plan = r.abandonment.as_ref().expect("E + L from the muster list");
    for c in &r.cases {
        println!(
            "{}: R {:?} T {:?} E {:?} L {:?} total {:?} of {} — {}",
            c.name, c.r_s, c.t_s, c.e_s, c.l_s, c.total_s, c.limit_s, c.text
        );
        assert_eq!(
            (c.runs, c.runs_left_behind, c.people),
            (3, 0, 1512),
            "{}",
            c.name
        );
        let (r_s, t_s) = (c.r_s.unwrap(), c.t_s.unwrap());
        assert!((r_s + t_s - c.assembly_s.unwrap()).abs() < 1e-9);
        // R is a response drawn from the case's distribution (night 420–700 s, day 300–500).
        let (lo, hi) = if c.case == Case::Night || c.case == Case::NightSecondary {
            (420.0, 700.0)
        } else {
            (300.0, 500.0)
        };
        assert!((lo..=hi).contains(&r_s), "{}: R {r_s}", c.name);
        // Walking to deck 4 from as far as deck 1 or 8 takes minutes, not seconds.
        assert!(t_s > 120.0 && t_s < 1800.0, "{}: T {t_s}", c.name);
        assert_eq!((c.e_s, c.l_s), (Some(plan.e_s), Some(plan.l_s)));
        assert_eq!(
            (c.embarkation_launching_s, c.places_short),
            (plan.total_s, 0)
        );
        let total = 1.25 * (r_s + t_s) + 2.0 / 3.0 * plan.total_s;
        assert!((c.total_s.unwrap() - total).abs() < 1e-9);
        assert!(
            c.text.starts_with("not assessed (3 of 50 runs"),
            "{}",
            c.text
        );
        // Everyone reaches a station or duty station, counted there.
        let arrived: f64 = c.stations.iter().map(|s| s.people).sum();
        assert!((arrived - 1512.0).abs() < 1e-9, "{}: {arrived}", c.name);
        if c.case == Case::NightSecondary || c.case == Case::DaySecondary {
            assert_eq!(c.unavailable.len(), 7, "one stairway, deck 1 to 8");
        } else {
            assert!(c.unavailable.is_empty());
        }
    }
}

/// The figures for the issue's note: the four cases at 50 runs (about 10 min on two
/// cores). `cargo test --release --test physics the_built_in_ship_at_50 -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn the_built_in_ship_at_50_runs_a_case() {
    use shipevac::assessment::{AssessmentRequest, assess};
    let ship = shipevac::ship::builtin::get("costa-allegra").unwrap();
    let never = std::sync::atomic::AtomicBool::new(false);
    let t0 = std::time::Instant::now();
    let r = assess(
        &ship,
        "builtin:costa-allegra",
        &AssessmentRequest::default(),
        &|_| {},
        &never,
    )
    .unwrap()
    .unwrap();
    for c in &r.cases {
        println!(
            "{}: R {:.0} T {:.0} E {:.0} L {:.0} total {:.0} of {:.0}: {}",
            c.name,
            c.r_s.unwrap_or(f64::NAN),
            c.t_s.unwrap_or(f64::NAN),
            c.e_s.unwrap_or(f64::NAN),
            c.l_s.unwrap_or(f64::NAN),
            c.total_s.unwrap_or(f64::NAN),
            c.limit_s,
            c.text
        );
    }
    println!("{} in {:.0} s", r.text, t0.elapsed().as_secs_f64());
    assert!(
        r.cases
            .iter()
            .all(|c| c.runs == 50 && c.runs_left_behind == 0)
    );
}

/// A scenario that goes to the stations takes its IMO block's E + L from the muster
/// list's craft (upright: the built-in ship's slowest station, 7:06 + 2:22), unless the
/// user gives E + L from trials; to the exits it stays the 30 min default.
#[test]
fn the_imo_block_takes_e_plus_l_from_the_muster_list() {
    use shipevac::analysis::abandonment;
    let ship = shipevac::ship::builtin::get("costa-allegra").unwrap();
    let plan = abandonment::plan(&ship, ship.muster.as_ref().unwrap(), 0.0, 0.0).unwrap();
    let imo = |to: &str, given: &str| {
        let sc: Scenario = parse_json(&format!(
            r#"{{"population": {{"count": 40}}, "sim": {{"evacuate_to": "{to}"}},
                "assessment": {{"embarkation_launching_s": {given}}}, "seed": 2}}"#
        ))
        .unwrap();
        let never = std::sync::atomic::AtomicBool::new(false);
        let r = shipevac::scenario::evaluate(&sc, ship.clone(), &|_| {}, &never).unwrap();
        let a = r.imo.expect("an assessment");
        (a.embarkation_launching_s, a.embarkation_launching_from)
    };
    assert_eq!(
        imo("assembly_stations", "null"),
        (plan.total_s, "muster list")
    );
    assert!(
        (plan.total_s - (426.0 + 142.0)).abs() < 1.0,
        "{}",
        plan.total_s
    );
    assert_eq!(imo("assembly_stations", "900"), (900.0, "given"));
    assert_eq!(imo("exits", "null"), (1800.0, "default"));
}
