//! Fuzzing as a habit: structure-aware generators of ships and scenarios, valid and
//! broken, driving parse → validate → (budgeted, tiny) simulate, and the HTTP layer
//! (the router in-process, `oneshot`). Properties: never a panic; every refusal a 4xx
//! naming a field; every acceptance finishes inside its budget.
//!
//! CI runs a few thousand cases. The soak runs many more:
//! `SHIPEVAC_FUZZ_CASES=1000000 cargo test --release --test fuzz -- --ignored`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::AtomicBool;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use serde_json::{Value, json};

use shipevac::scenario::budget::Budgets;
use shipevac::scenario::{Scenario, ShipRef, run};
use shipevac::ship::check;
use shipevac::ship::layout::Ship;
use shipevac::ship::routes::GridParams;

/// A star-shaped (so simple) polygon around (cx, cy), or a broken one.
fn polygon(cx: f64, cy: f64, r: f64) -> impl Strategy<Value = Vec<[f64; 2]>> {
    (
        prop::collection::vec(0.3f64..1.0, 3..9),
        0u8..12,
        0usize..8,
        prop_oneof![Just(1.0), Just(1.0), Just(1.0), Just(1e5), Just(1e-12)],
    )
        .prop_map(move |(radii, broken, k, scale)| {
            let n = radii.len();
            let mut pts: Vec<[f64; 2]> = radii
                .iter()
                .enumerate()
                .map(|(i, q)| {
                    let a = std::f64::consts::TAU * i as f64 / n as f64;
                    [cx + r * q * a.cos() * scale, cy + r * q * a.sin() * scale]
                })
                .collect();
            match broken {
                0 => pts.swap(0, k % n), // may cross itself
                1 => {
                    let p = pts[k % n];
                    pts.insert(k % n, p); // a repeated vertex
                }
                2 => pts.truncate(2),
                3 => pts = pts.iter().map(|p| [p[0], cy]).collect(), // no area
                _ => {}
            }
            pts
        })
}

fn rect(x0: f64, y0: f64, w: f64, h: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]]
}

/// One deck: a rectangle (mostly) or a star, some obstacles, exits, a public space.
fn deck(i: usize) -> impl Strategy<Value = Value> {
    (
        2.0f64..40.0,
        2.0f64..25.0,
        prop::bool::weighted(0.8),
        polygon(0.0, 0.0, 10.0),
        prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.2f64..2.0), 0..4),
        prop::collection::vec((0.0f64..1.0, 0.3f64..2.0, any::<bool>()), 0..3),
        0u32..60,
    )
        .prop_map(move |(w, h, is_rect, star, obstacles, exits, capacity)| {
            let outer = if is_rect { rect(0.0, 0.0, w, h) } else { star };
            let obstacles: Vec<_> = obstacles
                .iter()
                .map(|&(fx, fy, s)| rect(fx * w, fy * h, s, s))
                .collect();
            let exits: Vec<_> = exits
                .iter()
                .enumerate()
                .map(|(k, &(f, len, on_edge))| {
                    let (a, b) = if on_edge {
                        ([w, f * h], [w, (f * h + len).min(h)])
                    } else {
                        ([f * w, f * h], [f * w + len, f * h])
                    };
                    json!({"id": format!("e{k}"), "segment": [a, b]})
                })
                .collect();
            json!({
                "id": format!("d{i}"), "z": 3.0 * i as f64,
                "walkable": [{"outer": outer}],
                "obstacles": obstacles,
                "exits": exits,
                "pois": [{"id": format!("p{i}"), "kind": "public",
                          "polygon": rect(0.5, 0.5, 1.5, 1.5), "capacity": capacity}],
            })
        })
}

/// A ship of 1–3 decks with stairs between them (in either order).
fn ship() -> impl Strategy<Value = Value> {
    (
        1usize..4,
        prop::collection::vec(deck(0), 1..2),
        prop::collection::vec(deck(1), 1..2),
        prop::collection::vec(deck(2), 1..2),
        any::<bool>(),
        0.5f64..4.0,
    )
        .prop_map(|(n, d0, d1, d2, upwards, rise)| {
            let decks: Vec<Value> = [d0, d1, d2].into_iter().flatten().take(n).collect();
            let stairs: Vec<Value> = (1..n)
                .map(|k| {
                    let (lo, hi) = if upwards { (k - 1, k) } else { (k, k - 1) };
                    json!({"id": format!("s{k}"),
                        "from": {"deck": format!("d{lo}"), "segment": [[0, 0.5], [0, 1.5]]},
                        "to": {"deck": format!("d{hi}"), "segment": [[0, 0.5], [0, 1.5]]},
                        "width": 1, "run": 3, "rise": rise})
                })
                .collect();
            json!({"name": "fuzzed", "decks": decks, "stairs": stairs})
        })
}

