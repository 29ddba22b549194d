//! Real `shipevac worker` processes on one shared database (PostgreSQL when
//! `SHIPEVAC_TEST_PG` is set, else a SQLite file): they share the queue, and a job whose
//! worker is SIGKILLed is taken by another once the lease runs out and done once.

mod common;

use std::sync::Arc;
use std::time::Duration;

use serde_json::{Value, json};
use shipevac::service::store::{self, JobStatus, NewScenario, Store};
use tokio::io::AsyncBufReadExt;
use tokio::process::{Child, Command};

/// The IMO test-4 room with its 100 people and `replications` runs.
fn room(replications: u32) -> String {
    let mut sc: Value =
        serde_json::from_str(include_str!("../examples/verification/imo-04.json")).unwrap();
    sc["replications"] = json!(replications);
    sc.to_string()
}

/// A worker process, once it says it is ready.
async fn start_worker(url: &str, name: &str, lease_secs: &str) -> Child {
    start_worker_polling(url, name, lease_secs, "0.1").await
}

async fn start_worker_polling(url: &str, name: &str, lease_secs: &str, poll: &str) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args(["worker", "--threads", "1", "--poll-secs", poll])
        .args(["--lease-secs", lease_secs, "--name", name, "--db", url])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .kill_on_drop(true)
        .spawn()
        .unwrap();
    let mut lines = tokio::io::BufReader::new(child.stdout.take().unwrap()).lines();
    let line = lines.next_line().await.unwrap().unwrap_or_default();
    assert_eq!(line, format!("shipevac: worker {name} ready"));
    child
}

async fn submit(s: &dyn Store, id: &str, body: &str) {
    let sc = NewScenario {
        id,
        name: id,
        body,
        idempotency_key: None,
    };
    s.submit(sc, 1000).await.unwrap();
}

