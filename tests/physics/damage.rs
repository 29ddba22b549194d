//! A damage scenario (issue 32): the list the crowd feels is the flooding of the breach
//! in the ship file's subdivision, step by step, and what cannot be flooded is refused
//! with the field named.

use shipevac::files::{load_ship, parse_json};
use shipevac::flood::{FloodSettings, simulate};
use shipevac::scenario::Scenario;

const BREACH: &str = "two-compartments-amidships";

fn scenario(extra: &str) -> Scenario {
    parse_json(&format!(
        r#"{{"ship": "builtin:costa-allegra", "population": {{"count": 50}},
            "time_limit_s": 900 {extra}}}"#
    ))
    .unwrap()
}

#[test]
fn damage_list_is_the_floodings_heel_and_trim() {
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let sc = scenario(&format!(r#", "damage": {{"breach": "{BREACH}"}}"#));
    let world = sc.world(ship.clone()).unwrap();
    let list = &world.motion.as_ref().unwrap().list;
    // the flooding itself, for the scenario's time limit
    let case = ship
        .subdivision
        .as_ref()
        .unwrap()
        .flood_case(Some(BREACH))
        .unwrap();
    let h = simulate(
        &case,
        &shipevac::scenario::handling::damage_flood_settings(900.0),
    )
    .unwrap();
    for s in &h.samples {
        let (heel, trim) = list.at(s.t_s);
        assert!((heel - s.heel_rad).abs() < 1e-12 && (trim - s.trim_rad).abs() < 1e-12);
    }
    // the wing voids flood first: she lists to starboard, most near 2.5 min, then the
    // cross-flooding ducts bring her back upright (docs/flooding.md)
    let (peak, _) = list.max_abs();
    println!("damage list: peak heel {:.2}°", peak.to_degrees());
    assert!((5.0..15.0).contains(&peak.to_degrees()));
    assert!(list.at(150.0).0 > 0.0);
    assert!(list.at(900.0).0.abs() < 0.5_f64.to_radians());
    assert!(list.varies());
}

#[test]
fn an_alarm_after_the_breach_starts_the_crowd_on_the_flooding_that_far_on() {
    // "Muster now, or in a minute?": with the alarm 60 s after the breach the crowd's
    // clock starts on the list the flooding has reached by then, and everything the
    // report times (the critical heel, the history) is a minute earlier on it.
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let at = |alarm: f64| {
        let sc = scenario(&format!(
            r#", "damage": {{"breach": "{BREACH}", "critical_heel_deg": 5,
                "alarm_after_s": {alarm}}}"#
        ));
        sc.world(ship.clone()).unwrap()
    };
    let (now, later) = (at(0.0), at(60.0));
    let flood = |w: &shipevac::crowd::World| w.motion.as_ref().unwrap().flooding.clone().unwrap();
    let (f0, f60) = (flood(&now), flood(&later));
    let list = |w: &shipevac::crowd::World, t: f64| w.motion.as_ref().unwrap().list.at(t).0;
    // the state at the alarm is at most one flooding step old
    for t in [0.0, 30.0, 120.0, 600.0] {
        let (a, b) = (list(&now, t + 60.0), list(&later, t));
        assert!(
            (a - b).abs() < 0.05_f64.to_radians(),
            "{t} s: {a} against {b}"
        );
    }
    assert!(list(&later, 0.0).to_degrees() > 5.0, "past 5° a minute in");
    let (c0, c60) = (f0.critical_t_s.unwrap(), f60.critical_t_s.unwrap());
    println!("5° at {c0:.1} s after a prompt alarm; {c60:.1} s after one a minute late");
    assert!(c0 > 30.0 && c60 <= 0.0 + 1e-9, "{c0} {c60}");
    assert!(f60.history[0].heel_deg > 5.0);
    // and out of the accepted range, the field is named
    let e = scenario(&format!(
        r#", "damage": {{"breach": "{BREACH}", "alarm_after_s": -1}}"#
    ))
    .world(ship.clone())
    .err()
    .expect("refused");
    assert_eq!(e.path, "damage.alarm_after_s");
}

