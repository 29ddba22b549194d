//! The HTTP API over real HTTP: each test starts the service on port 0 with a fresh
//! SQLite file (`spawn_app`), or the real binary for the crash-recovery test.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use shipevac::scenario::EvalError;
use shipevac::service::state::Runner;
use shipevac::service::worker::{self, Ran};
use shipevac::service::{self, AppState, Config, Server};

/// The IMO test-4 room (8 m × 5 m, one 1 m door) with its 100 people.
fn room_scenario() -> Value {
    serde_json::from_str(include_str!("../examples/verification/imo-04.json")).unwrap()
}

/// A scenario that takes a fraction of a second: 10 people in the IMO-4 room.
fn tiny(replications: u32) -> Value {
    let mut sc = room_scenario();
    sc["population"]["groups"][0]["count"] = json!(10);
    sc["replications"] = json!(replications);
    sc["name"] = json!("tiny");
    sc
}

struct TestApp {
    base: String,
    client: reqwest::Client,
    state: AppState,
    db: PathBuf,
    server: Option<Server>,
    _dir: tempfile::TempDir,
}

struct Opts {
    workers: usize,
    max_queue: i64,
    tokens: Option<Vec<String>>,
    runner: Runner,
}

impl Default for Opts {
    fn default() -> Self {
        Opts {
            workers: 2,
            max_queue: 1000,
            tokens: None,
            runner: worker::evaluate_runner(),
        }
    }
}

async fn spawn_app() -> TestApp {
    spawn_with(Opts::default()).await
}

async fn spawn_with(o: Opts) -> TestApp {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("test.db");
    let mut config = Config::new("127.0.0.1:0".parse().unwrap(), db.clone());
    config.workers = o.workers;
    config.max_queue = o.max_queue;
    config.tokens = o.tokens;
    let state = service::state(config, o.runner).await.unwrap();
    let server = service::start(state.clone(), false).await.unwrap();
    TestApp {
        base: format!("http://{}", server.addr),
        client: reqwest::Client::new(),
        state,
        db,
        server: Some(server),
        _dir: dir,
    }
}

impl TestApp {
    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }
    async fn get(&self, path: &str) -> (u16, Value) {
        let r = self.client.get(self.url(path)).send().await.unwrap();
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }
    async fn post(&self, path: &str, body: &Value) -> (u16, Value) {
        self.post_raw(path, body.to_string()).await
    }
    /// POST announcing a `len`-byte body but sending only its first bytes, then read the
    /// answer. A client that writes the whole oversized body races the server, which
    /// answers 413 from the Content-Length and closes: the write then fails with a reset.
    async fn post_oversized(&self, path: &str, len: usize) -> (u16, Value) {
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
        let addr = self.base.trim_start_matches("http://");
        let mut tcp = tokio::net::TcpStream::connect(addr).await.unwrap();
        let head = format!(
            "POST {path} HTTP/1.1\r\nhost: {addr}\r\ncontent-type: application/json\r\ncontent-length: {len}\r\nconnection: close\r\n\r\n{{\"name\": \""
        );
        tcp.write_all(head.as_bytes()).await.unwrap();
        let mut raw = Vec::new();
        let _ = tokio::time::timeout(Duration::from_secs(10), async {
            let mut buf = [0u8; 4096];
            loop {
                match tcp.read(&mut buf).await {
                    Ok(0) | Err(_) => break,
                    Ok(n) => raw.extend_from_slice(&buf[..n]),
                }
                let text = String::from_utf8_lossy(&raw);
                if let Some((h, body)) = text.split_once("\r\n\r\n") {
                    let want = h
                        .lines()
                        .find_map(|l| {
                            l.to_ascii_lowercase()
                                .strip_prefix("content-length:")
                                .map(|v| v.trim().to_string())
                        })
                        .and_then(|v| v.parse::<usize>().ok());
                    if want.is_some_and(|w| body.len() >= w) {
                        break;
                    }
                }
            }
        })
        .await;
        let text = String::from_utf8_lossy(&raw).into_owned();
        let status = text
            .split_whitespace()
            .nth(1)
            .and_then(|c| c.parse().ok())
            .unwrap_or(0);
        let body = text.split_once("\r\n\r\n").map_or("", |(_, b)| b);
        (status, serde_json::from_str(body).unwrap_or(Value::Null))
    }
    async fn post_raw(&self, path: &str, body: String) -> (u16, Value) {
        let r = self
            .client
            .post(self.url(path))
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
            .unwrap();
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }
    async fn delete(&self, path: &str) -> (u16, Value) {
        let r = self.client.delete(self.url(path)).send().await.unwrap();
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }
    /// Submit a scenario; its id.
    async fn submit(&self, sc: &Value) -> String {
        let (s, b) = self.post("/api/v1/scenarios", sc).await;
        assert_eq!(s, 202, "{b}");
        b["id"].as_str().unwrap().to_string()
    }
    /// Poll the job until it is final.
    async fn wait_final(&self, id: &str) -> Value {
        wait_final(&self.client, &self.base, id).await
    }
    /// Run queued jobs in this task until the queue is empty (for workers = 0).
    async fn drain(&self) -> usize {
        let mut n = 0;
        while let Ran::Job(..) = worker::run_one(&self.state).await.unwrap() {
            n += 1;
        }
        n
    }
    async fn stop(mut self) {
        if let Some(s) = self.server.take() {
            s.stop().await.unwrap();
        }
    }
}

