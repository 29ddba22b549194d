//! Everything a scenario's replications add up to: the report stored and served.

use serde::Serialize;

use crate::analysis::damage_runs::DamageRuns;
use crate::analysis::density::{self, Bottleneck, DensityMap, ShipDensity};
use crate::analysis::digest::RunDigest;
use crate::analysis::imo::{Assessment, AssessmentInput};
use crate::analysis::kde::{Kde, kde};
use crate::analysis::stats::percentile_sorted;
use crate::analysis::summary::{RunSummary, place_name};
use crate::crowd::World;
use crate::crowd::outcome::{Frame, MotionStats, Place};
use crate::ship::layout::Ship;

/// Grid points of the density estimates.
const KDE_POINTS: usize = 200;
/// Cells from this density on form bottleneck clusters [p/m²] (Fruin level E and worse).
const BOTTLENECK_DENSITY: f64 = 2.17;

/// Evacuated share against time: mean and the 5–95 % band over replications.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShareCurve {
    pub dt_s: f64,
    pub mean: Vec<f64>,
    pub p05: Vec<f64>,
    pub p95: Vec<f64>,
}

/// Mean number per run of people who failed, by reason.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Failures {
    pub no_route: f64,
    pub time_limit: f64,
    /// Lost footing in a sudden motion and still holding on.
    pub no_footing: f64,
    /// The list past what anyone moves on, even on all fours, with no handrail leading on.
    pub isolated: f64,
    /// Standing in water too deep to walk in (a flooding ship, `crowd::water`).
    pub trapped_by_water: f64,
    pub total: f64,
    /// Where people were isolated, most first: 5 m squares of each deck with the mean
    /// number of people isolated there per run.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub isolated_where: Vec<IsolatedPlace>,
    /// Where people were trapped by water, most first, as `isolated_where`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub trapped_where: Vec<IsolatedPlace>,
}

/// A 5 m square of a deck where people were isolated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IsolatedPlace {
    pub deck: String,
    /// Centre of the square, ship frame [m].
    pub at: [f64; 2],
    /// Mean people isolated there per run.
    pub people: f64,
}

/// Side of the squares `isolated_where` counts people in [m].
const ISOLATED_CELL_M: f64 = 5.0;
/// Most squares listed.
const ISOLATED_PLACES: usize = 20;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bottlenecks {
    pub maps: Vec<DensityMap>,
    /// Worst first.
    pub ranked: Vec<Bottleneck>,
}

/// Replay of one replication.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trajectories {
    pub replication: u32,
    pub dt_s: f64,
    /// Deck ids in the order of the deck index of each frame entry.
    pub decks: Vec<String>,
    pub frames: Vec<Frame>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioReport {
    pub summary: RunSummary,
    /// Density of the evacuation time over the replications with everyone out [1/s]
    /// (the seed's Fig. 3); `null` from fewer than 10 such runs.
    pub evacuation_time_kde: Option<Kde>,
    /// Density of the evacuated share [0–1] over replications [1/(share)] (the seed's
    /// Fig. 4); `null` from fewer than 10 runs.
    pub evacuated_share_kde: Option<Kde>,
    pub evacuated_share: ShareCurve,
    pub failures: Failures,
    pub imo: Option<Assessment>,
    pub bottlenecks: Bottlenecks,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trajectories: Option<Trajectories>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionStats>,
    /// A damage scenario's flooding against the runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damage: Option<DamageRuns>,
}

fn share_curve(outcomes: &[RunDigest]) -> ShareCurve {
    let dt_s = outcomes.first().map_or(1.0, |o| o.curve_dt);
    let len = outcomes
        .iter()
        .map(|o| o.evacuated_curve.len())
        .max()
        .unwrap_or(0);
    let mut mean = Vec::with_capacity(len);
    let (mut p05, mut p95) = (Vec::with_capacity(len), Vec::with_capacity(len));
    for k in 0..len {
        let mut v: Vec<f64> = outcomes
            .iter()
            .map(|o| {
                let c = o
                    .evacuated_curve
                    .get(k)
                    .or(o.evacuated_curve.last())
                    .copied()
                    .unwrap_or(0);
                f64::from(c) / o.people.max(1) as f64
            })
            .collect();
        v.sort_by(f64::total_cmp);
        mean.push(v.iter().sum::<f64>() / v.len() as f64);
        p05.push(percentile_sorted(&v, 0.05));
        p95.push(percentile_sorted(&v, 0.95));
    }
    ShareCurve {
        dt_s,
        mean,
        p05,
        p95,
    }
}

fn failures(world: &World, outcomes: &[RunDigest]) -> Failures {
    let n = outcomes.len().max(1) as f64;
    let count = |k: usize| outcomes.iter().map(|o| o.failures[k]).sum::<usize>() as f64 / n;
    let (no_route, time_limit, no_footing) = (count(0), count(1), count(2));
    let (isolated, trapped_by_water) = (count(3), count(4));
    Failures {
        no_route,
        time_limit,
        no_footing,
        isolated,
        trapped_by_water,
        total: no_route + time_limit + no_footing + isolated + trapped_by_water,
        isolated_where: places(world, outcomes.iter().flat_map(|o| &o.isolated_at), n),
        trapped_where: places(world, outcomes.iter().flat_map(|o| &o.trapped_at), n),
    }
}

