//! The history: scenarios and sweeps, newest first, a page at a time, filtered.

use crate::support::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn history_lists_scenarios_and_sweeps_newest_first_a_page_at_a_time() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let (s, b) = app.post("/api/v1/ships", &room_scenario()["ship"]).await;
    assert_eq!(s, 201, "{b}");
    let ship = b["id"].as_str().unwrap().to_string();
    // Distinct creation times make the expected order plain (ties are ordered by id).
    let tick = || tokio::time::sleep(Duration::from_millis(3));
    let mut a = tiny(1);
    a["name"] = json!("inline room");
    let a = app.submit(&a).await;
    tick().await;
    let mut b = tiny(1);
    b["name"] = json!("stored room");
    b["ship"] = json!(ship);
    b["sea"] = json!({"hs_m": 2.5, "tp_s": 8.0});
    b["speed_kn"] = json!(12.0);
    b["heading_deg"] = json!(45.0);
    let b = app.submit(&b).await;
    tick().await;
    let mut c = tiny(1);
    c["name"] = json!("measured");
    c["ship"] = json!(ship);
    c["sea"] = json!({"record": {"csv": small_motion_csv(), "name": "mru-watch-2"}});
    let c = app.submit(&c).await;
    tick().await;
    let mut base = tiny(2);
    base["ship"] = json!(ship);
    base["speed_kn"] = json!(10);
    let (s, sw) = app
        .post(
            "/api/v1/sweeps",
            &json!({"name": "sweep room", "scenario": base, "sea_points": [3, 5],
                    "speeds_kn": [5, 10], "headings_deg": [0, 90]}),
        )
        .await;
    assert_eq!(s, 202, "{sw}");
    let sweep = sw["id"].as_str().unwrap().to_string();
    // Three scenarios; each sea state's job twice (plan, then join) and its four
    // options' parts (two runs each: one part apiece).
    assert_eq!(app.drain().await, 3 + 2 * 2 + 2 * 4);
    tick().await;
    let d = app.submit(&tiny(1)).await;
    assert_eq!(app.delete(&format!("/api/v1/jobs/{d}")).await.0, 200);

    let (s, page) = app.get("/api/v1/scenarios").await;
    assert_eq!(s, 200, "{page}");
    let items = page["items"].as_array().unwrap();
    let ids: Vec<&str> = items.iter().map(|i| i["id"].as_str().unwrap()).collect();
    assert_eq!(ids, [&*d, &*sweep, &*c, &*b, &*a], "newest first: {page}");
    assert_eq!(page["next"], Value::Null);
    assert_eq!(page["links"]["next"], Value::Null);
    let kinds: Vec<&str> = items.iter().map(|i| i["kind"].as_str().unwrap()).collect();
    assert_eq!(
        kinds,
        ["scenario", "sweep", "scenario", "scenario", "scenario"]
    );
    let (id, sw, ic, ib, ia) = (&items[0], &items[1], &items[2], &items[3], &items[4]);
    assert_eq!(id["status"], "cancelled");
    assert_eq!(id["p95_s"], Value::Null);
    // An inline ship has no reference, only its name.
    assert_eq!(ia["ship"], Value::Null);
    assert_eq!(ia["ship_name"], room_scenario()["ship"]["name"]);
    assert_eq!(ia["name"], "inline room");
    assert_eq!(ia["status"], "done");
    let (_, ra) = app.get(&format!("/api/v1/scenarios/{a}/result")).await;
    assert_eq!(ia["p95_s"], ra["summary"]["evacuation_time_s"]["p95"]);
    assert!(ia["finished_ms"].as_i64().unwrap() >= ia["created_ms"].as_i64().unwrap());
    assert_eq!(ia["links"]["page"], format!("/?scenario={a}"));
    assert_eq!(ib["ship"], ship.as_str());
    assert_eq!(ib["sea"], json!({"hs_m": 2.5, "tp_s": 8.0}));
    assert_eq!(ib["speed_kn"], 12.0);
    assert_eq!(ib["heading_deg"], 45.0);
    // A measured-motion sea shows its record's name, never the CSV.
    assert_eq!(ic["sea"], json!({"record": "mru-watch-2"}));
    assert_eq!(ic["status"], "done", "{ic}");
    assert!(!ic.to_string().contains("roll_deg"));
    // A sweep: its grid, its jobs together, and its best option's p95.
    assert_eq!(sw["name"], "sweep room");
    assert_eq!(sw["status"], "done");
    assert_eq!(sw["sea_points"], json!([3, 5]));
    assert_eq!(sw["speeds_kn"], json!([5.0, 10.0]));
    assert_eq!(sw["headings_deg"], json!([0.0, 90.0]));
    assert_eq!(
        (sw["jobs"].as_i64(), sw["jobs_final"].as_i64()),
        (Some(2), Some(2))
    );
    assert_eq!(sw["links"]["page"], format!("/?sweep={sweep}"));
    let (_, view) = app.get(&format!("/api/v1/sweeps/{sweep}")).await;
    let best = view["advice"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["best_p95_s"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(sw["p95_s"].as_f64(), Some(best));

    // Pages of two, following `links.next`, give the same list in the same order.
    let mut seen = Vec::new();
    let mut url = "/api/v1/scenarios?limit=2".to_string();
    for _ in 0..5 {
        let (s, p) = app.get(&url).await;
        assert_eq!(s, 200, "{p}");
        let n = p["items"].as_array().unwrap();
        assert!(n.len() <= 2);
        seen.extend(n.iter().map(|i| i["id"].as_str().unwrap().to_string()));
        match p["links"]["next"].as_str() {
            Some(next) => {
                assert!(next.contains(p["next"].as_str().unwrap()));
                url = next.to_string();
            }
            None => break,
        }
    }
    assert_eq!(seen, ids);
    // A new run does not shift a page already being read.
    let (_, p1) = app.get("/api/v1/scenarios?limit=2").await;
    let _later = app.submit(&tiny(1)).await;
    let (_, p2) = app.get(p1["links"]["next"].as_str().unwrap()).await;
    assert_eq!(p2["items"][0]["id"], ids[2]);

    // Filters: by ship reference, by status, both.
    let (s, p) = app.get(&format!("/api/v1/scenarios?ship={ship}")).await;
    assert_eq!(s, 200, "{p}");
    let got: Vec<&str> = p["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["id"].as_str().unwrap())
        .collect();
    assert_eq!(got, [&*sweep, &*c, &*b]);
    let (_, p) = app.get("/api/v1/scenarios?status=cancelled").await;
    assert_eq!(p["items"].as_array().unwrap().len(), 1);
    assert_eq!(p["items"][0]["id"], d.as_str());
    let (_, p) = app
        .get(&format!(
            "/api/v1/scenarios?status=done&ship={ship}&limit=1"
        ))
        .await;
    assert_eq!(p["items"][0]["id"], sweep.as_str());
    let next = p["links"]["next"].as_str().unwrap();
    assert!(
        next.contains("status=done") && next.contains("ship=ship:"),
        "{next}"
    );
    let (_, p) = app.get(next).await;
    assert_eq!(p["items"][0]["id"], c.as_str());
    let (_, p) = app.get("/api/v1/scenarios?status=queued").await;
    assert_eq!(
        p["items"].as_array().unwrap().len(),
        1,
        "the later run: {p}"
    );

    // Refusals name the parameter.
    for (query, field) in [
        ("limit=0", "limit"),
        ("limit=201", "limit"),
        ("limit=ten", "limit"),
        ("before=yesterday", "before"),
        ("before=12.", "before"),
        ("before=-1.abc", "before"),
        ("status=finished", "status"),
        ("ship=", "ship"),
        ("colour=red", "colour"),
        ("limit=2&limit=3", "limit"),
    ] {
        let (s, e) = app.get(&format!("/api/v1/scenarios?{query}")).await;
        assert_eq!(s, 422, "{query}: {e}");
        assert_eq!(e["field"], field, "{query}: {e}");
        assert_eq!(e["error"], "invalid");
        assert!(e["message"].as_str().unwrap().starts_with(field), "{e}");
    }
    let (s, p) = app.get("/api/v1/scenarios?limit=200").await;
    assert_eq!(s, 200, "{p}");
    app.stop().await;
}
