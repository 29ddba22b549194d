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
        &FloodSettings {
            t_end_s: 900.0,
            ..FloodSettings::default()
        },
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
fn without_cross_flooding_the_built_in_breach_capsizes_her() {
    // the wing voids alone flood to the sea's level: the list feeds itself until the
    // 2.8 m of freeboard leaves no righting lever (docs/flooding.md)
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let mut sub = ship.subdivision.clone().unwrap();
    sub.openings.retain(|o| !o.id.starts_with("duct-"));
    let case = sub.flood_case(Some(BREACH)).unwrap();
    let h = simulate(&case, &FloodSettings::default()).unwrap();
    let shipevac::flood::FloodOutcome::Capsize { t_s, heel_rad } = h.outcome else {
        panic!("{:?}", h.outcome);
    };
    let t20 = h
        .samples
        .iter()
        .find(|s| s.heel_rad > 20_f64.to_radians())
        .map(|s| s.t_s)
        .unwrap();
    println!(
        "no ducts: 20° at {t20:.0} s, capsize at {t_s:.0} s from {:.1}°",
        heel_rad.to_degrees()
    );
    assert!(t20 < t_s && t_s < 600.0);
}
