//! A damage scenario's answer over its runs (issue 32): when the flooding's list reaches
//! the critical heel, how many people are still aboard then (the mean with its 95 %
//! interval over the runs, and the most), when each deck takes water and when it closes,
//! the flooding history, and the master's headline ("the list reaches 20° at 14:00; in
//! 95 % of runs everyone is out by 9:00"). Per run, the people aboard at each 5° of list
//! are in `summary.runs[].list` (`list_runs`).

use serde::Serialize;

use crate::analysis::ci::{Ci, mean_ci};
use crate::analysis::digest::RunDigest;
use crate::analysis::list_runs::clock;
use crate::crowd::World;
use crate::crowd::water::{FLOODED_DEPTH_M, FloodPoint, Flooding, IMPASSABLE_DEPTH_M};
use crate::flood::FloodOutcome;

/// People still aboard at one instant, over the runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Aboard {
    pub mean: f64,
    /// 95 % t interval of the mean, clipped at 0 (a count); nulls from one run.
    pub ci95: Ci,
    pub max: usize,
    pub runs: usize,
}

/// When a deck takes water and when part of it closes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeckFlooded {
    pub deck: String,
    /// First time the water stands `FLOODED_DEPTH_M` (8 cm) deep somewhere on it [s].
    pub wet_s: Option<f64>,
    /// First time it stands `IMPASSABLE_DEPTH_M` (0.9 m) deep somewhere: nobody walks
    /// there from then [s].
    pub closed_s: Option<f64>,
    /// Deepest water on it over the flooding [m].
    pub max_depth_m: f64,
}

/// The water of one compartment over the deck it floods, for drawing on the plan: its
/// floor's extent and the depth plane d(x, y) = a + b x + c y [m] (dry where negative)
/// at most `MAX_WATER_SAMPLES` times, interpolated linearly between them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WaterOnDeck {
    pub deck: String,
    pub compartment: String,
    pub x_m: [f64; 2],
    pub y_m: [f64; 2],
    /// `[t_s, a, b, c]`, increasing in time.
    pub planes: Vec<[f64; 4]>,
}

/// Most depth planes a compartment's water carries in a report.
pub const MAX_WATER_SAMPLES: usize = 120;

/// The damage block of a report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DamageRuns {
    pub breach: String,
    /// The alarm after the breach [s]; every time here is since the alarm.
    pub alarm_after_s: f64,
    /// `equilibrium`, `still_flooding`, `capsized` or `sank` (as `shipevac flood`).
    pub outcome: &'static str,
    /// When she capsized or sank [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outcome_t_s: Option<f64>,
    pub critical_heel_deg: f64,
    /// First time the list reaches the critical heel [s]; null when it never does within
    /// the flooding computed (the time limit).
    pub time_to_critical_heel_s: Option<f64>,
    /// People aboard then; null when the list never reaches it.
    pub aboard_at_critical_heel: Option<Aboard>,
    /// Damaged GM at the last equilibrium [m], which the roll in a sea follows.
    pub damaged_gm_m: Option<f64>,
    /// Each deck tied to a compartment, with when it takes water.
    pub decks: Vec<DeckFlooded>,
    /// Heel, trim and sinkage over time.
    pub history: Vec<FloodPoint>,
    /// The water on the decks over time: each compartment that takes 8 cm somewhere.
    pub water: Vec<WaterOnDeck>,
    pub headline: String,
}

/// The water of every compartment that wets its deck, sampled evenly (the first and the
/// last sample kept).
fn water_on_decks(world: &World, f: &Flooding) -> Vec<WaterOnDeck> {
    let sub = world.ship.subdivision.as_ref();
    let mut out = Vec::new();
    for (deck, areas) in world.ship.decks.iter().zip(&f.water) {
        for a in areas.iter().filter(|a| a.max_depth_m() >= FLOODED_DEPTH_M) {
            let (ts, ps) = (a.times(), a.planes());
            let n = ts.len().min(MAX_WATER_SAMPLES);
            let planes = (0..n)
                .map(|j| {
                    if n < 2 {
                        0
                    } else {
                        j * (ts.len() - 1) / (n - 1)
                    }
                })
                .map(|k| [ts[k], ps[k][0], ps[k][1], ps[k][2]])
                .collect();
            out.push(WaterOnDeck {
                deck: deck.id.clone(),
                compartment: sub
                    .and_then(|s| s.compartments.get(a.compartment))
                    .map_or_else(|| a.compartment.to_string(), |c| c.id.clone()),
                x_m: a.x_m,
                y_m: a.y_m,
                planes,
            });
        }
    }
    out
}

