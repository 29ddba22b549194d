//! The IMO MSC.1/Circ.1533 verification tests 1–11, run on the scenario files in
//! `examples/verification/` (embedded here so that `shipevac verify` needs no files).
//! The integration tests and the `verify` command call the same checks.

use serde::Serialize;

use crate::crowd::outcome::Outcome;
use crate::crowd::population::{Demographic, ImoGroup};
use crate::error::parse_json;
use crate::scenario::{Scenario, ShipRef, replication_seed, run_replications};
use crate::ship::layout::Ship;
use crate::ship::validate::is_free;

/// The scenario files, in test order.
pub const SCENARIOS: [&str; 11] = [
    include_str!("../examples/verification/imo-01.json"),
    include_str!("../examples/verification/imo-02.json"),
    include_str!("../examples/verification/imo-03.json"),
    include_str!("../examples/verification/imo-04.json"),
    include_str!("../examples/verification/imo-05.json"),
    include_str!("../examples/verification/imo-06.json"),
    include_str!("../examples/verification/imo-07.json"),
    include_str!("../examples/verification/imo-08.json"),
    include_str!("../examples/verification/imo-09.json"),
    include_str!("../examples/verification/imo-10.json"),
    include_str!("../examples/verification/imo-11.json"),
];

/// One row of the verification table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Check {
    pub test: u32,
    pub name: String,
    pub expectation: String,
    pub result: String,
    pub pass: bool,
}

/// Load verification scenario `n` (1-based) with its inline ship.
pub fn scenario(n: usize) -> (Scenario, Ship) {
    let sc: Scenario = parse_json(SCENARIOS[n - 1]).expect("embedded scenario parses");
    let ship = match &sc.ship {
        ShipRef::Inline(s) => (**s).clone(),
        ShipRef::Named(_) => unreachable!("verification scenarios carry their ship inline"),
    };
    (sc, ship)
}

fn run(sc: &Scenario, ship: Ship, replications: u32) -> Vec<Outcome> {
    let world = sc.world(ship).expect("verification scenario is valid");
    run_replications(&world, sc.seed, replications)
}

fn check(test: u32, name: &str, expectation: &str, result: String, pass: bool) -> Check {
    Check {
        test,
        name: name.into(),
        expectation: expectation.into(),
        result,
        pass,
    }
}

/// Run test `n` (1–11).
pub fn run_test(n: u32) -> Check {
    match n {
        1 => test_1(),
        2 | 3 => test_stair(n),
        4 => test_4(),
        5 => test_5(),
        6 => test_6(),
        7 => test_7(),
        8 => test_8(),
        9 => test_9(),
        10 => test_10(),
        11 => test_11(),
        _ => check(n, "unknown", "tests 1–11", "no such test".into(), false),
    }
}

/// Run all eleven tests.
pub fn run_all() -> Vec<Check> {
    (1..=11).map(run_test).collect()
}

fn test_1() -> Check {
    let (sc, ship) = scenario(1);
    let t = run(&sc, ship, 1)[0].evacuation_time_s.unwrap_or(f64::NAN);
    check(
        1,
        &sc.name,
        "40 s ± 1 s",
        format!("{t:.2} s"),
        (t - 40.0).abs() <= 1.0,
    )
}

fn test_stair(n: u32) -> Check {
    let (sc, ship) = scenario(n as usize);
    let o = &run(&sc, ship, 1)[0];
    let t = o.evacuation_time_s.unwrap_or(f64::NAN);
    let on_stair = o.agents[0].stair_time_s;
    check(
        n,
        &sc.name,
        "10 s ± 0.5 s (on the stair: 10 s)",
        format!("{t:.2} s (on the stair {on_stair:.2} s)"),
        (t - 10.0).abs() <= 0.5 && (on_stair - 10.0).abs() <= 0.05,
    )
}

fn test_4() -> Check {
    let (sc, ship) = scenario(4);
    let flows: Vec<f64> = run(&sc, ship, 5)
        .iter()
        .map(|o| o.exits[0].mean_flow().unwrap_or(f64::NAN))
        .collect();
    let max = flows.iter().copied().fold(f64::NAN, f64::max);
    let mean = flows.iter().sum::<f64>() / flows.len() as f64;
    check(
        4,
        &sc.name,
        "flow ≤ 1.33 p/s (5 seeds)",
        format!("mean {mean:.2} p/s, highest {max:.2} p/s"),
        max <= 1.33 && flows.iter().all(|f| f.is_finite()),
    )
}

fn test_5() -> Check {
    let (sc, ship) = scenario(5);
    let o = &run(&sc, ship, 1)[0];
    let worst = o
        .agents
        .iter()
        .map(|a| a.moving_since_s.map_or(f64::INFINITY, |m| m - a.response_s))
        .fold(f64::NEG_INFINITY, f64::max);
    let early = o
        .agents
        .iter()
        .any(|a| a.moving_since_s.is_some_and(|m| m < a.response_s));
    check(
        5,
        &sc.name,
        "each starts within 0.1 s after its response time (10–100 s)",
        format!("largest delay {worst:.3} s, none early: {}", !early),
        worst <= 0.1 && !early,
    )
}

