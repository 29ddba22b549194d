//! The moving deck acts on people: signs, friction limit, handrails, slowing and the
//! comparison of sea states and decks. Physics: `crowd::inertial`.

use shipevac::crowd::World;
use shipevac::crowd::footing::{self, Surfaces};
use shipevac::crowd::gait;
use shipevac::crowd::outcome::{FailureReason, Outcome};
use shipevac::files::parse_json;
use shipevac::geometry::Vec2;
use shipevac::scenario::{Scenario, ShipRef, run_replications};
use shipevac::ship::Ship;

fn scenario(json: &str) -> (Scenario, Ship) {
    let sc: Scenario = parse_json(json).expect("scenario parses");
    let ship = match &sc.ship {
        ShipRef::Inline(s) => (**s).clone(),
        ShipRef::Named(_) => panic!("inline ship expected"),
    };
    (sc, ship)
}

fn run(sc: &Scenario, ship: &Ship, n: u32) -> Vec<Outcome> {
    run_replications(&sc.world(ship.clone()).expect("valid"), sc.seed, n)
}

/// One walker (1.0 m/s on the flat) in a 2 m wide, 42 m long corridor along `axis`
/// ("x" forward, "y" to port), walking towards +axis; deck 5 m up.
fn corridor(axis: &str, heel_deg: f64) -> (Scenario, Ship) {
    let (outer, exit, start) = if axis == "x" {
        (
            "[[0,-1],[42,-1],[42,1],[0,1]]",
            "[[42,-1],[42,1]]",
            "[1.0,0.0]",
        )
    } else {
        (
            "[[-1,-21],[1,-21],[1,21],[-1,21]]",
            "[[-1,21],[1,21]]",
            "[0.0,-20.0]",
        )
    };
    scenario(&format!(
        r#"{{"ship": {{"name": "corridor", "decks": [{{"id": "d", "z": 5, "walkable": [{{"outer": {outer}}}],
            "exits": [{{"id": "end", "segment": {exit}}}]}}]}},
          "population": {{"groups": [{{"count": 1, "demographic": {{"custom": {{"flat": [1,1], "stairs_down": [1,1], "stairs_up": [1,1]}}}},
            "placement": {{"points": [{{"deck": "d", "at": {start}}}]}}}}]}},
          "heel_deg": {heel_deg}, "params": {{"noise": 0}}}}"#
    ))
}

fn walk_time(axis: &str, heel_deg: f64) -> f64 {
    let (sc, ship) = corridor(axis, heel_deg);
    run(&sc, &ship, 1)[0]
        .evacuation_time_s
        .expect("walker gets out")
}

#[test]
fn calm_level_water_gives_the_crowd_core_outcome_bit_for_bit() {
    let (mut sc, ship) = shipevac::verification::scenario(4);
    sc.speed_kn = 12.0;
    sc.heading_deg = 45.0;
    let with_motion = run(&sc, &ship, 2);
    let core = World::new(
        ship,
        sc.population.groups().unwrap(),
        sc.params,
        sc.sim,
        None,
    )
    .unwrap();
    let alone = run_replications(&core, sc.seed, 2);
    assert_eq!(
        serde_json::to_string(&with_motion).unwrap(),
        serde_json::to_string(&alone).unwrap()
    );
}

#[test]
fn past_the_crawl_limit_without_rails_people_are_isolated_where_they_are() {
    // A floor of μ 0.2 (ice, oil): on all fours people hold to tan θ = 0.5 (26.6°).
    let (mut sc, ship) = shipevac::verification::scenario(4);
    sc.surfaces = Surfaces::uniform(0.2);
    sc.heel_deg = 28.0;
    sc.time_limit_s = Some(20.0);
    let o = &run(&sc, &ship, 1)[0];
    assert_eq!(o.evacuated, 0, "nobody moves on a 28° heel of μ 0.2");
    for a in &o.agents {
        assert_eq!(a.failure, Some(FailureReason::Isolated));
        let at = a.isolated_at.expect("where");
        assert!(
            (at.at[0] - a.start[0]).hypot(at.at[1] - a.start[1]) < 0.05,
            "isolated where they stood (no handrail in this room): {at:?} from {:?}",
            a.start
        );
        assert_eq!(a.slip_events, 0, "isolation is not a slip");
    }
    // Two degrees less and they crawl out, slowly.
    sc.heel_deg = 26.0;
    sc.time_limit_s = Some(900.0);
    let o = &run(&sc, &ship, 1)[0];
    assert_eq!(o.evacuated, 100, "on all fours at 26°");
}