/// The outcome's name and time, as `shipevac flood` prints them.
pub fn outcome_name(o: FloodOutcome) -> (&'static str, Option<f64>) {
    match o {
        FloodOutcome::Settled => ("equilibrium", None),
        FloodOutcome::TimeLimit => ("still_flooding", None),
        FloodOutcome::Capsize { t_s, .. } => ("capsized", Some(t_s)),
        FloodOutcome::Sinking { t_s } => ("sank", Some(t_s)),
    }
}

impl DamageRuns {
    /// Over `runs` of `world`; none unless its list comes from a flooding.
    pub fn of(world: &World, runs: &[RunDigest]) -> Option<Self> {
        let f: &Flooding = world.motion.as_ref()?.flooding.as_deref()?;
        let (outcome, outcome_t_s) = outcome_name(f.outcome);
        let t_crit = f.critical_t_s;
        let aboard = t_crit
            .filter(|_| !runs.is_empty())
            .map(|t| aboard_at(runs, t));
        let decks = world
            .ship
            .decks
            .iter()
            .zip(f.water.iter())
            .filter(|(_, areas)| !areas.is_empty())
            .map(|(d, areas)| {
                let first = |depth: f64| {
                    areas
                        .iter()
                        .filter_map(|a| a.first_reaching_s(depth))
                        .reduce(f64::min)
                };
                DeckFlooded {
                    deck: d.id.clone(),
                    wet_s: first(FLOODED_DEPTH_M),
                    closed_s: first(IMPASSABLE_DEPTH_M),
                    max_depth_m: areas.iter().map(|a| a.max_depth_m()).fold(0.0, f64::max),
                }
            })
            .collect();
        let water = water_on_decks(world, f);
        let critical_heel_deg = f.critical_heel_rad.to_degrees();
        let headline = headline(critical_heel_deg, t_crit, aboard.as_ref(), runs, f);
        Some(DamageRuns {
            breach: f.breach.clone(),
            alarm_after_s: f.alarm_after_s,
            outcome,
            outcome_t_s,
            critical_heel_deg,
            time_to_critical_heel_s: t_crit,
            aboard_at_critical_heel: aboard,
            damaged_gm_m: f.gm_m,
            decks,
            history: f.history.clone(),
            water,
            headline,
        })
    }
}

/// People aboard at time t in each run, from its evacuated curve (held after its end).
fn aboard_at(runs: &[RunDigest], t: f64) -> Aboard {
    let counts: Vec<usize> = runs
        .iter()
        .map(|r| {
            let k = (t / r.curve_dt).floor() as usize;
            let out = r.evacuated_curve.get(k).or(r.evacuated_curve.last());
            r.people.saturating_sub(out.copied().unwrap_or(0) as usize)
        })
        .collect();
    let values: Vec<f64> = counts.iter().map(|&c| c as f64).collect();
    let (mean, ci) = mean_ci(&values);
    Aboard {
        mean,
        ci95: ci.map(|v| v.map(|x| x.max(0.0))),
        max: counts.iter().copied().max().unwrap_or(0),
        runs: runs.len(),
    }
}

/// "the list reaches 20° at 14:00; in 95 % of runs everyone is out by 9:00" and the like.
fn headline(
    critical_deg: f64,
    t_crit: Option<f64>,
    aboard: Option<&Aboard>,
    runs: &[RunDigest],
    f: &Flooding,
) -> String {
    let list = match t_crit {
        Some(t) if t <= 0.0 => format!("the list is past {critical_deg:.0}° at the alarm"),
        Some(t) => format!("the list reaches {critical_deg:.0}° at {}", clock(t)),
        None => {
            let most = f
                .history
                .iter()
                .map(|p| p.heel_deg.abs())
                .fold(0.0, f64::max);
            format!("the list stays below {critical_deg:.0}° (at most {most:.1}°)")
        }
    };
    let mut times: Vec<f64> = runs.iter().filter_map(|r| r.evacuation_time_s).collect();
    times.sort_by(f64::total_cmp);
    let left = runs.len() - times.len();
    let people = match (runs.len(), left) {
        (0, _) => "no runs".to_string(),
        (n, 0) => {
            // nearest rank: the time 95 % of the runs are within
            let p95 = times[((0.95 * n as f64).ceil() as usize).max(1) - 1];
            format!("in 95 % of runs everyone is out by {}", clock(p95))
        }
        (n, k) => format!("in {k} of {n} runs someone is left aboard"),
    };
    let then = match aboard {
        Some(a) if a.max == 0 => "; everyone is out before it in every run".to_string(),
        Some(a) => format!(
            "; {:.0} people aboard then on average (at most {})",
            a.mean, a.max
        ),
        None => String::new(),
    };
    let trapped =
        runs.iter().map(|r| r.failures[4]).sum::<usize>() as f64 / runs.len().max(1) as f64;
    let water = if trapped > 0.0 {
        format!("; {trapped:.1} trapped by water per run")
    } else {
        String::new()
    };
    format!("{list}; {people}{then}{water}")
}
