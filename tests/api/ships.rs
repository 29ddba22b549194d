//! Ships: upload, list and run on one; the checks of `ship validate` and the budgets
//! applied before anything is built.

use crate::support::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn upload_a_ship_list_it_and_run_on_it() {
    let app = spawn_app().await;
    let ship = room_scenario()["ship"].clone();
    let (s, b) = app.post("/api/v1/ships", &ship).await;
    assert_eq!(s, 201, "{b}");
    let id = b["id"].as_str().unwrap().to_string();
    assert!(id.starts_with("ship:"));
    let (_, list) = app.get("/api/v1/ships").await;
    assert!(
        list["ships"]
            .as_array()
            .unwrap()
            .iter()
            .any(|s| s["id"] == id.as_str())
    );
    let (s, got) = app.get(&format!("/api/v1/ships/{id}")).await;
    assert_eq!(s, 200);
    assert_eq!(got["ship"]["name"], ship["name"]);
    assert_eq!(got["ship"]["decks"][0]["exits"][0]["id"], "door");
    assert_eq!(got["decks"][0]["bbox"]["max"], json!([8.0, 5.0]));
    let mut sc = tiny(1);
    sc["ship"] = json!(id);
    let job = app.submit(&sc).await;
    assert_eq!(app.wait_final(&job).await["status"], "done");
    app.stop().await;
}

/// A ship of one square deck `side` m across with a door.
fn square_ship(side: f64) -> Value {
    let h = side / 2.0;
    json!({"name": "square", "decks": [{"id": "d0", "z": 0,
        "walkable": [{"outer": [[-h, -h], [h, -h], [h, h], [-h, h]]}],
        "exits": [{"id": "door", "segment": [[h, 0], [h, 1]]}]}]})
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn requests_over_a_budget_are_refused_naming_the_field_before_anything_is_built() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    // 20 km × 20 km: 4·10⁸ wall cells, refused from the counts alone (it used to ask for
    // 9.6 GB), for a scenario and for an upload alike; nothing is stored.
    let mut sc = tiny(1);
    sc["ship"] = square_ship(20_000.0);
    let start = Instant::now();
    let (s, b) = app.post("/api/v1/scenarios", &sc).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("ship.decks")), "{b}");
    assert!(b["message"].as_str().unwrap().contains("budget"), "{b}");
    let (s, b) = app.post("/api/v1/ships", &square_ship(20_000.0)).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("decks")), "{b}");
    let ships = app.get("/api/v1/ships").await.1;
    assert!(!ships.to_string().contains("uploaded"), "{ships}");
    // A quadtree of 0.1 m cells everywhere on the built-in ship.
    let fine = json!({"population": {"count": 10},
        "sim": {"grid": {"min_cell": 0.1, "max_cell": 0.1}}});
    let (s, b) = app.post("/api/v1/scenarios", &fine).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("sim.grid")), "{b}");
    // One polygon of 100,000 vertices.
    let n = 100_000;
    let ring: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / f64::from(n);
            [50.0 * a.cos(), 50.0 * a.sin()]
        })
        .collect();
    let mut ship = square_ship(10.0);
    ship["decks"][0]["walkable"][0]["outer"] = json!(ring);
    let (s, b) = app.post("/api/v1/ships", &ship).await;
    assert_eq!(
        (s, b["field"].as_str()),
        (422, Some("decks[0].walkable[0].outer")),
        "{b}"
    );
    // Too much work: 20,000 people … are more than 4 per m² here; 1,000 replications of
    // a four-hour evacuation of the room's 100 at dt 0.001 s are too many agent-steps.
    let mut sc = room_scenario();
    sc["replications"] = json!(1000);
    sc["time_limit_s"] = json!(14_400);
    sc["sim"] = json!({"dt": 0.001, "route_interval_s": 0.2});
    let (s, b) = app.post("/api/v1/scenarios", &sc).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("replications")), "{b}");
    // Replay frames of 100 people every 0.1 s for four hours are over 128 MiB? No:
    // 100 × 144,000 × 32 B = 460 MB is.
    let mut sc = room_scenario();
    sc["time_limit_s"] = json!(14_400);
    sc["trajectories"] = json!({"replication": 0, "dt_s": 0.1});
    let (s, b) = app.post("/api/v1/scenarios", &sc).await;
    assert_eq!(
        (s, b["field"].as_str()),
        (422, Some("trajectories.dt_s")),
        "{b}"
    );
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "refusals are cheap"
    );
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM jobs").await, 0);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_api_runs_the_checks_of_ship_validate() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    // No exit anywhere.
    let mut sc = tiny(1);
    sc["ship"]["decks"][0]["exits"] = json!([]);
    let (s, b) = app.post("/api/v1/scenarios", &sc).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("ship.decks")), "{b}");
    assert!(
        b["message"]
            .as_str()
            .unwrap()
            .contains("no deck has an exit"),
        "{b}"
    );
    let (s, b) = app.post("/api/v1/ships", &sc["ship"]).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("decks")), "{b}");
    // A stair whose `from` is the upper deck.
    let two = json!({"name": "two decks", "decks": [
        {"id": "lo", "z": 0, "walkable": [{"outer": [[0, 0], [10, 0], [10, 5], [0, 5]]}],
         "exits": [{"id": "door", "segment": [[10, 2], [10, 3]]}]},
        {"id": "hi", "z": 3, "walkable": [{"outer": [[0, 0], [10, 0], [10, 5], [0, 5]]}]}],
        "stairs": [{"id": "s", "from": {"deck": "hi", "segment": [[0, 1], [0, 2]]},
                    "to": {"deck": "lo", "segment": [[0, 3], [0, 4]]},
                    "width": 1, "run": 4, "rise": 3}]});
    let (s, b) = app.post("/api/v1/ships", &two).await;
    assert_eq!(
        (s, b["field"].as_str()),
        (422, Some("stairs[0].to.deck")),
        "{b}"
    );
    // 2,000 people in the 40 m² room.
    let mut sc = room_scenario();
    sc["population"]["groups"][0]["count"] = json!(2000);
    let (s, b) = app.post("/api/v1/scenarios", &sc).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("population")), "{b}");
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM jobs").await, 0);
    app.stop().await;
}

fn dxf_fixture(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/tests/data/dxf/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dxf_drawing_uploads_as_a_ship_and_a_broken_one_names_its_entities() {
    let app = spawn_app().await;
    let (s, b) = app
        .post_as("/api/v1/ships", "image/vnd.dxf", dxf_fixture("mm-deck.dxf"))
        .await;
    assert_eq!(s, 201, "{b}");
    let (_, got) = app
        .get(&format!("/api/v1/ships/{}", b["id"].as_str().unwrap()))
        .await;
    assert_eq!(got["decks"][0]["exits"], 1, "{got}");
    assert_eq!(got["decks"][0]["bbox"]["max"], json!([30.0, 12.0]));
    let (s, b) = app
        .post_as(
            "/api/v1/ships",
            "application/dxf",
            dxf_fixture("broken.dxf"),
        )
        .await;
    assert_eq!(s, 422, "{b}");
    let text = b["problems"].to_string();
    for handle in ["2F", "31", "32", "33"] {
        assert!(
            text.contains(&format!("handle {handle} ")),
            "{handle}: {text}"
        );
    }
    let (s, b) = app
        .post_as("/api/v1/ships", "image/vnd.dxf", "  0\nSECTION\n".into())
        .await;
    assert_eq!(s, 422, "{b}");
    assert!(b["message"].as_str().unwrap().contains("truncated"), "{b}");
    app.stop().await;
}
