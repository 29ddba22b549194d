//! A broken ship file yields exactly its errors, each with its path: a self-crossing
//! polygon, a stair to a missing deck, an unreachable cabin.

use shipevac::ship::check::check;

const BROKEN: &str = r#"{
  "name": "broken",
  "decks": [
    {
      "id": "a", "z": 0,
      "walkable": [
        {"outer": [[0, 0], [20, 0], [20, 4], [0, 4]]},
        {"outer": [[30, 0], [34, 0], [34, 4], [30, 4]]}
      ],
      "obstacles": [[[5, 1], [8, 3], [8, 1], [5, 2]]],
      "exits": [{"id": "out", "segment": [[20, 1], [20, 3]]}],
      "pois": [
        {"id": "ok", "kind": "cabin", "polygon": [[1, 0], [4, 0], [4, 4], [1, 4]], "berths": 2},
        {"id": "island", "kind": "cabin", "polygon": [[30, 0], [34, 0], [34, 4], [30, 4]], "berths": 2}
      ]
    }
  ],
  "stairs": [
    {"id": "s", "from": {"deck": "a", "segment": [[0, 1], [0, 3]]},
     "to": {"deck": "nowhere", "segment": [[0, 1], [0, 3]]},
     "width": 1.2, "run": 4, "rise": 3}
  ]
}"#;

#[test]
fn broken_file_yields_each_error_with_its_path() {
    let ship: shipevac::ship::Ship = shipevac::files::parse_json(BROKEN).unwrap();
    let problems = check(&ship).unwrap_err().0;
    let lines: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
    assert_eq!(
        lines,
        [
            "decks[0].obstacles[0]: polygon intersects itself",
            "stairs[0].to.deck: no deck with id \"nowhere\"",
            "decks[0].pois[1]: cabin \"island\" has no route to an exit",
        ],
        "{lines:#?}"
    );
}

#[test]
fn capacities_must_fit_their_floor() {
    let text = BROKEN.replace(r#""berths": 2}"#, r#""berths": 9}"#);
    let ship: shipevac::ship::Ship = shipevac::files::parse_json(&text).unwrap();
    let problems = check(&ship).unwrap_err().0;
    assert!(
        problems
            .iter()
            .any(|p| p.path == "decks[0].pois[0].berths"
                && p.message.contains("more than one per 2 m²")),
        "{problems:#?}"
    );
}

#[test]
fn worked_example_of_the_format_doc_validates() {
    let doc = include_str!("../../docs/ship-format.md");
    let json = doc
        .split("## Worked example")
        .nth(1)
        .and_then(|s| s.split("```json").nth(1))
        .and_then(|s| s.split("```").next())
        .unwrap();
    let ship: shipevac::ship::Ship = shipevac::files::parse_json(json).unwrap();
    let s = check(&ship).unwrap_or_else(|p| panic!("{p}"));
    assert_eq!((s.cabins, s.berths, s.stairs, s.exits), (1, 2, 1, 1));
    assert_eq!(s.longest_route.unwrap().stairs, 1);
}
