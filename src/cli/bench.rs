//! `shipevac bench`: the speed of the crowd step and of the ship motion.

use std::process::ExitCode;
use std::time::Instant;

use shipevac::crowd::Outcome;
use shipevac::crowd::sim::stages::{Stage, StageTimes};
use shipevac::scenario::{Scenario, run_replications};
use shipevac::ship::layout::Ship;

use super::bad_input;

#[derive(clap::Args)]
pub struct Args {
    /// Simulated seconds of the crowd benchmark.
    #[arg(long, default_value_t = 30.0)]
    seconds: f64,
    /// Instead: how the cost grows with the number of people (rooms at IMO test 9's
    /// density, 250 to 10,000 people) and with the size of the ship (2 to 16 decks).
    #[arg(long)]
    scaling: bool,
}

pub fn run(a: &Args) -> ExitCode {
    if a.scaling {
        return scaling();
    }
    // Crowd: the IMO-9 room, 1000 people, one thread.
    let (mut sc, ship) = shipevac::verification::scenario(9);
    sc.sim.max_time_s = a.seconds;
    let (_, wall, o) = match build_and_run(&sc, ship.clone()) {
        Ok(r) => r,
        Err(e) => return bad_input(e),
    };
    // Person-seconds simulated per second do not depend on the step: the figure to
    // compare across time steps.
    println!(
        "crowd (IMO-9 room, 1000 people, dt {} s, {} simulated s): {:.3e} agent-steps/s on one thread, {:.3e} person-seconds simulated per second, {:.3} wall s per simulated s",
        sc.sim.dt,
        o.sim_time_s,
        o.agent_steps as f64 / wall,
        o.agent_steps as f64 * sc.sim.dt / wall,
        wall / o.sim_time_s
    );
    // Where the step's time goes: the same run again, each stage timed.
    match sc.world(ship.clone()) {
        Ok(w) => print_stages(&w.run_timed(1).1),
        Err(e) => return bad_input(e),
    }
    // The same room on a moving deck (sea state 7, 15 kn, beam seas): the cost of F_ship.
    let mut moving = sc.clone();
    moving.sea = shipevac::scenario::SeaInput::Points { points: 7 };
    moving.speed_kn = 15.0;
    moving.heading_deg = 90.0;
    let (_, mwall, mo) = match build_and_run(&moving, ship.clone()) {
        Ok(r) => r,
        Err(e) => return bad_input(e),
    };
    println!(
        "crowd on a moving deck (sea state 7, 15 kn, beam): {:.3e} agent-steps/s (motion series included), {:+.1} % per agent-step",
        mo.agent_steps as f64 / mwall,
        ((mwall / mo.agent_steps as f64) / (wall / o.agent_steps as f64) - 1.0) * 100.0
    );
    match moving.world(ship.clone()) {
        Ok(w) => print_stages(&w.run_timed(1).1),
        Err(e) => return bad_input(e),
    }
    // Time-step convergence on test 9: default dt against half of it, 3 seeds.
    let mean_time = |dt: f64| {
        let mut s = sc.clone();
        s.sim.dt = dt;
        s.sim.max_time_s = 3600.0;
        let w = s.world(ship.clone()).expect("valid");
        let outs = run_replications(&w, 7, 3);
        outs.iter().filter_map(|o| o.evacuation_time_s).sum::<f64>() / outs.len() as f64
    };
    let (t1, t2) = (mean_time(sc.sim.dt), mean_time(sc.sim.dt / 2.0));
    println!(
        "dt convergence (IMO test 9, 3 seeds): {:.1} s at dt {} s, {:.1} s at dt {} s: {:+.2} %",
        t1,
        sc.sim.dt,
        t2,
        sc.sim.dt / 2.0,
        (t1 - t2) / t2 * 100.0
    );
    // The world of the built-in ship, and one replication of the seed scenario on it.
    let ship = match shipevac::ship::builtin::get("costa-allegra") {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    let (build, run, o) = match build_and_run(&shipevac::benchmarks::seed_scenario(), ship) {
        Ok(r) => r,
        Err(e) => return bad_input(e),
    };
    println!(
        "world of the built-in ship (deck maps, quadtree, route graph, fields): {build:.3} s; one replication of the seed scenario (500 people, 7 points, 15 kn, 30°): {run:.3} s, {:.3e} agent-steps/s",
        o.agent_steps as f64 / run
    );
    // Motion: one hour at dt 0.05 s with the default field.
    let sea = shipevac::sea::SeaSpec::from_points(7).expect("table row");
    let start = Instant::now();
    let series = shipevac::sea::simulate(
        &shipevac::sea::Hull::default(),
        &sea,
        15.0 * shipevac::sea::KNOT_M_S,
        30f64.to_radians(),
        3600.0,
        0.05,
        1,
    );
    let wall = start.elapsed().as_secs_f64();
    match series {
        Ok(s) => println!(
            "motion (1 h at dt 0.05 s, 280 harmonics, 7 points, 15 kn, 30°): {wall:.3} s, {} samples",
            s.samples.len()
        ),
        Err(e) => return bad_input(e.to_string()),
    }
    ExitCode::SUCCESS
}

/// Cost per agent-step against the number of people and against the size of the ship.
fn scaling() -> ExitCode {
    println!(
        "people   agent-steps/s   ns per agent-step   vs 250 people (room at 1.67 p/m², 5 simulated s, one thread)"
    );
    let mut first = None;
    for n in [250, 1000, 4000, 10_000] {
        let sc = shipevac::benchmarks::room(n, 5.0);
        let ship = shipevac::files::resolve_ship(&sc.ship, std::path::Path::new("."))
            .map_err(|e| e.to_string());
        let (_, run, o) = match ship.and_then(|ship| build_and_run(&sc, ship)) {
            Ok(r) => r,
            Err(e) => return bad_input(e),
        };
        let ns = run * 1e9 / o.agent_steps as f64;
        let base = *first.get_or_insert(ns);
        println!(
            "{n:>6}   {:>13.3e}   {ns:>17.0}   {:>+12.0} %",
            1e9 / ns,
            (ns / base - 1.0) * 100.0
        );
    }
    println!(
        "decks   deck area m²   world build s   agent-steps/s   (generated cruise ship, 500 people in cabins starting at once, 5 simulated s, one thread)"
    );
    let base = shipevac::ship::generator::ShipParams::default();
    for decks in [2, 4, 8, 16] {
        let params = shipevac::ship::generator::ShipParams {
            decks: base.decks.iter().cycle().take(decks).cloned().collect(),
            embarkation_deck: base.embarkation_deck.min(decks - 1),
            ..base.clone()
        };
        let ship = match shipevac::ship::generator::generate(&params) {
            Ok(s) => s,
            Err(e) => return bad_input(e),
        };
        let area: f64 = (ship.decks.iter())
            .flat_map(|d| &d.walkable)
            .map(|a| shipevac::geometry::ring_area(&a.outer).abs())
            .sum();
        let sc = shipevac::benchmarks::builtin_ship(500, 5.0);
        let (build, run, o) = match build_and_run(&sc, ship) {
            Ok(r) => r,
            Err(e) => return bad_input(e),
        };
        let rate = o.agent_steps as f64 / run;
        println!("{decks:>5}   {area:>12.0}   {build:>13.2}   {rate:>13.3e}");
    }
    ExitCode::SUCCESS
}

/// Build the world of `sc` on `ship` and run one replication of it without frames:
/// (build s, run s, outcome).
/// Each stage's share of the timed step and its cost per step.
fn print_stages(t: &StageTimes) {
    let total = t.total().max(f64::MIN_POSITIVE);
    println!("stages of the step (one timed run, {} steps):", t.steps);
    println!("  {:<16} {:>7} {:>12}", "stage", "share", "µs per step");
    for s in Stage::ALL {
        println!(
            "  {:<16} {:>6.1} % {:>12.2}",
            s.name(),
            100.0 * t.of(s) / total,
            1e6 * t.of(s) / t.steps.max(1) as f64
        );
    }
}

fn build_and_run(sc: &Scenario, ship: Ship) -> Result<(f64, f64, Outcome), String> {
    let start = Instant::now();
    let world = sc.world(ship).map_err(|e| e.to_string())?;
    let build = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let o = world.run_with(1, false);
    Ok((build, start.elapsed().as_secs_f64(), o))
}