/// Every job done, each with exactly one `done` attempt; the workers that did them.
async fn all_done_once(s: &Arc<dyn Store>, ids: &[String]) -> Vec<String> {
    common::eventually("every job to finish", || {
        let s = s.clone();
        async move {
            for id in ids {
                if !s.job(id).await.unwrap().unwrap().status.is_final() {
                    return None;
                }
            }
            Some(())
        }
    })
    .await;
    let mut doers = Vec::new();
    for id in ids {
        let job = s.job(id).await.unwrap().unwrap();
        assert_eq!(job.status, JobStatus::Done, "{job:?}");
        let done: Vec<_> = s
            .attempts(id)
            .await
            .unwrap()
            .into_iter()
            .filter(|a| a.outcome.as_deref() == Some("done"))
            .collect();
        assert_eq!(done.len(), 1, "{id}: {done:?}");
        assert!(s.result(id, store::Part::Report).await.unwrap().is_some());
        doers.push(done[0].worker.clone());
    }
    doers
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_worker_processes_share_one_queue() {
    let db = common::shared_database().await;
    // Opening it here first applies the migrations before the workers race to.
    let s = store::open(&db.url).await.unwrap();
    let mut w1 = start_worker(&db.url, "w1", "30").await;
    let mut w2 = start_worker(&db.url, "w2", "30").await;
    let ids: Vec<String> = (0..8).map(|i| format!("job{i}")).collect();
    let body = room(3);
    for id in &ids {
        submit(s.as_ref(), id, &body).await;
    }
    let doers = all_done_once(&s, &ids).await;
    // Each job takes far longer than a poll, so the other worker joins in.
    for w in ["w1", "w2"] {
        assert!(
            doers.iter().any(|d| d == w),
            "{}: {w} ran nothing: {doers:?}",
            db.label
        );
    }
    w1.kill().await.unwrap();
    w2.kill().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sigkilled_workers_job_is_taken_by_another_and_done_once() {
    let db = common::shared_database().await;
    let s = store::open(&db.url).await.unwrap();
    let mut doomed = start_worker(&db.url, "doomed", "1").await;
    submit(s.as_ref(), "long", &room(40)).await;
    common::eventually("the doomed worker to start the job", || {
        let s = s.clone();
        async move {
            let running = s.job("long").await.unwrap().unwrap().status == JobStatus::Running;
            running.then_some(())
        }
    })
    .await;
    doomed.kill().await.unwrap(); // SIGKILL: no requeue, no last heartbeat
    let mut heir = start_worker(&db.url, "heir", "1").await;
    let doers = all_done_once(&s, &["long".to_string()]).await;
    assert_eq!(doers, ["heir"], "{}", db.label);
    let who = attempt_log(s.as_ref(), "long").await;
    assert_eq!(
        who,
        [
            ("doomed".into(), None),
            ("heir".into(), Some("done".into()))
        ],
        "{}",
        db.label
    );
    heir.kill().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_api_alone_queues_and_a_worker_process_runs() {
    let db = common::shared_database().await;
    drop(store::open(&db.url).await.unwrap());
    let (mut api, base) = start_api(&db.url).await;
    let client = reqwest::Client::new();
    let mut sc: Value = serde_json::from_str(&room(2)).unwrap();
    sc["population"]["groups"][0]["count"] = json!(10);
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
    let job_url = format!("{base}/api/v1/jobs/{id}");
    let job: Value = client
        .get(&job_url)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(job["status"], "queued", "no worker in the API process");
    // The job's event stream, read alongside until its `end`: the API runs no worker, so
    // it can only see the other process's work in the store.
    let events = read_events(&client, format!("{job_url}/events"));
    let mut worker = start_worker(&db.url, "solo", "30").await;
    let job = common::eventually("the worker process to finish the job", || {
        let (client, job_url) = (client.clone(), job_url.clone());
        async move {
            let job: Value = client.get(&job_url).send().await.ok()?.json().await.ok()?;
            (job["status"] != "queued" && job["status"] != "running").then_some(job)
        }
    })
    .await;
    assert_eq!(job["status"], "done", "{}: {job}", db.label);
    let r: Value = client
        .get(format!("{base}/api/v1/scenarios/{id}/result"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(r["summary"]["replications"], 2, "{r}");
    // The stream ends within a poll of the job being done (generous for a loaded machine).
    let text = tokio::time::timeout(Duration::from_secs(120), events)
        .await
        .expect("the job's event stream ends once the job is done")
        .unwrap();
    let last = last_event(&text);
    assert_eq!(last["status"], "done", "{text}");
    assert!(text.contains("event: end"), "{text}");
    worker.kill().await.unwrap();
    api.kill().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn on_postgres_a_worker_is_woken_by_notify_not_by_polling() {
    let Some(base) = common::pg_url() else {
        eprintln!("SHIPEVAC_TEST_PG not set: skipped");
        return;
    };
    let db = common::postgres(&base).await;
    let s = store::open(&db.url).await.unwrap();
    // It polls once a day: only the NOTIFY of each submission can start these jobs.
    let mut w = start_worker_polling(&db.url, "listener", "30", "86400").await;
    let ids: Vec<String> = (0..3).map(|i| format!("n{i}")).collect();
    let mut sc: Value = serde_json::from_str(&room(1)).unwrap();
    sc["population"]["groups"][0]["count"] = json!(10);
    for id in &ids {
        submit(s.as_ref(), id, &sc.to_string()).await;
        all_done_once(&s, std::slice::from_ref(id)).await;
    }
    w.kill().await.unwrap();
}

/// The API alone (`serve --workers 0`), its base URL once it listens.
async fn start_api(url: &str) -> (Child, String) {
    let mut api = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--workers",
            "0",
            "--db",
            url,
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .kill_on_drop(true)
        .spawn()
        .unwrap();
    let mut lines = tokio::io::BufReader::new(api.stdout.take().unwrap()).lines();
    let line = lines.next_line().await.unwrap().unwrap_or_default();
    let base = line
        .strip_prefix("shipevac: listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_string();
    (api, base)
}

/// Read a server-sent event stream alongside, to its end, as text.
fn read_events(client: &reqwest::Client, url: String) -> tokio::task::JoinHandle<String> {
    let client = client.clone();
    tokio::spawn(async move {
        let mut r = client.get(url).send().await.unwrap();
        let mut text = String::new();
        while let Some(chunk) = r.chunk().await.unwrap() {
            text.push_str(&String::from_utf8_lossy(&chunk));
        }
        text
    })
}

/// The data of the last event of a stream's text.
fn last_event(text: &str) -> Value {
    let last = text
        .lines()
        .filter_map(|l| l.strip_prefix("data:"))
        .next_back()
        .unwrap_or_else(|| panic!("no event: {text:?}"));
    serde_json::from_str(last.trim()).unwrap()
}

/// Who ran each attempt of a job, and how it ended.
async fn attempt_log(s: &dyn Store, id: &str) -> Vec<(String, Option<String>)> {
    s.attempts(id)
        .await
        .unwrap()
        .into_iter()
        .map(|a| (a.worker, a.outcome))
        .collect()
}

/// A sweep of 8 grid points (one sea state × 2 speeds × 4 headings) around the IMO
/// test-4 room with 30 people and 3 runs per option: 8 parts of 3 runs, each a second
/// or so on one thread, so a worker can be caught in the middle of one.
/// Eight parts of 24 runs of 30 people: ≈ 0.7 s each on an idle core, so a part seen
/// running is still running when the test kills or cancels it a few ms later (at 3 runs,
/// 0.1 s a part, it could end in between).
fn eight_point_sweep() -> Value {
    let mut sc: Value = serde_json::from_str(&room(24)).unwrap();
    sc["population"]["groups"][0]["count"] = json!(30);
    sc["time_limit_s"] = json!(120);
    sc["seed"] = json!(5);
    json!({
        "name": "e2e", "scenario": sc, "sea_points": [6],
        "speeds_kn": [0, 12], "headings_deg": [0, 60, 90, 150],
    })
}

/// Who finished each part: exactly one `done` attempt per part, the workers of those.
async fn parts_done_once(s: &dyn Store, question: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for p in s.parts(question).await.unwrap() {
        assert_eq!(p.status, JobStatus::Done, "{p:?}");
        let done: Vec<_> = s
            .attempts(&p.id)
            .await
            .unwrap()
            .into_iter()
            .filter(|a| a.outcome.as_deref() == Some("done"))
            .collect();
        assert_eq!(done.len(), 1, "{}: {done:?}", p.id);
        out.push((p.id, done[0].worker.clone()));
    }
    out
}

/// The API and two worker processes on one database: a sweep's parts are shared by
/// both workers, one of them is SIGKILLed in the middle of a part, the other takes that
/// part when its lease runs out, every part is done exactly once, the sweep's event
/// stream counts parts to the end, and the result is exactly the CLI's for the same
/// request (`shipevac::sweep::run`, the `shipevac sweep` path).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweeps_parts_are_shared_by_two_workers_and_survive_a_sigkill_mid_part() {
    let db = common::shared_database().await;
    let s = store::open(&db.url).await.unwrap();
    let (mut api, base) = start_api(&db.url).await;
    let client = reqwest::Client::new();
    let req = eight_point_sweep();
    let r = client
        .post(format!("{base}/api/v1/sweeps"))
        .json(&req)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let b: Value = r.json().await.unwrap();
    let id = b["id"].as_str().unwrap().to_string();
    let question = b["jobs"][0].as_str().unwrap().to_string();
    // The event stream, read alongside until its `end`.
    let events = read_events(&client, format!("{base}/api/v1/sweeps/{id}/events"));
    let mut doomed = start_worker(&db.url, "doomed", "2").await;
    let mut other = start_worker(&db.url, "other", "2").await;
    // Kill the doomed worker once it has done a part and is in the middle of another.
    let victim = common::eventually("the doomed worker to be inside its second part", || {
        let (s, q) = (s.clone(), question.clone());
        async move {
            let mut done = false;
            let mut running = None;
            for p in s.parts(&q).await.unwrap() {
                let a = s.attempts(&p.id).await.unwrap();
                let Some(last) = a.last().filter(|a| a.worker == "doomed") else {
                    continue;
                };
                match (p.status, last.outcome.as_deref()) {
                    (JobStatus::Done, Some("done")) => done = true,
                    (JobStatus::Running, None) => running = Some(p.id.clone()),
                    _ => {}
                }
            }
            if done { running } else { None }
        }
    })
    .await;
    doomed.kill().await.unwrap(); // SIGKILL: no requeue, no last heartbeat
    let job = common::eventually("the sweep's question to finish", || {
        let s = s.clone();
        let q = question.clone();
        async move {
            let j = s.job(&q).await.unwrap().unwrap();
            j.status.is_final().then_some(j)
        }
    })
    .await;
    assert_eq!(job.status, JobStatus::Done, "{}: {job:?}", db.label);
    let doers = parts_done_once(s.as_ref(), &question).await;
    assert_eq!(
        doers.len(),
        8,
        "{}: one part per grid point: {doers:?}",
        db.label
    );
    for w in ["doomed", "other"] {
        assert!(
            doers.iter().any(|(_, d)| d == w),
            "{}: {w} finished no part: {doers:?}",
            db.label
        );
    }
    // The killed part: lost with the doomed worker, then done once by the other.
    let who = attempt_log(s.as_ref(), &victim).await;
    assert_eq!(
        who,
        [
            ("doomed".into(), None),
            ("other".into(), Some("done".into()))
        ],
        "{}: {victim}",
        db.label
    );
    // The question's own attempts: its plan queued the parts, its join stored the result.
    let outcomes: Vec<_> = s
        .attempts(&question)
        .await
        .unwrap()
        .into_iter()
        .filter_map(|a| a.outcome)
        .collect();
    assert_eq!(outcomes, ["parts", "done"], "{}", db.label);

    // The result is the CLI's, number for number.
    let stored: Value = client
        .get(format!("{base}/api/v1/scenarios/{question}/result"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let (cli_req, ship) = {
        let req: shipevac::service::sweeps::SweepRequest =
            serde_json::from_value(req.clone()).unwrap();
        let shipevac::scenario::ShipRef::Inline(ship) = &req.scenario.ship else {
            panic!("the room's ship is inline");
        };
        let ship = (**ship).clone();
        (req, ship)
    };
    let cli = tokio::task::spawn_blocking(move || {
        shipevac::sweep::run(
            &cli_req.scenario,
            &ship,
            &cli_req.grid(),
            &cli_req.advice,
            &|_, _| {},
        )
        .unwrap()
    })
    .await
    .unwrap();
    assert_eq!(
        stored["points"],
        serde_json::to_value(&cli.grid).unwrap(),
        "{}",
        db.label
    );
    assert_eq!(
        stored["advice"],
        serde_json::to_value(&cli.advice[0]).unwrap()
    );
    assert_eq!(stored["runs"], 8 * 24);

    // The stream counted parts up to all 8 done and ended.
    let text = events.await.unwrap();
    let last = last_event(&text);
    assert_eq!(
        (&last["status"], &last["parts_done"], &last["parts_known"]),
        (&json!("done"), &json!(8), &json!(8)),
        "{text}"
    );
    assert!(text.contains("event: end"), "{text}");
    other.kill().await.unwrap();
    api.kill().await.unwrap();
}

/// Cancelling a sweep through the API cancels its parts, queued and running, in every
/// worker process: none is done afterwards and the worker goes idle.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelling_a_sweep_cancels_its_parts_in_the_worker_processes() {
    let db = common::shared_database().await;
    let s = store::open(&db.url).await.unwrap();
    let (mut api, base) = start_api(&db.url).await;
    let client = reqwest::Client::new();
    let b: Value = client
        .post(format!("{base}/api/v1/sweeps"))
        .json(&eight_point_sweep())
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let id = b["id"].as_str().unwrap().to_string();
    let question = b["jobs"][0].as_str().unwrap().to_string();
    let mut w = start_worker(&db.url, "solo", "30").await;
    common::eventually("a part to run", || {
        let (s, q) = (s.clone(), question.clone());
        async move {
            let parts = s.parts(&q).await.unwrap();
            parts
                .iter()
                .any(|p| p.status == JobStatus::Running)
                .then_some(())
        }
    })
    .await;
    let r = client
        .delete(format!("{base}/api/v1/sweeps/{id}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["points"][0]["status"], "cancelled", "{v}");
    // The worker stops its part at its next heartbeat, writes nothing, and is free for
    // the next job.
    submit(s.as_ref(), "after", &{
        let mut sc: Value = serde_json::from_str(&room(1)).unwrap();
        sc["population"]["groups"][0]["count"] = json!(10);
        sc.to_string()
    })
    .await;
    all_done_once(&s, &["after".to_string()]).await;
    let parts = s.parts(&question).await.unwrap();
    assert_eq!(parts.len(), 8, "{}", db.label);
    assert!(
        parts
            .iter()
            .all(|p| p.status == JobStatus::Cancelled && p.report.is_none()),
        "{}: {parts:?}",
        db.label
    );
    let again = client
        .delete(format!("{base}/api/v1/sweeps/{id}"))
        .send()
        .await
        .unwrap();
    assert_eq!(again.status().as_u16(), 409);
    w.kill().await.unwrap();
    api.kill().await.unwrap();
}

/// `serve` and `worker` with their log piped (not a terminal) write plain text: no ANSI
/// colour codes in a log file or a collector.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_piped_log_has_no_colour_codes() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("log.db");
    for (args, ready) in [
        (
            vec!["serve", "--addr", "127.0.0.1:0", "--workers", "1"],
            "shipevac: listening on ",
        ),
        (
            vec!["worker", "--threads", "1", "--name", "w"],
            "shipevac: worker w ready",
        ),
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_shipevac"))
            .args(&args)
            .arg("--db")
            .arg(&db)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .kill_on_drop(true)
            .spawn()
            .unwrap();
        let mut lines = tokio::io::BufReader::new(child.stdout.take().unwrap()).lines();
        let line = lines.next_line().await.unwrap().unwrap_or_default();
        assert!(line.starts_with(ready), "{args:?}: {line:?}");
        // Wait for the first INFO line on stderr (a loaded machine may be slow to write it)
        // before stopping the process, then read its log to the end.
        let mut err = tokio::io::BufReader::new(child.stderr.take().unwrap()).lines();
        let mut log = String::new();
        while let Some(l) = err.next_line().await.unwrap() {
            log.push_str(&l);
            log.push('\n');
            if l.contains("INFO") {
                break;
            }
        }
        std::process::Command::new("kill")
            .args(["-TERM", &child.id().unwrap().to_string()])
            .status()
            .unwrap();
        while let Some(l) = err.next_line().await.unwrap() {
            log.push_str(&l);
            log.push('\n');
        }
        child.wait().await.unwrap();
        assert!(log.contains("INFO"), "{args:?} logged: {log:?}");
        assert!(
            !log.contains('\u{1b}'),
            "{args:?} logged escape codes: {log:?}"
        );
    }
}
