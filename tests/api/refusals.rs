//! What the API refuses, and how: the right status, the error code, the field's path and
//! a message, for a body that is not JSON, a scenario, a sweep or a ship out of range, an
//! unknown id, route or method, a body too large and a bad query; nothing refused is
//! stored. (One test per kind of refusal: the failing one names what broke.)

use crate::support::*;

/// A service without workers: what is refused must not be queued either.
async fn no_workers() -> TestApp {
    spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await
}

/// `tiny(2)` changed by `f`.
fn scenario_with(f: &dyn Fn(&mut Value)) -> Value {
    let mut sc = tiny(2);
    f(&mut sc);
    sc
}

/// A one-point sweep of `tiny(1)` changed by `f`.
fn sweep_with(f: &dyn Fn(&mut Value)) -> Value {
    let mut sw =
        json!({"scenario": tiny(1), "sea_points": [3], "speeds_kn": [0], "headings_deg": [0]});
    f(&mut sw);
    sw
}

/// The IMO room's ship with a deck outline of two points.
fn bad_ship() -> Value {
    let mut ship = room_scenario()["ship"].clone();
    ship["decks"][0]["walkable"][0]["outer"] = json!([[0, 0], [8, 0]]);
    ship
}

/// Post each body to its path: the status, `error` and `field` expected, a message; then
/// that no job was stored.
async fn refused(app: &TestApp, cases: &[(&str, String, u16, &str, Option<&str>)]) {
    for (path, body, status, code, field) in cases {
        let (st, b) = app.post_raw(path, body.clone()).await;
        assert_eq!(st, *status, "{path} {body}: {b}");
        assert_eq!(b["error"].as_str(), Some(*code), "{body}: {b}");
        assert_eq!(b["field"].as_str(), *field, "{body}: {b}");
        assert!(!b["message"].as_str().unwrap().is_empty());
    }
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM jobs").await, 0);
}

const SCENARIOS: &str = "/api/v1/scenarios";
const SWEEPS: &str = "/api/v1/sweeps";
const SHIPS: &str = "/api/v1/ships";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_body_that_is_not_json_is_400_malformed_naming_where_it_broke() {
    let app = no_workers().await;
    let s = SCENARIOS;
    refused(
        &app,
        &[
            (
                s,
                "{\"population\": ".into(),
                400,
                "malformed",
                Some("population"),
            ),
            (s, "not json".into(), 400, "malformed", None),
        ],
    )
    .await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_scenario_field_of_the_wrong_type_or_out_of_range_is_422_naming_it() {
    let app = no_workers().await;
    let s = SCENARIOS;
    let with = scenario_with;
    refused(
        &app,
        &[
            (
                s,
                with(&|s| s["population"]["groups"][0]["count"] = json!("x")).to_string(),
                422,
                "invalid",
                Some("population.groups[0].count"),
            ),
            (
                s,
                json!({"ship": "builtin:x"}).to_string(),
                422,
                "invalid",
                Some("population"),
            ),
            (
                s,
                with(&|s| s["colour"] = json!("red")).to_string(),
                422,
                "invalid",
                Some("colour"),
            ),
            (
                s,
                with(&|s| s["replications"] = json!(0)).to_string(),
                422,
                "invalid",
                Some("replications"),
            ),
            (
                s,
                with(&|s| s["replications"] = json!(1001)).to_string(),
                422,
                "invalid",
                Some("replications"),
            ),
            (
                s,
                with(&|s| s["replications"] = json!(-3)).to_string(),
                422,
                "invalid",
                Some("replications"),
            ),
            (
                s,
                with(&|s| s["population"]["groups"][0]["count"] = json!(20_001)).to_string(),
                422,
                "invalid",
                Some("population"),
            ),
            (
                s,
                with(&|s| s["speed_kn"] = json!(99)).to_string(),
                422,
                "invalid",
                Some("speed_kn"),
            ),
            (
                s,
                with(&|s| s["heading_deg"] = json!("north")).to_string(),
                422,
                "invalid",
                Some("heading_deg"),
            ),
            (
                s,
                with(&|s| s["heading_deg"] = json!(1e308)).to_string(),
                422,
                "invalid",
                Some("heading_deg"),
            ),
            (
                s,
                with(&|s| s["heel_deg"] = json!(60)).to_string(),
                422,
                "invalid",
                Some("heel_deg"),
            ),
            (
                s,
                with(&|s| s["time_limit_s"] = json!(1e6)).to_string(),
                422,
                "invalid",
                Some("time_limit_s"),
            ),
            (
                s,
                with(&|s| s["trajectories"] = json!({"replication": 5})).to_string(),
                422,
                "invalid",
                Some("trajectories.replication"),
            ),
            (
                s,
                r#"{"name": "a", "name": "b", "population": {"count": 1}}"#.into(),
                422,
                "invalid",
                Some("name"),
            ),
            (
                s,
                with(&|s| s["name"] = json!("x".repeat(201))).to_string(),
                422,
                "invalid",
                Some("name"),
            ),
            (
                s,
                with(&|s| s["name"] = json!("drill\u{0}")).to_string(),
                422,
                "invalid",
                Some("name"),
            ),
        ],
    )
    .await;
    app.stop().await;
}

/// `sea` refuses what it does not know and names what is missing.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sea_out_of_range_unknown_or_incomplete_is_422_naming_the_field() {
    let app = no_workers().await;
    let s = SCENARIOS;
    let with = scenario_with;
    refused(
        &app,
        &[
            (
                s,
                with(&|s| s["sea"] = json!({"points": 12})).to_string(),
                422,
                "invalid",
                Some("sea.points"),
            ),
            (
                s,
                with(&|s| s["sea"] = json!({"hs_m": -1.0, "tp_s": 9.0})).to_string(),
                422,
                "invalid",
                Some("sea.hs_m"),
            ),
            (
                s,
                with(&|s| s["sea"] = json!({"points": 3, "bogus": 1})).to_string(),
                422,
                "invalid",
                Some("sea.bogus"),
            ),
            (
                s,
                with(&|s| s["sea"] = json!({"hs_m": 2.0})).to_string(),
                422,
                "invalid",
                Some("sea.tp_s"),
            ),
            (
                s,
                with(&|s| s["sea"] = json!({"points": "5"})).to_string(),
                422,
                "invalid",
                Some("sea.points"),
            ),
            (
                s,
                with(&|s| s["sea"] = json!({"points": 3, "hs_m": 2.0})).to_string(),
                422,
                "invalid",
                Some("sea"),
            ),
        ],
    )
    .await;
    app.stop().await;
}

