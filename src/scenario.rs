//! The scenario request and `run`: replications of one evacuation, in parallel, each a
//! pure function of the scenario and its own seed.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::analysis::density::ShipDensity;
use crate::analysis::digest::RunDigest;
use crate::analysis::imo::AssessmentInput;
use crate::budget::{Budgets, Frames, Horizon, ScenarioCost};
use crate::crowd::inertial::MotionParams;
use crate::crowd::outcome::Outcome;
use crate::crowd::population::{Demographic, GroupSpec, Placement, ResponseTime};
use crate::crowd::world::MAX_SIM_TIME_S;
use crate::crowd::{DeckMotion, SimSettings, SocialForceParams, World};
use crate::error::FieldError;
use crate::sea::hydro::{HullFile, HydroError};
use crate::sea::{Extend, HullModel, KNOT_M_S, MotionRecord, SeaSpec, SpectrumKind};
use crate::ship::layout::Ship;

pub use crate::analysis::adaptive::{AutoReplications, MAX_REPLICATIONS, Replications};
use crate::analysis::adaptive::{Convergence, next_total};
use crate::analysis::ci::half_width;

/// Which ship: inline, a path to a ship file, or `builtin:NAME`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ShipRef {
    Named(String),
    Inline(Box<Ship>),
}

/// A string names a ship; an object is one, read in place so that its errors keep their
/// path (`ship.decks[0].z`: an untagged enum would only say that no variant matched).
impl<'de> Deserialize<'de> for ShipRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = ShipRef;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a ship (an object), a ship file's path or builtin:NAME")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ShipRef, E> {
                Ok(ShipRef::Named(v.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<ShipRef, A::Error> {
                Ship::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(|s| ShipRef::Inline(Box::new(s)))
            }
        }
        d.deserialize_any(Visit)
    }
}

/// Who is on board: either `count` people of the IMO passenger mix in cabins (with a
/// response-time preset or distribution), or explicit `groups`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub response: Option<ResponseInput>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<GroupSpec>,
}

/// A response-time preset or an explicit distribution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ResponseInput {
    Preset(ResponsePreset),
    Distribution(ResponseTime),
}

/// Named response-time distributions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ResponsePreset {
    /// Everyone starts at once (the seed paper's assumption; the default).
    AllAtOnce,
    /// Passengers awake and about: uniform 300–500 s.
    Day,
    /// Passengers asleep in cabins: uniform 420–700 s.
    Night,
}

impl ResponsePreset {
    /// The distribution of a preset. Day and night follow the spread of the IMO
    /// (MSC/Circ.1238) advanced-analysis cases as documented in docs/scenario.md.
    pub fn distribution(self) -> ResponseTime {
        match self {
            ResponsePreset::AllAtOnce => ResponseTime::Fixed(0.0),
            ResponsePreset::Day => ResponseTime::Uniform([300.0, 500.0]),
            ResponsePreset::Night => ResponseTime::Uniform([420.0, 700.0]),
        }
    }
}

impl PopulationSpec {
    /// The groups this spec stands for.
    pub fn groups(&self) -> Result<Vec<GroupSpec>, FieldError> {
        match (self.count, self.groups.is_empty()) {
            (Some(_), false) => Err(FieldError::new(
                "population",
                "give either count or groups, not both",
            )),
            (None, true) => Err(FieldError::new(
                "population",
                "give count (people in cabins) or groups",
            )),
            (None, false) => {
                if self.response.is_some() {
                    return Err(FieldError::new(
                        "population.response",
                        "set the response per group when groups are given",
                    ));
                }
                Ok(self.groups.clone())
            }
            (Some(count), true) => Ok(vec![GroupSpec {
                name: Some("passengers".into()),
                count,
                demographic: Demographic::ImoPassengers,
                placement: Placement::Cabins,
                response: match self.response {
                    None => ResponseTime::default(),
                    Some(ResponseInput::Preset(p)) => p.distribution(),
                    Some(ResponseInput::Distribution(d)) => d,
                },
                route_group: None,
            }]),
        }
    }
}

/// The sea: a sea state in points (table in docs/sea-and-motion.md), Hs / Tp directly, or
/// the ship's measured motion (docs/sea-and-motion.md, "Measured motion").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "SeaFields")]
pub enum SeaInput {
    Points {
        points: u8,
    },
    Parameters {
        hs_m: f64,
        tp_s: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gamma: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        spreading_s: Option<f64>,
    },
    Record {
        record: RecordSource,
        /// How a record shorter than the evacuation goes on (default: mirrored).
        #[serde(default)]
        extend: Extend,
    },
}

