//! The IMO assessment of a ship (issue 33, items 3 and 5): the circular's four cases on
//! the stations of the ship's muster list, each run `runs` times, and E + L from its
//! survival craft (`analysis::abandonment`), against 1.25 (R + T) + 2/3 (E + L) ≤ n.
//!
//! Per case the run that counts is the circular's 95th percentile over the runs, taken
//! as a run: the ⌈0.95 N⌉-th shortest assembly (a run that left someone aboard counting
//! as the longest). Its R is the response time of the last person to arrive in it, its T
//! that person's travel time after responding, so R + T is the run's assembly time.
//! E and L are the muster list's (the slowest station's embarkation and launching at the
//! given list and trim), or the user's from trials. The ship passes when every case does.

pub mod cases;

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

use rayon::prelude::*;

use serde::{Deserialize, Serialize};

use crate::analysis::abandonment::{self, AbandonPlan};
use crate::analysis::density::ShipDensity;
use crate::analysis::imo::{AssessmentInput, ImoVerdict, MIN_RUNS};
use crate::analysis::report::{Bottlenecks, bottleneck_maps};
use crate::crowd::Outcome;
use crate::crowd::world::EvacuateTo;
use crate::error::FieldError;
use crate::scenario::budget::Budgets;
use crate::scenario::{
    PopulationSpec, Replications, Scenario, ShipRef, ValidScenario, replication_seed,
};
use crate::ship::layout::Ship;
pub use cases::Case;

/// Most runs a case may ask for.
pub const MAX_RUNS: u32 = 500;
/// Time limit of each run [s]: the circular's longest limit n (80 min).
const TIME_LIMIT_S: f64 = 80.0 * 60.0;

/// What an assessment is asked: the ship is resolved by the caller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AssessmentRequest {
    /// Runs of each case (at least 50 for a verdict).
    pub runs: u32,
    pub seed: u64,
    /// The list and trim E + L is planned at [deg] (a damaged ship's attitude; 0 upright).
    pub heel_deg: f64,
    pub trim_deg: f64,
    /// E + L measured in trials [s], instead of the muster list's model.
    pub embarkation_launching_s: Option<f64>,
    /// n [min]; `None`: 60, or 80 for more than three main vertical zones.
    pub limit_min: Option<f64>,
    pub main_vertical_zones: Option<u32>,
}

impl Default for AssessmentRequest {
    fn default() -> Self {
        AssessmentRequest {
            runs: MIN_RUNS,
            seed: 1,
            heel_deg: 0.0,
            trim_deg: 0.0,
            embarkation_launching_s: None,
            limit_min: None,
            main_vertical_zones: None,
        }
    }
}

/// One case's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseResult {
    pub name: &'static str,
    pub case: Case,
    pub runs: u32,
    /// Runs that left someone aboard.
    pub runs_left_behind: u32,
    /// The counted run (replication index) and its assembly time R + T [s]; `None` when
    /// it left someone aboard.
    pub counted_run: u32,
    pub assembly_s: Option<f64>,
    pub r_s: Option<f64>,
    pub t_s: Option<f64>,
    /// E and L from the muster list; `None` when E + L was given from trials.
    pub e_s: Option<f64>,
    pub l_s: Option<f64>,
    pub embarkation_launching_s: f64,
    /// People without a place in the survival craft at the list and trim.
    pub places_short: u64,
    /// 1.25 (R + T) + 2/3 (E + L) [s].
    pub total_s: Option<f64>,
    pub limit_s: f64,
    pub verdict: ImoVerdict,
    pub text: String,
    /// Passengers and crew of the case.
    pub people: usize,
    /// Mean per run of people sent to another station than their own.
    pub reassigned: f64,
    /// The stair flights the secondary case takes away.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub unavailable: Vec<String>,
    /// Each station's (and duty station's) arrivals: mean per run, and the mean time of
    /// its first and last arrival [s].
    pub stations: Vec<StationArrivals>,
    /// The mean density maps over the runs and the places people jam, worst first.
    pub bottlenecks: Bottlenecks,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StationArrivals {
    pub id: String,
    /// `assembly` (a passengers' station) or `duty` (a crew duty station).
    pub kind: &'static str,
    pub deck: String,
    pub people: f64,
    pub first_s: Option<f64>,
    pub last_s: Option<f64>,
    /// The counted run's arrivals here [s], ascending: the station's arrival curve.
    pub counted_run_s: Vec<f64>,
}

