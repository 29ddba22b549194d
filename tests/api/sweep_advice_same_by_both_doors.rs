//! The CLI's `sweep` and the API's sweeps advise alike: for the same base scenario, grid
//! and seed, `shipevac::sweep::run` and the `shipevac sweep` binary (the CLI path) and
//! the API's question and part jobs (`service::sweeps::Question::join`,
//! `service::sweeps::PartRef::run`, run and stored as the workers run and store them,
//! then read by `service::sweeps::view`) give the same p95 and
//! interval per point and the same paired advice, with a fixed number of replications
//! and with auto replications.

use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;

use serde_json::Value;
use shipevac::analysis::advice::AdviceSettings;
use shipevac::scenario::{AutoReplications, Replications, Scenario};
use shipevac::service::job_body::JobBody;
use shipevac::service::store::{Job, JobStatus, StoredPart, SweepPoint};
use shipevac::service::sweeps::{Join, SweepRequest, SweepView, view};
use shipevac::service::worker::split_report;
use shipevac::ship::Ship;

fn room(replications: Replications) -> (Scenario, Ship) {
    let (mut base, ship) =
        shipevac::files::load_scenario(Path::new("examples/verification/imo-04.json")).unwrap();
    base.population.groups[0].count = 10;
    base.replications = replications;
    base.seed = 11;
    (base, ship)
}

/// The API path as the workers take it: one job per sea state, its body stored as text
/// and parsed back; its joins (`Question::join`) over the parts stored so far, each
/// part's body and result stored as text and run as a worker runs it
/// (`PartRef::run`), rounds until the join gives the result, stored split as the
/// worker stores it and read by `view`.
fn api(req: &SweepRequest, ship: &Ship) -> SweepView {
    req.validate().unwrap();
    let stored: Vec<SweepPoint> = req
        .job_bodies()
        .into_iter()
        .enumerate()
        .map(|(i, (_, body))| {
            let id = format!("job{i}");
            let Ok(JobBody::SweepQuestion(q)) = JobBody::parse(&body) else {
                panic!("{body}")
            };
            let mut parts: Vec<StoredPart> = Vec::new();
            let report = loop {
                match q.join(&id, &parts).unwrap() {
                    Join::Done(r) => break r,
                    Join::Failed(m) => panic!("{m}"),
                    Join::Parts(new) => {
                        assert!(!new.is_empty());
                        // In reverse: the join must not depend on the order parts end.
                        for p in new.into_iter().rev() {
                            let Ok(JobBody::SweepPart(part)) = JobBody::parse(&p.body) else {
                                panic!("{}", p.body)
                            };
                            let r = part
                                .run(&q, ship, &|_| {}, &AtomicBool::new(false))
                                .unwrap();
                            parts.push(StoredPart {
                                id: p.id,
                                status: JobStatus::Done,
                                error: None,
                                body: p.body,
                                report: Some(split_report(r).report),
                            });
                        }
                    }
                }
            };
            let n = parts.len() as i64;
            SweepPoint {
                index: i as i64,
                job: Job {
                    id,
                    name: String::new(),
                    status: JobStatus::Done,
                    progress: 1.0,
                    error: None,
                    attempts: 1,
                    created_ms: 0,
                    started_ms: Some(0),
                    finished_ms: Some(0),
                    sweep_id: Some("sweep".into()),
                },
                report: Some(split_report(report).report),
                parts_known: n,
                parts_done: n,
            }
        })
        .collect();
    view("sweep", req, &stored)
}

fn same_by_both(req: &SweepRequest, ship: &Ship) -> (SweepView, shipevac::sweep::SweepResult) {
    let api = api(req, ship);
    let cli =
        shipevac::sweep::run(&req.scenario, ship, &req.grid(), &req.advice, &|_, _| {}).unwrap();
    let api_p95: Vec<_> = api.points.iter().map(|p| (p.p95_s, p.p95_ci95)).collect();
    let cli_p95: Vec<_> = cli
        .grid
        .iter()
        .map(|p| p.evacuation_time_s.map(|s| (s.p95, s.p95_ci95)))
        .map(|x| (x.and_then(|x| x.0), x.map(|x| x.1)))
        .collect();
    assert_eq!(api_p95, cli_p95);
    let api_runs: Vec<_> = api.points.iter().map(|p| p.replications).collect();
    let cli_runs: Vec<_> = cli.grid.iter().map(|p| Some(p.replications)).collect();
    assert_eq!(api_runs, cli_runs);
    let api_advice: Vec<Value> = api
        .advice
        .iter()
        .map(|a| serde_json::to_value(&a.advice).unwrap())
        .collect();
    let cli_advice: Vec<Value> = cli
        .advice
        .iter()
        .map(|a| serde_json::to_value(a).unwrap())
        .collect();
    assert_eq!(api_advice, cli_advice);
    assert!(api.advice.iter().all(|a| a.complete));
    (api, cli)
}

#[test]
fn cli_and_api_sweeps_give_the_same_advice_for_the_same_grid_and_seed() {
    let (base, ship) = room(6.into());
    let req = SweepRequest {
        name: "both doors".into(),
        scenario: base,
        sea_points: vec![3, 6],
        speeds_kn: vec![0.0, 10.0],
        headings_deg: vec![0.0, 90.0],
        initial_heels_deg: vec![],
        heel_rates_deg_per_min: vec![],
        final_heel_deg: None,
        alarms_after_s: vec![],
        advice: AdviceSettings::default(),
    };
    let (_, cli) = same_by_both(&req, &ship);
    assert_eq!(cli.advice.len(), 2);
    assert!(cli.advice.iter().all(|a| a.margin_ci_s.is_some()));
    assert!(cli.grid.iter().all(|p| p.replications == 6));
}