/// Most characters in a scenario's or a sweep's name: it is listed on every history page.
pub const MAX_NAME_CHARS: usize = 200;

/// A name of at most `MAX_NAME_CHARS` characters without control characters (which would
/// garble a log line or a table); empty is allowed (the service names the job by its id).
pub fn check_name(path: &str, name: &str) -> Result<(), FieldError> {
    let n = name.chars().count();
    if n > MAX_NAME_CHARS || name.chars().any(char::is_control) {
        return Err(FieldError::new(
            path,
            format!(
                "at most {MAX_NAME_CHARS} characters without control characters, got {n} \
                 characters"
            ),
        ));
    }
    Ok(())
}

/// `sea` as written: every field it may have, so that an unknown one is refused by name
/// and a wrong combination is told apart from a wrong value (an untagged enum only says
/// that no variant matched).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SeaFields {
    points: Option<u8>,
    hs_m: Option<f64>,
    tp_s: Option<f64>,
    gamma: Option<f64>,
    spreading_s: Option<f64>,
    record: Option<RecordSource>,
    extend: Option<Extend>,
}

impl TryFrom<SeaFields> for SeaInput {
    type Error = String;

    fn try_from(f: SeaFields) -> Result<Self, String> {
        let named = |present: &[(&str, bool)]| -> Vec<String> {
            present
                .iter()
                .filter(|(_, p)| *p)
                .map(|(n, _)| format!("`{n}`"))
                .collect()
        };
        let spectrum = f.hs_m.is_some() || f.tp_s.is_some();
        let spectrum_extras = [
            ("gamma", f.gamma.is_some()),
            ("spreading_s", f.spreading_s.is_some()),
        ];
        let kinds = named(&[
            ("points", f.points.is_some()),
            ("hs_m", spectrum),
            ("record", f.record.is_some()),
        ]);
        if kinds.len() > 1 {
            return Err(format!(
                "give one of `points`, `hs_m` with `tp_s`, or `record`, not {}",
                kinds.join(" and ")
            ));
        }
        if let Some(points) = f.points {
            let extra = named(&[
                spectrum_extras[0],
                spectrum_extras[1],
                ("extend", f.extend.is_some()),
            ]);
            if !extra.is_empty() {
                return Err(format!("{} does not go with `points`", extra.join(", ")));
            }
            return Ok(SeaInput::Points { points });
        }
        if let Some(record) = f.record {
            let extra = named(&spectrum_extras);
            if !extra.is_empty() {
                return Err(format!("{} does not go with `record`", extra.join(", ")));
            }
            return Ok(SeaInput::Record {
                record,
                extend: f.extend.unwrap_or_default(),
            });
        }
        if f.extend.is_some() {
            return Err("`extend` goes with `record` only".into());
        }
        // The message starts as serde's does, so that the API names `sea.hs_m` or `sea.tp_s`.
        match (f.hs_m, f.tp_s) {
            (Some(hs_m), Some(tp_s)) => Ok(SeaInput::Parameters {
                hs_m,
                tp_s,
                gamma: f.gamma,
                spreading_s: f.spreading_s,
            }),
            (Some(_), None) => Err("missing field `tp_s` (it goes with `hs_m`)".into()),
            (None, Some(_)) => Err("missing field `hs_m` (it goes with `tp_s`)".into()),
            (None, None) => {
                Err("give `points` (sea state 0–9), `hs_m` with `tp_s`, or `record`".into())
            }
        }
    }
}

/// Where a motion record is: a CSV file (read by the CLI, relative to the scenario file),
/// the CSV inline, or a record uploaded to the service (`POST /api/v1/motion-records`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RecordSource {
    Path(String),
    Inline {
        csv: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
    },
    Stored {
        id: String,
    },
}

/// What a scenario names outside itself, read by the caller at the edge (`files.rs` for
/// the CLI, the store for the service) into [`Scenario::external`] before it is parsed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct External {
    /// The hull with its hydrodynamic database, when `hull.hydrodynamics` names one.
    pub hull: Option<HullModel>,
    /// A record's name and CSV text, when `sea.record` is a path or an id.
    pub record: Option<(String, String)>,
}

impl Default for SeaInput {
    fn default() -> Self {
        SeaInput::Points { points: 0 }
    }
}