/// A scenario on a generated ship (or, rarely, the built-in one by name).
fn scenario(builtin: bool) -> impl Strategy<Value = Value> {
    (
        ship(),
        prop::bool::weighted(if builtin { 0.05 } else { 0.0 }),
        0usize..40,
        prop::bool::weighted(0.8),
        polygon(2.0, 2.0, 1.5),
        prop_oneof![
            (0u8..12).prop_map(|p| json!({"points": p})),
            (-1.0f64..20.0, -1.0f64..30.0).prop_map(|(h, t)| json!({"hs_m": h, "tp_s": t})),
        ],
        (-5.0f64..40.0, -400.0f64..400.0, -40.0f64..40.0),
        (
            prop_oneof![Just(0.01), Just(0.02), Just(0.005), Just(0.5), Just(0.0)],
            prop_oneof![Just(0.25), Just(0.5), Just(0.04), Just(0.1), Just(3.0)],
            prop_oneof![Just(2.0), Just(1.0), Just(0.05), Just(60.0)],
        ),
        (
            0u32..4,
            prop_oneof![Just(5.0), Just(20.0), Just(0.0), Just(1e9)],
        ),
        prop::option::weighted(0.2, (0u32..3, 0.05f64..5.0)),
        prop::option::weighted(
            0.2,
            (
                prop::collection::vec((-10.0f64..900.0, -50.0f64..50.0, -25.0f64..25.0), 0..4),
                prop::option::weighted(0.3, 0.0f64..1.0),
            ),
        ),
    )
        .prop_map(
            |(
                ship,
                named,
                count,
                region,
                poly,
                sea,
                (speed, heading, heel),
                grid,
                reps,
                traj,
                list,
            )| {
                let (dt, min_cell, max_cell) = grid;
                let (replications, time_limit) = reps;
                let population = if region {
                    json!({"groups": [{"count": count,
                        "placement": {"region": {"deck": "d0", "polygon": poly}}}]})
                } else {
                    json!({"count": count})
                };
                let mut sc = json!({
                    "name": "fuzz",
                    "ship": if named { json!("builtin:costa-allegra") } else { ship },
                    "population": population,
                    "sea": sea,
                    "speed_kn": speed, "heading_deg": heading, "heel_deg": heel,
                    "sim": {"dt": dt, "grid": {"min_cell": min_cell, "max_cell": max_cell}},
                    "replications": replications,
                    "time_limit_s": time_limit,
                    "seed": count,
                });
                if let Some((k, dt_s)) = traj {
                    sc["trajectories"] = json!({"replication": k, "dt_s": dt_s});
                }
                if let Some((points, mu)) = list {
                    // A list over time (often with a heel too: refused together), and a
                    // floor's friction, in and out of their ranges.
                    let points: Vec<[f64; 3]> =
                        points.into_iter().map(|(t, h, r)| [t, h, r]).collect();
                    sc["list"] = json!({"points": points});
                    if let Some(mu) = mu {
                        sc["surfaces"] = json!({"open_deck": {"mu": mu}});
                    }
                }
                sc
            },
        )
}

/// Tiny budgets for the simulation property: fast cases, and the budget itself tested.
fn tiny_budgets() -> Budgets {
    let mut b = Budgets::default();
    b.ship.route_nodes = 200_000;
    b.ship.raster_cells = 400_000;
    b.agent_steps = 2e6;
    b
}

