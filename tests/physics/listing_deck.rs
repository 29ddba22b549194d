//! A listing or trimmed ship slows people as measured people are slowed, and traps
//! nobody who can still stand (anchors: `shared/reference/deck-motion.md`; TNO, SHEBA,
//! Fang et al. +32.6 % at 20°). Beyond the friction angle people move hand over hand
//! where handrails lead out.

use shipevac::crowd::footing::CRAWL_MARGIN;
use shipevac::crowd::outcome::{FailureReason, Outcome};
use shipevac::files::{load_ship, parse_json};
use shipevac::scenario::{Scenario, ShipRef, run_replications};
use shipevac::ship::Ship;

/// Replications per condition: the same seeds in every condition (common random numbers),
/// so the ratios compare the same people.
const RUNS: u32 = 6;

fn builtin_mean(heel_deg: f64, trim_deg: f64) -> (f64, Vec<Outcome>) {
    let sc: Scenario = parse_json(&format!(
        r#"{{"ship": "builtin:costa-allegra", "population": {{"count": 500}},
            "heel_deg": {heel_deg}, "trim_deg": {trim_deg}, "seed": 7, "time_limit_s": 1800}}"#
    ))
    .unwrap();
    let world = sc
        .world(load_ship("builtin:costa-allegra").unwrap())
        .unwrap();
    let runs = run_replications(&world, sc.seed, RUNS);
    let mean = runs
        .iter()
        .map(|o| o.evacuation_time_s.expect("someone out"))
        .sum::<f64>()
        / f64::from(RUNS);
    (mean, runs)
}

fn assert_everyone_out(runs: &[Outcome], what: &str) {
    for o in runs {
        assert_eq!(o.failed, 0, "{what}: {} people never out", o.failed);
    }
}

#[test]
fn a_static_heel_up_to_20_degrees_slows_the_builtin_ship_as_measured_and_traps_nobody() {
    let (level, runs) = builtin_mean(0.0, 0.0);
    assert_everyone_out(&runs, "level");
    let mut last = level;
    // Upper bounds from the measured slowing of walkers (TNO ≤ 35 % at 20°) and Fang et
    // al.'s +32.6 % at 20°, with room for queues; at 20° a list is not free (≥ +10 %).
    for (heel, most) in [(5.0, 1.15), (10.0, 1.25), (15.0, 1.4), (20.0, 1.7)] {
        let (t, runs) = builtin_mean(heel, 0.0);
        assert_everyone_out(&runs, &format!("heel {heel}°"));
        let ratio = t / level;
        assert!(
            ratio <= most,
            "heel {heel}°: {t:.1} s vs level {level:.1} s = {ratio:.2}"
        );
        assert!(t >= 0.98 * last, "heel {heel}°: {t:.1} s after {last:.1} s");
        last = t;
        if heel == 20.0 {
            assert!(ratio >= 1.1, "a 20° list costs time: {ratio:.2}");
        }
    }
}

#[test]
fn a_static_trim_of_5_and_10_degrees_slows_the_builtin_ship_and_traps_nobody() {
    let (level, _) = builtin_mean(0.0, 0.0);
    let mut last = level * 0.98;
    for (trim, most) in [(5.0, 1.15), (10.0, 1.25)] {
        let (t, runs) = builtin_mean(0.0, trim);
        assert_everyone_out(&runs, &format!("trim {trim}°"));
        let ratio = t / level;
        assert!(
            ratio <= most,
            "trim {trim}°: {t:.1} s vs {level:.1} s = {ratio:.2}"
        );
        assert!(t >= last * 0.98, "trim {trim}°: {t:.1} s after {last:.1} s");
        last = t;
    }
}

fn inline(json: &str) -> (Scenario, Ship) {
    let sc: Scenario = parse_json(json).expect("scenario parses");
    let ship = match &sc.ship {
        ShipRef::Inline(s) => (**s).clone(),
        ShipRef::Named(_) => unreachable!(),
    };
    (sc, ship)
}

/// A 30 m corridor along the ship, 2 m wide, with handrails on both walls up to the
/// exit, eight people; heel `heel_deg`.
fn railed_corridor(heel_deg: f64, rails: bool) -> (Scenario, Ship) {
    let rails = if rails {
        r#""handrails": [[[0.5,-0.9],[30,-0.9]], [[0.5,0.9],[30,0.9]]],"#
    } else {
        ""
    };
    inline(&format!(
        r#"{{"ship": {{"name": "railed corridor", "decks": [{{"id": "d", "z": 4,
              "walkable": [{{"outer": [[0,-1],[30,-1],[30,1],[0,1]]}}], {rails}
              "exits": [{{"id": "end", "segment": [[30,-1],[30,1]]}}]}}]}},
            "population": {{"groups": [{{"count": 8, "placement": {{"region": {{"deck": "d",
              "polygon": [[1,-0.8],[6,-0.8],[6,0.8],[1,0.8]]}}}}}}]}},
            "heel_deg": {heel_deg}, "surfaces": {{"interior": {{"mu": 0.15}}}},
            "time_limit_s": 900, "seed": 2}}"#
    ))
}

#[test]
fn a_deck_past_the_crawl_limit_empties_hand_over_hand_where_rails_lead_out() {
    let (sc, ship) = railed_corridor(25.0, true);
    assert!(
        25f64.to_radians().tan() > sc.surfaces.interior.mu + CRAWL_MARGIN,
        "beyond what anyone holds on all fours"
    );
    let o = &run_replications(&sc.world(ship).unwrap(), sc.seed, 1)[0];
    assert_eq!(o.evacuated, 8, "everyone out along the rails");
    for a in &o.agents {
        assert!(a.hold_time_s > 0.0, "nobody can stand at 25° on μ 0.15");
        // Hand over hand at a quarter of the walking speed: 24–29 m at 0.1–0.5 m/s.
        let t = a.exit_time_s.unwrap();
        assert!(t > 24.0 / (0.25 * a.speed_flat) * 0.8, "{t} s");
    }
    let (sc, ship) = railed_corridor(25.0, false);
    let o = &run_replications(&sc.world(ship).unwrap(), sc.seed, 1)[0];
    assert_eq!(o.evacuated, 0, "without rails nobody moves");
    assert!(
        o.agents
            .iter()
            .all(|a| a.failure == Some(FailureReason::Isolated)),
        "and the reason says so"
    );
}

#[test]
fn the_last_person_out_is_accounted_for() {
    let (sc, ship) = railed_corridor(0.0, false);
    let world = sc.world(ship).unwrap();
    let o = &run_replications(&world, sc.seed, 1)[0];
    let last = o
        .agents
        .iter()
        .max_by(|a, b| a.exit_time_s.unwrap().total_cmp(&b.exit_time_s.unwrap()))
        .unwrap();
    let t = last.exit_time_s.unwrap();
    let accounted = last.free_walk_s + last.queued_s + last.stuck_s + last.hold_time_s;
    // Every step of a walker is free, queued, stuck or held (the first step is the
    // response).
    assert!((accounted - t).abs() < 0.05, "{accounted} of {t} s");
    assert!(
        last.free_walk_s > 0.8 * t,
        "an empty corridor is walked freely"
    );
}