#[test]
fn between_the_walking_and_the_standing_limit_people_walk_braced_and_all_get_out() {
    // Interior floors (μ 0.6): unaided to 21.8°, braced from there to 31°. The room's
    // people walk across the heel to its door: their speeds at 26° against 20° are the
    // gait table's across-slope factor times the braced stance's (crowd::footing), and
    // so, queue and door cap scaling with speed too, is the evacuation time.
    let mu = Surfaces::default().interior.mu;
    let across = |deg: f64| {
        let slope = Vec2::new(0.0, -deg.to_radians().tan());
        gait::slope_factor(slope, Vec2::new(1.0, 0.0), 1.0) * footing::stance(slope.norm(), mu).1
    };
    let expected = across(20.0) / across(26.0);
    assert!(
        (expected - 1.65).abs() < 0.01,
        "the model's speed ratio: {expected}"
    );
    let (mut sc, ship) = shipevac::verification::scenario(4);
    sc.heel_deg = 20.0;
    let at_20 = mean_time(&run(&sc, &ship, 4));
    sc.heel_deg = 26.0;
    let runs = run(&sc, &ship, 4);
    assert!(
        runs.iter()
            .flat_map(|o| &o.agents)
            .all(|a| a.slip_events == 0),
        "nobody loses footing at 26° on a dry floor"
    );
    assert!(runs.iter().all(|o| o.evacuated == 100));
    // Ten runs of each measured 1.61 (single pairs 1.54–1.71); ±15 % allows four runs'
    // spread and a door flow that is not exactly proportional to speed.
    let ratio = mean_time(&runs) / at_20;
    assert!(
        (ratio / expected - 1.0).abs() < 0.15,
        "braced walking is slower as the footing model says, not a stop: {ratio:.2}× the time \
         at 20° (speeds: {expected:.2}×)"
    );
}

#[test]
fn an_isolated_person_reaches_the_nearest_handrail_and_follows_it_towards_the_door() {
    let (sc, ship) = scenario(
        r#"{"ship": {"name": "room with a rail", "decks": [{"id": "d", "z": 0,
              "walkable": [{"outer": [[0,0],[10,0],[10,6],[0,6]]}],
              "exits": [{"id": "door", "segment": [[10,2],[10,3]]}],
              "handrails": [[[1,5.9],[9,5.9]]]}]},
            "population": {"groups": [{"count": 1, "placement": {"points": [{"deck": "d", "at": [5,2]}]}}]},
            "heel_deg": -26, "surfaces": {"interior": {"mu": 0.15}}, "time_limit_s": 60}"#,
    );
    let mut sc = sc;
    sc.sim.trajectory_dt = Some(1.0);
    let o = sc.world(ship).unwrap().run(3);
    let at = |k: usize| {
        let a = o.frames[k].agents[0];
        (f64::from(a.2), f64::from(a.3))
    };
    let reached = (0..o.frames.len())
        .find(|&k| (at(k).1 - 5.9).abs() < 0.6)
        .expect("reaches the rail at y = 5.9");
    assert!(
        (at(reached).0 - 5.0).abs() < 1.0,
        "its nearest point: {:?}",
        at(reached)
    );
    // Hand over hand towards the door (x = 10) to where the rail ends (x = 9), and no
    // further: no rail leads from there to the door.
    let last = at(o.frames.len() - 1);
    assert!(
        (last.0 - 9.0).abs() < 0.6 && (last.1 - 5.9).abs() < 0.6,
        "{last:?}"
    );
    assert_eq!(o.evacuated, 0);
    assert_eq!(o.agents[0].failure, Some(FailureReason::Isolated));
    assert!(o.agents[0].hold_time_s > 59.0);
}

#[test]
fn a_gentle_heel_slows_walking_up_and_across_and_speeds_it_down() {
    let level = walk_time("x", 0.0);
    let across = walk_time("x", 10.0);
    // Heel to starboard (> 0) lowers the starboard (−y) side: walking to +y is uphill.
    let up = walk_time("y", 10.0);
    let down = walk_time("y", -10.0);
    assert!(across > level * 1.05, "across {across} vs level {level}");
    assert!(up > level * 1.05, "up {up} vs level {level}");
    assert!(down < level * 0.97, "down {down} vs level {level}");
}

fn rolling_room(points: u8, z: f64) -> (Scenario, Ship) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/rolling-room.json"
    ))
    .unwrap();
    let (mut sc, mut ship) = scenario(&text);
    sc.sea = shipevac::scenario::SeaInput::Points { points };
    sc.speed_kn = 15.0;
    sc.heading_deg = 90.0;
    ship.decks[0].z = z;
    (sc, ship)
}