fn test_6() -> Check {
    let (mut sc, ship) = scenario(6);
    // A frame at every step.
    sc.sim.trajectory_dt = Some(sc.sim.dt);
    let o = &run(&sc, ship.clone(), 1)[0];
    let deck = &ship.decks[0];
    let samples: usize = o.frames.iter().map(|f| f.agents.len()).sum();
    let inside_wall = o
        .frames
        .iter()
        .flat_map(|f| &f.agents)
        .filter(|a| {
            !is_free(
                deck,
                crate::geometry::Vec2::new(f64::from(a.2), f64::from(a.3)),
            )
        })
        .count();
    check(
        6,
        &sc.name,
        "nobody inside a wall at any step; all round the corner",
        format!(
            "{inside_wall} of {samples} positions in a wall; {} of 20 out",
            o.evacuated
        ),
        inside_wall == 0 && o.evacuated == 20 && samples > 0,
    )
}

fn test_7() -> Check {
    let (sc, ship) = scenario(7);
    let world = sc.world(ship).expect("valid");
    let agents = world.draw_population(replication_seed(sc.seed, 0));
    let n = agents.len() as f64;
    let mut worst_share = 0.0f64;
    for g in ImoGroup::PASSENGERS {
        let share = agents.iter().filter(|a| a.demographic == g.name()).count() as f64 / n;
        worst_share = worst_share.max((share - g.passenger_share()).abs() * 100.0);
    }
    let in_range = |v: f64, r: [f64; 2]| v >= r[0] && v <= r[1];
    let outside = agents
        .iter()
        .filter(|a| {
            let g = ImoGroup::PASSENGERS
                .iter()
                .find(|g| g.name() == a.demographic);
            !g.is_some_and(|g| {
                let s = g.speeds();
                in_range(a.v_flat, s.flat)
                    && in_range(a.v_down, s.stairs_down)
                    && in_range(a.v_up, s.stairs_up)
            })
        })
        .count();
    let is_imo = matches!(world.groups[0].demographic, Demographic::ImoPassengers);
    check(
        7,
        &sc.name,
        "every speed in its group's range; shares within 2 points (10,000 people)",
        format!("{outside} speeds out of range; largest share error {worst_share:.2} points"),
        is_imo && outside == 0 && worst_share <= 2.0 && agents.len() == 10_000,
    )
}

fn test_8() -> Check {
    let (mut sc, ship) = scenario(8);
    let mut times = Vec::new();
    for counter in [0usize, 10, 50, 100] {
        sc.population.groups[1].count = counter;
        let groups: Vec<_> = sc
            .population
            .groups
            .iter()
            .filter(|g| g.count > 0)
            .cloned()
            .collect();
        let mut s = sc.clone();
        s.population.groups = groups;
        let outs = run(&s, ship.clone(), 5);
        // Time for the main group (group 0) to get through, mean of 5 seeds.
        let t: f64 = outs
            .iter()
            .map(|o| {
                o.agents
                    .iter()
                    .filter(|a| a.group == 0)
                    .map(|a| a.exit_time_s.unwrap_or(f64::INFINITY))
                    .fold(0.0, f64::max)
            })
            .sum::<f64>()
            / outs.len() as f64;
        times.push(t);
    }
    let grows = times.windows(2).all(|w| w[1] > w[0]) && times.iter().all(|t| t.is_finite());
    check(
        8,
        &sc.name,
        "main group's time grows with counter-flow 0, 10, 50, 100",
        format!(
            "{:.1} / {:.1} / {:.1} / {:.1} s",
            times[0], times[1], times[2], times[3]
        ),
        grows,
    )
}

fn test_9() -> Check {
    let (sc, ship) = scenario(9);
    let four = run(&sc, ship.clone(), 1)[0]
        .evacuation_time_s
        .unwrap_or(f64::NAN);
    let mut closed = ship;
    closed.decks[0].exits.retain(|e| e.id.starts_with('s'));
    let two = run(&sc, closed, 1)[0].evacuation_time_s.unwrap_or(f64::NAN);
    let ratio = two / four;
    check(
        9,
        &sc.name,
        "time with 2 exits / time with 4 exits in 1.6–2.4",
        format!("{four:.1} s → {two:.1} s, ratio {ratio:.2}"),
        (1.6..=2.4).contains(&ratio),
    )
}

fn test_10() -> Check {
    let (sc, ship) = scenario(10);
    let o = &run(&sc, ship, 1)[0];
    let wrong = o
        .agents
        .iter()
        .filter(|a| {
            let assigned = sc.population.groups[a.group].route_group.as_deref();
            a.exit.as_deref() != assigned
        })
        .count();
    check(
        10,
        &sc.name,
        "each of 23 people leaves by its assigned exit",
        format!(
            "{} of {} by the assigned exit",
            o.agents.len() - wrong,
            o.agents.len()
        ),
        wrong == 0 && o.agents.len() == 23,
    )
}

fn test_11() -> Check {
    let (sc, ship) = scenario(11);
    let o = &run(&sc, ship.clone(), 1)[0];
    let st = &o.stairs[0];
    let capacity = sc.params.stair_up_specific_flow * ship.stairs[0].width;
    let flow = st.mean_flow().unwrap_or(f64::NAN);
    check(
        11,
        &sc.name,
        "queue at the stair base: ≥ 8 waiting within 2 m of it at once, stair flow ≥ 90 % of its capacity",
        format!(
            "{} waiting at most; stair flow {flow:.2} p/s of {capacity:.2}; {} of 150 out",
            st.max_waiting, o.evacuated
        ),
        st.max_waiting >= 8 && flow >= 0.9 * capacity && o.evacuated == 150,
    )
}