impl SeaInput {
    /// The validated sea state (calm for a record); errors name the field (`sea.hs_m: …`).
    pub fn spec(&self) -> Result<SeaSpec, FieldError> {
        let spec = match *self {
            SeaInput::Points { points } => SeaSpec::from_points(points),
            SeaInput::Record { .. } => SeaSpec::from_points(0),
            SeaInput::Parameters {
                hs_m,
                tp_s,
                gamma,
                spreading_s,
            } => {
                let base =
                    SeaSpec::jonswap(hs_m, tp_s).map_err(|e| FieldError::from(e).under("sea"))?;
                SeaSpec::new(
                    hs_m,
                    tp_s,
                    SpectrumKind::Jonswap,
                    gamma.unwrap_or(base.gamma),
                    spreading_s.unwrap_or(base.spreading_s),
                )
            }
        };
        spec.map_err(|e| FieldError::from(e).under("sea"))
    }

    /// The measured motion, read from the inline CSV or the text the caller fetched.
    fn record(&self, external: &External) -> Result<Option<MotionRecord>, FieldError> {
        let SeaInput::Record { record, extend } = self else {
            return Ok(None);
        };
        let (name, text) = match (record, &external.record) {
            (RecordSource::Inline { csv, name }, _) => {
                (name.clone().unwrap_or_else(|| "inline".into()), csv.clone())
            }
            (_, Some((name, text))) => (name.clone(), text.clone()),
            (RecordSource::Path(_), None) => {
                return Err(FieldError::new(
                    "sea.record",
                    "a file is read by the CLI; over the API give the CSV inline \
                     ({\"csv\": …}) or upload it (POST /api/v1/motion-records) and give its id",
                ));
            }
            (RecordSource::Stored { id }, None) => {
                return Err(FieldError::new(
                    "sea.record.id",
                    format!("no motion record {id:?}"),
                ));
            }
        };
        let mut parsed = crate::sea::record::parse_csv(&name, &text, *extend)
            .map_err(|e| FieldError::new("sea.record", format!("{name}: {e}")))?;
        // The report names the uploaded record it ran, not only its name.
        if let RecordSource::Stored { id } = record {
            parsed.info.id = Some(id.clone());
        }
        Ok(Some(parsed))
    }
}

/// Replay frames to keep for one replication.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryRequest {
    /// Which replication (0-based).
    #[serde(default)]
    pub replication: u32,
    /// Sampling interval [s].
    #[serde(default = "one_f64")]
    pub dt_s: f64,
}

fn one_f64() -> f64 {
    1.0
}

/// A scenario: ship, population, sea and ship handling, settings, seed, replications.
/// The same document is a scenario file for `shipevac run` and the body of
/// `POST /api/v1/scenarios`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default)]
    pub name: String,
    #[serde(default = "default_ship")]
    pub ship: ShipRef,
    pub population: PopulationSpec,
    #[serde(default)]
    pub sea: SeaInput,
    /// Ship speed through the water [kn].
    #[serde(default)]
    pub speed_kn: f64,
    /// Where the waves come from, off the bow [deg]: 0 head, 90 beam from starboard,
    /// 180 following.
    #[serde(default)]
    pub heading_deg: f64,
    /// Static heel, positive to starboard [deg] (a damaged, listing ship).
    #[serde(default)]
    pub heel_deg: f64,
    /// Static trim, positive bow down [deg].
    #[serde(default)]
    pub trim_deg: f64,
    /// The hull (a hull file's fields, docs/sea-and-motion.md); the Costa Allegra default
    /// when absent. `hydrodynamics` (a WAMIT database) is read by the CLI.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull: Option<HullFile>,
    /// Time limit of each replication [s]; overrides `sim.max_time_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_limit_s: Option<f64>,
    /// Keep replay frames of one replication.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectories: Option<TrajectoryRequest>,
    /// Inputs of the IMO assessment beyond the simulation (R, E + L, the limit).
    #[serde(default)]
    pub assessment: AssessmentInput,
    /// Friction and balance of people on the moving deck.
    #[serde(default)]
    pub motion: MotionParams,
    #[serde(default)]
    pub sim: SimSettings,
    #[serde(default)]
    pub params: SocialForceParams,
    #[serde(default = "one")]
    pub seed: u64,
    /// A number, or `{"auto": {"statistic", "half_width_s", "max"}}`: run until the
    /// statistic's 95 % interval is that narrow (`analysis::adaptive`).
    #[serde(default)]
    pub replications: Replications,
    /// What `hull.hydrodynamics` and `sea.record` name, read at the edge; never part of
    /// the document.
    #[serde(skip)]
    pub external: External,
}

