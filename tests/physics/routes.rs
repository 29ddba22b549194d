//! Routes from the quadtree graph, followed as agents steer (furthest visible waypoint),
//! are within 3 % of the true shortest paths.

use shipevac::files::parse_json;
use shipevac::geometry::Vec2;
use shipevac::ship::Ship;
use shipevac::ship::routes::{GridParams, Routes, polyline_length};

fn route_length(ship_json: &str, from: Vec2) -> f64 {
    let ship: Ship = parse_json(ship_json).expect("ship parses");
    shipevac::ship::validate::validate(&ship).expect("ship is valid");
    let routes = Routes::build(&ship, GridParams::default(), &[None]);
    let field = routes.field(&None).expect("field");
    let path = routes
        .path(field, &ship, 0, from, 0.0)
        .expect("a route exists");
    polyline_length(&path)
}

fn assert_within_3_percent(got: f64, truth: f64) {
    println!(
        "route {got:.3} m, shortest {truth:.3} m, {:+.2} %",
        (got / truth - 1.0) * 100.0
    );
    assert!(
        (got - truth).abs() <= 0.03 * truth,
        "route {got:.3} m vs shortest {truth:.3} m"
    );
}

#[test]
fn l_shaped_corridor_route_is_within_3_percent_of_the_shortest_path() {
    let ship = r#"{"name": "L", "decks": [{"id": "d", "z": 0,
        "walkable": [{"outer": [[0,0],[20,0],[20,20],[18,20],[18,2],[0,2]]}],
        "exits": [{"id": "top", "segment": [[18,20],[20,20]]}]}]}"#;
    // Shortest: straight to the inner corner (18, 2), then straight up to (18, 20).
    let truth = 17.0f64.hypot(1.0) + 18.0;
    assert_within_3_percent(route_length(ship, Vec2::new(1.0, 1.0)), truth);
}

#[test]
fn route_around_a_pillar_is_within_3_percent_of_the_shortest_path() {
    let ship = r#"{"name": "pillar", "decks": [{"id": "d", "z": 0,
        "walkable": [{"outer": [[0,0],[20,0],[20,10],[0,10]]}],
        "obstacles": [[[9,4],[11,4],[11,6],[9,6]]],
        "exits": [{"id": "door", "segment": [[20,4.5],[20,5.5]]}]}]}"#;
    // Shortest: tangent to the pillar's corner (9, 6), along its top edge to (11, 6),
    // then to the door's nearest end (20, 5.5).
    let truth = 7.0f64.hypot(1.0) + 2.0 + 9.0f64.hypot(0.5);
    assert_within_3_percent(route_length(ship, Vec2::new(2.0, 5.0)), truth);
}

#[test]
fn no_route_when_the_exit_is_walled_off() {
    let ship: Ship = parse_json(
        r#"{"name": "two rooms", "decks": [{"id": "d", "z": 0,
        "walkable": [{"outer": [[0,0],[5,0],[5,5],[0,5]]}, {"outer": [[6,0],[11,0],[11,5],[6,5]]}],
        "exits": [{"id": "far", "segment": [[11,2],[11,3]]}]}]}"#,
    )
    .unwrap();
    let routes = Routes::build(&ship, GridParams::default(), &[None]);
    let field = routes.field(&None).unwrap();
    assert!(routes.cost_at(field, 0, Vec2::new(2.0, 2.0)).is_none());
    assert!(routes.cost_at(field, 0, Vec2::new(8.0, 2.0)).is_some());
}