/// The 5 m squares `at` falls in over `n` runs, with the mean people per run, most first.
fn places<'a>(world: &World, at: impl Iterator<Item = &'a Place>, n: f64) -> Vec<IsolatedPlace> {
    let mut cells: std::collections::BTreeMap<(usize, i64, i64), usize> = Default::default();
    for p in at {
        let cell = |v: f64| (v / ISOLATED_CELL_M).floor() as i64;
        *cells
            .entry((p.deck, cell(p.at[0]), cell(p.at[1])))
            .or_default() += 1;
    }
    let mut list: Vec<IsolatedPlace> = cells
        .into_iter()
        .map(|((d, x, y), k)| IsolatedPlace {
            deck: world.ship.decks[d].id.clone(),
            at: [
                (x as f64 + 0.5) * ISOLATED_CELL_M,
                (y as f64 + 0.5) * ISOLATED_CELL_M,
            ],
            people: k as f64 / n,
        })
        .collect();
    // Most first; ties keep deck and position order (the map's), so the list is stable.
    list.sort_by(|a, b| b.people.total_cmp(&a.people));
    list.truncate(ISOLATED_PLACES);
    list
}

/// The mean maps of `sums` over `ship`'s decks and their worst places, ranked (the share
/// at ≥ 4 p/m² of `assembly_s`, the mean evacuation time).
pub fn bottleneck_maps(ship: &Ship, sums: &ShipDensity, assembly_s: f64) -> Bottlenecks {
    let mut maps = Vec::new();
    let mut ranked = Vec::new();
    for (d, deck) in ship.decks.iter().enumerate() {
        if let Some(map) = sums.map(d, &deck.id) {
            ranked.extend(density::bottlenecks(
                &map,
                assembly_s,
                BOTTLENECK_DENSITY,
                |p| place_name(ship, d, p),
            ));
            maps.push(map);
        }
    }
    ranked.sort_by(|a, b| {
        b.congested_s
            .total_cmp(&a.congested_s)
            .then(b.peak_density.total_cmp(&a.peak_density))
    });
    ranked.truncate(50);
    Bottlenecks { maps, ranked }
}

/// The ship's muster list's E + L plan, when the runs went to its stations and the user
/// gave no E + L: its survival craft at the list and trim of the moment everyone is
/// assembled (the p95 time; the start when not reached), craft past their limits lost.
fn muster_plan(
    world: &World,
    assessment: &AssessmentInput,
    p95_s: Option<f64>,
) -> Option<crate::analysis::abandonment::AbandonPlan> {
    let muster = world.ship.muster.as_ref()?;
    if assessment.embarkation_launching_s.is_some()
        || world.settings.evacuate_to != crate::crowd::world::EvacuateTo::AssemblyStations
    {
        return None;
    }
    let (heel, trim) = world
        .motion
        .as_ref()
        .map_or((0.0, 0.0), |m| m.list_at(p95_s.unwrap_or(0.0)));
    crate::analysis::abandonment::plan(&world.ship, muster, heel, trim).ok()
}

/// Build the report of the runs `outcomes` (replication k at index k), whose density
/// records were summed into `density`.
pub fn build(
    name: &str,
    world: &World,
    outcomes: &[RunDigest],
    density: &ShipDensity,
    assessment: &AssessmentInput,
    trajectories_of: Option<u32>,
) -> ScenarioReport {
    let summary = RunSummary::new(name, world, outcomes);
    // The density of the runs with everyone out (the others have no time), and of each
    // run's evacuated share [0–1].
    let times: Vec<f64> = outcomes
        .iter()
        .filter_map(|o| o.evacuation_time_s)
        .collect();
    let shares: Vec<f64> = outcomes
        .iter()
        .map(|o| o.evacuated as f64 / o.people.max(1) as f64)
        .collect();
    let imo = summary.evacuation_time_s.map(|t| {
        let plan = muster_plan(world, assessment, t.p95);
        let input = AssessmentInput {
            embarkation_launching_s: assessment
                .embarkation_launching_s
                .or(plan.as_ref().map(|p| p.total_s)),
            ..*assessment
        };
        let mut a = input.assess_with_places(
            t.p95,
            world.simulates_response(),
            world.ship.vertical_zones.len(),
            t.runs as u32,
            t.incomplete_runs as u32,
            plan.as_ref().map_or(0, |p| p.places_short.ceil() as u64),
        );
        let muster_el = plan.map(|p| p.total_s);
        if assessment.embarkation_launching_s.is_none() && muster_el.is_some() {
            a.embarkation_launching_from = "muster list";
        }
        a
    });
    // Bottleneck maps average over the assembly time: the mean of the complete runs, or
    // the time limit when none finished.
    let assembly_s = summary
        .evacuation_time_s
        .map_or(0.0, |t| t.complete.map_or(t.time_limit_s, |c| c.mean));
    let trajectories = trajectories_of.and_then(|k| {
        outcomes
            .get(k as usize)
            .filter(|o| !o.frames.is_empty())
            .map(|o| Trajectories {
                replication: k,
                dt_s: world.settings.trajectory_dt.unwrap_or(1.0),
                decks: world.ship.decks.iter().map(|d| d.id.clone()).collect(),
                frames: o.frames.clone(),
            })
    });
    ScenarioReport {
        evacuation_time_kde: kde(&times, KDE_POINTS),
        evacuated_share_kde: kde(&shares, KDE_POINTS),
        evacuated_share: share_curve(outcomes),
        failures: failures(world, outcomes),
        imo,
        bottlenecks: bottleneck_maps(&world.ship, density, assembly_s),
        trajectories,
        motion: summary.motion,
        damage: DamageRuns::of(world, outcomes),
        summary,
    }
}