fn default_ship() -> ShipRef {
    ShipRef::Named("builtin:costa-allegra".into())
}

fn one() -> u64 {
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
    /// How the ship moves in this scenario (SI units; degrees and knots converted here).
    pub fn deck_motion(&self) -> Result<DeckMotion, FieldError> {
        let external = &self.external;
        let hull = match (&self.hull, &external.hull) {
            (None, _) => HullModel::default(),
            (Some(h), _) if h.hydrodynamics.is_none() => h.resolve(None).map_err(hull_error)?,
            (Some(_), Some(model)) => model.clone(),
            (Some(_), None) => {
                return Err(FieldError::new(
                    "hull.hydrodynamics",
                    "a hydrodynamic database is read from files by the CLI (shipevac run); \
                     the API does not take one",
                ));
            }
        };
        Ok(DeckMotion {
            sea: self.sea.spec()?,
            hull,
            record: self.sea.record(external)?.map(Arc::new),
            speed_m_s: self.speed_kn * KNOT_M_S,
            heading_rad: self.heading_deg.to_radians(),
            heel_rad: self.heel_deg.to_radians(),
            trim_rad: self.trim_deg.to_radians(),
            params: self.motion,
        })
    }

    /// Build the world of this scenario around a resolved ship, within the default budget.
    pub fn world(&self, ship: Ship) -> Result<World, FieldError> {
        self.world_within(ship, &Budgets::default())
    }

    /// What this scenario will cost on `ship`, refused with the field and the limit when
    /// over `budgets`. Counts only: nothing that grows with the cost is allocated.
    pub fn cost(&self, ship: &Ship, budgets: &Budgets) -> Result<ScenarioCost, FieldError> {
        let groups = self.population.groups()?;
        let max_time_s = self.time_limit_s.unwrap_or(self.sim.max_time_s);
        let trajectory_dt = match self.trajectories {
            Some(t) => Some(t.dt_s),
            None => self.sim.trajectory_dt,
        };
        // Frames are kept for the one replication asked for (and stored in the report),
        // or for every replication when only the settings ask (kept, not stored).
        let frames = match (self.trajectories, self.sim.trajectory_dt) {
            (Some(_), _) => Frames { kept: 1, stored: 1 },
            (None, Some(_)) => Frames {
                kept: self.replications.max_runs(),
                stored: 0,
            },
            (None, None) => Frames::default(),
        };
        budgets.check(
            ship,
            &groups,
            &Horizon {
                dt: self.sim.dt,
                max_time_s,
                curve_dt: self.sim.curve_dt,
                grid: self.sim.grid,
                trajectory_dt,
            },
            self.replications.max_runs(),
            frames,
        )
    }

    /// The simulation settings with the scenario's own time limit, range-checked with the
    /// replications.
    fn settings(&self) -> Result<SimSettings, FieldError> {
        self.replications.check()?;
        let mut sim = self.sim;
        if let Some(t) = self.time_limit_s {
            if !(t.is_finite() && t > 0.0 && t <= MAX_SIM_TIME_S) {
                return Err(FieldError::new(
                    "time_limit_s",
                    format!("must be above 0 and at most {MAX_SIM_TIME_S} s, got {t}"),
                ));
            }
            sim.max_time_s = t;
        }
        Ok(sim)
    }

    /// Build the world of this scenario around a resolved ship: cost it first (refused
    /// over `budgets`), then check and build.
    pub fn world_within(&self, ship: Ship, budgets: &Budgets) -> Result<World, FieldError> {
        let sim = self.settings()?;
        self.cost(&ship, budgets)?;
        let world = World::new(
            ship,
            self.population.groups()?,
            self.params,
            sim,
            Some(self.deck_motion()?),
        )?;
        budgets.check_density(&world.ship, &world.groups)?;
        Ok(world)
    }

    /// Every check of `parse_within` except the ship's own (`ship::check` does that, once
    /// per ship) and without building the route graph, the costly part: what the service
    /// runs when a scenario is submitted. Returns the scenario's cost.
    pub fn check_within(&self, ship: &Ship, budgets: &Budgets) -> Result<ScenarioCost, FieldError> {
        self.assessment.validate()?;
        let sim = self.settings()?;
        let cost = self.cost(ship, budgets)?;
        self.params.validate()?;
        sim.validate()?;
        self.deck_motion()?.validate()?;
        let groups = self.population.groups()?;
        crate::crowd::population::validate(&groups, ship)?;
        budgets.check_density(ship, &groups)?;
        self.check_trajectories()?;
        Ok(cost)
    }

    fn check_trajectories(&self) -> Result<(), FieldError> {
        if let Some(t) = self.trajectories {
            // Auto replications always run their first batch.
            let runs = self.replications.first_batch();
            if t.replication >= runs {
                return Err(FieldError::new(
                    "trajectories.replication",
                    format!(
                        "must be below the replications sure to run ({runs}), got {}",
                        t.replication
                    ),
                ));
            }
            if !(t.dt_s.is_finite() && (0.1..=60.0).contains(&t.dt_s)) {
                return Err(FieldError::new(
                    "trajectories.dt_s",
                    format!("must be between 0.1 and 60 s, got {}", t.dt_s),
                ));
            }
        }
        Ok(())
    }
}

