//! The scenario document: what a user writes (a scenario file for `shipevac run`, the
//! body of `POST /api/v1/scenarios`), with its defaults.

use serde::{Deserialize, Serialize};

use crate::analysis::adaptive::Replications;
use crate::analysis::imo::AssessmentInput;
use crate::crowd::footing::Surfaces;
use crate::crowd::inertial::MotionParams;
use crate::crowd::population::{Demographic, GroupSpec, Placement, ResponseTime};
use crate::crowd::{SimSettings, SocialForceParams};
use crate::error::FieldError;
use crate::sea::hydro::HullFile;
use crate::ship::layout::Ship;

use super::sea_input::{External, SeaInput};

/// Which ship: inline, a path to a ship file, or `builtin:NAME`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ShipRef {
    Named(String),
    Inline(Box<Ship>),
}

/// The built-in ship, where a document names none.
impl Default for ShipRef {
    fn default() -> Self {
        ShipRef::Named("builtin:costa-allegra".into())
    }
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
    /// A list that changes over time (a flooding ship), instead of `heel_deg` and
    /// `trim_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub list: Option<ListInput>,
    /// A breach of the ship's subdivision: the list over time is the flooding's
    /// (instead of `heel_deg`, `trim_deg` and `list`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damage: Option<DamageInput>,
    /// Static friction of each kind of floor (`crowd::footing`); defaults documented there.
    #[serde(default, skip_serializing_if = "is_default")]
    pub surfaces: Surfaces,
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

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// The list over time: `points` [[t_s, heel_deg, trim_deg], …], piecewise linear and
/// held after the last; or a heel growing from `initial_heel_deg` at
/// `heel_rate_deg_per_min` until `final_heel_deg` (trim 0), the master's way of saying it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListInput {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 3]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_heel_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heel_rate_deg_per_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_heel_deg: Option<f64>,
}

/// A damage case: the breach (an id from the ship file's `subdivision.breaches`) and the
/// heel the report times.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamageInput {
    pub breach: String,
    #[serde(default = "default_critical_heel")]
    pub critical_heel_deg: f64,
    /// How long after the breach the alarm sounds [s] (0: at once): the flooding has run
    /// that long when the scenario's clock, and everyone's response, starts.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub alarm_after_s: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn default_critical_heel() -> f64 {
    crate::analysis::list_runs::HEADLINE_HEEL_DEG
}

fn default_ship() -> ShipRef {
    ShipRef::default()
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
