//! Queues in front of a 1 m door reach the densities measured in front of bottlenecks
//! (Seyfried et al. 2009, Liddle et al. 2011: 2–4 p/m² and more), while the flow through
//! the door stays what it was: ≈ 1.9 p/s without the IMO cap (Seyfried 2009: 1.90 p/s at
//! 1.0 m) and ≤ 1.33 p/s with it (IMO test 4).

use shipevac::crowd::World;
use shipevac::crowd::outcome::Outcome;
use shipevac::files::parse_json;
use shipevac::scenario::Scenario;

/// A 10 m × 8 m room, a 1 m door in the middle of its east wall, `n` people of
/// `demographic` placed at random; frames every 0.5 s.
fn room(n: usize, demographic: &str, cap: Option<f64>) -> World {
    let cap = cap.map_or("null".to_string(), |c| c.to_string());
    let json = format!(
        r#"{{
  "name": "1 m door fed by a crowd",
  "ship": {{ "name": "room", "decks": [{{ "id": "d0", "name": "d0", "z": 0,
    "walkable": [{{ "outer": [[0, 0], [10, 0], [10, 8], [0, 8]] }}],
    "exits": [{{ "id": "door", "segment": [[10, 3.5], [10, 4.5]] }}] }}] }},
  "population": {{ "groups": [{{ "count": {n}, "demographic": {demographic},
    "placement": {{ "region": {{ "deck": "d0", "polygon": [[0, 0], [8, 0], [8, 8], [0, 8]] }} }} }}] }},
  "params": {{ "door_specific_flow": {cap} }},
  "sim": {{ "trajectory_dt": 0.5 }},
  "time_limit_s": 600
}}"#
    );
    let sc: Scenario = parse_json(&json).expect("scenario parses");
    let ship = match &sc.ship {
        shipevac::scenario::ShipRef::Inline(s) => (**s).clone(),
        _ => unreachable!(),
    };
    sc.world(ship).expect("valid scenario")
}

