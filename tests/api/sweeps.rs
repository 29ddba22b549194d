//! Sweeps through the API: every point run and advised; queue limits and replay by key.

use crate::support::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweep_runs_every_point_and_advises() {
    let app = spawn_app().await;
    let mut base = tiny(2);
    base["speed_kn"] = json!(10);
    let req = json!({
        "name": "tiny sweep", "scenario": base,
        "sea_points": [3, 5], "speeds_kn": [5, 10], "headings_deg": [0, 90],
    });
    let (s, b) = app.post("/api/v1/sweeps", &req).await;
    assert_eq!(s, 202, "{b}");
    assert_eq!(b["points"], 8);
    let id = b["id"].as_str().unwrap().to_string();
    for j in b["jobs"].as_array().unwrap() {
        assert_eq!(app.wait_final(j.as_str().unwrap()).await["status"], "done");
    }
    let (s, v) = app.get(&format!("/api/v1/sweeps/{id}")).await;
    assert_eq!(s, 200);
    assert_eq!(v["status"], "done");
    assert_eq!(v["points_done"], 8);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points[0]["sea_points"], 3);
    assert_eq!(points[7]["sea_points"], 5);
    assert_eq!(points[1]["heading_deg"], 90.0);
    assert!(points.iter().all(|p| p["p95_s"].as_f64().unwrap() > 0.0));
    let advice = v["advice"].as_array().unwrap();
    assert_eq!(advice.len(), 2);
    for a in advice {
        let best = a["best_p95_s"].as_f64().unwrap();
        let here: Vec<f64> = points
            .iter()
            .filter(|p| p["sea_points"] == a["sea_points"])
            .map(|p| p["p95_s"].as_f64().unwrap())
            .collect();
        assert_eq!(best, here.iter().copied().fold(f64::INFINITY, f64::min));
        assert!(a["margin_s"].as_f64().unwrap() >= 0.0);
        assert!(a["gain_over_current_s"].as_f64().unwrap() >= 0.0);
        assert_eq!(a["complete"], true);
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn queue_limits_say_when_waiting_helps_and_sweeps_replay_by_key() {
    let app = spawn_with(Opts {
        workers: 0,
        max_queue: 3,
        ..Opts::default()
    })
    .await;
    // Four sea states (a job each) can never fit a queue of three: 422, not a 429 to
    // retry for ever.
    // Two sea states: two jobs.
    let sw = |speeds: Value| json!({"scenario": tiny(1), "sea_points": [3, 4], "speeds_kn": speeds, "headings_deg": [0]});
    let four = json!({"scenario": tiny(1), "sea_points": [3, 4, 5, 6], "speeds_kn": [0], "headings_deg": [0]});
    let (s, b) = app.post("/api/v1/sweeps", &four).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("sea_points")), "{b}");
    // Idempotent sweeps: the same key and body replay the first sweep.
    let post = |key: &'static str, body: Value| {
        app.client
            .post(app.url("/api/v1/sweeps"))
            .header("idempotency-key", key)
            .json(&body)
            .send()
    };
    let a: Value = post("sweep-1", sw(json!([0, 5])))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let r = post("sweep-1", sw(json!([0, 5]))).await.unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let b: Value = r.json().await.unwrap();
    assert_eq!(
        (a["id"].clone(), b["replayed"].clone()),
        (b["id"].clone(), json!(true))
    );
    assert_eq!(a["jobs"], b["jobs"]);
    let r = post("sweep-1", sw(json!([0, 10]))).await.unwrap();
    assert_eq!(r.status().as_u16(), 409);
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM jobs").await, 2);
    // Full now (2 + 2 > 3): waiting helps, and the answer says how long to wait.
    let r = post("sweep-2", sw(json!([0, 5]))).await.unwrap();
    assert_eq!(r.status().as_u16(), 429);
    assert!(r.headers().get("retry-after").is_some());
    app.stop().await;
}