/// The whole assessment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AssessmentReport {
    pub version: &'static str,
    pub ship: String,
    pub request: AssessmentRequest,
    /// Where E + L comes from: "muster list" (modelled) or "trials" (the user's figure).
    pub embarkation_launching_from: &'static str,
    /// The muster list's plan at the request's list and trim.
    pub abandonment: Option<AbandonPlan>,
    pub cases: Vec<CaseResult>,
    /// Pass when every case passes; fail when one fails; not assessed under 50 runs.
    pub verdict: ImoVerdict,
    pub text: String,
}

impl AssessmentRequest {
    pub fn validate(&self) -> Result<(), FieldError> {
        if !(1..=MAX_RUNS).contains(&self.runs) {
            return Err(FieldError::new(
                "runs",
                format!("must be 1–{MAX_RUNS}, got {}", self.runs),
            ));
        }
        for (name, v, hi) in [
            ("heel_deg", self.heel_deg, 45.0),
            ("trim_deg", self.trim_deg, 20.0),
        ] {
            if !(v.is_finite() && v.abs() <= hi) {
                return Err(FieldError::new(
                    name,
                    format!("must be within ±{hi}°, got {v}"),
                ));
            }
        }
        self.input(self.embarkation_launching_s.unwrap_or(0.0))
            .validate()
            .map_err(|e| FieldError {
                path: e.path.trim_start_matches("assessment.").to_string(),
                message: e.message,
            })
    }

    fn input(&self, embarkation_launching_s: f64) -> AssessmentInput {
        AssessmentInput {
            response_s: None,
            embarkation_launching_s: Some(embarkation_launching_s),
            limit_min: self.limit_min,
            main_vertical_zones: self.main_vertical_zones,
        }
    }
}

/// The scenario of one case: the case's population going to its stations on `ship`.
pub fn case_scenario(ship: &Ship, case: Case, req: &AssessmentRequest) -> Scenario {
    // Every other field its default.
    let mut sc: Scenario = serde_json::from_value(serde_json::json!({"population": {"count": 1}}))
        .expect("the minimal scenario parses");
    sc.name = format!("{}: {}", ship.name, case.name());
    sc.ship = ShipRef::Inline(Box::new(ship.clone()));
    sc.population = PopulationSpec {
        groups: cases::population(ship, case),
        ..Default::default()
    };
    sc.time_limit_s = Some(TIME_LIMIT_S);
    sc.seed = req.seed;
    sc.replications = Replications::Fixed(req.runs);
    sc.sim.evacuate_to = EvacuateTo::AssemblyStations;
    sc
}

/// Check what an assessment needs of the ship and the request, building nothing.
pub fn check(ship: &Ship, req: &AssessmentRequest, budgets: &Budgets) -> Result<(), FieldError> {
    req.validate()?;
    let Some(m) = ship.muster.as_ref().filter(|m| !m.stations.is_empty()) else {
        return Err(FieldError::new(
            "ship",
            "the assessment needs a ship with a muster list (`muster.stations`)",
        ));
    };
    if req.embarkation_launching_s.is_none() {
        abandonment::plan(
            ship,
            m,
            req.heel_deg.to_radians(),
            req.trim_deg.to_radians(),
        )
        .map_err(|e| FieldError::new("heel_deg", e))?;
    }
    let (passengers, _) = cases::head_count(ship);
    if passengers == 0 {
        return Err(FieldError::new("ship", "the ship has no berths to fill"));
    }
    let sc = case_scenario(ship, Case::Day, req);
    sc.check_within(ship, budgets)
        .map_err(|e| e.under("case day"))?;
    Ok(())
}

