//! Assessments through the API (issue 33, item 5): queued, split into parts any worker
//! claims, joined into the report `shipevac assess` prints for the same request; refused
//! naming the field; cancelled with their parts.

use crate::support::*;

/// A 40 m corridor deck with four cabins, a lounge, one assembly station and a duty
/// station: a run takes milliseconds.
fn corridor() -> Value {
    serde_json::from_str(include_str!("../data/muster-corridor/ship.json")).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_assessment_runs_in_parts_and_reports_as_the_cli_does() {
    let app = spawn_app().await;
    let req = json!({"ship": corridor(), "runs": 12, "seed": 3});
    let (s, b) = app.post("/api/v1/assessments", &req).await;
    assert_eq!(s, 202, "{b}");
    let id = b["id"].as_str().unwrap().to_string();
    assert_eq!(
        b["links"]["assessment"],
        format!("/api/v1/assessments/{id}")
    );
    assert_eq!(app.wait_final(&id).await["status"], "done");
    let (s, v) = app.get(&format!("/api/v1/assessments/{id}")).await;
    assert_eq!(s, 200, "{v}");
    assert_eq!(
        (
            &v["status"],
            &v["progress"],
            &v["runs_done"],
            &v["runs_total"]
        ),
        (&json!("done"), &json!(1.0), &json!(48), &json!(48))
    );
    // Each case's 12 runs in parts of 10 and 2, the secondary cases' after the primary.
    let parts = count(
        &app.db,
        "SELECT COUNT(*) FROM jobs WHERE parent_id IS NOT NULL",
    )
    .await;
    assert_eq!(parts, 8);

    // The same report as the core's in one process (the CLI's `assess`).
    let ship: shipevac::ship::layout::Ship = serde_json::from_value(corridor()).unwrap();
    let request = shipevac::assessment::AssessmentRequest {
        runs: 12,
        seed: 3,
        ..Default::default()
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let here = shipevac::assessment::assess(&ship, "muster corridor", &request, &|_| {}, &never)
        .unwrap()
        .unwrap();
    assert_eq!(v["report"], serde_json::to_value(&here).unwrap());
    let cases = v["report"]["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    for c in cases {
        assert_eq!(c["runs"], 12, "{c}");
        // 8 passengers and 2 crew: the curve of the counted run holds each arrival.
        let arrivals: usize = c["stations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["counted_run_s"].as_array().unwrap().len())
            .sum();
        assert_eq!(arrivals, 10, "{c}");
        assert!(
            c["text"]
                .as_str()
                .unwrap()
                .starts_with("not assessed (12 of 50")
        );
    }

    // Listed in the history as an assessment; not served as a scenario.
    let (_, h) = app.get("/api/v1/scenarios").await;
    let item = &h["items"][0];
    assert_eq!(
        (&item["kind"], &item["id"]),
        (&json!("assessment"), &json!(id))
    );
    assert_eq!(item["links"]["page"], format!("/?assessment={id}"));
    for path in [
        format!("/api/v1/scenarios/{id}"),
        format!("/api/v1/scenarios/{id}/result"),
    ] {
        let (s, b) = app.get(&path).await;
        assert_eq!(s, 404, "{path}: {b}");
        assert!(
            b["message"]
                .as_str()
                .unwrap()
                .contains("/api/v1/assessments/"),
            "{b}"
        );
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn assessment_requests_are_refused_naming_the_field() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let mut no_muster = corridor();
    no_muster.as_object_mut().unwrap().remove("muster");
    for (body, field) in [
        (json!({"ship": corridor(), "runs": 0}), "runs"),
        (json!({"ship": corridor(), "runs": 501}), "runs"),
        (json!({"ship": corridor(), "heel_deg": 50}), "heel_deg"),
        (json!({"ship": no_muster, "runs": 2}), "ship"),
        (json!({"ship": "builtin:nowhere"}), "ship"),
        (json!({"ship": corridor(), "rns": 5}), "rns"),
    ] {
        let (s, b) = app.post("/api/v1/assessments", &body).await;
        assert_eq!(s, 422, "{body}: {b}");
        assert_eq!(b["field"].as_str(), Some(field), "{body}: {b}");
    }
    let (s, _) = app.get("/api/v1/assessments/0000000000000000").await;
    assert_eq!(s, 404);
    let scenario = app.submit(&tiny(1)).await;
    let (s, b) = app.get(&format!("/api/v1/assessments/{scenario}")).await;
    assert_eq!(s, 404, "a scenario is not an assessment: {b}");
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM jobs").await, 1);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelling_an_assessment_cancels_its_parts() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let (s, b) = app
        .post(
            "/api/v1/assessments",
            &json!({"ship": corridor(), "runs": 25}),
        )
        .await;
    assert_eq!(s, 202, "{b}");
    let id = b["id"].as_str().unwrap().to_string();
    // The first join queues the primary cases' parts: 3 each.
    assert_eq!(
        worker::run_one(&app.state).await.unwrap(),
        Ran::Job(id.clone(), service::store::JobStatus::Running)
    );
    let queued = "SELECT COUNT(*) FROM jobs WHERE parent_id IS NOT NULL AND status = 'queued'";
    assert_eq!(count(&app.db, queued).await, 6);
    // One part done: its runs show in the progress.
    let Ran::Job(..) = worker::run_one(&app.state).await.unwrap() else {
        panic!("a part to run")
    };
    let (_, v) = app.get(&format!("/api/v1/assessments/{id}")).await;
    assert_eq!(
        (&v["status"], &v["runs_done"]),
        (&json!("running"), &json!(10)),
        "{v}"
    );
    assert_eq!(v["report"], Value::Null);

    let (s, _) = app.delete(&format!("/api/v1/jobs/{id}")).await;
    assert_eq!(s, 200);
    assert_eq!(count(&app.db, queued).await, 0);
    assert_eq!(app.drain().await, 0, "nothing left to claim");
    let (_, v) = app.get(&format!("/api/v1/assessments/{id}")).await;
    assert_eq!(v["status"], "cancelled", "{v}");
    app.stop().await;
}