/// A ship reference that names no ship (and never a file), and a bad inline or uploaded
/// ship: 422 on the ship's own path, every problem listed.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_ship_or_ship_reference_is_422_naming_the_path_and_listing_every_problem() {
    let app = no_workers().await;
    let s = SCENARIOS;
    let with = scenario_with;
    refused(
        &app,
        &[
            (
                s,
                with(&|s| s["ship"] = json!("/etc/passwd")).to_string(),
                422,
                "invalid",
                Some("ship"),
            ),
            (
                s,
                with(&|s| s["ship"] = json!("builtin:no-such-ship")).to_string(),
                422,
                "invalid",
                Some("ship"),
            ),
            (
                s,
                with(&|s| s["ship"] = json!("ship:0000")).to_string(),
                422,
                "invalid",
                Some("ship"),
            ),
            (
                s,
                with(&|s| s["ship"] = bad_ship()).to_string(),
                422,
                "invalid",
                Some("ship.decks[0].walkable[0].outer"),
            ),
            // An inline ship's own errors keep their path.
            (
                s,
                with(&|s| s["ship"]["decks"][0]["z"] = json!("a")).to_string(),
                422,
                "invalid",
                Some("ship.decks[0].z"),
            ),
            (
                SHIPS,
                bad_ship().to_string(),
                422,
                "invalid",
                Some("decks[0].walkable[0].outer"),
            ),
            (
                SHIPS,
                json!({"decks": []}).to_string(),
                422,
                "invalid",
                Some("name"),
            ),
        ],
    )
    .await;
    // Every problem of a bad ship is listed.
    let (_, b) = app.post(SHIPS, &bad_ship()).await;
    assert!(!b["problems"].as_array().unwrap().is_empty(), "{b}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweep_grid_or_base_scenario_out_of_range_is_422_naming_the_field() {
    let app = no_workers().await;
    let sweep = sweep_with;
    refused(
        &app,
        &[
            (
                SWEEPS,
                sweep(&|w| w["sea_points"] = json!([1, 2, 3, 4, 5, 6, 7, 8, 9, 0]))
                    .to_string()
                    .replace("\"speeds_kn\":[0]", "\"speeds_kn\":[0,1,2,3,4,5,6,7,8,9,10]"),
                422,
                "invalid",
                Some("sea_points"),
            ),
            (
                SWEEPS,
                sweep(&|w| w["speeds_kn"] = json!([5, 50])).to_string(),
                422,
                "invalid",
                Some("speeds_kn[1]"),
            ),
            (
                SWEEPS,
                sweep(&|w| w["headings_deg"] = json!([])).to_string(),
                422,
                "invalid",
                Some("headings_deg"),
            ),
            (
                SWEEPS,
                sweep(&|w| w["scenario"]["replications"] = json!(0)).to_string(),
                422,
                "invalid",
                Some("scenario.replications"),
            ),
            (
                SWEEPS,
                sweep(&|w| {
                    w["scenario"]["sea"] = json!({"record": {"csv": "t,roll_deg,pitch_deg,heave\n0,1,0,0\n1,1,0,0\n", "name": "mru"}})
                })
                .to_string(),
                422,
                "invalid",
                Some("scenario.sea"),
            ),
            (
                SWEEPS,
                sweep(&|w| w["headings_deg"] = json!([30, 390])).to_string(),
                422,
                "invalid",
                Some("headings_deg[1]"),
            ),
            (
                SWEEPS,
                sweep(&|w| w["sea_points"] = json!([2, 2])).to_string(),
                422,
                "invalid",
                Some("sea_points[1]"),
            ),
            (
                SWEEPS,
                sweep(&|w| w["headings_deg"] = json!([1e308])).to_string(),
                422,
                "invalid",
                Some("headings_deg[0]"),
            ),
            // A hazard sweep: both lists or neither, rates in range, no list of its own.
            (
                SWEEPS,
                sweep(&|w| w["initial_heels_deg"] = json!([0, 10])).to_string(),
                422,
                "invalid",
                Some("heel_rates_deg_per_min"),
            ),
            (
                SWEEPS,
                sweep(&|w| {
                    w["initial_heels_deg"] = json!([0]);
                    w["heel_rates_deg_per_min"] = json!([1, 0]);
                })
                .to_string(),
                422,
                "invalid",
                Some("heel_rates_deg_per_min[1]"),
            ),
            (
                SWEEPS,
                sweep(&|w| {
                    w["initial_heels_deg"] = json!([0]);
                    w["heel_rates_deg_per_min"] = json!([1]);
                    w["scenario"]["heel_deg"] = json!(5);
                })
                .to_string(),
                422,
                "invalid",
                Some("scenario.list"),
            ),
            // A damage sweep: alarms need the base scenario's breach, and in range.
            (
                SWEEPS,
                sweep(&|w| w["alarms_after_s"] = json!([0, 600])).to_string(),
                422,
                "invalid",
                Some("alarms_after_s"),
            ),
            (
                SWEEPS,
                sweep(&|w| {
                    w["alarms_after_s"] = json!([0, 3601]);
                    w["scenario"]["damage"] = json!({"breach": "two-compartments-amidships"});
                })
                .to_string(),
                422,
                "invalid",
                Some("alarms_after_s[1]"),
            ),
        ],
    )
    .await;
    app.stop().await;
}