/// Run the four cases (the secondary after their primary, which says which stairway
/// they lose). `progress` gets the share done (0–1); `None` when cancelled. The service
/// runs the same steps split into parts (`case_world`, `run_case`, `lost_for`,
/// `case_result`, `report`), so both give the same report.
pub fn assess(
    ship: &Ship,
    ship_name: &str,
    req: &AssessmentRequest,
    progress: &(dyn Fn(f64) + Sync),
    cancel: &AtomicBool,
) -> Result<Option<AssessmentReport>, FieldError> {
    check(ship, req, &Budgets::default())?;
    let el = el_plan(ship, req)?;
    let mut results = Vec::new();
    let mut primaries: Vec<(Case, Vec<RunFigures>)> = Vec::new();
    let done = AtomicU32::new(0);
    let total = 4.0 * f64::from(req.runs);
    let on_run = || progress(f64::from(done.fetch_add(1, Ordering::Relaxed) + 1) / total);
    for case in Case::ALL {
        let lost = match primaries.iter().find(|c| c.0 == case.primary()) {
            Some((_, runs)) if case.is_secondary() => lost_for(ship, runs),
            _ => Vec::new(),
        };
        let valid = case_world(ship, case, &lost, req)?;
        let Some(runs) = run_case(&valid, 0..req.runs, &on_run, cancel) else {
            return Ok(None);
        };
        results.push(case_result(
            case,
            &case_ship(ship, &lost),
            &runs,
            req,
            &el,
            names_of(ship, &lost),
        ));
        if !case.is_secondary() {
            primaries.push((case, runs.runs));
        }
    }
    Ok(Some(report(ship_name, req, el, results)))
}

/// The ship of a case: `ship` without the stair flights `lost` (a secondary case's).
pub fn case_ship(ship: &Ship, lost: &[usize]) -> Ship {
    if lost.is_empty() {
        ship.clone()
    } else {
        cases::without_stairs(ship, lost)
    }
}

/// The scenario of one case on `ship` without the stair flights `lost`, its world built.
pub fn case_world(
    ship: &Ship,
    case: Case,
    lost: &[usize],
    req: &AssessmentRequest,
) -> Result<ValidScenario, FieldError> {
    let case_ship = case_ship(ship, lost);
    case_scenario(&case_ship, case, req)
        .parse(case_ship)
        .map_err(|e| e.under(case.name()))
}

/// Runs `runs` of a case's world (replication k seeded as in every scenario), each
/// reduced to what the assessment keeps of it, and their density records summed;
/// `None` when cancelled. `on_run` after each run.
pub fn run_case(
    valid: &ValidScenario,
    runs: Range<u32>,
    on_run: &(dyn Fn() + Sync),
    cancel: &AtomicBool,
) -> Option<CaseRuns> {
    let world = valid.world();
    let ids = target_ids(&world.ship);
    let seed = valid.scenario().seed;
    // Summed as each run ends and then dropped, as a scenario's (exact sums: any order).
    let density = std::sync::Mutex::new(ShipDensity::default());
    let figures = runs
        .into_par_iter()
        .map(|k| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let mut o = world.run_cancellable(replication_seed(seed, k), false, cancel)?;
            density
                .lock()
                .expect("no panic while adding")
                .add(&std::mem::take(&mut o.density));
            on_run();
            Some(RunFigures::of(k, &o, &ids, world.ship.stairs.len()))
        })
        .collect::<Option<Vec<_>>>()?;
    Some(CaseRuns {
        runs: figures,
        density: density.into_inner().expect("no panic while adding"),
    })
}

/// Some runs of a case: their figures in replication order and their density records'
/// sums (a part job's result in the service).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CaseRuns {
    pub runs: Vec<RunFigures>,
    pub density: ShipDensity,
}

impl CaseRuns {
    /// Append the next runs (a later part of the same case).
    pub fn extend(&mut self, next: CaseRuns) {
        self.runs.extend(next.runs);
        self.density.merge(&next.density);
    }
}

/// The stair flights a primary case's runs make its secondary case lose: the widest
/// stairway, of equally wide ones the busiest (`cases::lost_stairway`).
pub fn lost_for(ship: &Ship, primary: &[RunFigures]) -> Vec<usize> {
    let mut load = vec![0.0; ship.stairs.len()];
    for r in primary {
        for (l, &c) in load.iter_mut().zip(&r.stairs) {
            *l += f64::from(c);
        }
    }
    cases::lost_stairway(ship, &load).unwrap_or_default()
}

/// The ids of stair flights, for the report.
pub fn names_of(ship: &Ship, stairs: &[usize]) -> Vec<String> {
    stairs.iter().map(|&i| ship.stairs[i].id.clone()).collect()
}

/// The places people arrive at, in the order of `Targets`: the assembly stations, then
/// the crew duty stations, each with its deck and kind.
fn target_ids(ship: &Ship) -> Vec<(String, usize, &'static str)> {
    let t = crate::ship::targets::Targets::of(ship);
    t.stations
        .iter()
        .map(|s| (s.id.clone(), s.deck, "assembly"))
        .chain(t.posts.iter().map(|p| (p.id.clone(), p.deck, "duty")))
        .collect()
}

