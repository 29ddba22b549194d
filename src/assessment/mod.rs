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

use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use crate::analysis::abandonment::{self, AbandonPlan};
use crate::analysis::imo::{AssessmentInput, ImoVerdict, MIN_RUNS};
use crate::crowd::Outcome;
use crate::crowd::world::EvacuateTo;
use crate::error::FieldError;
use crate::scenario::{self, PopulationSpec, Replications, Scenario, ShipRef};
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
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StationArrivals {
    pub id: String,
    pub deck: String,
    pub people: f64,
    pub first_s: Option<f64>,
    pub last_s: Option<f64>,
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
pub fn check(ship: &Ship, req: &AssessmentRequest) -> Result<(), FieldError> {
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
    sc.check_within(ship, &scenario::budget::Budgets::default())
        .map_err(|e| e.under("case day"))?;
    Ok(())
}

/// Run the four cases (the secondary after their primary, which says which stairway
/// they lose). `progress` gets the share done (0–1); `None` when cancelled.
pub fn assess(
    ship: &Ship,
    ship_name: &str,
    req: &AssessmentRequest,
    progress: &(dyn Fn(f64) + Sync),
    cancel: &AtomicBool,
) -> Result<Option<AssessmentReport>, FieldError> {
    check(ship, req)?;
    let muster = ship.muster.as_ref().expect("checked");
    let plan = match req.embarkation_launching_s {
        Some(_) => None,
        None => Some(
            abandonment::plan(
                ship,
                muster,
                req.heel_deg.to_radians(),
                req.trim_deg.to_radians(),
            )
            .expect("checked"),
        ),
    };
    let el = match (&plan, req.embarkation_launching_s) {
        (Some(p), _) => ElTerms {
            e_s: Some(p.e_s),
            l_s: Some(p.l_s),
            total_s: p.total_s,
            places_short: p.places_short.ceil() as u64,
        },
        (None, Some(total_s)) => ElTerms {
            e_s: None,
            l_s: None,
            total_s,
            places_short: 0,
        },
        (None, None) => unreachable!("one or the other"),
    };
    let mut results = Vec::new();
    let mut carried: Vec<(Case, Vec<f64>)> = Vec::new();
    for (k, case) in Case::ALL.into_iter().enumerate() {
        let (case_ship, lost) = if case.is_secondary() {
            let load = &carried
                .iter()
                .find(|c| c.0 == case.primary())
                .expect("primary first")
                .1;
            let lost = cases::lost_stairway(ship, load).unwrap_or_default();
            (cases::without_stairs(ship, &lost), lost)
        } else {
            (ship.clone(), Vec::new())
        };
        let sc = case_scenario(&case_ship, case, req);
        let valid = sc
            .parse(case_ship.clone())
            .map_err(|e| e.under(case.name()))?;
        let step = |p: f64| progress((k as f64 + p) / 4.0);
        let Some(ev) = scenario::run(&valid, true, &step, cancel) else {
            return Ok(None);
        };
        if !case.is_secondary() {
            carried.push((case, stair_loads(&ev.outcomes, ship.stairs.len())));
        }
        let unavailable = lost.iter().map(|&i| ship.stairs[i].id.clone()).collect();
        results.push(case_result(
            case,
            &case_ship,
            &ev.outcomes,
            req,
            &el,
            unavailable,
        ));
    }
    let verdict = if results.iter().any(|c| c.verdict == ImoVerdict::NotAssessed) {
        ImoVerdict::NotAssessed
    } else if results.iter().all(|c| c.verdict == ImoVerdict::Pass) {
        ImoVerdict::Pass
    } else {
        ImoVerdict::Fail
    };
    let worst = results
        .iter()
        .max_by(|a, b| {
            a.total_s
                .unwrap_or(f64::INFINITY)
                .total_cmp(&b.total_s.unwrap_or(f64::INFINITY))
        })
        .expect("four cases");
    let text = format!(
        "{} (worst case: {}, {})",
        verdict_word(verdict),
        worst.name,
        worst.text
    );
    Ok(Some(AssessmentReport {
        version: env!("CARGO_PKG_VERSION"),
        ship: ship_name.to_string(),
        request: req.clone(),
        embarkation_launching_from: if plan.is_some() {
            "muster list"
        } else {
            "trials"
        },
        abandonment: plan,
        cases: results,
        verdict,
        text,
    }))
}

/// E + L of every case: the muster list's terms, or the user's total from trials.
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

/// People over each stair flight, summed over the runs.
fn stair_loads(outcomes: &[Outcome], stairs: usize) -> Vec<f64> {
    let mut load = vec![0.0; stairs];
    for o in outcomes {
        for (k, s) in o.stairs.iter().enumerate().take(stairs) {
            load[k] += s.count as f64;
        }
    }
    load
}

/// The run that counts: the ⌈0.95 N⌉-th shortest, incomplete runs longest (by index, and
/// its time when complete).
fn counted_run(outcomes: &[Outcome]) -> (usize, Option<f64>) {
    let mut order: Vec<usize> = (0..outcomes.len()).collect();
    let key = |k: usize| outcomes[k].evacuation_time_s.unwrap_or(f64::INFINITY);
    order.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
    let rank = ((0.95 * outcomes.len() as f64).ceil() as usize).clamp(1, outcomes.len());
    let k = order[rank - 1];
    (k, outcomes[k].evacuation_time_s)
}

fn case_result(
    case: Case,
    ship: &Ship,
    outcomes: &[Outcome],
    req: &AssessmentRequest,
    el: &ElTerms,
    unavailable: Vec<String>,
) -> CaseResult {
    let runs = outcomes.len() as u32;
    let left = outcomes
        .iter()
        .filter(|o| o.evacuation_time_s.is_none())
        .count() as u32;
    let (k, assembly) = counted_run(outcomes);
    // R and T of the counted run: its last arrival's response and travel after it.
    let last = assembly.and_then(|t| {
        outcomes[k]
            .agents
            .iter()
            .find(|a| a.exit_time_s == Some(t))
            .map(|a| (a.response_s, t - a.response_s))
    });
    let (r_s, t_s) = (last.map(|l| l.0), last.map(|l| l.1));
    let a = AssessmentInput {
        response_s: Some(r_s.unwrap_or(0.0)),
        ..req.input(el.total_s)
    }
    .assess_with_places(
        t_s,
        true,
        ship.vertical_zones.len(),
        runs,
        left,
        el.places_short,
    );
    let n = outcomes.len().max(1) as f64;
    let people = outcomes.first().map_or(0, |o| o.agents.len());
    let reassigned = outcomes
        .iter()
        .map(|o| o.agents.iter().filter(|a| a.reassigned).count() as f64)
        .sum::<f64>()
        / n;
    let targets = crate::ship::targets::Targets::of(ship);
    let ids: Vec<(&str, usize)> = targets
        .stations
        .iter()
        .map(|s| (s.id.as_str(), s.deck))
        .chain(targets.posts.iter().map(|p| (p.id.as_str(), p.deck)))
        .collect();
    let stations = ids
        .iter()
        .map(|&(id, deck)| {
            let rows: Vec<_> = outcomes
                .iter()
                .filter_map(|o| {
                    o.exits
                        .iter()
                        .find(|e| e.id == id && e.place == ship.decks[deck].id)
                })
                .collect();
            let mean = |f: &dyn Fn(&crate::crowd::outcome::FlowStats) -> Option<f64>| {
                let v: Vec<f64> = rows.iter().filter_map(|r| f(r)).collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            };
            StationArrivals {
                id: id.to_string(),
                deck: ship.decks[deck].id.clone(),
                people: rows.iter().map(|r| r.count as f64).sum::<f64>() / n,
                first_s: mean(&|r| r.first_s),
                last_s: mean(&|r| r.last_s),
            }
        })
        .collect();
    CaseResult {
        name: case.name(),
        case,
        runs,
        runs_left_behind: left,
        counted_run: k as u32,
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
        people,
        reassigned,
        unavailable,
        stations,
    }
}
