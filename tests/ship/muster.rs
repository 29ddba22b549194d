//! The muster list in the ship file: a small ship with one validates; capacities over
//! the limit, ids referring to nothing and a cabin assigned twice are refused with the
//! path of the station (or field); the built-in ship's list validates and gives E + L.

use shipevac::analysis::abandonment;
use shipevac::ship::{Ship, builtin, check::check, validate::Problem};

/// A 40 m × 10 m deck at z = 10 m (y from −5 to 5): two cabins of 4 berths and a bar of
/// 20; station "aft" (50 m²) for the cabins with a 10-person boat on each side, station
/// "fwd" (50 m²) for the bar with a 30-person MES and 4 crew embarking there.
const SHIP: &str = r#"{
  "name": "two stations",
  "decks": [{
    "id": "a", "z": 10,
    "walkable": [{"outer": [[0, -5], [40, -5], [40, 5], [0, 5]]}],
    "exits": [{"id": "out", "segment": [[40, -2], [40, 2]]}],
    "pois": [
      {"id": "c1", "kind": "cabin", "polygon": [[0, 1], [10, 1], [10, 5], [0, 5]], "berths": 4},
      {"id": "c2", "kind": "cabin", "polygon": [[10, 1], [20, 1], [20, 5], [10, 5]], "berths": 4},
      {"id": "bar", "kind": "public", "polygon": [[20, 1], [30, 1], [30, 5], [20, 5]], "capacity": 20}
    ]
  }],
  "muster": {
    "stations": [
      {"id": "aft", "deck": "a", "polygon": [[0, -5], [10, -5], [10, 0], [0, 0]], "assigned": ["c1", "c2"]},
      {"id": "fwd", "deck": "a", "polygon": [[20, -5], [30, -5], [30, 0], [20, 0]], "assigned": ["bar"]}
    ],
    "craft": [
      {"id": "boat-p", "kind": "lifeboat", "capacity": 10, "station": "aft", "deck": "a", "at": [5, 5], "davit_z": 14},
      {"id": "boat-s", "kind": "lifeboat", "capacity": 10, "station": "aft", "deck": "a", "at": [5, -5], "davit_z": 14},
      {"id": "mes", "kind": "mes", "capacity": 30, "station": "fwd", "deck": "a", "at": [25, -5], "davit_z": 10, "rate_per_min": 30}
    ],
    "crew_stations": [
      {"id": "crew-1", "deck": "a", "at": [25, -2], "crew": 4, "embarks_at": "fwd"}
    ]
  }
}"#;

fn problems(text: &str) -> Vec<Problem> {
    let ship: Ship = shipevac::files::parse_json(text).unwrap();
    check(&ship).unwrap_err().0
}

fn has(ps: &[Problem], path: &str, words: &[&str]) -> bool {
    ps.iter()
        .any(|p| p.path == path && words.iter().all(|w| p.message.contains(w)))
}

#[test]
fn a_ship_with_a_muster_list_validates_and_round_trips() {
    let ship: Ship = shipevac::files::parse_json(SHIP).unwrap();
    check(&ship).unwrap_or_else(|p| panic!("{p}"));
    let back: Ship = shipevac::files::parse_json(&serde_json::to_string(&ship).unwrap()).unwrap();
    assert_eq!(back, ship);
}

#[test]
fn a_station_too_small_for_its_people_is_refused_naming_the_station() {
    // 2 m² hold 5 at 0.35 m² a person; 8 berths are assigned
    let text = SHIP.replace(
        r#"[[0, -5], [10, -5], [10, 0], [0, 0]]"#,
        r#"[[0, -5], [1, -5], [1, -3], [0, -3]]"#,
    );
    let ps = problems(&text);
    assert!(
        has(
            &ps,
            "muster.stations[0]",
            &["\"aft\"", "holds 5", "8 passengers"]
        ),
        "{ps:#?}"
    );
}