#[test]
fn auto_replications_give_the_same_runs_and_advice_by_both_doors_and_stop_within_the_target() {
    let auto = AutoReplications {
        half_width_s: 1.0,
        max: 200,
        ..Default::default()
    };
    let (base, ship) = room(Replications::Auto { auto });
    let req = SweepRequest {
        name: "auto".into(),
        scenario: base.clone(),
        sea_points: vec![6],
        speeds_kn: vec![0.0, 15.0],
        headings_deg: vec![90.0],
        initial_heels_deg: vec![],
        heel_rates_deg_per_min: vec![],
        final_heel_deg: None,
        alarms_after_s: vec![],
        advice: AdviceSettings { tolerance_s: 2.0 },
    };
    let (_, cli) = same_by_both(&req, &ship);
    for p in &cli.grid {
        let c = p
            .convergence
            .as_ref()
            .expect("auto reports its convergence");
        let t = p.evacuation_time_s.unwrap();
        assert_eq!(c.replications, p.replications);
        assert!(
            p.replications >= 80 && p.replications <= 200,
            "{}",
            p.replications
        );
        if c.converged {
            let [lo, hi] = t.p95_ci95;
            assert!(0.5 * (hi.unwrap() - lo.unwrap()) <= 1.0);
        } else {
            assert_eq!(p.replications, 200);
        }
    }
    let a = &cli.advice[0];
    assert_eq!(a.comparisons.len(), 1);
    assert!(!a.text.is_empty());

    // The binary with the same request as flags gives the same advice in summary.json.
    let dir = tempfile::tempdir().unwrap();
    let ship_file = dir.path().join("room.json");
    std::fs::write(&ship_file, serde_json::to_string(&ship).unwrap()).unwrap();
    let scenario_file = dir.path().join("base.json");
    std::fs::write(&scenario_file, serde_json::to_string(&base).unwrap()).unwrap();
    let out = dir.path().join("out");
    let status = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args(["sweep", "--ship", ship_file.to_str().unwrap()])
        .args(["--scenario", scenario_file.to_str().unwrap()])
        .args([
            "--sea-states",
            "6",
            "--speeds-kn",
            "0,15",
            "--headings-deg",
            "90",
        ])
        .args([
            "--replications",
            "auto",
            "--ci-s",
            "1",
            "--max-replications",
            "200",
        ])
        .args(["--tolerance-s", "2", "--seed", "11"])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["sweep"]["advice"],
        serde_json::to_value(&cli.advice).unwrap()
    );
}

#[test]
fn a_bad_auto_setting_is_refused_naming_its_field() {
    let (base, _) = room(Replications::Auto {
        auto: AutoReplications {
            half_width_s: 0.0,
            ..Default::default()
        },
    });
    let req = SweepRequest {
        name: String::new(),
        scenario: base,
        sea_points: vec![3],
        speeds_kn: vec![0.0],
        headings_deg: vec![0.0],
        initial_heels_deg: vec![],
        heel_rates_deg_per_min: vec![],
        final_heel_deg: None,
        alarms_after_s: vec![],
        advice: AdviceSettings::default(),
    };
    let e = req.validate().unwrap_err().to_string();
    assert!(e.contains("scenario.replications.auto.half_width_s"), "{e}");
}

/// A hazard sweep (the list's initial heel × heel rate) runs as one question per cell by
/// both doors, each point naming its list, with the same numbers.
#[test]
fn a_hazard_sweep_gives_the_same_map_by_both_doors() {
    let (base, ship) = room(4.into());
    let req = SweepRequest {
        name: "hazard".into(),
        scenario: base,
        sea_points: vec![0],
        speeds_kn: vec![0.0],
        headings_deg: vec![0.0],
        initial_heels_deg: vec![0.0, 20.0],
        heel_rates_deg_per_min: vec![5.0, 30.0],
        final_heel_deg: Some(40.0),
        alarms_after_s: vec![],
        advice: AdviceSettings::default(),
    };
    assert_eq!(req.job_bodies().len(), 4, "one question per cell");
    let (api, cli) = same_by_both(&req, &ship);
    let lists: Vec<_> = api
        .points
        .iter()
        .map(|p| (p.at.initial_heel_deg, p.at.heel_rate_deg_per_min))
        .collect();
    assert_eq!(
        lists,
        [
            (Some(0.0), Some(5.0)),
            (Some(0.0), Some(30.0)),
            (Some(20.0), Some(5.0)),
            (Some(20.0), Some(30.0))
        ]
    );
    let shares: Vec<_> = api.points.iter().map(|p| p.evacuated_share_mean).collect();
    let cli_shares: Vec<_> = cli
        .grid
        .iter()
        .map(|p| Some(p.evacuated_share.mean))
        .collect();
    assert_eq!(shares, cli_shares);
    let isolated: Vec<_> = api.points.iter().map(|p| p.isolated_mean).collect();
    let cli_isolated: Vec<_> = cli.grid.iter().map(|p| Some(p.isolated_mean)).collect();
    assert_eq!(isolated, cli_isolated);
}
