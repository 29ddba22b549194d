//! Motion records: uploaded and named by id they run as the same record inline; bad ones
//! are refused naming the line and column; their own 32 MiB limit; a record changed
//! behind the service's back is never run on.

use crate::support::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_uploaded_motion_record_named_by_id_runs_as_the_same_record_inline() {
    let app = spawn_app().await;
    let csv = motion_csv();
    let (s, rec) = app
        .post_as(
            "/api/v1/motion-records?name=bridge%20MRU",
            "text/csv",
            csv.clone(),
        )
        .await;
    assert_eq!(s, 201, "{rec}");
    let id = rec["id"].as_str().unwrap().to_string();
    assert_eq!(rec["name"], "bridge MRU");
    assert_eq!(rec["rows"], 2401, "{rec}");
    assert_eq!(rec["rate_hz"].as_f64().unwrap().round(), 20.0, "{rec}");
    assert!(
        (rec["duration_s"].as_f64().unwrap() - 120.0).abs() < 1e-6,
        "{rec}"
    );
    assert_eq!(rec["bytes"], csv.len());
    assert_eq!(rec["sha256"].as_str().unwrap().len(), 64);
    // Its metadata, its text as sent, the list; the same upload again is the same record.
    let (s, meta) = app.get(&format!("/api/v1/motion-records/{id}")).await;
    assert_eq!(s, 200, "{meta}");
    assert_eq!(meta["rows"], rec["rows"]);
    let text = app
        .client
        .get(app.url(&format!("/api/v1/motion-records/{id}/csv")))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert_eq!(text, csv);
    let (_, list) = app.get("/api/v1/motion-records").await;
    assert_eq!(list["motion_records"][0]["id"], id.as_str(), "{list}");
    let (s, again) = app
        .post(
            "/api/v1/motion-records",
            &json!({"name": "bridge MRU", "csv": csv}),
        )
        .await;
    assert_eq!(
        (s, &again["id"], &again["replayed"]),
        (200, &json!(id), &json!(true)),
        "{again}"
    );
    let (s, b) = app.get("/api/v1/motion-records/0123456789abcdef").await;
    assert_eq!((s, b["error"].as_str()), (404, Some("not_found")), "{b}");

    // The same scenario by id and inline: the same seed gives the same evacuation.
    let mut by_id = tiny(2);
    by_id["sea"] = json!({"record": {"id": id}});
    let mut inline = tiny(2);
    inline["sea"] = json!({"record": {"csv": csv, "name": "bridge MRU"}});
    let (a, b) = (app.submit(&by_id).await, app.submit(&inline).await);
    assert_eq!(app.wait_final(&a).await["status"], "done");
    assert_eq!(app.wait_final(&b).await["status"], "done");
    let (_, ra) = app.get(&format!("/api/v1/scenarios/{a}/result")).await;
    let (_, rb) = app.get(&format!("/api/v1/scenarios/{b}/result")).await;
    let runs = |r: &Value| r["summary"]["runs"].clone();
    assert!(runs(&ra).as_array().is_some_and(|v| v.len() == 2), "{ra}");
    assert_eq!(runs(&ra), runs(&rb));
    assert_eq!(
        ra["summary"]["evacuation_time_s"],
        rb["summary"]["evacuation_time_s"]
    );
    // The report names the record it used; the stored scenario names it by id only.
    let used = &ra["summary"]["motion_record"];
    assert_eq!(
        (&used["id"], &used["name"]),
        (&json!(id), &json!("bridge MRU")),
        "{used}"
    );
    assert_eq!(used["rows"], 2401);
    assert!(rb["summary"]["motion_record"].get("id").is_none());
    let (_, stored) = app.get(&format!("/api/v1/scenarios/{a}")).await;
    assert_eq!(stored["scenario"]["sea"]["record"], json!({"id": id}));
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_motion_records_are_refused_naming_the_line_and_the_column() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let path = "/api/v1/motion-records";
    let (s, b) = app
        .post_as(
            path,
            "text/csv; charset=utf-8",
            "t,roll,pitch,heave\n0,0,0,0\n0.1,x,0,0\n".into(),
        )
        .await;
    assert_eq!(s, 422, "{b}");
    assert_eq!(
        (&b["error"], &b["field"]),
        (&json!("invalid"), &json!("csv"))
    );
    assert_eq!(
        (&b["line"], &b["column"]),
        (&json!(3), &json!("roll")),
        "{b}"
    );
    assert!(
        b["message"]
            .as_str()
            .unwrap()
            .starts_with("line 3: roll: not a number"),
        "{b}"
    );
    // Degrees in a radian column, sent as JSON.
    let rows: String = (0..100).map(|i| format!("{i},12.5,1,0.2\n")).collect();
    let (s, b) = app
        .post(
            path,
            &json!({"name": "deg", "csv": format!("t,roll,pitch,heave\n{rows}")}),
        )
        .await;
    assert_eq!(
        (s, &b["line"], &b["column"]),
        (422, &json!(2), &json!("roll")),
        "{b}"
    );
    assert!(b["message"].as_str().unwrap().contains("roll_deg"), "{b}");
    // Missing csv, a bad name, not UTF-8, the wrong media type.
    let (s, b) = app.post(path, &json!({"name": "x"})).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("csv")), "{b}");
    let (s, b) = app.post(path, &json!({"name": "", "csv": "t"})).await;
    assert_eq!((s, b["field"].as_str()), (422, Some("name")), "{b}");
    let r = app
        .client
        .post(app.url(path))
        .header("content-type", "text/csv")
        .body(vec![b't', 0xff, b'\n'])
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 422);
    let (s, b) = app.post_as(path, "text/plain", "t,roll\n".into()).await;
    assert_eq!(
        (s, b["error"].as_str()),
        (415, Some("unsupported_media_type")),
        "{b}"
    );
    // None of it was stored.
    let (_, list) = app.get(path).await;
    assert_eq!(list["motion_records"], json!([]));

    // A scenario naming a record that is not there.
    let mut sc = tiny(1);
    sc["sea"] = json!({"record": {"id": "0123456789abcdef"}});
    let (s, b) = app.post("/api/v1/scenarios", &sc).await;
    assert_eq!(
        (s, b["field"].as_str()),
        (422, Some("sea.record.id")),
        "{b}"
    );
    assert!(
        b["message"].as_str().unwrap().contains("0123456789abcdef"),
        "{b}"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn motion_records_have_their_own_32_mib_limit() {
    use shipevac::service::api::records::MAX_RECORD_BYTES;
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    // Over 4 MiB (every other body's limit) is accepted: 6 MiB, 33 min at 100 Hz.
    let mut csv = String::from("t,roll_deg,pitch_deg,heave_m\n");
    let mut i = 0u32;
    while csv.len() < 6 * 1024 * 1024 {
        let t = f64::from(i) * 0.01;
        csv.push_str(&format!(
            "{t:.2},{:.3},{:.3},{:.3}\n",
            5.0 * (0.5 * t).sin(),
            (0.6 * t).sin(),
            (0.7 * t).cos()
        ));
        i += 1;
    }
    let (s, b) = app
        .post_as("/api/v1/motion-records?name=long", "text/csv", csv)
        .await;
    assert_eq!(s, 201, "{b}");
    assert_eq!(b["rows"], i, "{b}");
    // With a token file, an upload needs the token like every other POST; reads do not.
    let guarded = spawn_with(Opts {
        workers: 0,
        tokens: Some(vec!["s3cret".into()]),
        ..Opts::default()
    })
    .await;
    let (s, b) = guarded
        .post_as(
            "/api/v1/motion-records",
            "text/csv",
            "t,roll,pitch,heave\n".into(),
        )
        .await;
    assert_eq!((s, b["error"].as_str()), (401, Some("unauthorized")), "{b}");
    assert_eq!(guarded.get("/api/v1/motion-records").await.0, 200);
    guarded.stop().await;
    // Over the limit: 413 from the announced length, before the body is read.
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let addr = app.base.trim_start_matches("http://").to_string();
    let mut tcp = tokio::net::TcpStream::connect(&addr).await.unwrap();
    let head = format!(
        "POST /api/v1/motion-records HTTP/1.1\r\nhost: {addr}\r\ncontent-type: text/csv\r\n\
         content-length: {}\r\nconnection: close\r\n\r\nt,roll,pitch,heave\n",
        MAX_RECORD_BYTES + 1
    );
    tcp.write_all(head.as_bytes()).await.unwrap();
    // Read until the answer's body is complete (the server may keep the socket open).
    let mut raw = Vec::new();
    let _ = tokio::time::timeout(Duration::from_secs(60), async {
        let mut buf = [0u8; 4096];
        loop {
            match tcp.read(&mut buf).await {
                Ok(0) | Err(_) => break,
                Ok(n) => raw.extend_from_slice(&buf[..n]),
            }
            let text = String::from_utf8_lossy(&raw);
            if let Some((h, body)) = text.split_once("\r\n\r\n") {
                let want = h.lines().find_map(|l| {
                    l.to_ascii_lowercase()
                        .strip_prefix("content-length:")
                        .and_then(|v| v.trim().parse::<usize>().ok())
                });
                if want.is_some_and(|w| body.len() >= w) {
                    break;
                }
            }
        }
    })
    .await;
    let text = String::from_utf8_lossy(&raw);
    assert!(text.starts_with("HTTP/1.1 413"), "{text}");
    let body: Value = serde_json::from_str(text.split_once("\r\n\r\n").unwrap().1).unwrap();
    assert_eq!(body["error"], "too_large");
    assert!(
        body["message"]
            .as_str()
            .unwrap()
            .contains(&MAX_RECORD_BYTES.to_string()),
        "{body}"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_never_runs_on_a_motion_record_changed_behind_the_services_back() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let rows: String = (0..=100)
        .map(|i| format!("{:.1},2,0,0\n", f64::from(i) * 0.1))
        .collect();
    let (s, rec) = app
        .post_as(
            "/api/v1/motion-records?name=steady",
            "text/csv",
            format!("t,roll_deg,pitch_deg,heave\n{rows}"),
        )
        .await;
    assert_eq!(s, 201, "{rec}");
    let id = rec["id"].as_str().unwrap().to_string();
    let mut sc = tiny(1);
    sc["sea"] = json!({"record": {"id": id}});
    let job = app.submit(&sc).await;
    // The database refuses the change; an operator who drops the trigger still cannot
    // make the job run on other motion than it was validated with.
    let opts = sqlx::sqlite::SqliteConnectOptions::new().filename(&app.db);
    let pool = sqlx::SqlitePool::connect_with(opts).await.unwrap();
    let update = "UPDATE motion_records SET csv = replace(csv, ',2,', ',9,')";
    let e = sqlx::query(update).execute(&pool).await.unwrap_err();
    assert!(e.to_string().contains("immutable"), "{e}");
    sqlx::query("DROP TRIGGER motion_records_immutable")
        .execute(&pool)
        .await
        .unwrap();
    sqlx::query(update).execute(&pool).await.unwrap();
    pool.close().await;
    assert_eq!(app.drain().await, 1);
    let j = app.wait_final(&job).await;
    assert_eq!(j["status"], "failed", "{j}");
    assert!(j["error"].as_str().unwrap().contains("digest"), "{j}");
    app.stop().await;
}