/// A hull file's error as a field of the scenario's `hull`.
fn hull_error(e: HydroError) -> FieldError {
    match e {
        HydroError::Hull { field, reason } => FieldError::new(field, reason).under("hull"),
        e => FieldError::new("hull.hydrodynamics", e.to_string()),
    }
}

pub use crate::analysis::report::ScenarioReport;
pub use crate::analysis::summary::RunSummary;

/// A scenario checked whole, with its world built: valid by construction, since
/// `Scenario::parse` is the only way to make one. Every door (CLI `run`, the API's
/// scenarios and sweeps) parses, then runs this.
pub struct ValidScenario {
    scenario: Scenario,
    world: World,
}

impl ValidScenario {
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    /// Parse `other`, which may differ from this scenario only in its sea, speed and
    /// heading (a sweep's grid point), sharing this world's ship and route graph instead
    /// of building them again; any other difference is parsed in full.
    pub fn for_point(
        &self,
        other: &Scenario,
        budgets: &Budgets,
    ) -> Result<ValidScenario, FieldError> {
        let same_but_motion = Scenario {
            sea: self.scenario.sea.clone(),
            speed_kn: self.scenario.speed_kn,
            heading_deg: self.scenario.heading_deg,
            ..other.clone()
        } == self.scenario;
        if !same_but_motion {
            return other.parse_within((*self.world.ship).clone(), budgets);
        }
        // Ship, population, settings, limits and replay are this scenario's, checked.
        Ok(ValidScenario {
            scenario: other.clone(),
            world: self.world.with_motion(Some(other.deck_motion()?))?,
        })
    }
}

impl Scenario {
    /// Check everything (handling, sea, population, parameters, replications, limits,
    /// assessment, replay) and build the world around a resolved ship.
    pub fn parse(&self, ship: Ship) -> Result<ValidScenario, FieldError> {
        self.parse_within(ship, &Budgets::default())
    }

    /// `parse` within `budgets`: a scenario over any budget is refused before its world is
    /// built.
    pub fn parse_within(&self, ship: Ship, budgets: &Budgets) -> Result<ValidScenario, FieldError> {
        self.assessment.validate()?;
        let mut world = self.world_within(ship, budgets)?;
        self.check_trajectories()?;
        if let Some(t) = self.trajectories {
            world.settings.trajectory_dt = Some(t.dt_s);
        }
        Ok(ValidScenario {
            scenario: self.clone(),
            world,
        })
    }
}

/// Why an evaluation stopped without a report.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// Bad input, naming the field.
    #[error(transparent)]
    Invalid(#[from] FieldError),
    /// The report could not be written out (a bug, not the input's fault).
    #[error("{0}")]
    Internal(String),
    #[error("cancelled")]
    Cancelled,
}

/// A run of a whole scenario: the report its replications add up to and, if asked for,
/// every replication's outcome (replication k at index k).
pub struct Evaluation {
    /// Every run's outcome, person by person, when asked for (else empty: the report
    /// keeps a digest of each run, and memory stays flat in the replications).
    pub outcomes: Vec<Outcome>,
    pub report: ScenarioReport,
}