async fn wait_final(client: &reqwest::Client, base: &str, id: &str) -> Value {
    let start = Instant::now();
    loop {
        let job: Value = client
            .get(format!("{base}/api/v1/jobs/{id}"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if ["done", "failed", "cancelled"].contains(&job["status"].as_str().unwrap()) {
            return job;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "job {id} not final: {job}"
        );
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
}

async fn count(db: &std::path::Path, sql: &'static str) -> i64 {
    let opts = sqlx::sqlite::SqliteConnectOptions::new().filename(db);
    let pool = sqlx::SqlitePool::connect_with(opts).await.unwrap();
    let n: i64 = sqlx::query_scalar(sql).fetch_one(&pool).await.unwrap();
    pool.close().await;
    n
}

/// Every job's status in `db` (for a failing assertion's message).
async fn statuses(db: &std::path::Path) -> Vec<String> {
    let opts = sqlx::sqlite::SqliteConnectOptions::new().filename(db);
    let pool = sqlx::SqlitePool::connect_with(opts).await.unwrap();
    let s: Vec<String> = sqlx::query_scalar("SELECT status FROM jobs")
        .fetch_all(&pool)
        .await
        .unwrap();
    pool.close().await;
    s
}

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
    let app = spawn_with(Opts {
        workers: 0,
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
    assert_eq!(app.drain().await, 1);
    let mut rest = String::new();
    while let Some(c) = resp.chunk().await.unwrap() {
        rest.push_str(std::str::from_utf8(&c).unwrap());
    }
    assert!(rest.contains("\"status\":\"running\""), "{rest}");
    assert!(
        rest.trim_end()
            .ends_with("\"status\":\"done\",\"progress\":1.0}"),
        "{rest}"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_inputs_get_the_right_status_and_field() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let with = |f: &dyn Fn(&mut Value)| {
        let mut sc = tiny(2);
        f(&mut sc);
        sc
    };
    let mut bad_ship = room_scenario()["ship"].clone();
    bad_ship["decks"][0]["walkable"][0]["outer"] = json!([[0, 0], [8, 0]]);
    let bad_ship_sc = with(&|s| s["ship"] = bad_ship.clone());
    let sweep = |f: &dyn Fn(&mut Value)| {
        let mut sw =
            json!({"scenario": tiny(1), "sea_points": [3], "speeds_kn": [0], "headings_deg": [0]});
        f(&mut sw);
        sw
    };
    let s = "/api/v1/scenarios";
    let cases: Vec<(&str, String, u16, &str, Option<&str>)> = vec![
        (
            s,
            "{\"population\": ".into(),
            400,
            "malformed",
            Some("population"),
        ),
        (s, "not json".into(), 400, "malformed", None),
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
            bad_ship_sc.to_string(),
            422,
            "invalid",
            Some("ship.decks[0].walkable[0].outer"),
        ),
        (
            "/api/v1/sweeps",
            sweep(&|w| w["sea_points"] = json!([1, 2, 3, 4, 5, 6, 7, 8, 9, 0]))
                .to_string()
                .replace("\"speeds_kn\":[0]", "\"speeds_kn\":[0,1,2,3,4,5,6,7,8,9,10]"),
            422,
            "invalid",
            Some("sea_points"),
        ),
        (
            "/api/v1/sweeps",
            sweep(&|w| w["speeds_kn"] = json!([5, 50])).to_string(),
            422,
            "invalid",
            Some("speeds_kn[1]"),
        ),
        (
            "/api/v1/sweeps",
            sweep(&|w| w["headings_deg"] = json!([])).to_string(),
            422,
            "invalid",
            Some("headings_deg"),
        ),
        (
            "/api/v1/sweeps",
            sweep(&|w| w["scenario"]["replications"] = json!(0)).to_string(),
            422,
            "invalid",
            Some("scenario.replications"),
        ),
        (
            "/api/v1/sweeps",
            sweep(&|w| {
                w["scenario"]["sea"] =
                    json!({"record": {"csv": "t,roll_deg,pitch_deg,heave\n0,1,0,0\n1,1,0,0\n", "name": "mru"}})
            })
            .to_string(),
            422,
            "invalid",
            Some("scenario.sea"),
        ),
        (
            "/api/v1/ships",
            bad_ship.to_string(),
            422,
            "invalid",
            Some("decks[0].walkable[0].outer"),
        ),
        (
            "/api/v1/ships",
            json!({"decks": []}).to_string(),
            422,
            "invalid",
            Some("name"),
        ),
        (
            s,
            r#"{"name": "a", "name": "b", "population": {"count": 1}}"#.into(),
            422,
            "invalid",
            Some("name"),
        ),
        // `sea` refuses what it does not know and names what is missing.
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
        // An inline ship's own errors keep their path.
        (
            s,
            with(&|s| s["ship"]["decks"][0]["z"] = json!("a")).to_string(),
            422,
            "invalid",
            Some("ship.decks[0].z"),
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
        (
            "/api/v1/sweeps",
            sweep(&|w| w["headings_deg"] = json!([30, 390])).to_string(),
            422,
            "invalid",
            Some("headings_deg[1]"),
        ),
        (
            "/api/v1/sweeps",
            sweep(&|w| w["sea_points"] = json!([2, 2])).to_string(),
            422,
            "invalid",
            Some("sea_points[1]"),
        ),
        (
            "/api/v1/sweeps",
            sweep(&|w| w["headings_deg"] = json!([1e308])).to_string(),
            422,
            "invalid",
            Some("headings_deg[0]"),
        ),
    ];
    assert!(cases.len() >= 15);
    for (path, body, status, code, field) in &cases {
        let (st, b) = app.post_raw(path, body.clone()).await;
        assert_eq!(st, *status, "{path} {body}: {b}");
        assert_eq!(b["error"].as_str(), Some(*code), "{body}: {b}");
        assert_eq!(b["field"].as_str(), *field, "{body}: {b}");
        assert!(!b["message"].as_str().unwrap().is_empty());
    }
    // Every problem of a bad ship is listed.
    let (_, b) = app.post("/api/v1/ships", &bad_ship).await;
    assert!(!b["problems"].as_array().unwrap().is_empty(), "{b}");

    // Unknown ids, routes and methods; too large a body.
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
    let r = app.client.put(app.url(s)).send().await.unwrap();
    assert_eq!(r.status().as_u16(), 405);
    let b: Value = r.json().await.unwrap();
    assert_eq!(b["error"], "method_not_allowed");
    let (st, b) = app.post_oversized(s, 5 * 1024 * 1024).await;
    assert_eq!((st, b["error"].as_str()), (413, Some("too_large")), "{b}");

    // Query strings: a bad value, a misspelt or a repeated parameter is named (before
    // the id is looked up); a path that is not UTF-8 is malformed, with the reason.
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

    // Nothing bad was stored.
    assert_eq!(count(&app.db, "SELECT COUNT(*) FROM jobs").await, 0);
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

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_a_token_mutations_need_it_and_reads_stay_open() {
    let app = spawn_with(Opts {
        workers: 0,
        tokens: Some(vec!["s3cret".into()]),
        ..Opts::default()
    })
    .await;
    let (s, b) = app.post("/api/v1/scenarios", &tiny(1)).await;
    assert_eq!((s, b["error"].as_str()), (401, Some("unauthorized")));
    let r = app
        .client
        .post(app.url("/api/v1/scenarios"))
        .bearer_auth("wrong")
        .json(&tiny(1))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 401);
    let r = app
        .client
        .post(app.url("/api/v1/scenarios"))
        .bearer_auth("s3cret")
        .json(&tiny(1))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(app.get(&format!("/api/v1/jobs/{id}")).await.0, 200);
    assert_eq!(app.delete(&format!("/api/v1/jobs/{id}")).await.0, 401);
    assert_eq!(app.get("/api/v1/health").await.0, 200);
    app.stop().await;
}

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

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_served_openapi_is_the_checked_in_one_and_lists_every_route() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let (s, served) = app.get("/api/v1/openapi.json").await;
    assert_eq!(s, 200);
    let file: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json"))
            .unwrap(),
    )
    .unwrap();
    assert_eq!(served, file);
    assert_eq!(file["openapi"], "3.1.0");
    let paths = file["paths"].as_object().unwrap();
    for (method, path) in shipevac::service::api::ROUTES {
        let op = &paths
            .get(*path)
            .unwrap_or_else(|| panic!("{path} missing from openapi.json"))[method.to_lowercase()];
        assert!(op.is_object(), "{method} {path} missing from openapi.json");
    }
    // And every documented operation is routed (not the fallback, not 405).
    for (path, ops) in paths {
        for method in ops.as_object().unwrap().keys() {
            let url = app.url(&path.replace("{id}", "x"));
            let m = reqwest::Method::from_bytes(method.to_uppercase().as_bytes()).unwrap();
            let r = app.client.request(m, url).body("{}").send().await.unwrap();
            assert_ne!(r.status().as_u16(), 405, "{method} {path}");
            if r.headers()["content-type"]
                .to_str()
                .unwrap()
                .starts_with("application/json")
            {
                let b: Value = r.json().await.unwrap();
                assert_ne!(b["error"], "no_route", "{method} {path}");
            }
        }
    }
    assert_eq!(
        ROUTES_COUNT,
        paths
            .values()
            .map(|o| o.as_object().unwrap().len())
            .sum::<usize>()
    );
    // The history: its parameters are the documented ones, and a served page and its
    // entries have every required key and no undocumented one.
    let get = &paths["/api/v1/scenarios"]["get"];
    let names: Vec<&str> = get["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["limit", "before", "ship", "status"]);
    assert_eq!(get["parameters"][0]["schema"]["maximum"], 200);
    assert_eq!(get["parameters"][0]["schema"]["default"], 50);
    let schemas = &file["components"]["schemas"];
    let keys_match = |value: &Value, schema: &Value, what: &str| {
        let props = schema["properties"].as_object().unwrap();
        for k in schema["required"].as_array().unwrap() {
            assert!(
                value.get(k.as_str().unwrap()).is_some(),
                "{what} lacks {k}: {value}"
            );
        }
        for k in value.as_object().unwrap().keys() {
            assert!(props.contains_key(k), "{what} has undocumented {k}");
        }
    };
    app.submit(&tiny(1)).await;
    let (_, page) = app.get("/api/v1/scenarios?limit=1").await;
    keys_match(&page, &schemas["HistoryPage"], "HistoryPage");
    keys_match(&page["items"][0], &schemas["HistoryEntry"], "HistoryEntry");
    app.stop().await;
}
const ROUTES_COUNT: usize = shipevac::service::api::ROUTES.len();

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_metrics_and_the_dashboard_are_served() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let (s, h) = app.get("/api/v1/health").await;
    assert_eq!((s, h["status"].as_str()), (200, Some("ok")));
    app.submit(&tiny(1)).await;
    let m = app
        .client
        .get(app.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(m.contains("shipevac_queue_length 1"), "{m}");
    assert!(m.contains("# TYPE shipevac_job_run_seconds histogram"));
    let page = app
        .client
        .get(app.url("/"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(page.contains("/api/v1/openapi.json"));
    app.stop().await;
}

/// The real binary on a database file; its base URL once it listens.
async fn start_binary(db: &std::path::Path) -> (tokio::process::Child, String) {
    use tokio::io::AsyncBufReadExt;
    let mut child = tokio::process::Command::new(env!("CARGO_BIN_EXE_shipevac"))
        // A short lease: the restarted service takes the killed run's job once it ends.
        .args(["serve", "--addr", "127.0.0.1:0", "--workers", "1"])
        .args(["--lease-secs", "1", "--poll-secs", "0.2", "--db"])
        .arg(db)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .kill_on_drop(true)
        .spawn()
        .unwrap();
    let mut lines = tokio::io::BufReader::new(child.stdout.take().unwrap()).lines();
    let line = tokio::time::timeout(Duration::from_secs(30), lines.next_line())
        .await
        .expect("the service prints its address")
        .unwrap()
        .unwrap();
    let base = line
        .strip_prefix("shipevac: listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_string();
    (child, base)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_killed_mid_run_completes_after_restart_exactly_once() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("restart.db");
    let client = reqwest::Client::new();
    let (mut child, base) = start_binary(&db).await;
    // 100 people, many replications: long enough to be killed while running.
    let mut sc = room_scenario();
    sc["replications"] = json!(40);
    let r = client
        .post(format!("{base}/api/v1/scenarios"))
        .json(&sc)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let start = Instant::now();
    loop {
        let job: Value = client
            .get(format!("{base}/api/v1/jobs/{id}"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if job["status"] == "running" {
            break;
        }
        assert_eq!(job["status"], "queued");
        assert!(start.elapsed() < Duration::from_secs(30));
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    child.kill().await.unwrap(); // SIGKILL: no chance to clean up
    assert_eq!(
        count(&db, "SELECT COUNT(*) FROM jobs WHERE status = 'running'").await,
        1,
        "killed mid-job"
    );
    assert_eq!(count(&db, "SELECT COUNT(*) FROM results").await, 0);

    let (mut child, base) = start_binary(&db).await;
    let job = wait_final(&client, &base, &id).await;
    assert_eq!(job["status"], "done", "{job}");
    assert_eq!(job["attempts"], 2, "{job}");
    let r: Value = client
        .get(format!("{base}/api/v1/scenarios/{id}/result"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(r["summary"]["replications"], 40);
    assert_eq!(count(&db, "SELECT COUNT(*) FROM results").await, 1);
    assert_eq!(count(&db, "SELECT COUNT(*) FROM jobs").await, 1);
    child.kill().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_graceful_shutdown_puts_the_running_job_back_in_the_queue() {
    let runner: Runner = Arc::new(|_sc, _ship, _progress, cancel| {
        while !cancel.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(5));
        }
        Err(EvalError::Cancelled)
    });
    let app = spawn_with(Opts {
        workers: 1,
        runner,
        ..Opts::default()
    })
    .await;
    let id = app.submit(&tiny(1)).await;
    let start = Instant::now();
    while app.get(&format!("/api/v1/jobs/{id}")).await.1["status"] != "running" {
        assert!(start.elapsed() < Duration::from_secs(20));
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let TestApp {
        server, db, _dir, ..
    } = app;
    server.unwrap().stop().await.unwrap();
    assert_eq!(
        count(&db, "SELECT COUNT(*) FROM jobs WHERE status = 'queued'").await,
        1
    );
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

// ---- Issue 16: no request can take the service down; cancel means stop. ----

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
async fn sigterm_exits_within_five_seconds_and_leaves_no_job_running() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("term.db");
    let client = reqwest::Client::new();
    let (mut child, base) = start_binary(&db).await;
    let r = client
        .post(format!("{base}/api/v1/scenarios"))
        // People who start at night (420–700 s), 20 runs: a job of ≈ 20 s on two idle
        // cores, still running 2 s in (2 runs took 2.6 s once dt was 0.02 s, and finished
        // before the SIGTERM on a quiet machine).
        .json(&json!({"population": {"count": 1000, "response": "night"}, "replications": 20}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let job: Value = client
            .get(format!("{base}/api/v1/jobs/{id}"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if job["status"] == "running" {
            break;
        }
        assert!(Instant::now() < deadline, "never started: {job}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // An open event stream must not hold the shutdown up.
    let stream = client
        .get(format!("{base}/api/v1/jobs/{id}/events"))
        .send()
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_secs(2)).await;
    let pid = child.id().unwrap();
    let asked = Instant::now();
    std::process::Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status()
        .unwrap();
    let status = tokio::time::timeout(Duration::from_secs(5), child.wait())
        .await
        .expect("exited within 5 s of SIGTERM")
        .unwrap();
    eprintln!("exited {:?} after SIGTERM: {status}", asked.elapsed());
    drop(stream);
    assert_eq!(
        count(&db, "SELECT COUNT(*) FROM jobs WHERE status = 'running'").await,
        0
    );
    assert_eq!(
        count(&db, "SELECT COUNT(*) FROM jobs WHERE status = 'queued'").await,
        1,
        "requeued, to run again at the next start (jobs by status: {:?})",
        statuses(&db).await
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn browser_safety_json_only_no_cors_case_insensitive_bearer_no_trailing_data() {
    let app = spawn_with(Opts {
        workers: 0,
        tokens: Some(vec!["s3cret".into()]),
        ..Opts::default()
    })
    .await;
    let post = |ct: Option<&'static str>, auth: &'static str, body: String| {
        let mut r = app
            .client
            .post(app.url("/api/v1/scenarios"))
            .header("authorization", auth)
            .header("origin", "https://evil.example")
            .body(body);
        if let Some(ct) = ct {
            r = r.header("content-type", ct);
        }
        r.send()
    };
    // A page elsewhere can send text/plain or a form without a preflight: refused.
    for ct in [
        Some("text/plain"),
        Some("application/x-www-form-urlencoded"),
        None,
    ] {
        let r = post(ct, "Bearer s3cret", tiny(1).to_string())
            .await
            .unwrap();
        assert_eq!(r.status().as_u16(), 415, "{ct:?}");
        assert!(r.headers().get("access-control-allow-origin").is_none());
        let b: Value = r.json().await.unwrap();
        assert_eq!(b["error"], "unsupported_media_type");
    }
    // The scheme is case-insensitive (RFC 7235); charset parameters are fine.
    let r = post(
        Some("application/json; charset=utf-8"),
        "bearer s3cret",
        tiny(1).to_string(),
    )
    .await
    .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    assert!(r.headers().get("access-control-allow-origin").is_none());
    // Data after the JSON body.
    let r = post(
        Some("application/json"),
        "BEARER s3cret",
        format!("{} {{\"more\": 1}}", tiny(1)),
    )
    .await
    .unwrap();
    assert_eq!(r.status().as_u16(), 400);
    assert_eq!(r.json::<Value>().await.unwrap()["error"], "malformed");
    // A preflight from another origin gets no permission.
    let r = app
        .client
        .request(reqwest::Method::OPTIONS, app.url("/api/v1/scenarios"))
        .header("origin", "https://evil.example")
        .header("access-control-request-method", "POST")
        .send()
        .await
        .unwrap();
    assert!(r.headers().get("access-control-allow-origin").is_none());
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

/// A motion record as `shipevac motion --csv` writes it: 120 s of sea state 7 on the beam.
fn motion_csv() -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mru.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args([
            "motion",
            "--sea-state",
            "7",
            "--heading-deg",
            "90",
            "--duration-s",
            "120",
            "--seed",
            "3",
            "--csv",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(&path).unwrap()
}

impl TestApp {
    /// POST a body with a content type.
    async fn post_as(&self, path: &str, content_type: &str, body: String) -> (u16, Value) {
        let r = self
            .client
            .post(self.url(path))
            .header("content-type", content_type)
            .body(body)
            .send()
            .await
            .unwrap();
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }
}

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

/// A small measured-motion record (the columns `shipevac motion --csv` writes): 60 s at
/// 10 Hz of a 9 s roll of 3° and a 7 s heave of 0.4 m.
fn small_motion_csv() -> String {
    let mut s = String::from("t,roll_deg,pitch_deg,heave\n");
    for k in 0..=600 {
        let t = f64::from(k) * 0.1;
        let w = std::f64::consts::TAU;
        s.push_str(&format!(
            "{t:.1},{:.4},{:.4},{:.4}\n",
            3.0 * (w * t / 9.0).sin(),
            0.8 * (w * t / 6.0).sin(),
            0.4 * (w * t / 7.0).sin()
        ));
    }
    s
}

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