/// What the assessment keeps of one run of a case (the service stores these per part):
/// a few numbers and each station's arrival times, not the people's outcomes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunFigures {
    pub replication: u32,
    /// Passengers and crew of the run.
    pub people: u32,
    /// The run's assembly time R + T [s], its last arrival; `None` when it left someone
    /// aboard.
    pub assembly_s: Option<f64>,
    /// The response time of that last arrival [s].
    pub last_response_s: Option<f64>,
    /// People sent to another station than their own.
    pub reassigned: u32,
    /// People over each stair flight of the ship.
    pub stairs: Vec<u32>,
    /// Arrival times at each station, then each duty station (`Targets`' order) [s],
    /// ascending.
    pub arrivals_s: Vec<Vec<f64>>,
}

impl RunFigures {
    fn of(
        replication: u32,
        o: &Outcome,
        ids: &[(String, usize, &str)],
        stairs: usize,
    ) -> RunFigures {
        let assembly_s = o.evacuation_time_s;
        // The first person (in the population's order) whose arrival ends the run.
        let last_response_s = assembly_s.and_then(|t| {
            o.agents
                .iter()
                .find(|a| a.exit_time_s == Some(t))
                .map(|a| a.response_s)
        });
        let mut arrivals_s = vec![Vec::new(); ids.len()];
        for a in &o.agents {
            let (Some(t), Some(at)) = (a.exit_time_s, a.exit.as_deref()) else {
                continue;
            };
            if let Some(k) = ids.iter().position(|(id, ..)| id == at) {
                arrivals_s[k].push(t);
            }
        }
        for a in &mut arrivals_s {
            a.sort_by(f64::total_cmp);
        }
        let mut flights = vec![0; stairs];
        for (f, s) in flights.iter_mut().zip(&o.stairs) {
            *f = s.count as u32;
        }
        RunFigures {
            replication,
            people: o.agents.len() as u32,
            assembly_s,
            last_response_s,
            reassigned: o.agents.iter().filter(|a| a.reassigned).count() as u32,
            stairs: flights,
            arrivals_s,
        }
    }
}

/// E + L of every case (the muster list's plan at the request's list and trim, or the
/// user's figure from trials).
pub fn el_plan(ship: &Ship, req: &AssessmentRequest) -> Result<ElPlan, FieldError> {
    if let Some(total_s) = req.embarkation_launching_s {
        let terms = ElTerms {
            e_s: None,
            l_s: None,
            total_s,
            places_short: 0,
        };
        return Ok(ElPlan { plan: None, terms });
    }
    let m = (ship.muster.as_ref())
        .ok_or_else(|| FieldError::new("ship", "the ship has no muster list"))?;
    let p = abandonment::plan(
        ship,
        m,
        req.heel_deg.to_radians(),
        req.trim_deg.to_radians(),
    )
    .map_err(|e| FieldError::new("heel_deg", e))?;
    let terms = ElTerms {
        e_s: Some(p.e_s),
        l_s: Some(p.l_s),
        total_s: p.total_s,
        places_short: p.places_short.ceil() as u64,
    };
    Ok(ElPlan {
        plan: Some(p),
        terms,
    })
}

/// The whole assessment from its four cases' results.
pub fn report(
    ship_name: &str,
    req: &AssessmentRequest,
    el: ElPlan,
    results: Vec<CaseResult>,
) -> AssessmentReport {
    let verdict = if results.iter().any(|c| c.verdict == ImoVerdict::NotAssessed) {
        ImoVerdict::NotAssessed
    } else if results.iter().all(|c| c.verdict == ImoVerdict::Pass) {
        ImoVerdict::Pass
    } else {
        ImoVerdict::Fail
    };
    let text = match results.iter().max_by(|a, b| {
        a.total_s
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.total_s.unwrap_or(f64::INFINITY))
    }) {
        Some(worst) => format!(
            "{} (worst case: {}, {})",
            verdict_word(verdict),
            worst.name,
            worst.text
        ),
        None => verdict_word(verdict).to_string(),
    };
    AssessmentReport {
        version: env!("CARGO_PKG_VERSION"),
        ship: ship_name.to_string(),
        request: req.clone(),
        embarkation_launching_from: if el.plan.is_some() {
            "muster list"
        } else {
            "trials"
        },
        abandonment: el.plan,
        cases: results,
        verdict,
        text,
    }
}

