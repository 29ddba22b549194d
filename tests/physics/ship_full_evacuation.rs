//! A full ship (1,072 passengers, the seed's berths) evacuates in calm water with no
//! failures.

use shipevac::files::load_ship;
use shipevac::scenario::{Scenario, run_replications};

#[test]
fn full_ship_evacuates_in_calm_water_without_failures() {
    let sc: Scenario = shipevac::files::parse_json(
        r#"{"ship": "builtin:costa-allegra", "population": {"count": 1072}, "seed": 3}"#,
    )
    .unwrap();
    let world = sc
        .world(load_ship("builtin:costa-allegra").unwrap())
        .unwrap();
    let o = &run_replications(&world, sc.seed, 1)[0];
    assert_eq!(o.failed, 0);
    assert_eq!(o.evacuated, 1072);
    let t = o.evacuation_time_s.unwrap();
    // Eight exits per deck and at most ~30 m to walk: a few minutes at most.
    assert!(t > 20.0 && t < 600.0, "{t} s");
}
