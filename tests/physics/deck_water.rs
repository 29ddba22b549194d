//! Water on a deck (issue 32): a barge whose tween deck, below the waterline, floods
//! through a hole in the side (`tests/data/flooded-deck/`). The water stands at the sea's
//! level, the lost-buoyancy sinkage above the floor; walkers through it slow by the wading
//! curve of `crowd::water` (Li, Song, Zhang & Bode 2026), and whoever stands in water
//! waist deep is trapped by water, with where.

use shipevac::crowd::Outcome;
use shipevac::crowd::outcome::FailureReason;
use shipevac::crowd::water::wading_factor;
use shipevac::files::{load_ship, parse_json};
use shipevac::scenario::{Scenario, run_replications};

const SHALLOW: &str = "tests/data/flooded-deck/shallow.json";
const DEEP: &str = "tests/data/flooded-deck/deep.json";
/// The deep barge split by a centreline casing into two corridors joined at the ends;
/// only the starboard wing of the flooded length takes water.
const WING: &str = "tests/data/flooded-deck/wing.json";

/// Lost-buoyancy sinkage of the barge (L 100, B 20) when the full-width tween
/// compartment (20 × 20 m, μ 0.95) floods from its floor `z_f` below the waterline:
/// (A_wp − μ A_c) s = μ A_c z_f.
fn sinkage_m(z_f: f64) -> f64 {
    let (a_wp, a_c, mu) = (100.0 * 20.0, 20.0 * 20.0, 0.95);
    mu * a_c * z_f / (a_wp - mu * a_c)
}

/// Ten walkers at exactly 1 m/s, forward of the flooded length, setting off at
/// `response_s`, and the damage when `breach`.
fn scenario(at_x: f64, response_s: f64, breach: bool) -> Scenario {
    walkers(
        |k| (at_x + (k / 5) as f64 * 1.2, -2.4 + (k % 5) as f64 * 1.2),
        response_s,
        breach,
    )
}

/// Ten walkers at exactly 1 m/s on the tween deck, walker k at `at(k)`, setting off at
/// `response_s`, and the breach `side` when `breach`.
fn walkers(at: impl Fn(usize) -> (f64, f64), response_s: f64, breach: bool) -> Scenario {
    let points: Vec<String> = (0..10)
        .map(|k| {
            let (x, y) = at(k);
            format!(r#"{{"deck": "tween", "at": [{x}, {y}]}}"#)
        })
        .collect();
    let damage = if breach {
        r#", "damage": {"breach": "side"}"#
    } else {
        ""
    };
    parse_json(&format!(
        r#"{{"ship": "inline", "population": {{"groups": [{{"count": 10,
              "demographic": {{"custom": {{"flat": [1.0, 1.0], "stairs_down": [0.8, 0.8],
              "stairs_up": [0.6, 0.6]}}}},
              "placement": {{"points": [{}]}}, "response": {{"fixed": {response_s}}}}}]}},
            "seed": 5, "time_limit_s": 900 {damage}}}"#,
        points.join(",")
    ))
    .unwrap()
}

fn runs(file: &str, sc: &Scenario) -> Vec<Outcome> {
    let world = sc.world(load_ship(file).unwrap()).unwrap();
    run_replications(&world, sc.seed, 2)
}

fn mean_time(runs: &[Outcome]) -> f64 {
    runs.iter()
        .map(|o| o.evacuation_time_s.expect("everyone out"))
        .sum::<f64>()
        / runs.len() as f64
}

#[test]
fn walkers_through_knee_deep_water_take_as_long_as_the_wading_curve_says() {
    // Water settles 0.30 m + sinkage deep; people set off after it has (5 min in, 99 %
    // of it in at 4.9 min) and wade the compartment's 20 m at f(depth) × 1 m/s.
    let depth = 0.3 + sinkage_m(0.3);
    let dry = mean_time(&runs(SHALLOW, &scenario(22.0, 600.0, false)));
    let wet = mean_time(&runs(SHALLOW, &scenario(22.0, 600.0, true)));
    let predicted = 20.0 * (1.0 / wading_factor(depth) - 1.0);
    println!(
        "depth {depth:.3} m, factor {:.3}: dry {dry:.1} s, wet {wet:.1} s, extra {:.1} s \
         (predicted {predicted:.1} s)",
        wading_factor(depth),
        wet - dry
    );
    assert!(
        ((wet - dry) / predicted - 1.0).abs() < 0.15,
        "extra {:.1} s against {predicted:.1} s",
        wet - dry
    );
}

