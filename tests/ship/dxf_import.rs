//! `ship import` on drawings written by a CAD library (ezdxf; `tests/data/dxf/
//! make_fixtures.py`): walkable areas equal the script's analytic ones, a broken drawing
//! is refused with each bad entity's handle, a scenario on an imported ship runs, and
//! damaged files are refused without a panic.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use shipevac::ship::Ship;
use shipevac::ship::check::check;
use shipevac::ship::dxf::{self, Drawing, Options};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dxf")
}

fn expected() -> Value {
    let text = std::fs::read_to_string(fixtures().join("expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// `shipevac ship import` on a case of `expected.json`, run in the fixtures folder:
/// (status, stderr, the ship written).
fn import(case: &Value, out: &Path) -> (i32, String, Option<Ship>) {
    let strs = |k: &str| -> Vec<String> {
        case[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect()
    };
    let o = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .current_dir(fixtures())
        .args(["ship", "import"])
        .args(strs("files"))
        .args(strs("args"))
        .arg("--out")
        .arg(out)
        .output()
        .expect("binary runs");
    let ship = std::fs::read_to_string(out)
        .ok()
        .map(|t| serde_json::from_str(&t).unwrap());
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        ship,
    )
}

#[test]
fn imported_walkable_areas_equal_the_drawing_scripts_analytic_areas() {
    let dir = tempfile::tempdir().unwrap();
    let all = expected();
    let mut decks_seen = 0;
    for name in ["mm-deck", "two-decks", "side-by-side", "blocks"] {
        let case = &all[name];
        let out = dir.path().join(format!("{name}.json"));
        let (code, err, ship) = import(case, &out);
        assert_eq!(code, 0, "{name}: {err}");
        let ship = ship.unwrap();
        let summary = check(&ship).unwrap();
        let want = case["decks"].as_object().unwrap();
        assert_eq!(summary.decks.len(), want.len(), "{name}");
        for d in &summary.decks {
            let a = want[&d.id].as_f64().unwrap();
            let rel = (d.walkable_m2 - a).abs() / a;
            assert!(
                rel < 1e-3,
                "{name} deck {}: {} m² vs {a} m²",
                d.id,
                d.walkable_m2
            );
            decks_seen += 1;
        }
        if let Some(n) = case.get("stairs") {
            assert_eq!(ship.stairs.len() as u64, n.as_u64().unwrap(), "{name}");
        }
    }
    assert_eq!(decks_seen, 8);
}

#[test]
fn decks_drawn_as_blocks_and_a_layout_import_moved_by_their_insert_and_validate() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("blocks.json");
    let (code, err, ship) = import(&expected()["blocks"], &out);
    assert_eq!(code, 0, "{err}");
    let ship = ship.unwrap();
    let ids: Vec<&str> = ship.decks.iter().map(|d| d.id.as_str()).collect();
    assert_eq!(ids, ["A", "B", "C"]);
    // Deck B's block is drawn turned by -90° and inserted turned by +90° at (100, 50),
    // its map origin: its exit lies where the script drew it, at x = 40, y 3..5.
    let e = &ship.decks[1].exits[0].segment;
    for p in [e.a, e.b] {
        assert!((p.x - 40.0).abs() < 1e-9, "{p:?}");
        assert!(
            (p.y - 3.0).abs() < 1e-9 || (p.y - 5.0).abs() < 1e-9,
            "{p:?}"
        );
    }
    // The stair from block A's edge reaches block B's: its head on B at x = 24.
    let s = &ship.stairs[0];
    assert_eq!((s.from.deck.as_str(), s.to.deck.as_str()), ("A", "B"));
    assert!((s.to.segment.a.x - 24.0).abs() < 1e-9, "{:?}", s.to.segment);
    assert_eq!((s.width, s.run, s.rise), (2.0, 4.0, 3.0));
    let o = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args(["ship", "validate"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_block_or_layout_the_drawing_lacks_is_named_by_its_layer_map_path() {
    let dir = tempfile::tempdir().unwrap();
    let map: Value = serde_json::from_str(
        r#"{"ignore": ["TITLE"], "decks": [
            {"id": "A", "z": 0, "block": "DECK_A"},
            {"id": "B", "z": 3, "block": "DECK_X"},
            {"id": "C", "z": 6, "layout": "Deck 9"}]}"#,
    )
    .unwrap();
    let path = dir.path().join("map.json");
    std::fs::write(&path, map.to_string()).unwrap();
    let case = serde_json::json!({
        "files": ["blocks.dxf"],
        "args": ["--layers", path.to_str().unwrap()],
    });
    let (code, err, ship) = import(&case, &dir.path().join("s.json"));
    assert_eq!(code, 2, "{err}");
    assert!(ship.is_none());
    assert!(!err.contains("panicked"), "{err}");
    let line = err
        .lines()
        .find(|l| l.contains("decks[1].block"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(line.starts_with("blocks.dxf"), "{line}");
    assert!(line.contains("no block \"DECK_X\""), "{line}");
    assert!(
        line.contains("\"DECK_B\""),
        "lists the blocks there are: {line}"
    );
    let line = err
        .lines()
        .find(|l| l.contains("decks[2].layout"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(line.contains("no layout \"Deck 9\""), "{line}");
    assert!(line.contains("\"Deck 4\""), "{line}");
    // Deck B's INSERT, no longer a deck, is a model-space entity where no deck is.
    let line = err
        .lines()
        .find(|l| l.contains("where no deck is"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        line.contains("layer WALKABLE") && line.contains("at (100, 50)"),
        "{line}"
    );
}

#[test]
fn the_stair_between_two_drawings_joins_the_right_ends() {
    let dir = tempfile::tempdir().unwrap();
    let (code, err, ship) = import(&expected()["two-decks"], &dir.path().join("s.json"));
    assert_eq!(code, 0, "{err}");
    let ship = ship.unwrap();
    let s = &ship.stairs[0];
    assert_eq!(
        (s.from.deck.as_str(), s.to.deck.as_str()),
        ("deck-a", "deck-b")
    );
    assert_eq!(s.from.segment.a.x, 20.0, "the foot is on deck-a's edge");
    assert_eq!(s.to.segment.a.x, 24.0, "the head is on deck-b's edge");
    assert_eq!((s.width, s.run, s.rise), (2.0, 4.0, 2.9));
    // The door line became a strip joining the cabin to the corridor.
    assert_eq!(ship.decks[0].walkable.len(), 3);
}

#[test]
fn a_broken_drawing_exits_2_naming_each_bad_entity_by_its_handle() {
    let case = &expected()["broken"];
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("broken.json");
    let (code, err, ship) = import(case, &out);
    assert_eq!(code, 2, "{err}");
    assert!(ship.is_none(), "nothing written for a refused drawing");
    assert!(!err.contains("panicked"), "{err}");
    let handles = case["handles"].as_object().unwrap();
    assert_eq!(handles.len(), 4);
    for (what, handle) in handles {
        let handle = handle.as_str().unwrap();
        let line = err
            .lines()
            .find(|l| l.contains(&format!("handle {handle} ")))
            .unwrap_or_else(|| panic!("no line for handle {handle}: {err}"));
        assert!(line.contains(what.as_str()), "{what}: {line}");
        assert!(line.starts_with("broken.dxf: layer "), "{line}");
        assert!(line.contains(" at ("), "{line}");
    }
}

#[test]
fn a_scenario_on_an_imported_ship_runs_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let ship = dir.path().join("ship.json");
    let (code, err, _) = import(&expected()["two-decks"], &ship);
    assert_eq!(code, 0, "{err}");
    // 20 people in deck-a's corridor: out by the stair and deck-b's exit.
    let scenario = r#"{
        "name": "imported two decks", "ship": "ship.json",
        "population": {"groups": [{"count": 20, "placement": {"region": {"deck": "deck-a",
            "polygon": [[1, 0.5], [15, 0.5], [15, 2.5], [1, 2.5]]}}}]},
        "replications": 2, "seed": 7}"#;
    let sc = dir.path().join("scenario.json");
    std::fs::write(&sc, scenario).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .arg("run")
        .arg(&sc)
        .arg("--json")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["agents"], 20);
    assert_eq!(v["evacuated"].as_f64(), Some(20.0), "{v}");
    assert_eq!(v["failed"].as_f64(), Some(0.0));
    // At least the walk to the stair foot, 4 m of stair and the walk to the door.
    let t = v["evacuation_time_s"]["complete"]["min"].as_f64().unwrap();
    assert!(t > 10.0, "{t}");
}

#[test]
fn truncated_or_damaged_drawings_are_refused_without_a_panic() {
    let bytes = std::fs::read(fixtures().join("mm-deck.dxf")).unwrap();
    let try_import = |b: &[u8]| {
        let d = Drawing {
            name: "mm-deck.dxf",
            bytes: b,
        };
        dxf::import(&[d], &Options::default())
    };
    assert!(try_import(&bytes).is_ok());
    let step = bytes.len() / 97;
    for n in (0..bytes.len() - 1).step_by(step) {
        let e = try_import(&bytes[..n]).unwrap_err();
        assert!(!e.problems.is_empty(), "cut at {n}");
    }
    // Digits turned to letters and lines dropped through the entities section.
    let text = String::from_utf8(bytes.clone()).unwrap();
    let start = text.find("ENTITIES").unwrap();
    for k in 0..60 {
        let mut t = text.clone().into_bytes();
        let at = start + (k * 7919) % (t.len() - start - 20);
        if t[at].is_ascii_digit() {
            t[at] = b'x';
        } else {
            t.drain(at..at + 7);
        }
        let _ = try_import(&t); // may import or not; must not panic
    }
}
