//! A job's end other than success: cancelled queued or running (and stopped within a
//! second), a panicking simulation, and rows stored in older shapes still running.

use crate::support::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_a_queued_job_and_a_running_one() {
    // A runner that runs until cancelled.
    let runner: Runner = Arc::new(|_sc, _ship, progress, cancel| {
        while !cancel.load(Ordering::Relaxed) {
            progress(0.5);
            std::thread::sleep(Duration::from_millis(5));
        }
        Err(EvalError::Cancelled)
    });
    let app = spawn_with(Opts {
        workers: 0,
        runner,
        ..Opts::default()
    })
    .await;
    // Queued.
    let id = app.submit(&tiny(1)).await;
    let (s, b) = app.delete(&format!("/api/v1/jobs/{id}")).await;
    assert_eq!((s, b["status"].as_str()), (200, Some("cancelled")), "{b}");
    let (s, b) = app.delete(&format!("/api/v1/jobs/{id}")).await;
    assert_eq!((s, b["error"].as_str()), (409, Some("already_finished")));
    assert_eq!(app.drain().await, 0, "a cancelled job is never run");
    let (s, b) = app.get(&format!("/api/v1/scenarios/{id}/result")).await;
    assert_eq!((s, b["error"].as_str()), (409, Some("no_result")), "{b}");

    // Running: a worker task runs it; cancel it while it runs.
    let id = app.submit(&tiny(1)).await;
    let st = app.state.clone();
    let worker = tokio::spawn(async move { worker::run_one(&st).await.unwrap() });
    let start = Instant::now();
    while app.get(&format!("/api/v1/jobs/{id}")).await.1["status"] != "running" {
        assert!(start.elapsed() < Duration::from_secs(20));
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let (s, b) = app.delete(&format!("/api/v1/jobs/{id}")).await;
    assert_eq!((s, b["status"].as_str()), (200, Some("cancelled")), "{b}");
    let ran = worker.await.unwrap();
    assert_eq!(
        ran,
        Ran::Job(id.clone(), shipevac::service::store::JobStatus::Cancelled)
    );
    assert_eq!(app.wait_final(&id).await["status"], "cancelled");
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM results").await, 0);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn delete_stops_a_running_replication_within_a_second() {
    let app = spawn_with(Opts {
        workers: 1,
        ..Opts::default()
    })
    .await;
    // 1,000 people on the built-in ship who start at night (420–700 s after the alarm),
    // 20 runs: ≈ 20 s of work on two idle cores (one run is ≈ 1.3 s at dt 0.02 s).
    let sc = json!({"name": "long", "population": {"count": 1000, "response": "night"}, "replications": 20});
    let id = app.submit(&sc).await;
    let deadline = Instant::now() + Duration::from_secs(60);
    while app.get(&format!("/api/v1/jobs/{id}")).await.1["status"] != "running" {
        assert!(Instant::now() < deadline, "never started");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // Let the world be built and the replication start (the route graph takes a moment).
    tokio::time::sleep(Duration::from_secs(2)).await;
    assert_eq!(
        app.get(&format!("/api/v1/jobs/{id}")).await.1["status"],
        "running"
    );
    let (s, b) = app.delete(&format!("/api/v1/jobs/{id}")).await;
    assert_eq!((s, b["status"].as_str()), (200, Some("cancelled")), "{b}");
    let asked = Instant::now();
    // The simulation thread lets go of the job once it has stopped.
    while !app.state.running.lock().unwrap().is_empty() {
        assert!(
            asked.elapsed() < Duration::from_millis(1500),
            "the replication ran on after DELETE"
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    eprintln!("stopped {:?} after DELETE", asked.elapsed());
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM results").await, 0);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_panicking_simulation_fails_its_job_and_the_worker_lives_on() {
    let real = worker::evaluate_runner();
    let runner: Runner = Arc::new(move |sc, ship, progress, cancel| {
        if sc.name == "boom" {
            panic!("boom");
        }
        real(sc, ship, progress, cancel)
    });
    let app = spawn_with(Opts {
        workers: 1,
        runner,
        ..Opts::default()
    })
    .await;
    let mut boom = tiny(1);
    boom["name"] = json!("boom");
    let a = app.submit(&boom).await;
    let b = app.submit(&tiny(1)).await;
    let ja = app.wait_final(&a).await;
    assert_eq!(ja["status"], "failed");
    assert_eq!(ja["error"], "simulation panicked: boom");
    assert_eq!(app.wait_final(&b).await["status"], "done");
    let (s, e) = app.get(&format!("/api/v1/scenarios/{a}/result")).await;
    assert_eq!(s, 409);
    assert!(e["message"].as_str().unwrap().contains("panicked"));
    app.stop().await;
}

/// Rows stored before job bodies were tagged (a plain scenario, `{"sweep_question": …}`,
/// `{"sweep_part": …}`) still run after an upgrade, and are served as they were; new
/// submissions are stored tagged.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn jobs_stored_in_the_old_shapes_still_run() {
    use shipevac::service::job_body::JobBody;
    use shipevac::service::store::NewScenario;
    use shipevac::service::sweeps::SweepRequest;

    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let store = app.state.store.clone();
    let sc = tiny(2);
    let (job, _) = store
        .submit(
            NewScenario {
                id: "old-scenario",
                name: "tiny",
                body: &sc.to_string(),
                idempotency_key: None,
            },
            100,
        )
        .await
        .unwrap();
    assert_eq!(job.status.as_str(), "queued");
    let req = json!({
        "name": "old sweep", "scenario": tiny(2),
        "sea_points": [3], "speeds_kn": [0, 5], "headings_deg": [90],
    });
    let parsed: SweepRequest = serde_json::from_value(req.clone()).unwrap();
    let question = &parsed.questions()[0];
    let old_question = json!({ "sweep_question": question }).to_string();
    let points = [(
        "old-q".to_string(),
        question.scenario.name.clone(),
        old_question,
    )];
    store
        .submit_sweep("old-sweep", &req.to_string(), &points, 100, None)
        .await
        .unwrap();

    // Oldest first: the scenario, then the question's first join, which queues parts.
    let ran = worker::run_one(&app.state).await.unwrap();
    assert_eq!(
        ran,
        Ran::Job("old-scenario".into(), service::store::JobStatus::Done)
    );
    let ran = worker::run_one(&app.state).await.unwrap();
    assert_eq!(
        ran,
        Ran::Job("old-q".into(), service::store::JobStatus::Running)
    );
    // Store the parts as the old service did.
    let opts = sqlx::sqlite::SqliteConnectOptions::new().filename(&app.db);
    let pool = sqlx::SqlitePool::connect_with(opts).await.unwrap();
    let parts: Vec<(String, String)> =
        sqlx::query_as("SELECT id, body FROM scenarios WHERE id LIKE 'old-q.%'")
            .fetch_all(&pool)
            .await
            .unwrap();
    assert_eq!(parts.len(), 2, "one part per option");
    for (id, body) in &parts {
        let Ok(JobBody::SweepPart(p)) = JobBody::parse(body) else {
            panic!("{body}")
        };
        sqlx::query("UPDATE scenarios SET body = ? WHERE id = ?")
            .bind(json!({ "sweep_part": p }).to_string())
            .bind(id)
            .execute(&pool)
            .await
            .unwrap();
    }
    assert_eq!(app.drain().await, 3, "two parts and the last join");

    let (s, v) = app.get("/api/v1/jobs/old-scenario").await;
    assert_eq!((s, v["status"].as_str()), (200, Some("done")), "{v}");
    let (_, stored) = app.get("/api/v1/scenarios/old-scenario").await;
    assert_eq!(stored["scenario"]["name"], "tiny");
    assert!(stored["scenario"].get("job").is_none(), "{stored}");
    let (_, q) = app.get("/api/v1/scenarios/old-q").await;
    assert_eq!(q["scenario"]["sweep_question"]["sea_points"], 3, "{q}");
    let (s, v) = app.get("/api/v1/sweeps/old-sweep").await;
    assert_eq!((s, v["status"].as_str()), (200, Some("done")), "{v}");
    let points = v["points"].as_array().unwrap();
    assert!(
        points.iter().all(|p| p["p95_s"].as_f64().unwrap() > 0.0),
        "{v}"
    );
    assert_eq!(v["advice"].as_array().unwrap().len(), 1, "{v}");

    // What is submitted now is stored tagged.
    let id = app.submit(&tiny(1)).await;
    let body: String = sqlx::query_scalar("SELECT body FROM scenarios WHERE id = ?")
        .bind(&id)
        .fetch_one(&pool)
        .await
        .unwrap();
    assert!(body.starts_with(r#"{"job":"scenario","#), "{body}");
    pool.close().await;
    app.stop().await;
}
