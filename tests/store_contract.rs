//! The `Store` contract, run against every back-end (SQLite always, PostgreSQL when
//! `SHIPEVAC_TEST_PG` is set): claims, leases, exactly-once results, cancel,
//! idempotency, progress, sweeps. No test sleeps for a duration and asserts: a lease
//! that must run out is waited for by polling.

mod common;

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Duration;

use shipevac::service::store::{self, JobStatus, NewScenario, ReportParts, Store, StoreError};

const HOUR: Duration = Duration::from_secs(3600);

async fn stores() -> Vec<(common::Db, Arc<dyn Store>)> {
    let mut out = Vec::new();
    for db in common::databases().await {
        let s = store::open(&db.url).await.unwrap();
        out.push((db, s));
    }
    out
}

async fn submit(s: &dyn Store, id: &str) {
    let sc = NewScenario {
        id,
        name: "n",
        body: "{}",
        idempotency_key: None,
    };
    s.submit(sc, 1000).await.unwrap();
}

fn report(text: &str) -> ReportParts {
    ReportParts {
        report: text.into(),
        ..ReportParts::default()
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn claims_take_the_oldest_job_and_each_job_once() {
    for (db, s) in stores().await {
        for i in 0..3 {
            submit(s.as_ref(), &format!("j{i}")).await;
        }
        for i in 0..3 {
            let c = s.claim("w", HOUR).await.unwrap().unwrap();
            assert_eq!(
                (c.id.as_str(), c.attempt),
                (&*format!("j{i}"), 1),
                "{}",
                db.label
            );
            assert_eq!(c.body, "{}");
        }
        assert!(s.claim("w", HOUR).await.unwrap().is_none(), "{}", db.label);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_claimers_never_share_a_job() {
    for (db, s) in stores().await {
        for i in 0..40 {
            submit(s.as_ref(), &format!("j{i:02}")).await;
        }
        let tasks: Vec<_> = (0..8)
            .map(|w| {
                let s = s.clone();
                tokio::spawn(async move {
                    let mut got = Vec::new();
                    while let Some(c) = s.claim(&format!("w{w}"), HOUR).await.unwrap() {
                        got.push(c.id);
                    }
                    got
                })
            })
            .collect();
        let mut all = Vec::new();
        for t in tasks {
            all.extend(t.await.unwrap());
        }
        let distinct: HashSet<_> = all.iter().collect();
        assert_eq!(all.len(), 40, "{}", db.label);
        assert_eq!(distinct.len(), 40, "{}", db.label);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dead_workers_job_is_claimed_again_when_its_lease_ends_and_done_once() {
    for (db, s) in stores().await {
        let l = db.label;
        submit(s.as_ref(), "j").await;
        let a = s
            .claim("worker-a", Duration::from_millis(200))
            .await
            .unwrap()
            .unwrap();
        assert_eq!(a.attempt, 1);
        // worker-a dies: no more heartbeats. worker-b gets the job once the lease ends.
        let b = common::eventually("the lease to run out", || {
            let s = s.clone();
            async move { s.claim("worker-b", HOUR).await.unwrap() }
        })
        .await;
        assert_eq!((b.id.as_str(), b.attempt), ("j", 2), "{l}");
        // worker-a comes back from the dead: every write of its attempt is refused.
        assert!(!s.heartbeat("j", 1, 0.9, HOUR).await.unwrap(), "{l}");
        assert!(
            !s.finish_done("j", 1, &report("stale")).await.unwrap(),
            "{l}"
        );
        assert!(!s.finish_failed("j", 1, "stale").await.unwrap(), "{l}");
        s.requeue("j", 1).await.unwrap();
        assert_eq!(
            s.job("j").await.unwrap().unwrap().status,
            JobStatus::Running
        );
        // worker-b's result is written; a second writer of the same attempt is refused.
        assert!(s.heartbeat("j", 2, 0.5, HOUR).await.unwrap(), "{l}");
        assert!(
            s.finish_done("j", 2, &report("fresh")).await.unwrap(),
            "{l}"
        );
        assert!(
            !s.finish_done("j", 2, &report("again")).await.unwrap(),
            "{l}"
        );
        let job = s.job("j").await.unwrap().unwrap();
        assert_eq!((job.status, job.attempts), (JobStatus::Done, 2), "{l}");
        let r = s.result("j", store::Part::Report).await.unwrap();
        assert_eq!(r, Some(Some("fresh".into())), "{l}");
        let att = s.attempts("j").await.unwrap();
        let who: Vec<_> = att
            .iter()
            .map(|a| (a.attempt, a.worker.as_str(), a.outcome.as_deref()))
            .collect();
        assert_eq!(
            who,
            [(1, "worker-a", None), (2, "worker-b", Some("done"))],
            "{l}"
        );
        assert!(s.claim("worker-c", Duration::ZERO).await.unwrap().is_none());
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_heartbeat_keeps_the_job() {
    for (db, s) in stores().await {
        submit(s.as_ref(), "j").await;
        // A lease that has already run out, renewed for an hour before anyone looks.
        s.claim("a", Duration::from_millis(1))
            .await
            .unwrap()
            .unwrap();
        assert!(
            s.heartbeat("j", 1, 0.25, HOUR).await.unwrap(),
            "{}",
            db.label
        );
        assert!(s.claim("b", HOUR).await.unwrap().is_none(), "{}", db.label);
        assert_eq!(s.recover().await.unwrap(), 0, "{}", db.label);
        let job = s.job("j").await.unwrap().unwrap();
        assert_eq!(job.progress, 0.25);
        // Progress never goes back.
        assert!(s.heartbeat("j", 1, 0.1, HOUR).await.unwrap());
        assert_eq!(s.job("j").await.unwrap().unwrap().progress, 0.25);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn recover_requeues_only_expired_leases() {
    for (db, s) in stores().await {
        submit(s.as_ref(), "live").await;
        submit(s.as_ref(), "dead").await;
        s.claim("a", HOUR).await.unwrap().unwrap();
        s.claim("b", Duration::from_millis(1))
            .await
            .unwrap()
            .unwrap();
        let n = common::eventually("the short lease to run out", || {
            let s = s.clone();
            async move { Some(s.recover().await.unwrap()).filter(|&n| n > 0) }
        })
        .await;
        assert_eq!(n, 1, "{}", db.label);
        assert_eq!(
            s.job("live").await.unwrap().unwrap().status,
            JobStatus::Running
        );
        assert_eq!(
            s.job("dead").await.unwrap().unwrap().status,
            JobStatus::Queued
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_stops_queued_and_running_jobs() {
    for (db, s) in stores().await {
        let l = db.label;
        submit(s.as_ref(), "q").await;
        submit(s.as_ref(), "r").await;
        let before = s.cancel("q").await.unwrap().unwrap();
        assert_eq!(before.status, JobStatus::Queued);
        let c = s.claim("w", HOUR).await.unwrap().unwrap();
        assert_eq!(c.id, "r", "{l}");
        s.cancel("r").await.unwrap().unwrap();
        assert!(!s.heartbeat("r", 1, 0.5, HOUR).await.unwrap(), "{l}");
        assert!(!s.finish_done("r", 1, &report("x")).await.unwrap(), "{l}");
        for id in ["q", "r"] {
            assert_eq!(
                s.job(id).await.unwrap().unwrap().status,
                JobStatus::Cancelled
            );
        }
        assert_eq!(s.result("r", store::Part::Report).await.unwrap(), None);
        // The attempt that was running ends as cancelled, not open as a lost worker's.
        let log = s.attempts("r").await.unwrap();
        assert_eq!(log.len(), 1, "{l}");
        assert_eq!(log[0].outcome.as_deref(), Some("cancelled"), "{l}");
        assert!(log[0].finished_ms.is_some(), "{l}");
        assert!(s.attempts("q").await.unwrap().is_empty(), "{l}");
        assert!(s.cancel("nope").await.unwrap().is_none());
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn requeue_and_failure_end_the_attempt() {
    for (db, s) in stores().await {
        let l = db.label;
        submit(s.as_ref(), "j").await;
        s.claim("a", HOUR).await.unwrap().unwrap();
        s.requeue("j", 1).await.unwrap();
        assert_eq!(s.job("j").await.unwrap().unwrap().status, JobStatus::Queued);
        let c = s.claim("b", HOUR).await.unwrap().unwrap();
        assert_eq!(c.attempt, 2, "{l}");
        assert!(s.finish_failed("j", 2, "boom").await.unwrap(), "{l}");
        let job = s.job("j").await.unwrap().unwrap();
        assert_eq!(job.status, JobStatus::Failed);
        assert_eq!(job.error.as_deref(), Some("boom"));
        let outcomes: Vec<_> = s
            .attempts("j")
            .await
            .unwrap()
            .into_iter()
            .map(|a| a.outcome)
            .collect();
        assert_eq!(
            outcomes,
            [Some("requeued".into()), Some("failed".into())],
            "{l}"
        );
        let counts = s.counts().await.unwrap();
        assert!(counts.contains(&(JobStatus::Failed, 1)), "{l}: {counts:?}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idempotency_keys_and_the_queue_limit() {
    for (db, s) in stores().await {
        let l = db.label;
        let sc = |id, body| NewScenario {
            id,
            name: "n",
            body,
            idempotency_key: Some("k"),
        };
        let (first, created) = s.submit(sc("a", "{}"), 10).await.unwrap();
        assert!(created, "{l}");
        let (again, created) = s.submit(sc("b", "{}"), 10).await.unwrap();
        assert!(!created, "{l}");
        assert_eq!(again.id, first.id);
        let e = s.submit(sc("c", "{\"x\":1}"), 10).await.unwrap_err();
        assert!(matches!(e, StoreError::IdempotencyMismatch(_)), "{l}: {e}");
        submit(s.as_ref(), "d").await;
        let full = NewScenario {
            id: "e",
            name: "n",
            body: "{}",
            idempotency_key: None,
        };
        let e = s.submit(full, 2).await.unwrap_err();
        assert!(
            matches!(
                e,
                StoreError::QueueFull {
                    queued: 2,
                    limit: 2
                }
            ),
            "{l}: {e}"
        );
        let points: Vec<_> = (0..3)
            .map(|i| (format!("p{i}"), "p".into(), "{}".into()))
            .collect();
        let e = s
            .submit_sweep("s", "{}", &points, 4, None)
            .await
            .unwrap_err();
        assert!(matches!(e, StoreError::QueueFull { .. }), "{l}: {e}");
        assert!(s.sweep("s").await.unwrap().is_none(), "{l}: all or nothing");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweeps_points_are_queued_in_order_and_report_back() {
    for (db, s) in stores().await {
        let l = db.label;
        let points: Vec<_> = (0..3)
            .map(|i| (format!("p{i}"), format!("point {i}"), "{}".into()))
            .collect();
        s.submit_sweep("s", "{\"grid\":1}", &points, 100, None)
            .await
            .unwrap();
        let c = s.claim("w", HOUR).await.unwrap().unwrap();
        assert_eq!(c.id, "p0", "{l}");
        assert!(s.finish_done("p0", 1, &report("r0")).await.unwrap());
        let (body, pts) = s.sweep("s").await.unwrap().unwrap();
        assert_eq!(body, "{\"grid\":1}");
        let got: Vec<_> = pts
            .iter()
            .map(|p| (p.index, p.job.status, p.report.clone()))
            .collect();
        assert_eq!(
            got,
            [
                (0, JobStatus::Done, Some("r0".into())),
                (1, JobStatus::Queued, None),
                (2, JobStatus::Queued, None)
            ],
            "{l}"
        );
        assert_eq!(pts[1].job.sweep_id.as_deref(), Some("s"));
        let d = s.durations().await.unwrap();
        assert_eq!(d.count, 1, "{l}");
        s.ping().await.unwrap();
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_that_keeps_losing_its_worker_fails_after_max_attempts_and_is_never_claimed() {
    for (db, s) in stores().await {
        let l = db.label;
        submit(s.as_ref(), "poison").await;
        // Three workers in a row die mid-run (no heartbeat, no outcome).
        for attempt in 1..=3 {
            let c = common::eventually("the lease to run out", || {
                let s = s.clone();
                async move {
                    s.claim_limited("doomed", Duration::from_millis(1), 3)
                        .await
                        .unwrap()
                }
            })
            .await;
            assert_eq!((c.id.as_str(), c.attempt), ("poison", attempt), "{l}");
        }
        // Once the third lease runs out, a claim fails the job with the reason instead of
        // running it a fourth time, and finds nothing else to do.
        common::eventually("the poison job to fail", || {
            let s = s.clone();
            async move {
                assert!(s.claim_limited("w", HOUR, 3).await.unwrap().is_none());
                let job = s.job("poison").await.unwrap().unwrap();
                (job.status == JobStatus::Failed).then_some(())
            }
        })
        .await;
        let job = s.job("poison").await.unwrap().unwrap();
        assert_eq!(job.status, JobStatus::Failed, "{l}");
        assert!(
            job.error.as_deref().unwrap_or("").contains("3 attempts"),
            "{l}: {job:?}"
        );
        assert!(s.claim("w", Duration::ZERO).await.unwrap().is_none(), "{l}");
        let outcomes: Vec<_> = s
            .attempts("poison")
            .await
            .unwrap()
            .into_iter()
            .map(|a| a.outcome)
            .collect();
        assert_eq!(
            outcomes,
            [None, None, None, Some("failed".to_string())],
            "{l}"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn graceful_requeues_do_not_count_as_lost_attempts() {
    for (db, s) in stores().await {
        let l = db.label;
        submit(s.as_ref(), "j").await;
        for attempt in 1..=5 {
            let c = s.claim_limited("w", HOUR, 2).await.unwrap().unwrap();
            assert_eq!(c.attempt, attempt, "{l}");
            s.requeue("j", attempt).await.unwrap();
        }
        assert_eq!(
            s.job("j").await.unwrap().unwrap().status,
            JobStatus::Queued,
            "{l}"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweep_with_an_idempotency_key_is_queued_once() {
    for (db, s) in stores().await {
        let l = db.label;
        let points: Vec<_> = (0..2)
            .map(|i| (format!("p{i}"), format!("point {i}"), "{}".into()))
            .collect();
        let again: Vec<_> = (0..2)
            .map(|i| (format!("q{i}"), format!("point {i}"), "{}".into()))
            .collect();
        let first = s
            .submit_sweep("s1", "{\"g\":1}", &points, 100, Some("k"))
            .await
            .unwrap();
        assert_eq!(first, ("s1".to_string(), true), "{l}");
        let replay = s
            .submit_sweep("s2", "{\"g\":1}", &again, 100, Some("k"))
            .await
            .unwrap();
        assert_eq!(replay, ("s1".to_string(), false), "{l}");
        assert!(
            s.job("q0").await.unwrap().is_none(),
            "{l}: nothing new queued"
        );
        let e = s
            .submit_sweep("s3", "{\"g\":2}", &again, 100, Some("k"))
            .await
            .unwrap_err();
        assert!(matches!(e, StoreError::IdempotencyMismatch(_)), "{l}: {e}");
    }
}

fn motion_record(id: &str, name: &str, csv: &str, created_ms: i64) -> store::StoredMotionRecord {
    store::StoredMotionRecord {
        meta: store::MotionRecordMeta {
            id: id.into(),
            name: name.into(),
            sha256: format!("sha-of-{csv}"),
            bytes: csv.len() as i64,
            summary: "{\"rows\":2}".into(),
            created_ms,
        },
        csv: csv.into(),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_motion_record_is_stored_once_read_back_whole_and_never_updated() {
    for (db, s) in stores().await {
        let l = db.label;
        let a = motion_record("r1", "bridge MRU", "t,roll,pitch,heave\n0,0,0,0\n", 2);
        let b = motion_record("r0", "aft MRU", "t,roll,pitch,heave\n0,0.1,0,0\n", 1);
        assert!(s.insert_motion_record(&a).await.unwrap(), "{l}");
        assert!(s.insert_motion_record(&b).await.unwrap(), "{l}");
        // The same id again writes nothing, and the first text stays.
        let mut other = a.clone();
        other.csv = "t,roll,pitch,heave\n9,9,9,9\n".into();
        assert!(!s.insert_motion_record(&other).await.unwrap(), "{l}");
        assert_eq!(s.motion_record("r1").await.unwrap(), Some(a.clone()), "{l}");
        assert_eq!(
            s.motion_record_meta("r1").await.unwrap(),
            Some(a.meta.clone()),
            "{l}"
        );
        assert_eq!(s.motion_record("nope").await.unwrap(), None, "{l}");
        assert_eq!(s.motion_record_meta("nope").await.unwrap(), None, "{l}");
        // Oldest first, without the CSV.
        assert_eq!(
            s.motion_records().await.unwrap(),
            vec![b.meta.clone(), a.meta.clone()],
            "{l}"
        );
        // The database itself refuses to change a stored record.
        let update = "UPDATE motion_records SET csv = 'x' WHERE id = 'r1'";
        let refused = if l == "sqlite" {
            let path = db.url.trim_start_matches("sqlite://");
            let opts = sqlx::sqlite::SqliteConnectOptions::new().filename(path);
            let pool = sqlx::SqlitePool::connect_with(opts).await.unwrap();
            let r = sqlx::query(update)
                .execute(&pool)
                .await
                .map(|r| r.rows_affected());
            pool.close().await;
            r
        } else {
            let pool = sqlx::PgPool::connect(&db.url).await.unwrap();
            let r = sqlx::query(update)
                .execute(&pool)
                .await
                .map(|r| r.rows_affected());
            pool.close().await;
            r
        };
        let e = refused.expect_err(l);
        assert!(e.to_string().contains("immutable"), "{l}: {e}");
        assert_eq!(s.motion_record("r1").await.unwrap(), Some(a), "{l}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_history_pages_scenarios_and_sweeps_newest_first_with_filters() {
    use store::{HistoryKind, HistoryQuery};
    for (db, s) in stores().await {
        let l = db.label;
        let put = |id: &'static str, body: String| {
            let s = s.clone();
            async move {
                s.submit(
                    NewScenario {
                        id,
                        name: id,
                        body: &body,
                        idempotency_key: None,
                    },
                    1000,
                )
                .await
                .unwrap();
            }
        };
        put(
            "a",
            r#"{"ship":"builtin:x","sea":{"points":5},"speed_kn":15.0,"heading_deg":30.0}"#.into(),
        )
        .await;
        put(
            "b",
            r#"{"ship":{"name":"Room","decks":[]},"sea":{"hs_m":2.5,"tp_s":8.0}}"#.into(),
        )
        .await;
        put(
            "c",
            r#"{"ship":"ship:1","sea":{"record":{"csv":"t,roll\n0,0\n","name":"mru"}}}"#.into(),
        )
        .await;
        // Not JSON: listed, with nothing read from it, rather than failing the page.
        put("d", "not json".into()).await;
        let points: Vec<_> = (0..2)
            .map(|i| (format!("p{i}"), format!("point {i}"), "{}".into()))
            .collect();
        s.submit_sweep(
            "w",
            r#"{"name":"grid","scenario":{"ship":"builtin:x","speed_kn":10.0},"sea_points":[3,5],"speeds_kn":[5.0],"headings_deg":[0.0,90.0]}"#,
            &points,
            100,
            None,
        )
        .await
        .unwrap();
        // d is cancelled; a, b and the first sweep point run (b's report is not JSON);
        // c is claimed and still running; the second sweep point waits.
        s.cancel("d").await.unwrap();
        let mut claimed = Vec::new();
        for _ in 0..4 {
            let c = s.claim("w", HOUR).await.unwrap().unwrap();
            claimed.push(c.id.clone());
            let text = match c.id.as_str() {
                "a" => r#"{"summary":{"evacuation_time_s":{"p95":123.5}}}"#,
                "p0" => r#"{"advice":{"best_p95_s":90.0}}"#,
                "c" => continue,
                _ => "not json either",
            };
            assert!(
                s.finish_done(&c.id, c.attempt, &report(text))
                    .await
                    .unwrap()
            );
        }
        assert_eq!(claimed, ["a", "b", "c", "p0"], "{l}: FIFO");
        let all = |q: HistoryQuery| {
            let s = s.clone();
            async move { s.history(&q).await.unwrap() }
        };
        let q = |limit| HistoryQuery {
            limit,
            ..HistoryQuery::default()
        };
        let full = all(q(50)).await;
        let ids: HashSet<&str> = full.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(
            ids,
            HashSet::from(["a", "b", "c", "d", "w"]),
            "{l}: sweep points are not listed apart"
        );
        for pair in full.windows(2) {
            assert!(
                (pair[0].created_ms, &pair[0].id) > (pair[1].created_ms, &pair[1].id),
                "{l}: newest first, then by id: {full:?}"
            );
        }
        let by = |id: &str| full.iter().find(|e| e.id == id).unwrap().clone();
        let (a, b, c, d, w) = (by("a"), by("b"), by("c"), by("d"), by("w"));
        assert_eq!(
            (a.kind, a.status),
            (HistoryKind::Scenario, JobStatus::Done),
            "{l}"
        );
        assert_eq!(a.ship.as_deref(), Some("builtin:x"), "{l}");
        assert_eq!(
            (a.sea_points, a.speed_kn, a.heading_deg),
            (Some(5.0), Some(15.0), Some(30.0))
        );
        assert_eq!(a.p95_s, Some(123.5), "{l}");
        assert!(a.finished_ms.is_some());
        assert_eq!(
            (b.ship.as_deref(), b.ship_name.as_deref()),
            (None, Some("Room")),
            "{l}"
        );
        assert_eq!(
            (b.hs_m, b.tp_s, b.p95_s),
            (Some(2.5), Some(8.0), None),
            "{l}"
        );
        assert_eq!(c.record.as_deref(), Some("mru"), "{l}");
        assert_eq!(
            c.status,
            JobStatus::Running,
            "{l}: c is claimed but not done"
        );
        assert_eq!(
            (d.status, d.ship.clone(), d.jobs_final),
            (JobStatus::Cancelled, None, 1),
            "{l}"
        );
        assert_eq!(
            (w.kind, w.name.as_str()),
            (HistoryKind::Sweep, "grid"),
            "{l}"
        );
        assert_eq!(
            w.status,
            JobStatus::Running,
            "{l}: one point done, one queued"
        );
        assert_eq!((w.jobs, w.jobs_final, w.p95_s), (2, 1, Some(90.0)), "{l}");
        assert_eq!(w.finished_ms, None, "{l}");
        let list =
            |t: &Option<String>| serde_json::from_str::<Vec<f64>>(t.as_deref().unwrap()).unwrap();
        assert_eq!(list(&w.sea_list), [3.0, 5.0], "{l}");
        assert_eq!(list(&w.heading_list), [0.0, 90.0], "{l}");
        assert_eq!(w.speed_kn, Some(10.0));
        assert!((w.progress - 0.5).abs() < 1e-9, "{l}: {}", w.progress);
        // The sweep finishes: done, its best option the lower of the two.
        let c2 = s.claim("w", HOUR).await.unwrap().unwrap();
        assert_eq!(c2.id, "p1", "{l}");
        assert!(
            s.finish_done(
                "p1",
                c2.attempt,
                &report(r#"{"advice":{"best_p95_s":80.0}}"#)
            )
            .await
            .unwrap()
        );
        let w = all(q(50)).await.into_iter().find(|e| e.id == "w").unwrap();
        assert_eq!(
            (w.status, w.jobs_final, w.p95_s),
            (JobStatus::Done, 2, Some(80.0)),
            "{l}"
        );
        assert!(w.finished_ms.is_some(), "{l}");

        // Pages of two by the cursor give the full list in order.
        let full = all(q(50)).await;
        let mut paged = Vec::new();
        let mut before = None;
        loop {
            let page = all(HistoryQuery {
                limit: 2,
                before: before.clone(),
                ..HistoryQuery::default()
            })
            .await;
            assert!(page.len() <= 2, "{l}");
            let Some(last) = page.last() else { break };
            before = Some((last.created_ms, last.id.clone()));
            paged.extend(page);
        }
        assert_eq!(paged, full, "{l}");
        // Filters.
        let ids = |v: Vec<store::HistoryEntry>| v.into_iter().map(|e| e.id).collect::<HashSet<_>>();
        let ship = all(HistoryQuery {
            limit: 50,
            ship: Some("builtin:x".into()),
            ..HistoryQuery::default()
        })
        .await;
        assert_eq!(
            ids(ship),
            HashSet::from(["a".to_string(), "w".to_string()]),
            "{l}"
        );
        let done = all(HistoryQuery {
            limit: 50,
            status: Some(JobStatus::Done),
            ..HistoryQuery::default()
        })
        .await;
        assert_eq!(
            ids(done),
            HashSet::from(["a".to_string(), "b".to_string(), "w".to_string()]),
            "{l}"
        );
        let cancelled = all(HistoryQuery {
            limit: 50,
            status: Some(JobStatus::Cancelled),
            ship: Some("builtin:x".into()),
            ..HistoryQuery::default()
        })
        .await;
        assert!(cancelled.is_empty(), "{l}");
        assert_eq!(all(q(1)).await.len(), 1, "{l}");
    }
}

fn new_parts(parent: &str, n: usize) -> Vec<store::NewPart> {
    (0..n)
        .map(|i| store::NewPart {
            id: format!("{parent}.{i}"),
            name: format!("part {i}"),
            body: format!("{{\"part\":{i}}}"),
        })
        .collect()
}

/// A question with parts queued: the question parked and untouchable by its old
/// attempt, parts claimable in order and outside the queue limit, the question queued
/// again (exactly once, a new attempt) when the last part ends, its parts listed with
/// their results, and its sweep counting parts.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_questions_parts_run_as_jobs_and_the_last_to_end_queues_its_join() {
    for (db, s) in stores().await {
        let l = db.label;
        let points = vec![("q".to_string(), "question".to_string(), "{}".to_string())];
        s.submit_sweep("s", "{}", &points, 2, None).await.unwrap();
        let q = s.claim("planner", HOUR).await.unwrap().unwrap();
        assert_eq!((q.id.as_str(), q.attempt), ("q", 1), "{l}");
        assert!(
            s.enqueue_parts("q", 1, &new_parts("q", 3)).await.unwrap(),
            "{l}"
        );
        // Parked: still running, but its attempt may write nothing more.
        let job = s.job("q").await.unwrap().unwrap();
        assert_eq!(job.status, JobStatus::Running, "{l}");
        assert!(!s.heartbeat("q", 1, 0.5, HOUR).await.unwrap(), "{l}");
        assert!(
            !s.finish_done("q", 1, &report("early")).await.unwrap(),
            "{l}"
        );
        assert!(
            !s.enqueue_parts("q", 1, &new_parts("x", 1)).await.unwrap(),
            "{l}"
        );
        s.requeue("q", 1).await.unwrap();
        assert_eq!(
            s.recover().await.unwrap(),
            0,
            "{l}: a parked job has no lease to lose"
        );
        // Three parts queued, yet the queue counts none of them against its limit.
        let other = NewScenario {
            id: "other",
            name: "n",
            body: "{}",
            idempotency_key: None,
        };
        s.submit(other, 1).await.unwrap();
        let att = s.attempts("q").await.unwrap();
        assert_eq!(att[0].outcome.as_deref(), Some("parts"), "{l}");
        let mut claimed = Vec::new();
        for _ in 0..3 {
            claimed.push(s.claim("w", HOUR).await.unwrap().unwrap());
        }
        let ids: Vec<_> = claimed.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["q.0", "q.1", "q.2"], "{l}");
        assert_eq!(claimed[1].body, "{\"part\":1}");
        // Two end; the question waits for the third.
        assert!(s.finish_done("q.0", 1, &report("r0")).await.unwrap());
        assert!(s.finish_done("q.2", 1, &report("r2")).await.unwrap());
        let (_, pts) = s.sweep("s").await.unwrap().unwrap();
        assert_eq!((pts[0].parts_known, pts[0].parts_done), (3, 2), "{l}");
        // The parts as jobs, by id: their state without their results.
        let jobs: Vec<_> = s
            .part_jobs("q")
            .await
            .unwrap()
            .into_iter()
            .map(|j| (j.id, j.status))
            .collect();
        assert_eq!(
            jobs,
            [
                ("q.0".into(), JobStatus::Done),
                ("q.1".into(), JobStatus::Running),
                ("q.2".into(), JobStatus::Done)
            ],
            "{l}"
        );
        assert!(s.part_jobs("other").await.unwrap().is_empty(), "{l}");
        assert_eq!(pts[0].job.status, JobStatus::Running, "{l}");
        assert!((pts[0].job.progress - 2.0 / 3.0).abs() < 1e-9, "{l}");
        assert!(s.finish_done("q.1", 1, &report("r1")).await.unwrap());
        // The last one queued the join: the oldest job in the queue, a new attempt.
        let j = s.claim("joiner", HOUR).await.unwrap().unwrap();
        assert_eq!((j.id.as_str(), j.attempt), ("q", 2), "{l}");
        let parts = s.parts("q").await.unwrap();
        let got: Vec<_> = parts
            .iter()
            .map(|p| (p.id.as_str(), p.status, p.report.as_deref()))
            .collect();
        assert_eq!(
            got,
            [
                ("q.0", JobStatus::Done, Some("r0")),
                ("q.1", JobStatus::Done, Some("r1")),
                ("q.2", JobStatus::Done, Some("r2"))
            ],
            "{l}"
        );
        assert!(
            s.finish_done("q", 2, &report("answer")).await.unwrap(),
            "{l}"
        );
        let who: Vec<_> = s
            .attempts("q")
            .await
            .unwrap()
            .into_iter()
            .map(|a| (a.worker, a.outcome))
            .collect();
        assert_eq!(
            who,
            [
                ("planner".into(), Some("parts".into())),
                ("joiner".into(), Some("done".into()))
            ],
            "{l}"
        );
        // Parts are not scenarios of the history.
        let page = s
            .history(&store::HistoryQuery {
                limit: 10,
                ..Default::default()
            })
            .await
            .unwrap();
        let listed: Vec<_> = page.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(listed, ["other", "s"], "{l}");
    }
}

/// Two parts ending at the same moment from two workers: exactly one join is queued
/// (neither may miss being the last, nor may both count as it).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn parts_ending_together_queue_one_join() {
    for (db, s) in stores().await {
        let l = db.label;
        for round in 0..20 {
            let q = format!("q{round}");
            let points = vec![(q.clone(), "question".to_string(), "{}".to_string())];
            s.submit_sweep(&format!("s{round}"), "{}", &points, 100, None)
                .await
                .unwrap();
            let c = s.claim("planner", HOUR).await.unwrap().unwrap();
            assert_eq!(c.id, q);
            assert!(s.enqueue_parts(&q, 1, &new_parts(&q, 2)).await.unwrap());
            let a = s.claim("a", HOUR).await.unwrap().unwrap();
            let b = s.claim("b", HOUR).await.unwrap().unwrap();
            let (s1, s2) = (s.clone(), s.clone());
            let t1 = tokio::spawn(async move { s1.finish_done(&a.id, 1, &report("a")).await });
            let t2 = tokio::spawn(async move { s2.finish_done(&b.id, 1, &report("b")).await });
            assert!(
                t1.await.unwrap().unwrap() && t2.await.unwrap().unwrap(),
                "{l}"
            );
            let j = s.claim("joiner", HOUR).await.unwrap();
            assert_eq!(
                j.map(|j| (j.id, j.attempt)),
                Some((q.clone(), 2)),
                "{l} {round}"
            );
            assert!(
                s.claim("joiner", HOUR).await.unwrap().is_none(),
                "{l} {round}"
            );
            assert!(s.finish_done(&q, 2, &report("done")).await.unwrap());
        }
    }
}

/// Cancelling a question cancels its parts, queued and running; a part that fails
/// still queues the join (which then fails the question with the part's reason).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_reaches_a_questions_parts_and_a_failed_part_still_queues_the_join() {
    for (db, s) in stores().await {
        let l = db.label;
        let points = vec![
            ("q".to_string(), "question".to_string(), "{}".to_string()),
            ("r".to_string(), "question".to_string(), "{}".to_string()),
        ];
        s.submit_sweep("s", "{}", &points, 100, None).await.unwrap();
        s.claim("w", HOUR).await.unwrap().unwrap();
        assert!(s.enqueue_parts("q", 1, &new_parts("q", 2)).await.unwrap());
        let r = s.claim("w", HOUR).await.unwrap().unwrap();
        assert_eq!(r.id, "r", "{l}");
        assert!(s.enqueue_parts("r", 1, &new_parts("r", 2)).await.unwrap());
        let running = s.claim("w", HOUR).await.unwrap().unwrap();
        assert_eq!(running.id, "q.0", "{l}");
        s.cancel("q").await.unwrap().unwrap();
        for id in ["q", "q.0", "q.1"] {
            let job = s.job(id).await.unwrap().unwrap();
            assert_eq!(job.status, JobStatus::Cancelled, "{l} {id}");
        }
        assert!(!s.heartbeat("q.0", 1, 0.5, HOUR).await.unwrap(), "{l}");
        assert!(!s.finish_done("q.0", 1, &report("x")).await.unwrap(), "{l}");
        // The running part's attempt ends as cancelled; the parked question's stays
        // `parts`.
        let log = s.attempts("q.0").await.unwrap();
        assert_eq!(log[0].outcome.as_deref(), Some("cancelled"), "{l}");
        let log = s.attempts("q").await.unwrap();
        assert_eq!(log[0].outcome.as_deref(), Some("parts"), "{l}");
        // The other question's parts: one fails, one is done; then its join is queued.
        let a = s.claim("w", HOUR).await.unwrap().unwrap();
        let b = s.claim("w", HOUR).await.unwrap().unwrap();
        assert_eq!((a.id.as_str(), b.id.as_str()), ("r.0", "r.1"), "{l}");
        assert!(s.finish_failed("r.0", 1, "bad option").await.unwrap());
        assert!(s.claim("w", HOUR).await.unwrap().is_none(), "{l}");
        assert!(s.finish_done("r.1", 1, &report("ok")).await.unwrap());
        let j = s.claim("w", HOUR).await.unwrap().unwrap();
        assert_eq!((j.id.as_str(), j.attempt), ("r", 2), "{l}");
        let parts = s.parts("r").await.unwrap();
        assert_eq!(parts[0].status, JobStatus::Failed, "{l}");
        assert_eq!(parts[0].error.as_deref(), Some("bad option"), "{l}");
    }
}

/// An assessment's job is listed as one, with the ship its body names.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_history_lists_an_assessment_as_one() {
    use store::{HistoryKind, HistoryQuery};
    for (db, s) in stores().await {
        let l = db.label;
        for (id, body) in [
            ("s1", r#"{"ship":"builtin:x","sea":{"points":5}}"#),
            (
                "a1",
                r#"{"job":"assessment","name":"n","ship":"builtin:x","request":{"runs":2},"part_runs":10}"#,
            ),
        ] {
            let new = NewScenario {
                id,
                name: id,
                body,
                idempotency_key: None,
            };
            s.submit(new, 10).await.unwrap();
        }
        let page = s
            .history(&HistoryQuery {
                limit: 10,
                ..HistoryQuery::default()
            })
            .await
            .unwrap();
        let mut kinds: Vec<_> = page
            .iter()
            .map(|e| (e.id.as_str(), e.kind, e.ship.as_deref()))
            .collect();
        kinds.sort_by_key(|k| k.0);
        assert_eq!(
            kinds,
            [
                ("a1", HistoryKind::Assessment, Some("builtin:x")),
                ("s1", HistoryKind::Scenario, Some("builtin:x"))
            ],
            "{l}"
        );
    }
}
