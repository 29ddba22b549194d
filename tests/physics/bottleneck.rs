//! Flow through a 2 m long bottleneck by its width (issue 35, item 4; the experiment of
//! `tools/bottleneck_table.py`, without PedPy): young walkers and no IMO door cap pass
//! Seyfried et al. 2009's specific flow, 1.9 p/(m·s) ± 15 %, at 0.8–1.2 m, and no less
//! where it is wider (J ∝ b; Liddle et al. 2011: ≈ 2.0–2.2 p/(m·s) up to 2.5 m).

use shipevac::crowd::World;
use shipevac::files::parse_json;
use shipevac::scenario::{Scenario, ShipRef};

const N: usize = 150;

/// An 8 m × 8 m waiting room, the bottleneck 2 m long and `b` wide centred on its east
/// wall, a room 4 m deep behind it whose far wall is the exit; 150 people of free speed
/// 1.2–1.46 m/s in the waiting room's first 6 m.
fn bottleneck(b: f64, seed: u64) -> World {
    let (lo, hi) = (4.0 - b / 2.0, 4.0 + b / 2.0);
    let json = format!(
        r#"{{
  "name": "bottleneck {b} m",
  "ship": {{ "name": "bottleneck", "decks": [{{ "id": "d0", "name": "d0", "z": 0,
    "walkable": [{{ "outer": [[0, 0], [8, 0], [8, {lo}], [10, {lo}], [10, 0], [14, 0],
      [14, 8], [10, 8], [10, {hi}], [8, {hi}], [8, 8], [0, 8]] }}],
    "exits": [{{ "id": "out", "segment": [[14, 0], [14, 8]] }}] }}] }},
  "population": {{ "groups": [{{ "count": {N}, "demographic": {{ "custom": {{
    "flat": [1.2, 1.46], "stairs_down": [0.8, 1.0], "stairs_up": [0.6, 0.8] }} }},
    "placement": {{ "region": {{ "deck": "d0", "polygon": [[0, 0], [6, 0], [6, 8], [0, 8]] }} }} }}] }},
  "params": {{ "door_specific_flow": null }},
  "time_limit_s": 400,
  "seed": {seed}
}}"#
    );
    let sc: Scenario = parse_json(&json).expect("scenario parses");
    let ShipRef::Inline(ship) = &sc.ship else {
        unreachable!()
    };
    sc.world((**ship).clone()).expect("valid scenario")
}

/// Specific flow [p/(m·s)] of the steady part: between the 15th and the 135th out (the
/// exit is 4 m past the bottleneck, so its crossings follow the bottleneck's, shifted).
fn specific_flow(b: f64, seed: u64) -> f64 {
    let o = bottleneck(b, seed).run(seed);
    assert_eq!(o.evacuated, N, "everyone through {b} m");
    let mut t: Vec<f64> = o.agents.iter().filter_map(|a| a.exit_time_s).collect();
    t.sort_by(f64::total_cmp);
    let (k1, k2) = (15, 135);
    (k2 - k1) as f64 / (t[k2] - t[k1]) / b
}

#[test]
#[ignore = "issue 35 item 4 open: the defaults pass 1.27–1.57 p/(m·s); run with --ignored"]
fn specific_flow_through_a_bottleneck_is_seyfrieds_at_every_width() {
    let widths = [0.8, 1.0, 1.2, 1.6, 2.4];
    let flows: Vec<f64> = std::thread::scope(|s| {
        let hs: Vec<_> = widths
            .iter()
            .map(|&b| s.spawn(move || (specific_flow(b, 1) + specific_flow(b, 2)) / 2.0))
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (&b, &j) in widths.iter().zip(&flows) {
        println!("bottleneck {b} m: specific flow {j:.2} p/(m·s)");
    }
    for (&b, &j) in widths.iter().zip(&flows) {
        assert!(
            j >= 0.85 * 1.9,
            "{b} m: {j:.2} p/(m·s), below Seyfried 2009's 1.9 − 15 %"
        );
        if b <= 1.2 {
            assert!(j <= 1.15 * 1.9, "{b} m: {j:.2} p/(m·s), above 1.9 + 15 %");
        }
    }
}