#[test]
fn people_in_waist_deep_water_are_trapped_by_water_where_they_stand() {
    // The deep barge's tween deck floods to 1.0 m + sinkage = 1.23 m: past the 0.90 m
    // no one walks in. People inside the flooded length who set off late are caught.
    assert!(1.0 + sinkage_m(1.0) > 0.9);
    let o = runs(DEEP, &scenario(-4.0, 600.0, true));
    for r in &o {
        assert_eq!(r.evacuated, 0);
        for a in &r.agents {
            assert_eq!(a.failure, Some(FailureReason::TrappedByWater));
            let p = a.trapped_at.expect("where");
            assert!(p.at[0].abs() <= 10.0 && p.at[1].abs() <= 4.0, "{:?}", p.at);
        }
    }
    // the same people setting off at once outrun the water (it takes minutes to rise)
    let early = runs(DEEP, &scenario(-4.0, 0.0, true));
    assert!(early.iter().all(|r| r.failed == 0));
    // and forward of it, with no route round the flooded length, they wait at its edge,
    // cut off by it
    let beyond = runs(DEEP, &scenario(22.0, 600.0, true));
    for r in &beyond {
        assert_eq!(r.evacuated, 0);
        for a in &r.agents {
            assert_eq!(a.failure, Some(FailureReason::TrappedByWater));
            assert!(a.trapped_at.expect("where").at[0] > 10.0);
        }
    }
}

/// Ten walkers at 1 m/s in the starboard corridor of the wing barge, 2 × 5 of them from
/// x = 22 m, setting off at `response_s`.
fn wing_scenario(response_s: f64, breach: bool) -> Scenario {
    walkers(
        |k| (22.0 + (k / 5) as f64 * 1.2, -3.3 + (k % 5) as f64 * 0.6),
        response_s,
        breach,
    )
}

#[test]
fn routes_turn_round_water_too_deep_to_walk_in() {
    // The starboard wing floods deeper than 0.9 m (1 m below the sea, the barge sinking
    // and heeling towards it); the port corridor stays dry. Setting off after that, the
    // walkers cross to port at the forward end and come back at the aft end: the
    // detour, 2 × 3.6 m across the casing's ends, costs a few seconds, not their lives.
    let dry = runs(WING, &wing_scenario(600.0, false));
    let wet = runs(WING, &wing_scenario(600.0, true));
    for r in &wet {
        assert_eq!(
            r.failed,
            0,
            "{:?}",
            r.agents.iter().map(|a| a.failure).collect::<Vec<_>>()
        );
    }
    let (t_dry, t_wet) = (mean_time(&dry), mean_time(&wet));
    println!("dry {t_dry:.1} s, round the water {t_wet:.1} s");
    // 52 m straight aft at 1 m/s from the walkers' response at 600 s; round the casing a
    // few metres more, on a deck heeled a few degrees
    assert!(t_wet > t_dry + 2.0, "{t_wet:.1} against {t_dry:.1}");
    assert!(t_wet < t_dry + 25.0, "{t_wet:.1} against {t_dry:.1}");
}

#[test]
fn the_report_says_when_the_deck_floods_and_where_people_were_caught() {
    let sc = scenario(-4.0, 600.0, true);
    let report =
        shipevac::scenario::evaluate(&sc, load_ship(DEEP).unwrap(), &|_| {}, &Default::default())
            .unwrap();
    let d = report.damage.as_ref().expect("a damage block");
    let deck = &d.decks[0];
    println!("{deck:?}; {}", d.headline);
    assert_eq!(deck.deck, "tween");
    // wet before it closes, and it settles 1.23 m deep (the floor 1.0 m below the
    // waterline plus the lost-buoyancy sinkage)
    let (wet, closed) = (deck.wet_s.unwrap(), deck.closed_s.unwrap());
    assert!(0.0 < wet && wet < closed && closed < 600.0);
    assert!((deck.max_depth_m - (1.0 + sinkage_m(1.0))).abs() < 0.01);
    let f = &report.failures;
    assert_eq!(f.trapped_by_water, 10.0);
    assert_eq!(f.trapped_where.iter().map(|p| p.people).sum::<f64>(), 10.0);
    assert!(f.trapped_where.iter().all(|p| p.deck == "tween"));
    assert!(d.headline.contains("left aboard"), "{}", d.headline);
}