fn mean_time(o: &[Outcome]) -> f64 {
    o.iter().map(|o| o.evacuation_time_s.unwrap()).sum::<f64>() / o.len() as f64
}

#[test]
fn sea_state_9_in_beam_seas_evacuates_the_rolling_room_slower_than_calm_water() {
    let (calm, ship) = rolling_room(0, 12.0);
    let (storm, _) = rolling_room(9, 12.0);
    let (t_calm, t_storm) = (
        mean_time(&run(&calm, &ship, 2)),
        mean_time(&run(&storm, &ship, 2)),
    );
    assert!(
        t_storm > 1.1 * t_calm,
        "storm {t_storm} s vs calm {t_calm} s"
    );
}

#[test]
fn a_lower_deck_is_less_affected_than_an_upper_one() {
    let (low, low_ship) = rolling_room(9, 2.0);
    let (high, high_ship) = rolling_room(9, 20.0);
    let (t_low, t_high) = (
        mean_time(&run(&low, &low_ship, 2)),
        mean_time(&run(&high, &high_ship, 2)),
    );
    assert!(
        t_high > t_low,
        "deck 20 m up: {t_high} s; deck 2 m up: {t_low} s"
    );
}

#[test]
fn motion_inputs_out_of_range_are_rejected_with_their_field() {
    let (mut sc, ship) = shipevac::verification::scenario(4);
    sc.heel_deg = 60.0;
    assert!(
        sc.world(ship.clone())
            .err()
            .unwrap()
            .to_string()
            .starts_with("heel_deg:")
    );
    sc.heel_deg = 0.0;
    sc.sea = shipevac::scenario::SeaInput::Parameters {
        hs_m: -1.0,
        tp_s: 8.0,
        gamma: None,
        spreading_s: None,
    };
    assert!(sc.world(ship).err().unwrap().path.starts_with("sea.hs_m"));
}

#[test]
fn the_seeds_top_speed_of_25_knots_is_accepted_and_31_is_not() {
    let (mut sc, ship) = shipevac::verification::scenario(4);
    sc.sea = shipevac::scenario::SeaInput::Points { points: 5 };
    sc.speed_kn = 25.0;
    assert!(sc.world(ship.clone()).is_ok());
    sc.speed_kn = 31.0;
    assert!(sc.world(ship).err().unwrap().path == "speed_kn");
}

#[test]
fn people_on_a_rolling_deck_tip_in_a_storm_and_not_in_calm_water() {
    let (calm, ship) = rolling_room(0, 12.0);
    let (storm, _) = rolling_room(9, 12.0);
    let mii =
        |o: &[Outcome]| -> u32 { o.iter().flat_map(|o| &o.agents).map(|a| a.mii_events).sum() };
    let calm_runs = run(&calm, &ship, 1);
    assert_eq!(mii(&calm_runs), 0, "a still deck tips nobody");
    let storm_runs = run(&storm, &ship, 1);
    let events = mii(&storm_runs);
    assert!(events > 0, "sea state 9 in beam seas 12 m up: people tip");
    let per_deck: u32 = storm_runs[0].mii.iter().map(|d| d.events).sum();
    assert_eq!(per_deck, events, "each MII is counted on its deck");
}

/// A sweep's grid point built on another point's world (ship and route graph shared)
/// runs exactly as the same point parsed from scratch; a point differing in anything
/// but its sea, speed and heading is not taken for one that shares.
#[test]
fn a_grid_point_sharing_the_route_graph_runs_as_if_parsed_alone() {
    let (base, ship) = rolling_room(0, 12.0);
    let (point, _) = rolling_room(8, 12.0);
    let budgets = shipevac::scenario::budget::Budgets::default();
    let first = base.parse(ship.clone()).expect("valid");
    let shared = first.for_point(&point, &budgets).expect("valid");
    let alone = point.parse(ship.clone()).expect("valid");
    assert!(std::sync::Arc::ptr_eq(
        &shared.world().routes,
        &first.world().routes
    ));
    let (a, b) = (shared.world().run(3), alone.world().run(3));
    assert_eq!(a.evacuation_time_s, b.evacuation_time_s);
    assert_eq!(a.agent_steps, b.agent_steps);
    assert!(a.motion.is_some());
    let mut other = point.clone();
    other.heel_deg = 5.0;
    let listed = first.for_point(&other, &budgets).expect("valid");
    assert!(!std::sync::Arc::ptr_eq(
        &listed.world().routes,
        &first.world().routes
    ));
}