#[test]
fn damage_refusals_name_the_field() {
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let err = |extra: &str, ship: shipevac::ship::layout::Ship| {
        scenario(extra).world(ship).err().expect("refused")
    };
    let e = err(r#", "damage": {"breach": "bow"}"#, ship.clone());
    assert_eq!(e.path, "damage.breach");
    assert!(e.to_string().contains(BREACH), "{e}");
    let e = err(
        &format!(r#", "heel_deg": 5, "damage": {{"breach": "{BREACH}"}}"#),
        ship.clone(),
    );
    assert_eq!(e.path, "damage");
    let e = err(
        &format!(r#", "damage": {{"breach": "{BREACH}", "critical_heel_deg": 80}}"#),
        ship.clone(),
    );
    assert_eq!(e.path, "damage.critical_heel_deg");
    let mut intact = ship;
    intact.subdivision = None;
    let e = err(&format!(r#", "damage": {{"breach": "{BREACH}"}}"#), intact);
    assert_eq!(e.path, "damage.breach");
    assert!(e.to_string().contains("no subdivision"), "{e}");
}

#[test]
fn without_cross_flooding_the_built_in_breach_leaves_her_at_a_heavy_list() {
    // the wing voids alone flood to the sea's level and the list feeds itself until
    // deck 1's side, buoyant to deck 2 (docs/flooding.md), holds her at a heavy list with
    // the deck edge under; the ducts are what bring her back upright
    let mut ship = load_ship("builtin:costa-allegra").unwrap();
    let sub = ship.subdivision.as_mut().unwrap();
    sub.openings.retain(|o| !o.id.starts_with("duct-"));
    let r =
        shipevac::analysis::damage::assess(&ship, BREACH, &FloodSettings::default(), 15.0).unwrap();
    let t15 = r.critical.as_ref().expect("passes 15°").t_s;
    let deck1 = r.bulkhead_deck.as_ref().and_then(|d| d.t_s);
    println!(
        "no ducts: {} at {:.1}°, sinkage {:.2} m; 15° at {t15:.0} s; deck 1 edge under at \
         {deck1:?} s",
        r.outcome, r.final_.heel_deg, r.final_.sinkage_m,
    );
    assert_eq!(r.outcome, "equilibrium");
    assert!(r.final_.heel_deg > 15.0 && r.final_.heel_deg < 20.0);
    assert!(deck1.is_some() && t15 < 600.0);
}

#[test]
fn the_report_says_when_the_list_reaches_the_critical_heel_and_who_is_aboard_then() {
    // 5°: the wing voids' list passes it on the way to its 8.8° peak (docs/flooding.md)
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let sc: Scenario = parse_json(&format!(
        r#"{{"ship": "builtin:costa-allegra", "population": {{"count": 200,
            "response": {{"uniform": [30, 120]}}}}, "replications": 4, "seed": 3,
            "time_limit_s": 900, "damage": {{"breach": "{BREACH}", "critical_heel_deg": 5}}}}"#
    ))
    .unwrap();
    let v = sc.parse(ship.clone()).unwrap();
    let e = shipevac::scenario::run(&v, true, &|_| {}, &Default::default()).unwrap();
    let d = e.report.damage.as_ref().expect("a damage block");
    // the time against the flooding alone (`shipevac flood --critical-heel-deg 5`, with
    // the scenario's equalisation head)
    let settings = shipevac::scenario::handling::damage_flood_settings(900.0);
    let alone = shipevac::analysis::damage::assess(&ship, BREACH, &settings, 5.0).unwrap();
    let t = d.time_to_critical_heel_s.expect("reaches 5°");
    assert!((t - alone.critical.as_ref().unwrap().t_s).abs() < 1e-9);
    // the people aboard then, counted from each run's own people
    let aboard: Vec<f64> = e
        .outcomes
        .iter()
        .map(|o| {
            o.agents
                .iter()
                .filter(|a| a.exit_time_s.is_none_or(|x| x > t))
                .count() as f64
        })
        .collect();
    let a = d.aboard_at_critical_heel.as_ref().unwrap();
    let mean = aboard.iter().sum::<f64>() / aboard.len() as f64;
    println!(
        "5° at {t:.0} s; aboard then {:.1} {:?}; {}",
        a.mean, a.ci95, d.headline
    );
    // the curve counts exits to the second, so within what leaves in one second
    assert!((a.mean - mean).abs() <= 3.0, "{} against {mean}", a.mean);
    assert!(a.ci95[0].unwrap() <= a.mean && a.mean <= a.ci95[1].unwrap());
    assert!(
        d.headline.starts_with("the list reaches 5° at "),
        "{}",
        d.headline
    );
    // the history ends where the flooding does
    let last = d.history.last().unwrap();
    assert!((last.sinkage_m - alone.final_.sinkage_m).abs() < 1e-9);
    assert_eq!(d.outcome, "equilibrium");
    assert!(d.damaged_gm_m.unwrap() > 0.5 && d.damaged_gm_m.unwrap() < 2.0);
    // deck 1's spaces stay dry: the breach is below the bulkhead deck and she comes back
    // upright
    assert_eq!(d.decks.len(), 1);
    assert!(d.decks[0].wet_s.is_none(), "{:?}", d.decks[0]);
}

#[test]
fn the_bow_collision_puts_water_on_deck_1() {
    // The fore peak and the stores aft of it flood and she trims by the bow until the
    // sea comes in through the hole in deck 1's side: water spreads aft along deck 1
    // through the corridors' fire doors (docs/flooding.md, "The built-in ship damaged").
    // Known defect (docs/flooding.md): the generated hull runs 11 m further forward than
    // deck 1's plan, so the water lies forward of where anyone walks.
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let alone = shipevac::analysis::damage::assess(
        &ship,
        "bow-collision",
        &shipevac::scenario::handling::damage_flood_settings(3600.0),
        20.0,
    )
    .unwrap();
    assert_eq!(alone.outcome, "equilibrium");
    assert!(alone.final_.trim_deg > 1.0 && alone.final_.heel_deg.abs() < 0.1);
    let sc: Scenario = parse_json(
        r#"{"ship": "builtin:costa-allegra", "population": {"count": 100,
            "response": {"uniform": [60, 300]}}, "replications": 2, "seed": 2,
            "time_limit_s": 900, "damage": {"breach": "bow-collision"}}"#,
    )
    .unwrap();
    let report = shipevac::scenario::evaluate(&sc, ship, &|_| {}, &Default::default()).unwrap();
    let d = report.damage.unwrap();
    let deck1 = &d.decks[0];
    println!("bow collision: {deck1:?}; {}", d.headline);
    assert_eq!(deck1.deck, "1");
    assert!(deck1.wet_s.is_some_and(|t| t < 300.0));
    // knee deep at most at the bow: slowed, never closed
    assert!(deck1.max_depth_m > 0.1 && deck1.max_depth_m < 0.9);
    assert!(deck1.closed_s.is_none());
    assert!(d.time_to_critical_heel_s.is_none());
    assert_eq!(report.failures.trapped_by_water, 0.0);
}

