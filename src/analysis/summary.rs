//! The summary of a scenario's replications: evacuation-time statistics, the last person
//! out of each run, holding on, motion-induced interruptions (what `shipevac run --json`
//! prints and the report's `summary`).

use serde::Serialize;

use crate::analysis::adaptive::Convergence;
use crate::analysis::digest::RunDigest;
use crate::analysis::list_runs::ListSummary;
pub use crate::analysis::list_runs::{ListMark, RunList};
use crate::analysis::stats::{EvacuationTimes, ShareStats, share_stats};
use crate::crowd::World;
use crate::crowd::outcome::{MotionStats, Outcome};
use crate::geometry::Vec2;
use crate::sea::Stat;
use crate::ship::layout::Ship;

/// One line per run of the `--json` summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunLine {
    pub seed: u64,
    /// When everyone was out [s]; `null` when someone was left aboard.
    pub evacuation_time_s: Option<f64>,
    /// When the last person who got out did [s] (a lower bound of the evacuation time
    /// when someone was left aboard).
    pub last_exit_s: Option<f64>,
    /// The time limit cut the run with someone aboard: its time reads "> limit".
    pub cut_by_time_limit: bool,
    pub evacuated: usize,
    pub failed: usize,
    /// Where the last person out lost their time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub last_out: Option<LastOut>,
    /// Longest time anyone was stuck (not moving towards the goal with free space ahead) [s].
    pub max_stuck_s: f64,
    /// How the run went as the list grew, when it changes (a `list` or a motion record).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub list: Option<RunList>,
}

/// The last person out of a run and where their time went [s, m].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LastOut {
    pub exit_s: f64,
    pub demographic: &'static str,
    pub response_s: f64,
    pub walked_m: f64,
    pub free_walk_s: f64,
    pub queued_s: f64,
    pub stuck_s: f64,
    pub held_s: f64,
    pub stair_s: f64,
    /// The place of their longest delay (queue or stuck), or where they started.
    #[serde(rename = "where")]
    pub place: String,
}

impl LastOut {
    pub(crate) fn of(world: &World, o: &Outcome) -> Option<LastOut> {
        let (exit_s, a) = o
            .agents
            .iter()
            .filter_map(|a| Some((a.exit_time_s?, a)))
            .max_by(|a, b| a.0.total_cmp(&b.0))?;
        let deck_name = |d: usize| world.ship.decks[d].id.clone();
        let place = match a.longest_delay {
            Some(l) => format!(
                "{:.0} s delayed on deck {} at {}",
                l.s,
                deck_name(l.deck),
                place_name(&world.ship, l.deck, l.at.into())
            ),
            None => format!(
                "started on deck {} at {}",
                deck_name(a.start_deck),
                place_name(&world.ship, a.start_deck, a.start.into())
            ),
        };
        Some(LastOut {
            exit_s,
            demographic: a.demographic,
            response_s: a.response_s,
            walked_m: a.distance_m,
            free_walk_s: a.free_walk_s,
            queued_s: a.queued_s,
            stuck_s: a.stuck_s,
            held_s: a.hold_time_s,
            stair_s: a.stair_time_s,
            place,
        })
    }
}

/// Motion-induced interruptions beside the NATO STANAG 4154 criterion.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MiiSummary {
    /// MIIs per person-minute of walking, over all people, decks and runs.
    pub per_min: f64,
    pub worst_deck: String,
    pub worst_deck_per_min: f64,
    /// STANAG 4154's limit for crew work: 1 MII per minute.
    pub criterion_per_min: f64,
    /// Mean number of MIIs per person per run.
    pub per_person: f64,
}

impl MiiSummary {
    fn of(world: &World, outcomes: &[RunDigest]) -> Option<MiiSummary> {
        let decks = world.ship.decks.len();
        let mut events = vec![0u64; decks];
        let mut person_s = vec![0.0; decks];
        for o in outcomes {
            for (d, m) in o.mii.iter().enumerate() {
                events[d] += u64::from(m.events);
                person_s[d] += m.person_s;
            }
        }
        let total_s: f64 = person_s.iter().sum();
        if total_s <= 0.0 {
            return None;
        }
        let rate = |e: u64, s: f64| if s > 0.0 { e as f64 / (s / 60.0) } else { 0.0 };
        let (worst, worst_rate) = (0..decks)
            .map(|d| (d, rate(events[d], person_s[d])))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        let people: usize = outcomes.iter().map(|o| o.people).sum();
        Some(MiiSummary {
            per_min: rate(events.iter().sum(), total_s),
            worst_deck: world.ship.decks[worst].id.clone(),
            worst_deck_per_min: worst_rate,
            criterion_per_min: 1.0,
            per_person: events.iter().sum::<u64>() as f64 / people.max(1) as f64,
        })
    }
}

/// How much people had to hold on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Holding {
    /// Share of people who lost their footing at least once [-].
    pub share: f64,
    /// Mean time without footing of those who lost it [s].
    pub mean_s: f64,
    /// Longest time without footing [s].
    pub max_s: f64,
}

impl Holding {
    fn of(outcomes: &[RunDigest]) -> Self {
        let held: Vec<f64> = outcomes.iter().flat_map(|o| &o.held_s).copied().collect();
        let people: usize = outcomes.iter().map(|o| o.people).sum();
        Holding {
            share: held.len() as f64 / people.max(1) as f64,
            mean_s: if held.is_empty() {
                0.0
            } else {
                held.iter().sum::<f64>() / held.len() as f64
            },
            max_s: held.iter().copied().fold(0.0, f64::max),
        }
    }
}

