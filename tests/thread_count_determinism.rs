//! Guarantee: the same scenario and seed give bit-identical outcomes whatever the number
//! of threads running the replications, and whether or not the step is timed.

use shipevac::scenario::run_replications;
use shipevac::verification::scenario;

fn outcomes_json(threads: usize) -> String {
    let (mut sc, ship) = scenario(4);
    sc.sim.trajectory_dt = Some(0.5);
    let world = sc.world(ship).expect("valid scenario");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let outs = pool.install(|| run_replications(&world, 42, 4));
    serde_json::to_string(&outs).expect("serialises")
}

#[test]
fn outcomes_are_bit_identical_for_one_two_and_four_threads() {
    let one = outcomes_json(1);
    assert_eq!(one, outcomes_json(2));
    assert_eq!(one, outcomes_json(4));
}

#[test]
fn different_seeds_give_different_outcomes() {
    let (sc, ship) = scenario(4);
    let world = sc.world(ship).expect("valid scenario");
    let a = run_replications(&world, 1, 1);
    let b = run_replications(&world, 2, 1);
    assert_ne!(a[0].evacuation_time_s, b[0].evacuation_time_s);
}

#[test]
fn an_auto_replication_sweep_is_bit_identical_for_one_and_three_threads() {
    use shipevac::analysis::advice::AdviceSettings;
    use shipevac::sweep::{Grid, run};
    let (mut sc, ship) = scenario(4);
    sc.population.groups[0].count = 10;
    sc.replications =
        shipevac::files::parse_json(r#"{"auto": {"half_width_s": 0.5, "max": 100}}"#).unwrap();
    let grid = Grid::new(vec![5], vec![0.0, 20.0], vec![90.0]);
    let json = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let r = pool.install(|| run(&sc, &ship, &grid, &AdviceSettings::default(), &|_, _| {}));
        let r = r.expect("valid sweep");
        (
            serde_json::to_string(&r).unwrap(),
            serde_json::to_string(&r.rows).unwrap(),
        )
    };
    assert_eq!(json(1), json(3));
}

/// Timing the step's stages (`shipevac bench`) changes nothing it computes, and every
/// step is charged to its stages.
#[test]
fn a_run_timed_stage_by_stage_is_bit_identical_to_an_untimed_one() {
    use shipevac::crowd::sim::stages::Stage;
    let (sc, ship) = scenario(4);
    let world = sc.world(ship).expect("valid scenario");
    let plain = world.run_with(7, false);
    let (timed, times) = world.run_timed(7);
    assert_eq!(
        serde_json::to_string(&plain).unwrap(),
        serde_json::to_string(&timed).unwrap()
    );
    // One lap per stage per step, the last at the evacuation's end.
    let steps = (timed.sim_time_s / sc.sim.dt).round() as u64;
    assert_eq!(times.steps, steps);
    assert!(times.of(Stage::Forces) > 0.0 && times.of(Stage::Advance) > 0.0);
    assert!(Stage::ALL.iter().all(|&s| times.of(s) >= 0.0));
}
