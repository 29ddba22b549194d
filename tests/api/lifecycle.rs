//! The real binary stopped and restarted: a job killed mid-run completes once after a
//! restart, a graceful stop and SIGTERM leave no job running.

use crate::support::*;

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