/// Density [p/m²] in the square of `side` whose middle of its east edge is the door's
/// middle, in every frame while at least `min_left` people are still inside.
fn queue_density(o: &Outcome, side: f64, min_left: usize) -> Vec<f64> {
    o.frames
        .iter()
        .filter(|f| f.agents.len() >= min_left)
        .map(|f| {
            let n = f
                .agents
                .iter()
                .filter(|a| {
                    let (x, y) = (f64::from(a.2), f64::from(a.3));
                    x >= 10.0 - side && (y - 4.0).abs() <= 0.5 * side
                })
                .count();
            n as f64 / (side * side)
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn report(label: &str, o: &Outcome) -> (f64, f64, f64) {
    let flow = o.exits[0].mean_flow().expect("people went out");
    let d4 = queue_density(o, 2.0, 40);
    let d1 = queue_density(o, 1.0, 40);
    let peak_cell = o.density[0].peak.iter().copied().max().unwrap_or(0);
    let (m4, m1) = (median(d4.clone()), median(d1));
    let p4 = d4.iter().copied().fold(0.0, f64::max);
    println!(
        "{label}: flow {flow:.2} p/s; before the door, median over the queue: {m4:.2} p/m² in 4 m², {m1:.2} p/m² in 1 m²; densest 4 m² {p4:.2} p/m²; densest 1 m² cell {peak_cell} p"
    );
    (flow, m4, m1)
}

#[test]
fn queue_before_an_uncapped_1_m_door_is_dense() {
    // Young men, as in Seyfried et al. 2009's students, no IMO cap.
    let w = room(200, r#"{ "group": "male_under_30" }"#, None);
    let o = w.run(7);
    assert_eq!(o.evacuated, 200, "everyone goes out");
    // The 1 m² at the door itself streams through (reported, not asserted).
    let (_, m4, _) = report("Seyfried (no cap)", &o);
    assert!(
        m4 >= 2.0,
        "median density of the 4 m² before the door {m4:.2} p/m²"
    );
}

#[test]
fn imo_capped_door_keeps_its_flow_and_a_dense_queue() {
    let w = room(200, r#""imo_passengers""#, Some(1.33));
    let o = w.run(11);
    assert_eq!(o.evacuated, 200, "everyone goes out");
    let (flow, m4, _) = report("IMO passengers, 1.33 p/(m·s)", &o);
    assert!(flow <= 1.33, "flow {flow:.2} p/s above the IMO limit");
    // Flow through a door scales with walking speed (the hydraulic F = D·S): the IMO
    // passenger mix walks 0.91 m/s on average (MSC.1/Circ.1533 Annex 3, midpoints and
    // shares), 0.615 of Seyfried's students (here: men under 30, 1.48 m/s), so its own
    // flow is about 0.615 × 1.9 = 1.17 p/s; ±20 %, and the cap may only lower it.
    assert!(
        flow >= 0.8 * 0.615 * 1.9,
        "flow {flow:.2} p/s below the passenger mix's scaled Seyfried flow"
    );
    assert!(
        m4 >= 2.0,
        "median density of the 4 m² before the door {m4:.2} p/m²"
    );
}

#[test]
fn uncapped_1_m_door_flow_is_seyfrieds() {
    let w = room(200, r#"{ "group": "male_under_30" }"#, None);
    let o = w.run(7);
    let (flow, _, _) = report("Seyfried (no cap)", &o);
    assert!(
        (1.9 * 0.8..=1.9 * 1.2).contains(&flow),
        "flow {flow:.2} p/s, Seyfried 2009: 1.90 ± 20 %"
    );
}

/// The same room with its 1 m door 0.2 m deep in the east wall and a room 4 m deep behind
/// it, whose far wall is the exit: the door leads somewhere, as in the experiments.
fn room_with_room_behind(n: usize, demographic: &str, params: &str) -> World {
    let json = format!(
        r#"{{
  "name": "1 m door into a room behind",
  "ship": {{ "name": "rooms", "decks": [{{ "id": "d0", "name": "d0", "z": 0,
    "walkable": [{{ "outer": [[0, 0], [10, 0], [10, 3.5], [10.2, 3.5], [10.2, 0], [14.2, 0],
      [14.2, 8], [10.2, 8], [10.2, 4.5], [10, 4.5], [10, 8], [0, 8]] }}],
    "exits": [{{ "id": "out", "segment": [[14.2, 0], [14.2, 8]] }}] }}] }},
  "population": {{ "groups": [{{ "count": {n}, "demographic": {demographic},
    "placement": {{ "region": {{ "deck": "d0", "polygon": [[0, 0], [8, 0], [8, 8], [0, 8]] }} }} }}] }},
  "params": {params},
  "time_limit_s": 600
}}"#
    );
    let sc: Scenario = parse_json(&json).expect("scenario parses");
    let shipevac::scenario::ShipRef::Inline(ship) = &sc.ship else {
        unreachable!()
    };
    sc.world((**ship).clone()).expect("valid scenario")
}

fn mean_exit_flow(w: &World, seeds: &[u64]) -> f64 {
    let flows: Vec<f64> = seeds
        .iter()
        .map(|&s| w.run(s).exits[0].mean_flow().expect("people went out"))
        .collect();
    flows.iter().sum::<f64>() / flows.len() as f64
}

#[test]
fn an_exit_people_walk_on_past_passes_what_a_door_with_room_behind_it_passes() {
    // Removed at the line, the first of the queue has nobody ahead; walking on for
    // 0.25 s they brake the next as those beyond a real door do.
    let young = r#"{ "group": "male_under_30" }"#;
    let seeds = [1, 2, 3];
    let behind = mean_exit_flow(
        &room_with_room_behind(200, young, r#"{ "door_specific_flow": null }"#),
        &seeds,
    );
    let mut exit = room(200, young, None);
    let mut flows = Vec::new();
    for t in [0.0, 0.25] {
        exit.params.exit_walk_on_s = t;
        flows.push(mean_exit_flow(&exit, &seeds));
    }
    println!(
        "1 m exit: {:.2} p/s removed at the line, {:.2} p/s walking on 0.25 s; \
         door with room behind: {behind:.2} p/s",
        flows[0], flows[1]
    );
    assert!(
        (flows[1] / behind - 1.0).abs() <= 0.1,
        "walking on: {:.2} p/s against {behind:.2} p/s",
        flows[1]
    );
    assert!(flows[0] > flows[1], "removed at the line it passes more");
}
