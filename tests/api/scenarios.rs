//! A scenario through the API: submitted, followed (polling and events), its result and the
//! parts served apart; concurrent and repeated submissions; the queue's limit.

use crate::support::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn submit_poll_and_read_the_result() {
    let app = spawn_app().await;
    let (s, b) = app.post("/api/v1/scenarios", &tiny(3)).await;
    assert_eq!(s, 202);
    let id = b["id"].as_str().unwrap().to_string();
    assert_eq!(
        b["links"]["result"],
        format!("/api/v1/scenarios/{id}/result")
    );
    let job = app.wait_final(&id).await;
    assert_eq!(job["status"], "done", "{job}");
    assert_eq!(job["progress"], 1.0);
    assert_eq!(job["attempts"], 1);
    assert!(job["finished_ms"].as_i64().unwrap() >= job["started_ms"].as_i64().unwrap());
    // Who ran it: one attempt, by this process's worker, done.
    let log = job["attempt_log"].as_array().expect("attempt_log");
    assert_eq!(log.len(), 1, "{job}");
    assert_eq!(log[0]["attempt"], 1);
    assert_eq!(log[0]["outcome"], "done");
    assert!(!log[0]["worker"].as_str().unwrap().is_empty(), "{job}");

    let (s, r) = app.get(&format!("/api/v1/scenarios/{id}/result")).await;
    assert_eq!(s, 200);
    assert_eq!(r["summary"]["replications"], 3);
    assert_eq!(r["summary"]["agents"], 10);
    assert_eq!(r["summary"]["runs"].as_array().unwrap().len(), 3);
    assert!(r["summary"]["evacuation_time_s"]["p95"].as_f64().unwrap() > 0.0);
    assert!(r.get("bottlenecks").is_none() && r.get("trajectories").is_none());

    let (s, sc) = app.get(&format!("/api/v1/scenarios/{id}")).await;
    assert_eq!(s, 200);
    assert_eq!(sc["scenario"]["replications"], 3);
    assert_eq!(sc["job"]["status"], "done");

    // Served on their own: the density maps per deck and the ranked list.
    let (s, b) = app
        .get(&format!("/api/v1/scenarios/{id}/bottlenecks"))
        .await;
    assert_eq!(s, 200);
    assert!(!b["maps"].as_array().unwrap().is_empty());
    assert!(b["ranked"].is_array());
    let (s, e) = app
        .get(&format!("/api/v1/scenarios/{id}/trajectories"))
        .await;
    assert_eq!(s, 404);
    assert!(
        e["message"]
            .as_str()
            .unwrap()
            .contains("did not ask for trajectories")
    );

    // The event stream of a finished job is its final state, then it closes.
    let text = app
        .client
        .get(app.url(&format!("/api/v1/jobs/{id}/events")))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(text.contains("event: end"), "{text}");
    assert!(text.contains("\"status\":\"done\""), "{text}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn events_stream_progress_until_the_job_ends() {
    // The job is held in "running" until the stream has shown it, so that a busy machine
    // cannot take it from queued to done between two of the stream's polls.
    let release = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let gate = release.clone();
    let real = worker::evaluate_runner();
    let runner: Runner = Arc::new(move |sc, ship, progress, cancel| {
        while !gate.load(Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(5));
        }
        real(sc, ship, progress, cancel)
    });
    let app = spawn_with(Opts {
        workers: 0,
        runner,
        ..Opts::default()
    })
    .await;
    let id = app.submit(&tiny(4)).await;
    let mut resp = app
        .client
        .get(app.url(&format!("/api/v1/jobs/{id}/events")))
        .send()
        .await
        .unwrap();
    assert_eq!(
        resp.headers()["content-type"].to_str().unwrap(),
        "text/event-stream"
    );
    let first = String::from_utf8(resp.chunk().await.unwrap().unwrap().to_vec()).unwrap();
    assert!(first.contains("\"status\":\"queued\""), "{first}");
    let state = app.state.clone();
    let worker = tokio::spawn(async move { worker::run_one(&state).await.unwrap() });
    let mut rest = String::new();
    while !rest.contains("\"status\":\"running\"") {
        let c = resp
            .chunk()
            .await
            .unwrap()
            .expect("the stream ended before running");
        rest.push_str(std::str::from_utf8(&c).unwrap());
    }
    release.store(true, Ordering::SeqCst);
    while let Some(c) = resp.chunk().await.unwrap() {
        rest.push_str(std::str::from_utf8(&c).unwrap());
    }
    assert!(matches!(worker.await.unwrap(), Ran::Job(..)));
    assert!(
        rest.trim_end()
            .ends_with("\"status\":\"done\",\"progress\":1.0}"),
        "{rest}"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bottlenecks_and_trajectories_are_served_apart_from_the_result() {
    // A stand-in for the lead's analysis keys.
    let runner: Runner = Arc::new(|sc, _ship, _progress, _cancel| {
        Ok(json!({
            "summary": {"replications": sc.replications},
            "kde": {"x": [1.0], "density": [0.5]},
            "bottlenecks": {"decks": [{"deck": "d0", "grid": [[0.0]]}], "ranked": []},
            "trajectories": {"replication": 1, "dt_s": 1.0, "frames": [[0.0, 1.0]]},
        }))
    });
    let app = spawn_with(Opts {
        workers: 1,
        runner,
        ..Opts::default()
    })
    .await;
    let mut sc = tiny(2);
    sc["trajectories"] = json!({"replication": 1});
    let id = app.submit(&sc).await;
    assert_eq!(app.wait_final(&id).await["status"], "done");
    let (_, r) = app.get(&format!("/api/v1/scenarios/{id}/result")).await;
    assert_eq!(r["kde"]["density"][0], 0.5);
    assert!(
        r.get("bottlenecks").is_none() && r.get("trajectories").is_none(),
        "{r}"
    );
    let (s, b) = app
        .get(&format!("/api/v1/scenarios/{id}/bottlenecks"))
        .await;
    assert_eq!((s, b["decks"][0]["deck"].as_str()), (200, Some("d0")));
    let (s, t) = app
        .get(&format!(
            "/api/v1/scenarios/{id}/trajectories?replication=1"
        ))
        .await;
    assert_eq!((s, t["frames"][0][1].as_f64()), (200, Some(1.0)));
    let (s, e) = app
        .get(&format!(
            "/api/v1/scenarios/{id}/trajectories?replication=0"
        ))
        .await;
    assert_eq!(s, 404);
    assert!(
        e["message"]
            .as_str()
            .unwrap()
            .contains("replication 1 only"),
        "{e}"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn fifty_concurrent_submissions_all_complete_exactly_once() {
    let app = spawn_app().await;
    let mut tasks = Vec::new();
    for k in 0..50 {
        let (client, url) = (app.client.clone(), app.url("/api/v1/scenarios"));
        let mut sc = tiny(1);
        sc["seed"] = json!(k);
        tasks.push(tokio::spawn(async move {
            let r = client.post(url).json(&sc).send().await.unwrap();
            assert_eq!(r.status().as_u16(), 202);
            let b: Value = r.json().await.unwrap();
            b["id"].as_str().unwrap().to_string()
        }));
    }
    let mut ids = Vec::new();
    for t in tasks {
        ids.push(t.await.unwrap());
    }
    let mut unique = ids.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), 50);
    for id in &ids {
        let job = app.wait_final(id).await;
        assert_eq!(job["status"], "done", "{job}");
        assert_eq!(job["attempts"], 1, "{job}");
    }
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM results").await, 50);
    assert_eq!(
        count(&app.db, "SELECT COUNT(*) FROM jobs WHERE status = 'done'").await,
        50
    );
    let metrics = app
        .client
        .get(app.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(
        metrics.contains("shipevac_jobs{state=\"done\"} 50"),
        "{metrics}"
    );
    assert!(metrics.contains("shipevac_queue_length 0"), "{metrics}");
    assert!(
        metrics.contains("shipevac_job_run_seconds_count 50"),
        "{metrics}"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idempotency_key_returns_the_same_job() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let send = |sc: Value, key: &'static str| {
        let c = app.client.clone();
        let url = app.url("/api/v1/scenarios");
        async move {
            let r = c
                .post(url)
                .header("Idempotency-Key", key)
                .json(&sc)
                .send()
                .await
                .unwrap();
            (r.status().as_u16(), r.json::<Value>().await.unwrap())
        }
    };
    let (s1, b1) = send(tiny(2), "link-drop-1").await;
    let (s2, b2) = send(tiny(2), "link-drop-1").await;
    assert_eq!((s1, s2), (202, 202));
    assert_eq!(b1["id"], b2["id"]);
    assert_eq!(
        (b1["replayed"].as_bool(), b2["replayed"].as_bool()),
        (Some(false), Some(true))
    );
    let (s3, b3) = send(tiny(3), "link-drop-1").await;
    assert_eq!(
        (s3, b3["error"].as_str()),
        (409, Some("idempotency_key_reused"))
    );
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM jobs").await, 1);
    assert_eq!(app.drain().await, 1);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_answers_429() {
    let app = spawn_with(Opts {
        workers: 0,
        max_queue: 2,
        ..Opts::default()
    })
    .await;
    app.submit(&tiny(1)).await;
    app.submit(&tiny(1)).await;
    let (s, b) = app.post("/api/v1/scenarios", &tiny(1)).await;
    assert_eq!((s, b["error"].as_str()), (429, Some("queue_full")), "{b}");
    let sw = json!({"scenario": tiny(1), "sea_points": [3], "speeds_kn": [0], "headings_deg": [0]});
    let (s, _) = app.post("/api/v1/sweeps", &sw).await;
    assert_eq!(s, 429);
    assert_eq!(app.drain().await, 2);
    app.submit(&tiny(1)).await;
    app.stop().await;
}