fn mean_motion(outcomes: &[RunDigest]) -> Option<MotionStats> {
    let all: Vec<&MotionStats> = outcomes.iter().filter_map(|o| o.motion.as_ref()).collect();
    if all.is_empty() {
        return None;
    }
    let n = all.len() as f64;
    let avg = |f: &dyn Fn(&MotionStats) -> Stat| Stat {
        rms: all.iter().map(|m| f(m).rms).sum::<f64>() / n,
        max: all.iter().map(|m| f(m).max).sum::<f64>() / n,
    };
    Some(MotionStats {
        roll_deg: avg(&|m| m.roll_deg),
        pitch_deg: avg(&|m| m.pitch_deg),
        heave_m: avg(&|m| m.heave_m),
    })
}

/// The summary `shipevac run --json` prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    pub scenario: String,
    pub agents: usize,
    pub replications: usize,
    /// Over runs: when everyone was out [s]; the share of runs with everyone out first,
    /// the quantiles over all runs ("not reached", `null`, where too many runs left
    /// someone aboard), and the statistics of the complete runs (`EvacuationTimes`).
    pub evacuation_time_s: Option<EvacuationTimes>,
    /// Share of people evacuated per run, and of runs with nobody left behind, with 95 %
    /// intervals.
    pub evacuated_share: ShareStats,
    /// What auto replications did (absent for a fixed number).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub convergence: Option<Convergence>,
    /// Mean per run of people who reached safety / failed.
    pub evacuated: f64,
    pub failed: f64,
    /// Losing footing on the moving deck, over all people of all runs.
    pub holding: Holding,
    /// Motion-induced interruptions (tipping), if the deck moved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mii: Option<MiiSummary>,
    /// The ship motion (mean over runs of each run's RMS and maximum), if it moved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionStats>,
    /// The measured motion the crowd felt, when the sea was a record.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion_record: Option<crate::sea::RecordInfo>,
    /// How the runs went as the list grew, when it changes (a `list` or a motion record).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub list: Option<ListSummary>,
    /// When the runs went to the muster list's stations (`sim.evacuate_to`): mean per run
    /// of the people sent to another station than their own, theirs out of reach.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reassigned: Option<f64>,
    pub runs: Vec<RunLine>,
}

impl RunSummary {
    pub fn new(name: &str, world: &World, outcomes: &[RunDigest]) -> Self {
        let runs: Vec<RunLine> = outcomes
            .iter()
            .map(|o| RunLine {
                seed: o.seed,
                evacuation_time_s: o.evacuation_time_s,
                last_exit_s: o.last_exit_s,
                cut_by_time_limit: o.time_limited,
                evacuated: o.evacuated,
                failed: o.failed,
                last_out: o.last_out.clone(),
                max_stuck_s: o.max_stuck_s,
                list: RunList::of(
                    world,
                    &o.evacuated_curve,
                    o.curve_dt,
                    o.people,
                    o.last_exit_s,
                ),
            })
            .collect();
        let n = outcomes.len().max(1) as f64;
        RunSummary {
            scenario: name.to_string(),
            agents: outcomes.first().map_or(0, |o| o.people),
            replications: outcomes.len(),
            evacuation_time_s: RunDigest::times(world, outcomes),
            evacuated_share: share_stats(
                &outcomes
                    .iter()
                    .map(|o| (o.evacuated, o.people))
                    .collect::<Vec<_>>(),
            ),
            convergence: None,
            evacuated: outcomes.iter().map(|o| o.evacuated as f64).sum::<f64>() / n,
            failed: outcomes.iter().map(|o| o.failed as f64).sum::<f64>() / n,
            holding: Holding::of(outcomes),
            mii: MiiSummary::of(world, outcomes),
            motion: mean_motion(outcomes),
            motion_record: world
                .motion
                .as_ref()
                .and_then(|m| m.record.as_ref())
                .map(|r| r.info.clone()),
            list: ListSummary::of(
                world,
                &runs
                    .iter()
                    .filter_map(|r| r.list.as_ref())
                    .collect::<Vec<_>>(),
                &runs.iter().map(|r| r.evacuation_time_s).collect::<Vec<_>>(),
            ),
            reassigned: (world.settings.evacuate_to
                == crate::crowd::world::EvacuateTo::AssemblyStations)
                .then(|| outcomes.iter().map(|o| o.reassigned as f64).sum::<f64>() / n),
            runs,
        }
    }
}

/// Name of the place at `p` on deck `d`: the nearest exit, stair end or point of interest.
pub fn place_name(ship: &Ship, d: usize, p: Vec2) -> String {
    let deck = &ship.decks[d];
    let mut best: Option<(f64, String)> = None;
    let mut consider = |dist: f64, name: String| {
        if best.as_ref().is_none_or(|(b, _)| dist < *b) {
            best = Some((dist, name));
        }
    };
    for e in &deck.exits {
        consider(e.segment.distance_to(p), format!("exit {}", e.id));
    }
    // A stair by where it leads (its id is the generator's, "stair-mid2-2-3").
    for s in &ship.stairs {
        for (end, other, way) in [(&s.from, &s.to, "up"), (&s.to, &s.from, "down")] {
            if end.deck == deck.id {
                consider(
                    end.segment.distance_to(p),
                    format!("the stair {way} to deck {}", other.deck),
                );
            }
        }
    }
    for poi in &deck.pois {
        let c = poi.polygon.iter().fold(Vec2::ZERO, |a, &q| a + q)
            * (1.0 / poi.polygon.len().max(1) as f64);
        consider((c - p).norm(), format!("near {}", poi.id));
    }
    match best {
        Some((d, name)) if d < 15.0 => format!("{name} ({:.0} m away)", d),
        _ => format!("({:.1}, {:.1})", p.x, p.y),
    }
}