fn cases(default: u32) -> u32 {
    std::env::var("SHIPEVAC_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// CI draws the same cases every run (a failure reproduces, nothing flakes); the soak
/// (`SHIPEVAC_FUZZ_CASES` set) draws new ones each time.
fn runner(n: u32) -> TestRunner {
    let config = Config {
        cases: n,
        failure_persistence: None,
        ..Config::default()
    };
    if std::env::var_os("SHIPEVAC_FUZZ_CASES").is_some() {
        TestRunner::new(config)
    } else {
        let rng = proptest::test_runner::TestRng::deterministic_rng(config.rng_algorithm);
        TestRunner::new_with_rng(config, rng)
    }
}

/// parse → validate → simulate one scenario document; `Err` describes a broken property.
fn core_case(doc: &Value) -> Result<(), String> {
    let Ok(sc) = serde_json::from_value::<Scenario>(doc.clone()) else {
        return Ok(()); // refused by the parser, with a path (checked by the HTTP case)
    };
    let ShipRef::Inline(ship) = &sc.ship else {
        return Ok(());
    };
    let budgets = tiny_budgets();
    let ship: Ship = (**ship).clone();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // The ship check of `ship validate`, within the budget, never panics.
        if let Err(ps) = check::check_within(&ship, GridParams::default(), &budgets.ship)
            && (ps.0.is_empty() || ps.0.iter().any(|p| p.path.is_empty()))
        {
            return Err(format!("a ship problem without a path: {ps:?}"));
        }
        // One list of checks: what the submit path accepts (the ship's check, then the
        // scenario's), the worker builds; what the scenario's checks refuse, it refuses.
        // (The ship's check may refuse more than the worker's, e.g. a deck without a way
        // out: the service asks more of an uploaded ship than the CLI of a file.)
        let ship_ok = check::check_within(&ship, GridParams::default(), &budgets.ship).is_ok();
        let checked = sc.check_within(&ship, &budgets);
        let parsed = sc.parse_within(ship.clone(), &budgets);
        match (&checked, &parsed) {
            (Ok(_), Err(e)) if ship_ok => {
                return Err(format!("submission accepts but the worker refuses: {e}"));
            }
            (Err(e), Ok(_)) => {
                return Err(format!("the worker builds what submission refuses: {e}"));
            }
            _ => {}
        }
        let cost = match parsed {
            Err(e) if e.path.is_empty() => return Err(format!("refusal without a field: {e}")),
            Err(_) => return Ok(()),
            Ok(v) => {
                let cost = sc.cost(&ship, &budgets).map_err(|e| e.to_string())?;
                let eval = run(&v, true, &|_| {}, &AtomicBool::new(false))
                    .ok_or("not cancelled, yet no result")?;
                (cost, eval)
            }
        };
        let (cost, eval) = cost;
        let steps: f64 = eval
            .outcomes
            .iter()
            .map(|o| o.steps as f64 * o.agents.len() as f64)
            .sum();
        if steps > cost.agent_steps {
            return Err(format!(
                "{steps} agent-steps over the cost {}",
                cost.agent_steps
            ));
        }
        let mut report = serde_json::to_value(&eval.report).map_err(|e| e.to_string())?;
        let traj = report
            .as_object_mut()
            .and_then(|o| o.remove("trajectories"))
            .map_or(0, |t| t.to_string().len());
        let size = report.to_string().len();
        if size as f64 > cost.report_bytes || traj as f64 > cost.trajectory_bytes.max(64.0) {
            return Err(format!(
                "report {size} B / trajectories {traj} B over the cost {} / {}",
                cost.report_bytes, cost.trajectory_bytes
            ));
        }
        Ok(())
    }));
    match outcome {
        Ok(r) => r,
        Err(p) => Err(format!(
            "panic: {}",
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
    }
}

fn run_core(n: u32) {
    let start = std::time::Instant::now();
    runner(n)
        .run(&scenario(false), |doc| {
            core_case(&doc).map_err(|e| TestCaseError::fail(format!("{e}\n{doc}")))
        })
        .unwrap();
    eprintln!("core: {n} cases in {:.1?}", start.elapsed());
}

#[test]
fn fuzz_parse_validate_simulate_never_panics_and_stays_in_budget() {
    run_core(cases(400));
}

/// Mutations of a valid document: a value replaced by another JSON type, a key dropped,
/// an unknown key added, the text truncated or padded.
fn mutated(builtin: bool) -> impl Strategy<Value = String> {
    (
        scenario(builtin),
        0u8..8,
        any::<u32>(),
        prop_oneof![
            Just(json!(null)),
            Just(json!("x")),
            Just(json!(-1)),
            Just(json!(1e308)),
            Just(json!([])),
            Just(json!({})),
            Just(json!(true)),
            Just(json!(4_000_000_000u64)),
        ],
    )
        .prop_map(|(mut doc, how, pick, junk)| {
            fn paths(v: &Value, at: &str, out: &mut Vec<String>) {
                match v {
                    Value::Object(m) => {
                        for (k, c) in m {
                            let p = format!("{at}/{k}");
                            out.push(p.clone());
                            paths(c, &p, out);
                        }
                    }
                    Value::Array(a) => {
                        for (i, c) in a.iter().enumerate().take(4) {
                            let p = format!("{at}/{i}");
                            out.push(p.clone());
                            paths(c, &p, out);
                        }
                    }
                    _ => {}
                }
            }
            let mut all = Vec::new();
            paths(&doc, "", &mut all);
            let path = all[pick as usize % all.len()].clone();
            match how {
                0..=2 => {
                    if let Some(v) = doc.pointer_mut(&path) {
                        *v = junk;
                    }
                }
                3 => {
                    if let Some((parent, key)) = path.rsplit_once('/')
                        && let Some(Value::Object(m)) = doc.pointer_mut(parent)
                    {
                        m.remove(key);
                    }
                }
                4 => {
                    if let Some(Value::Object(m)) = doc.pointer_mut(&path) {
                        m.insert("surprise".into(), json!(1));
                    }
                }
                5 => {
                    let t = doc.to_string();
                    return t[..(pick as usize % t.len().max(1))].to_string();
                }
                6 => return format!("{doc} trailing"),
                _ => {}
            }
            doc.to_string()
        })
}

fn run_http(n: u32) {
    use axum::body::Body;
    use axum::http::Request;
    use tower::ServiceExt;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let start = std::time::Instant::now();
    rt.block_on(async {
        let mut config =
            shipevac::service::Config::new(([127, 0, 0, 1], 0).into(), "sqlite::memory:");
        config.workers = 0;
        config.max_queue = i64::MAX;
        let state = shipevac::service::state(config, shipevac::service::worker::evaluate_runner())
            .await
            .unwrap();
        let app = shipevac::service::api::app(state);
        let mut strategy = runner(n);
        let handle = tokio::runtime::Handle::current();
        let outcome =
            tokio::task::block_in_place(|| {
                strategy.run(
                &(mutated(true), prop_oneof![
                    Just("/api/v1/scenarios"),
                    Just("/api/v1/ships"),
                    Just("/api/v1/sweeps")
                ]),
                |(body, path)| {
                    // Ships and sweeps get the scenario's ship, or a sweep around it.
                    let body = match path {
                        "/api/v1/ships" => serde_json::from_str::<Value>(&body)
                            .ok()
                            .and_then(|v| v.get("ship").cloned())
                            .map_or(body, |s| s.to_string()),
                        "/api/v1/sweeps" => format!(
                            "{{\"scenario\": {body}, \"sea_points\": [3], \"speeds_kn\": [0, 5], \
                             \"headings_deg\": [0]}}"
                        ),
                        _ => body,
                    };
                    let req = Request::post(path)
                        .header("content-type", "application/json")
                        .body(Body::from(body.clone()))
                        .unwrap();
                    let resp = handle
                        .block_on(app.clone().oneshot(req))
                        .map_err(|e| TestCaseError::fail(format!("{e}")))?;
                    let status = resp.status().as_u16();
                    let bytes = handle
                        .block_on(axum::body::to_bytes(resp.into_body(), usize::MAX))
                        .unwrap();
                    let v: Value = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
                    prop_assert!(
                        (200..300).contains(&status) || (400..500).contains(&status),
                        "{status} {v} for {path} {body}"
                    );
                    if status == 422 {
                        prop_assert!(
                            v["field"].as_str().is_some_and(|f| !f.is_empty()),
                            "a 422 without a field: {v} for {path} {body}"
                        );
                    }
                    if status >= 400 {
                        prop_assert!(v["error"].is_string(), "{status} {v}");
                    }
                    Ok(())
                },
            )
            });
        outcome.unwrap();
    });
    eprintln!("http: {n} cases in {:.1?}", start.elapsed());
}

#[test]
fn fuzz_http_every_answer_is_2xx_or_a_4xx_naming_the_field() {
    run_http(cases(1500));
}

#[test]
fn fuzz_ship_check_and_budget_never_panic() {
    let start = std::time::Instant::now();
    let n = cases(2000);
    runner(n)
        .run(&ship(), |doc| {
            let Ok(ship) = serde_json::from_value::<Ship>(doc.clone()) else {
                return Ok(());
            };
            let r = catch_unwind(AssertUnwindSafe(|| {
                let _ = check::check_within(&ship, GridParams::default(), &tiny_budgets().ship);
            }));
            prop_assert!(r.is_ok(), "panic on {doc}");
            Ok(())
        })
        .unwrap();
    eprintln!("ships: {n} cases in {:.1?}", start.elapsed());
}

/// The soak: `SHIPEVAC_FUZZ_CASES` (e.g. 1000000) cases of each property.
#[test]
#[ignore]
fn fuzz_soak() {
    let n = cases(1_000_000);
    run_core(n / 20);
    run_http(n);
}
