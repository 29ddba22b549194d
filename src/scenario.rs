//! The scenario request and `run`: replications of one evacuation, in parallel, each a
//! pure function of the scenario and its own seed.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::analysis::stats::{Summary, summarize};
use crate::crowd::outcome::Outcome;
use crate::crowd::population::GroupSpec;
use crate::crowd::{SimSettings, SocialForceParams, World};
use crate::ship::layout::Ship;

/// Most replications one scenario may ask for.
pub const MAX_REPLICATIONS: u32 = 1000;

/// Which ship: inline, a path to a ship file, or `builtin:NAME`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ShipRef {
    Named(String),
    Inline(Box<Ship>),
}

/// Who is on board.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationSpec {
    pub groups: Vec<GroupSpec>,
}

/// A scenario file: ship, population, settings, seed and number of replications.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default)]
    pub name: String,
    pub ship: ShipRef,
    pub population: PopulationSpec,
    #[serde(default)]
    pub sim: SimSettings,
    #[serde(default)]
    pub params: SocialForceParams,
    #[serde(default = "one")]
    pub seed: u64,
    #[serde(default = "one_u32")]
    pub replications: u32,
}

fn one() -> u64 {
    1
}
fn one_u32() -> u32 {
    1
}

/// Seed of replication `k` of a scenario seeded `seed` (SplitMix64 finaliser, Steele et
/// al. 2014), so neighbouring replications get unrelated streams.
pub fn replication_seed(seed: u64, k: u32) -> u64 {
    let mut z = seed.wrapping_add(
        u64::from(k)
            .wrapping_add(1)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15),
    );
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Scenario {
    /// Build the world of this scenario around a resolved ship.
    pub fn world(&self, ship: Ship) -> Result<World, String> {
        if self.replications == 0 || self.replications > MAX_REPLICATIONS {
            return Err(format!(
                "replications: must be between 1 and {MAX_REPLICATIONS}, got {}",
                self.replications
            ));
        }
        World::new(ship, self.population.groups.clone(), self.params, self.sim)
    }
}

/// Run `n` replications of a world; outcome k uses `replication_seed(seed, k)`. The
/// result is the same for any size of the rayon pool.
pub fn run_replications(world: &World, seed: u64, n: u32) -> Vec<Outcome> {
    (0..n)
        .into_par_iter()
        .map(|k| world.run(replication_seed(seed, k)))
        .collect()
}

/// One line per run of the `--json` summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunLine {
    pub seed: u64,
    pub evacuation_time_s: Option<f64>,
    pub evacuated: usize,
    pub failed: usize,
}

/// The summary `shipevac run --json` prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    pub scenario: String,
    pub agents: usize,
    pub replications: usize,
    /// Over runs: time the last person reached safety [s].
    pub evacuation_time_s: Option<Summary>,
    /// Mean per run of people who reached safety / failed.
    pub evacuated: f64,
    pub failed: f64,
    pub runs: Vec<RunLine>,
}

impl RunSummary {
    pub fn new(name: &str, outcomes: &[Outcome]) -> Self {
        let times: Vec<f64> = outcomes
            .iter()
            .filter_map(|o| o.evacuation_time_s)
            .collect();
        let n = outcomes.len().max(1) as f64;
        RunSummary {
            scenario: name.to_string(),
            agents: outcomes.first().map_or(0, |o| o.agents.len()),
            replications: outcomes.len(),
            evacuation_time_s: summarize(&times),
            evacuated: outcomes.iter().map(|o| o.evacuated as f64).sum::<f64>() / n,
            failed: outcomes.iter().map(|o| o.failed as f64).sum::<f64>() / n,
            runs: outcomes
                .iter()
                .map(|o| RunLine {
                    seed: o.seed,
                    evacuation_time_s: o.evacuation_time_s,
                    evacuated: o.evacuated,
                    failed: o.failed,
                })
                .collect(),
        }
    }
}