/// Unknown ids, routes and methods; too large a body.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unknown_ids_routes_and_methods_and_a_body_too_large_get_their_own_codes() {
    let app = no_workers().await;
    for path in [
        "/api/v1/jobs/nope",
        "/api/v1/scenarios/nope",
        "/api/v1/scenarios/nope/result",
        "/api/v1/sweeps/nope",
        "/api/v1/ships/ship:nope",
        "/api/v1/ships/builtin:nope",
    ] {
        let (st, b) = app.get(path).await;
        assert_eq!(
            (st, b["error"].as_str()),
            (404, Some("not_found")),
            "{path}"
        );
    }
    let (st, b) = app.delete("/api/v1/jobs/nope").await;
    assert_eq!((st, b["error"].as_str()), (404, Some("not_found")));
    let (st, b) = app.get("/api/v1/no-such-thing").await;
    assert_eq!((st, b["error"].as_str()), (404, Some("no_route")));
    let r = app.client.put(app.url(SCENARIOS)).send().await.unwrap();
    assert_eq!(r.status().as_u16(), 405);
    let b: Value = r.json().await.unwrap();
    assert_eq!(b["error"], "method_not_allowed");
    let (st, b) = app.post_oversized(SCENARIOS, 5 * 1024 * 1024).await;
    assert_eq!((st, b["error"].as_str()), (413, Some("too_large")), "{b}");
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM jobs").await, 0);
    app.stop().await;
}

/// Query strings: a bad value, a misspelt or a repeated parameter is named (before the id
/// is looked up); a path that is not UTF-8 is malformed, with the reason.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_misspelt_or_repeated_query_parameter_is_named_and_a_non_utf8_path_is_malformed() {
    let app = no_workers().await;
    for (path, field) in [
        (
            "/api/v1/scenarios/nope/trajectories?replication=abc",
            "replication",
        ),
        (
            "/api/v1/scenarios/nope/trajectories?replication=-1",
            "replication",
        ),
        (
            "/api/v1/scenarios/nope/trajectories?replicaton=1",
            "replicaton",
        ),
        (
            "/api/v1/scenarios/nope/trajectories?replication=1&replication=2",
            "replication",
        ),
    ] {
        let (st, b) = app.get(path).await;
        assert_eq!(
            (st, b["error"].as_str()),
            (422, Some("invalid")),
            "{path}: {b}"
        );
        assert_eq!(b["field"].as_str(), Some(field), "{path}: {b}");
    }
    let (st, b) = app
        .post_as(
            "/api/v1/motion-records?name=a&name=b",
            "text/csv",
            "t,roll_deg,pitch_deg,heave\n0,1,0,0\n1,1,0,0\n".into(),
        )
        .await;
    assert_eq!(st, 422, "{b}");
    assert_eq!(b["field"].as_str(), Some("name"), "{b}");
    let (st, b) = app.get("/api/v1/jobs/%FF").await;
    assert_eq!((st, b["error"].as_str()), (400, Some("malformed")), "{b}");
    assert_ne!(b["message"].as_str(), Some("Bad Request"), "{b}");
    app.stop().await;
}