#[test]
fn craft_too_small_for_the_station_are_refused_naming_the_station() {
    let text = SHIP.replace(r#""capacity": 10"#, r#""capacity": 3"#);
    let ps = problems(&text);
    assert!(
        has(
            &ps,
            "muster.stations[0]",
            &["craft of station \"aft\" hold 6", "8 persons"]
        ),
        "{ps:#?}"
    );
    // the crew count against their station's craft: 20 passengers + 4 crew > 22
    let text = SHIP.replace(r#""capacity": 30"#, r#""capacity": 22"#);
    let ps = problems(&text);
    assert!(
        has(
            &ps,
            "muster.stations[1]",
            &["hold 22", "24 persons", "4 crew"]
        ),
        "{ps:#?}"
    );
}

#[test]
fn a_declared_capacity_beyond_the_clear_area_is_refused() {
    let text = SHIP.replace(
        r#""id": "aft", "deck": "a","#,
        r#""id": "aft", "capacity": 500, "deck": "a","#,
    );
    let ps = problems(&text);
    // 50 m² at 0.35 m² a person: 142
    assert!(
        has(
            &ps,
            "muster.stations[0].capacity",
            &["declared 500", "holds 142"]
        ),
        "{ps:#?}"
    );
}

#[test]
fn a_cabin_assigned_twice_and_ids_that_name_nothing_are_refused() {
    let text = SHIP
        .replace(
            r#""assigned": ["bar"]"#,
            r#""assigned": ["bar", "c1", "ghost"]"#,
        )
        .replace(r#""station": "fwd""#, r#""station": "nowhere""#)
        .replace(r#""embarks_at": "fwd""#, r#""embarks_at": "gone""#)
        .replace(r#""id": "boat-s""#, r#""id": "boat-p""#);
    let ps = problems(&text);
    for (path, words) in [
        (
            "muster.stations[1].assigned[1]",
            &["\"c1\" is already assigned at muster.stations[0]"][..],
        ),
        (
            "muster.stations[1].assigned[2]",
            &["no cabin or public space \"ghost\""][..],
        ),
        ("muster.craft[2].station", &["no station \"nowhere\""][..]),
        (
            "muster.crew_stations[0].embarks_at",
            &["no station \"gone\""][..],
        ),
        ("muster.craft[1].id", &["duplicate craft id \"boat-p\""][..]),
    ] {
        assert!(has(&ps, path, words), "{path}: {ps:#?}");
    }
}

#[test]
fn unknown_fields_and_an_mes_without_its_chute_rate_are_refused() {
    let text = SHIP.replace(r#""crew": 4,"#, r#""crew": 4, "rank": "AB","#);
    assert!(shipevac::files::parse_json::<Ship>(&text).is_err());
    let text = SHIP.replace(r#", "rate_per_min": 30"#, "");
    assert!(has(
        &problems(&text),
        "muster.craft[2].rate_per_min",
        &["chute rate"]
    ));
}

#[test]
fn the_small_ship_embarks_and_launches_as_by_hand() {
    let ship: Ship = shipevac::files::parse_json(SHIP).unwrap();
    let a = abandonment::plan(&ship, ship.muster.as_ref().unwrap(), 0.0, 0.0).unwrap();
    let p = abandonment::Params::default();
    // aft: 8 persons, 4 a boat at 20 a minute = 12 s; H = 14 m at 0.4 + 0.28 m/s
    let aft = &a.per_station[0];
    let l = 14.0 / 0.68 + p.lifeboat_release_s + p.lifeboat_clearing_s;
    assert!(
        (aft.e_s - 12.0).abs() < 1e-9 && (aft.l_s - l).abs() < 1e-9,
        "{aft:?}"
    );
    // fwd: 24 persons down one chute at 30 a minute = 48 s, after its deployment
    let fwd = &a.per_station[1];
    assert!((fwd.e_s - 48.0).abs() < 1e-9, "{fwd:?}");
    assert!((fwd.l_s - (p.mes_deploy_s + p.mes_clearing_s)).abs() < 1e-9);
    assert_eq!(a.critical_station.as_deref(), Some("fwd"));
    assert!((a.total_s - fwd.total_s).abs() < 1e-12 && a.within_limit);
}

#[test]
fn builtin_muster_list_validates_and_places_everyone() {
    for name in builtin::NAMES {
        let ship = builtin::get(name).unwrap();
        shipevac::ship::validate::validate(&ship).unwrap_or_else(|p| panic!("{name}:\n{p}"));
        let m = ship.muster.as_ref().unwrap();
        let berths: u64 = ship
            .decks
            .iter()
            .flat_map(|d| d.pois.iter())
            .map(|q| u64::from(q.berths))
            .sum();
        let a = abandonment::plan(&ship, m, 0.0, 0.0).unwrap();
        // every berth and the 400 crew have a place; upright within SOLAS's 30 min
        assert_eq!(a.persons, berths + 400, "{name}");
        assert!(a.places >= a.persons && a.places_short == 0.0, "{name}");
        assert!(
            a.within_limit && a.total_s < abandonment::SOLAS_LIMIT_S,
            "{name}: {}",
            a.total_s
        );
        // lifeboats boarded full within LSA Code 4.4.3.1's 10 min
        assert!(
            a.craft
                .iter()
                .all(|c| c.full_boarding_s <= abandonment::LSA_BOARDING_LIMIT_S)
        );
        // 22° to port: the starboard craft are lost, half the places remain
        let b = abandonment::plan(&ship, m, -22f64.to_radians(), 0.0).unwrap();
        assert_eq!(b.places_left * 2, b.places, "{name}");
        assert!((b.places_short - (a.persons - b.places_left) as f64).abs() < 1e-6);
        assert!(!b.within_limit);
    }
}

#[test]
fn a_space_with_no_route_to_its_station_is_refused_naming_the_assignment() {
    // Station "fwd" moved to a separate space (x 50–60) no walk from the bar reaches.
    let text = SHIP
        .replace(
            r#""walkable": [{"outer": [[0, -5], [40, -5], [40, 5], [0, 5]]}]"#,
            r#""walkable": [{"outer": [[0, -5], [40, -5], [40, 5], [0, 5]]}, {"outer": [[50, -5], [60, -5], [60, 5], [50, 5]]}]"#,
        )
        .replace(
            r#"[[20, -5], [30, -5], [30, 0], [20, 0]]"#,
            r#"[[50, -5], [60, -5], [60, 0], [50, 0]]"#,
        )
        .replace(r#""at": [25, -5]"#, r#""at": [55, -5]"#)
        .replace(r#""at": [25, -2]"#, r#""at": [55, -2]"#);
    let ps = problems(&text);
    assert!(
        has(
            &ps,
            "muster.stations[1].assigned[0]",
            &["public space \"bar\" has no route to its assembly station \"fwd\""]
        ),
        "{ps:#?}"
    );
    assert!(
        !ps.iter().any(|p| p.path.starts_with("muster.stations[0]")),
        "{ps:#?}"
    );
}
