//! The workloads the benchmarks measure, shared by `cargo bench` (criterion) and
//! `shipevac bench`, so that both print figures of the same thing.

use crate::error::parse_json;
use crate::scenario::{Scenario, SeaInput};

/// A square room at IMO test 9's density (1000 people in 600 m²: 1.67 p/m²) with a 2 m
/// exit in the middle of each wall, so that the cost per agent-step is compared at the
/// same crowding whatever the number of people.
pub fn room(n: usize, seconds: f64) -> Scenario {
    let side = (n as f64 * 0.6).sqrt();
    let (a, b) = (0.5 * side - 1.0, 0.5 * side + 1.0);
    parse_json(&format!(
        r#"{{ "ship": {{ "name": "room", "decks": [{{ "id": "d0", "name": "d0", "z": 0,
              "walkable": [{{ "outer": [[0, 0], [{side}, 0], [{side}, {side}], [0, {side}]] }}],
              "exits": [{{ "id": "s", "segment": [[{a}, 0], [{b}, 0]] }},
                        {{ "id": "n", "segment": [[{a}, {side}], [{b}, {side}]] }},
                        {{ "id": "w", "segment": [[0, {a}], [0, {b}]] }},
                        {{ "id": "e", "segment": [[{side}, {a}], [{side}, {b}]] }}] }}] }},
              "population": {{ "groups": [{{ "count": {n}, "demographic": {{ "group": "male_30_to_50" }},
                "placement": {{ "region": {{ "deck": "d0",
                  "polygon": [[0, 0], [{side}, 0], [{side}, {side}], [0, {side}]] }} }} }}] }},
              "sim": {{ "max_time_s": {seconds} }} }}"#
    ))
    .expect("benchmark room parses")
}

/// The built-in ship with `n` people who all start at once, for `seconds` simulated.
pub fn builtin_ship(n: usize, seconds: f64) -> Scenario {
    parse_json(&format!(
        r#"{{ "ship": "builtin:costa-allegra",
              "population": {{ "count": {n}, "response": "all_at_once" }},
              "sim": {{ "max_time_s": {seconds} }} }}"#
    ))
    .expect("benchmark scenario parses")
}

/// The seed scenario (`examples/costa-allegra-500.json`) at sea state 7, 15 kn, 30°.
pub fn seed_scenario() -> Scenario {
    let mut sc: Scenario =
        parse_json(include_str!("../examples/costa-allegra-500.json")).expect("example parses");
    sc.sea = SeaInput::Points { points: 7 };
    sc.speed_kn = 15.0;
    sc
}