/// The one run path of a scenario (CLI `run`, API scenarios): its replications in
/// parallel, reporting progress (0–1) after each and stopping early when `cancel` is
/// set; `None` when cancelled. Auto replications run in batches until the statistic's
/// interval is narrow enough (progress then counts towards `max`). Deterministic for
/// any thread count. `keep_outcomes` keeps every run's outcome for the caller.
pub fn run(
    v: &ValidScenario,
    keep_outcomes: bool,
    progress: &(dyn Fn(f64) + Sync),
    cancel: &AtomicBool,
) -> Option<Evaluation> {
    let (sc, world) = (&v.scenario, &v.world);
    let done = AtomicU32::new(0);
    let max = sc.replications.max_runs();
    // Each run's density record is summed as soon as it ends and then dropped: it is
    // most of a run's memory (10 bytes per m² of deck), and the sums are exact, so the
    // order runs end in does not matter.
    let density = std::sync::Mutex::new(ShipDensity::default());
    // So is the outcome, once its digest is taken (unless the caller keeps it).
    let batch = |from: u32, to: u32| -> Option<Vec<(RunDigest, Option<Outcome>)>> {
        (from..to)
            .into_par_iter()
            .map(|k| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                // Frames of the one replication asked for, or of all if the settings ask.
                let frames = match sc.trajectories {
                    Some(t) => t.replication == k,
                    None => world.settings.trajectory_dt.is_some(),
                };
                let mut o = world.run_cancellable(replication_seed(sc.seed, k), frames, cancel)?;
                density
                    .lock()
                    .expect("no panic while adding")
                    .add(&std::mem::take(&mut o.density));
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(f64::from(d) / f64::from(max));
                Some((RunDigest::of(world, &o), keep_outcomes.then_some(o)))
            })
            .collect()
    };
    let (mut runs, mut outcomes): (Vec<RunDigest>, Vec<Option<Outcome>>) =
        batch(0, sc.replications.first_batch())?.into_iter().unzip();
    let mut convergence = None;
    if let Some(auto) = sc.replications.auto() {
        let mut batches = vec![runs.len() as u32];
        loop {
            let times: Vec<f64> = runs.iter().filter_map(|o| o.evacuation_time_s).collect();
            let stats = crate::analysis::stats::summarize(&times);
            let (value, ci) = stats.map_or((None, [None, None]), |s| {
                let (v, ci) = s.get(auto.statistic);
                (Some(v), ci)
            });
            let c = Convergence::new(&auto, value, ci, batches.clone());
            let n = runs.len() as u32;
            if c.converged || n >= auto.max {
                convergence = Some(c);
                break;
            }
            let next = next_total(n, half_width(ci), auto.half_width_s, auto.max);
            let (more_runs, more_outcomes): (Vec<_>, Vec<_>) = batch(n, next)?.into_iter().unzip();
            runs.extend(more_runs);
            outcomes.extend(more_outcomes);
            batches.push(next);
        }
    }
    let density = density.into_inner().expect("no panic while adding");
    let mut report = crate::analysis::report::build(
        &sc.name,
        world,
        &runs,
        &density,
        &sc.assessment,
        sc.trajectories.map(|t| t.replication),
    );
    report.summary.convergence = convergence;
    Some(Evaluation {
        outcomes: outcomes.into_iter().flatten().collect(),
        report,
    })
}

/// Parse and run a scenario within the default budgets.
pub fn evaluate(
    sc: &Scenario,
    ship: Ship,
    progress: &(dyn Fn(f64) + Sync),
    cancel: &AtomicBool,
) -> Result<ScenarioReport, EvalError> {
    evaluate_within(sc, ship, &Budgets::default(), progress, cancel)
}

/// Parse (within `budgets`) and run a scenario, for the API's jobs.
pub fn evaluate_within(
    sc: &Scenario,
    ship: Ship,
    budgets: &Budgets,
    progress: &(dyn Fn(f64) + Sync),
    cancel: &AtomicBool,
) -> Result<ScenarioReport, EvalError> {
    let v = sc.parse_within(ship, budgets)?;
    run(&v, false, progress, cancel)
        .map(|e| e.report)
        .ok_or(EvalError::Cancelled)
}

/// Run `n` replications of a world; outcome k uses `replication_seed(seed, k)`. The
/// result is the same for any size of the rayon pool.
pub fn run_replications(world: &World, seed: u64, n: u32) -> Vec<Outcome> {
    (0..n)
        .into_par_iter()
        .map(|k| world.run(replication_seed(seed, k)))
        .collect()
}