/// E + L as the assessment uses it: the plan (when modelled) and its terms.
#[derive(Clone, Debug)]
pub struct ElPlan {
    plan: Option<AbandonPlan>,
    terms: ElTerms,
}

/// E + L of every case: the muster list's terms, or the user's total from trials.
#[derive(Clone, Debug)]
struct ElTerms {
    e_s: Option<f64>,
    l_s: Option<f64>,
    total_s: f64,
    places_short: u64,
}

fn verdict_word(v: ImoVerdict) -> &'static str {
    match v {
        ImoVerdict::Pass => "pass",
        ImoVerdict::Fail => "fail",
        ImoVerdict::NotAssessed => "not assessed",
    }
}

/// The run that counts: the ⌈0.95 N⌉-th shortest, incomplete runs longest (by index, and
/// its time when complete).
fn counted_run(runs: &[RunFigures]) -> (usize, Option<f64>) {
    let mut order: Vec<usize> = (0..runs.len()).collect();
    let key = |k: usize| runs[k].assembly_s.unwrap_or(f64::INFINITY);
    order.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
    let rank = ((0.95 * runs.len() as f64).ceil() as usize).clamp(1, runs.len());
    let k = order[rank - 1];
    (k, runs[k].assembly_s)
}

/// One case's figures from its runs (in replication order) on the case's ship.
pub fn case_result(
    case: Case,
    ship: &Ship,
    case_runs: &CaseRuns,
    req: &AssessmentRequest,
    el: &ElPlan,
    unavailable: Vec<String>,
) -> CaseResult {
    let el = &el.terms;
    let runs = &case_runs.runs;
    let left = runs.iter().filter(|r| r.assembly_s.is_none()).count() as u32;
    let (k, assembly) = counted_run(runs);
    // The maps' congested share is of the mean assembly time of the complete runs.
    let complete: Vec<f64> = runs.iter().filter_map(|r| r.assembly_s).collect();
    let mean_assembly = complete.iter().sum::<f64>() / complete.len().max(1) as f64;
    // R and T of the counted run: its last arrival's response and travel after it.
    let r_s = assembly.and(runs[k].last_response_s);
    let t_s = assembly.zip(r_s).map(|(t, r)| t - r);
    let a = AssessmentInput {
        response_s: Some(r_s.unwrap_or(0.0)),
        ..req.input(el.total_s)
    }
    .assess_with_places(
        t_s,
        true,
        ship.vertical_zones.len(),
        runs.len() as u32,
        left,
        el.places_short,
    );
    let n = runs.len().max(1) as f64;
    let reassigned = runs.iter().map(|r| f64::from(r.reassigned)).sum::<f64>() / n;
    let stations = target_ids(ship)
        .into_iter()
        .enumerate()
        .map(|(j, (id, deck, kind))| {
            let times: Vec<&[f64]> = runs
                .iter()
                .map(|r| r.arrivals_s.get(j).map_or(&[][..], Vec::as_slice))
                .collect();
            let mean = |f: fn(&[f64]) -> Option<&f64>| {
                let v: Vec<f64> = times.iter().filter_map(|t| f(t).copied()).collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            };
            StationArrivals {
                deck: ship.decks[deck].id.clone(),
                people: times.iter().map(|t| t.len() as f64).sum::<f64>() / n,
                first_s: mean(<[f64]>::first),
                last_s: mean(<[f64]>::last),
                counted_run_s: times.get(k).map_or_else(Vec::new, |t| t.to_vec()),
                id,
                kind,
            }
        })
        .collect();
    CaseResult {
        name: case.name(),
        case,
        runs: runs.len() as u32,
        runs_left_behind: left,
        counted_run: runs.get(k).map_or(0, |r| r.replication),
        assembly_s: assembly,
        r_s,
        t_s,
        e_s: el.e_s,
        l_s: el.l_s,
        embarkation_launching_s: el.total_s,
        places_short: el.places_short,
        total_s: a.total_s,
        limit_s: a.limit_s,
        verdict: a.verdict,
        text: a.text,
        people: runs.first().map_or(0, |r| r.people as usize),
        reassigned,
        unavailable,
        stations,
        bottlenecks: bottleneck_maps(ship, &case_runs.density, mean_assembly),
    }
}