/// "Muster now, or in two minutes?" as a sweep: one question per alarm, each with the
/// paired advice over the options, each point's crowd starting on the flooding that far on.
#[test]
fn a_damage_sweep_asks_one_question_per_alarm() {
    use shipevac::analysis::advice::AdviceSettings;
    use shipevac::sweep::{Grid, point_scenario};
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let mut base = scenario(&format!(
        r#", "damage": {{"breach": "{BREACH}", "critical_heel_deg": 5}}, "replications": 3"#
    ));
    base.time_limit_s = Some(300.0);
    let grid = Grid {
        alarms_after_s: vec![0.0, 120.0],
        ..Grid::new(vec![0], vec![0.0, 10.0], vec![0.0])
    };
    grid.validate().unwrap();
    shipevac::sweep::check_base(&base, &grid).unwrap();
    let heel_at_alarm = |alarm: f64| {
        let at = grid
            .points()
            .into_iter()
            .find(|p| p.alarm_after_s == Some(alarm))
            .unwrap();
        let w = point_scenario(&base, &grid, at)
            .world(ship.clone())
            .unwrap();
        w.motion.as_ref().unwrap().list.at(0.0).0.to_degrees()
    };
    // upright at a prompt alarm; two minutes on, the wing voids have her past 5°
    let (h0, h120) = (heel_at_alarm(0.0), heel_at_alarm(120.0));
    println!("heel at the alarm: {h0:.2}° now, {h120:.2}° two minutes on");
    assert!(h0.abs() < 0.01 && h120 > 5.0, "{h0} {h120}");
    let r =
        shipevac::sweep::run(&base, &ship, &grid, &AdviceSettings::default(), &|_, _| {}).unwrap();
    assert_eq!(r.grid.len(), 4);
    assert_eq!(r.advice.len(), 2);
    let said: Vec<String> = r
        .advice
        .iter()
        .map(|a| a.best.condition().to_string())
        .collect();
    assert_eq!(
        said,
        [
            "sea state 0, alarm at the breach",
            "sea state 0, alarm 2 min after the breach"
        ]
    );
    // alarms without a breach, or a breach swept as a hazard map, are refused by name
    let mut intact = base.clone();
    intact.damage = None;
    let e = shipevac::sweep::check_base(&intact, &grid).unwrap_err();
    assert_eq!(e.path, "alarms_after_s");
    let bad = Grid {
        alarms_after_s: vec![0.0, -5.0],
        ..grid.clone()
    };
    assert_eq!(bad.validate().unwrap_err().path, "alarms_after_s[1]");
}
