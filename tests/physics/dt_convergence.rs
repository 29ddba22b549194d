//! The time step does not change the answer: the default dt (0.02 s) gives the evacuation
//! times of half of it, on the ship in a storm and in the IMO exit-closure room
//! (`shared/reference/crowd.md`: "≤ 0.01 s for these stiff contact terms, or a stable
//! scheme shown equal"). Both steps run the same replications (same people, same
//! response times, same sea), so the paired difference is the time step's alone plus
//! the fluctuation's different draws (docs/performance.md, "The time step": over 100
//! paired runs at 0, 7 and 9 points the mean moves by −0.1 to −0.2 s).

use shipevac::crowd::{Outcome, SimSettings};
use shipevac::files::{load_ship, parse_json};
use shipevac::scenario::{Scenario, run_replications};
use shipevac::verification;

fn times(runs: &[Outcome]) -> Vec<f64> {
    runs.iter()
        .map(|o| {
            assert_eq!(o.failed, 0, "nobody may be left behind");
            o.evacuation_time_s.expect("everyone out")
        })
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Mean evacuation time at `dt` and at `dt / 2` over the same `n` replications.
fn at_dt_and_half(sc: &Scenario, ship: &shipevac::ship::Ship, n: u32) -> (f64, f64) {
    let run = |dt: f64| {
        let mut s = sc.clone();
        s.sim.dt = dt;
        let world = s.world(ship.clone()).expect("valid scenario");
        mean(&times(&run_replications(&world, s.seed, n)))
    };
    let dt = SimSettings::default().dt;
    (run(dt), run(dt / 2.0))
}

#[test]
fn the_default_step_gives_the_times_of_half_of_it_on_the_ship_at_sea_state_9() {
    let sc: Scenario = parse_json(
        r#"{"ship": "builtin:costa-allegra", "population": {"count": 500},
            "sea": {"points": 9}, "speed_kn": 15, "heading_deg": 30, "seed": 1}"#,
    )
    .unwrap();
    let ship = load_ship("builtin:costa-allegra").unwrap();
    let (t, t_half) = at_dt_and_half(&sc, &ship, 12);
    // 12 paired runs: the fluctuation alone moves the mean by ≈ 0.6 s (sd of a paired
    // difference 2.1 s at 9 points); an unstable or inaccurate step moves it by more.
    assert!(
        (t - t_half).abs() < 2.0,
        "mean {t:.2} s at the default dt, {t_half:.2} s at half of it"
    );
}

#[test]
fn the_default_step_gives_the_times_of_half_of_it_in_the_imo_exit_closure_room() {
    // IMO test 9's room, 1000 people, four exits: door queues at 2.5–3.5 p/m², where the
    // contact forces work hardest.
    let (sc, ship) = verification::scenario(9);
    let (t, t_half) = at_dt_and_half(&sc, &ship, 4);
    assert!(
        (t - t_half).abs() / t_half < 0.02,
        "mean {t:.1} s at the default dt, {t_half:.1} s at half of it"
    );
}
