//! What a replication needs that does not change between replications: the ship, its
//! route graph, the population recipe, the parameters and how the deck moves, checked
//! once when the world is built.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::crowd::footing::{DeckFloors, Surfaces};
use crate::crowd::inertial::MotionParams;
use crate::crowd::list::ListCurve;
use crate::crowd::params::SocialForceParams;
use crate::crowd::population::{self, AgentSpec, GroupSpec};
use crate::crowd::water::Flooding;
use crate::crowd::water_routes::WaterRoutes;
use crate::error::FieldError;
use crate::geometry::{Segment, Vec2};
use std::sync::Arc;

use crate::sea::{HullModel, MotionRecord, SeaSpec};
use crate::ship::layout::Ship;
use crate::ship::routes::{GridParams, RouteField, Routes};
use crate::ship::targets::Destination;
use crate::ship::validate::is_free;

/// Simulation settings of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSettings {
    /// Time step [s]. HFV 2000 ask ≤ 0.01 s for their stiff contact terms; with the
    /// calibrated soft bodies (2000 N/m, docs/model.md) 0.02 s gives the same evacuation
    /// times as 0.01 and 0.005 s over 100 paired runs (docs/performance.md, "The time
    /// step"), at half the cost.
    pub dt: f64,
    /// Time limit [s]; whoever is still on board then has failed.
    pub max_time_s: f64,
    /// An agent with no route for this many consecutive steps has failed (the seed's rule;
    /// 2 s at the default dt).
    pub no_route_steps: u32,
    /// How often each agent re-plans its next waypoint [s].
    pub route_interval_s: f64,
    /// Sampling interval of the evacuated-share curve [s].
    pub curve_dt: f64,
    /// Sampling interval of the replay frames [s]; `None` records none.
    pub trajectory_dt: Option<f64>,
    pub grid: GridParams,
    /// Where people go: the ship's exits, or the muster list's assembly stations.
    pub evacuate_to: EvacuateTo,
}

/// Where the evacuation ends.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EvacuateTo {
    /// The nearest exit open to one's route group (rooms, the IMO verification tests,
    /// the seed paper's evacuation).
    #[default]
    Exits,
    /// The assembly station the ship's muster list assigns to one's cabin or public
    /// space (the nearest station when none is assigned, or when one's own cannot be
    /// reached: counted as reassigned); crew to their duty stations (MSC.1/Circ.1533's
    /// assembly analysis).
    AssemblyStations,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            dt: 0.02,
            max_time_s: 3600.0,
            no_route_steps: 100,
            route_interval_s: 0.2,
            curve_dt: 1.0,
            trajectory_dt: None,
            grid: GridParams::default(),
            evacuate_to: EvacuateTo::Exits,
        }
    }
}

/// Longest simulated evacuation a scenario may ask for [s].
pub const MAX_SIM_TIME_S: f64 = 4.0 * 3600.0;

impl SimSettings {
    pub fn validate(&self) -> Result<(), FieldError> {
        let range = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(FieldError::new(
                    format!("sim.{name}"),
                    format!("must be between {lo} and {hi}, got {v}"),
                ))
            }
        };
        range("dt", self.dt, 0.001, 0.02)?;
        range("max_time_s", self.max_time_s, 1.0, MAX_SIM_TIME_S)?;
        range("route_interval_s", self.route_interval_s, self.dt, 5.0)?;
        range("curve_dt", self.curve_dt, 0.1, 60.0)?;
        range("grid.min_cell", self.grid.min_cell, 0.05, 2.0)?;
        range(
            "grid.max_cell",
            self.grid.max_cell,
            self.grid.min_cell,
            50.0,
        )?;
        if let Some(t) = self.trajectory_dt {
            range("trajectory_dt", t, self.dt, 60.0)?;
        }
        if self.no_route_steps == 0 {
            return Err(FieldError::new("sim.no_route_steps", "must be at least 1"));
        }
        Ok(())
    }
}

/// Everything a replication needs that does not change between replications: the ship,
/// its route graph, the population recipe and the parameters. The costly parts (ship,
/// route graph, fields, rails) are shared, so the options of a sweep that differ only in
/// how the deck moves build them once (`World::with_motion`).
#[derive(Clone)]
pub struct World {
    pub ship: Arc<Ship>,
    pub routes: Arc<Routes>,
    pub groups: Vec<GroupSpec>,
    pub params: SocialForceParams,
    pub settings: SimSettings,
    /// The destinations route fields lead to, sorted; `fields` and every epoch of
    /// `water_routes` hold one field per destination, in this order.
    pub(super) keys: Arc<Vec<Destination>>,
    pub(super) fields: Arc<Vec<RouteField>>,
    /// The assembly station each cabin and public space musters at: (deck, POI) → station.
    muster_of: Arc<std::collections::HashMap<(usize, usize), usize>>,
    /// The fields as the flooding's water closes and opens parts of the decks (a damage
    /// case whose water gets too deep to walk in somewhere).
    pub(super) water_routes: Option<Arc<WaterRoutes>>,
    /// Inward unit normal of each stair end's landing: [from, to].
    pub(super) landing_normals: Arc<Vec<[Vec2; 2]>>,
    /// The moving deck, if the ship moves or lists.
    pub motion: Option<DeckMotion>,
    /// Handrail segments of each deck.
    pub(super) handrails: Arc<Vec<Vec<Segment>>>,
    /// Where each deck's floor is not interior (open decks), for its friction.
    pub(super) floors: Arc<Vec<DeckFloors>>,
}

/// How the ship moves: a sea, the hull, speed and heading, the list over time, and the
/// floors' friction. Each replication draws its own sea from its seed, unless the motion
/// is a measured record (the same for every replication, on top of the list, its slow
/// part counted as list: `MotionRecord::list_at`).
#[derive(Clone, Debug, PartialEq)]
pub struct DeckMotion {
    pub sea: SeaSpec,
    pub hull: HullModel,
    /// The ship's measured motion, when given instead of a sea.
    pub record: Option<Arc<MotionRecord>>,
    /// [m/s]
    pub speed_m_s: f64,
    /// Where the waves come from, off the bow [rad].
    pub heading_rad: f64,
    /// Heel (> 0 starboard down) and trim (> 0 bow down) over time [rad].
    pub list: ListCurve,
    /// The flooding the list comes from, with the water on the decks (a damage case).
    pub flooding: Option<Arc<Flooding>>,
    /// Static friction of each kind of floor.
    pub surfaces: Surfaces,
    pub params: MotionParams,
}

/// Steepest heel a list may reach [deg]: the slope tables' last row (`crowd::gait`); a
/// sinking ship passes 30° (the Sewol reached 45°), where people are isolated.
pub const MAX_LIST_HEEL_DEG: f64 = 45.0;
/// Steepest trim [deg].
pub const MAX_TRIM_DEG: f64 = 20.0;
impl DeckMotion {
    /// The one check of a moving deck, whichever door the scenario came in by. Angles are
    /// reported in degrees, as given.
    pub fn validate(&self) -> Result<(), FieldError> {
        self.params.validate()?;
        self.sea
            .validate()
            .map_err(|e| FieldError::from(e).under("sea"))?;
        self.hull
            .hull()
            .validate()
            .map_err(|e| FieldError::from(e).under("hull"))?;
        self.surfaces.validate()?;
        let (heel, trim) = self.list.max_abs();
        for (name, v, lim) in [
            ("heel", heel, MAX_LIST_HEEL_DEG),
            ("trim", trim, MAX_TRIM_DEG),
        ] {
            if v > lim.to_radians() * (1.0 + 1e-12) {
                return Err(FieldError::new(
                    "list",
                    format!(
                        "the {name} must stay within ±{lim} degrees, got {}",
                        (v.to_degrees() * 1e9).round() / 1e9
                    ),
                ));
            }
        }
        // The user's ranges of speed and heading are `scenario::handling`'s; here only
        // what the motion model needs.
        if !(self.speed_m_s.is_finite() && self.speed_m_s >= 0.0) {
            return Err(FieldError::new(
                "speed_kn",
                format!("must be a speed of 0 or more, got {} m/s", self.speed_m_s),
            ));
        }
        if !self.heading_rad.is_finite() {
            return Err(FieldError::new("heading_deg", "must be a finite angle"));
        }
        Ok(())
    }

    /// Whether this is no motion at all (calm, upright): the crowd core alone.
    pub fn is_still_and_level(&self) -> bool {
        self.sea.is_calm() && self.record.is_none() && self.list.is_level()
    }

    /// The list at time t: the list curve's, with a record's slow part [rad].
    pub fn list_at(&self, t: f64) -> (f64, f64) {
        let (h, p) = self.list.at(t);
        let [r, q] = self.record.as_ref().map_or([0.0; 2], |m| m.list_at(t));
        (h + r, p + q)
    }
}

impl World {
    /// The ship's own checks (`ship::validate`): the first problem names the field, the
    /// others follow, one a line.
    pub fn check_ship(ship: &Ship) -> Result<(), FieldError> {
        crate::ship::validate::validate(ship).map_err(|ps| {
            let mut message = ps.0[0].message.clone();
            for p in &ps.0[1..] {
                message.push_str(&format!("\nship: {p}"));
            }
            FieldError::new(ps.0[0].path.clone(), message).under("ship")
        })
    }

    /// Every check of a world's inputs but the ship's own (`check_ship`), building nothing:
    /// the parameters, the settings, how the deck moves and the population on this ship.
    pub fn check(
        ship: &Ship,
        groups: &[GroupSpec],
        params: &SocialForceParams,
        settings: &SimSettings,
        motion: Option<&DeckMotion>,
    ) -> Result<(), FieldError> {
        params.validate()?;
        settings.validate()?;
        if let Some(m) = motion {
            m.validate()?;
        }
        if settings.evacuate_to == EvacuateTo::AssemblyStations
            && ship.muster.as_ref().is_none_or(|m| m.stations.is_empty())
        {
            return Err(FieldError::new(
                "sim.evacuate_to",
                "assembly_stations needs a ship with a muster list (`muster.stations`)",
            ));
        }
        population::validate(groups, ship)
    }

    /// Check the ship, population and settings and build the route graph. The messages
    /// of errors start with the path of the bad field.
    pub fn new(
        ship: Ship,
        groups: Vec<GroupSpec>,
        params: SocialForceParams,
        settings: SimSettings,
        motion: Option<DeckMotion>,
    ) -> Result<World, FieldError> {
        Self::check_ship(&ship)?;
        Self::check(&ship, &groups, &params, &settings, motion.as_ref())?;
        Ok(Self::build(ship, groups, params, settings, motion))
    }

    /// Build the world (the route graph, its fields, rails and landings) from inputs that
    /// `check_ship` and `check` accepted.
    pub fn build(
        ship: Ship,
        groups: Vec<GroupSpec>,
        params: SocialForceParams,
        settings: SimSettings,
        motion: Option<DeckMotion>,
    ) -> World {
        let motion = motion.filter(|m| !m.is_still_and_level());
        let handrails = ship
            .decks
            .iter()
            .map(|d| {
                d.handrails
                    .iter()
                    .flat_map(|rail| rail.windows(2).map(|w| Segment::new(w[0], w[1])))
                    .collect()
            })
            .collect();
        let keys = route_keys(&ship, &groups, settings.evacuate_to);
        let routes = Routes::build_to(&ship, settings.grid, &keys);
        let water_routes = water_routes(&routes, &keys, motion.as_ref());
        let fields: Vec<RouteField> = keys
            .iter()
            .map(|k| routes.field_to(k).expect("built").clone())
            .collect();
        let muster_of = Arc::new(
            ship.muster
                .as_ref()
                .map(|m| crate::ship::muster::station_of_poi(&ship, m))
                .unwrap_or_default(),
        );
        let landing_normals = ship
            .stairs
            .iter()
            .map(|s| {
                let n = |end: &crate::ship::layout::StairEnd| {
                    let d = ship.deck_index(&end.deck).expect("validated");
                    inward_normal(&ship, d, &end.segment)
                };
                [n(&s.from), n(&s.to)]
            })
            .collect();
        let floors = ship.decks.iter().map(DeckFloors::of).collect();
        World {
            ship: Arc::new(ship),
            routes: Arc::new(routes),
            groups,
            params,
            settings,
            keys: Arc::new(keys),
            fields: Arc::new(fields),
            muster_of,
            water_routes,
            landing_normals: Arc::new(landing_normals),
            motion,
            handrails: Arc::new(handrails),
            floors: Arc::new(floors),
        }
    }

    /// This world with the deck moving otherwise (another sea, speed or heading), its
    /// ship, route graph and fields shared rather than built again.
    pub fn with_motion(&self, motion: Option<DeckMotion>) -> Result<World, FieldError> {
        if let Some(m) = &motion {
            m.validate()?;
        }
        let motion = motion.filter(|m| !m.is_still_and_level());
        let flooding = |m: Option<&DeckMotion>| m.and_then(|m| m.flooding.clone());
        let same_water = match (flooding(self.motion.as_ref()), flooding(motion.as_ref())) {
            (Some(a), Some(b)) => Arc::ptr_eq(&a, &b) || a == b,
            (None, None) => true,
            _ => false,
        };
        let water_routes = if same_water {
            self.water_routes.clone()
        } else {
            water_routes(&self.routes, &self.keys, motion.as_ref())
        };
        Ok(World {
            motion,
            water_routes,
            ..self.clone()
        })
    }

    /// The route fields in force at time t, by route key.
    pub(super) fn fields_at(&self, t: f64) -> &[RouteField] {
        match &self.water_routes {
            Some(w) if w.epoch_at(t) > 0 => w.fields(w.epoch_at(t)),
            _ => &self.fields,
        }
    }

    /// Whether the population has response times of its own (the IMO assessment then adds
    /// no separate R).
    pub fn simulates_response(&self) -> bool {
        self.groups
            .iter()
            .any(|g| !matches!(g.response, population::ResponseTime::Fixed(r) if r == 0.0))
    }

    /// The people of one replication, as drawn from its seed, each with where they go.
    pub fn draw_population(&self, seed: u64) -> Vec<AgentSpec> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut people = population::draw(&self.groups, &self.ship, &self.routes, &mut rng);
        if self.settings.evacuate_to == EvacuateTo::AssemblyStations {
            self.send_to_stations(&mut people);
        }
        people
    }

    /// Passengers to the station their cabin or public space musters at (the nearest
    /// without one); crew to the duty stations, in turn by each station's crew number
    /// (as passengers when the list has none).
    fn send_to_stations(&self, people: &mut [AgentSpec]) {
        let posts = &self.routes.targets.posts;
        let rota: Vec<usize> = posts
            .iter()
            .enumerate()
            .flat_map(|(k, p)| std::iter::repeat_n(k, p.crew as usize))
            .collect();
        let mut crew_seen = 0;
        for a in people.iter_mut() {
            let is_crew = a.demographic.starts_with("crew_");
            a.destination = if is_crew && !rota.is_empty() {
                crew_seen += 1;
                Destination::CrewPost(rota[(crew_seen - 1) % rota.len()])
            } else {
                a.poi
                    .and_then(|p| self.muster_of.get(&p).copied())
                    .map_or(Destination::AnyStation, Destination::Station)
            };
        }
    }

    /// The index of a destination's field among `keys`.
    pub(super) fn key_of(&self, dest: &Destination) -> Option<usize> {
        self.keys.binary_search(dest).ok()
    }

    /// The destination of the field at `key`.
    pub(super) fn destination(&self, key: usize) -> &Destination {
        &self.keys[key]
    }
}

/// Unit normal of a segment pointing into the free space of its deck.
fn inward_normal(ship: &Ship, deck: usize, seg: &Segment) -> Vec2 {
    let n = (seg.b - seg.a).perp().normalized();
    let m = seg.midpoint();
    if is_free(&ship.decks[deck], m + n * 0.2) {
        n
    } else {
        -n
    }
}

/// The destinations of a population, sorted, once each: each group's route group to the
/// exits, or every assembly station, the nearest of them and every duty station.
fn route_keys(ship: &Ship, groups: &[GroupSpec], to: EvacuateTo) -> Vec<Destination> {
    let mut keys: Vec<Destination> = match to {
        EvacuateTo::Exits => groups
            .iter()
            .map(|g| Destination::Exits(g.route_group.clone()))
            .collect(),
        EvacuateTo::AssemblyStations => {
            let (stations, posts) = ship
                .muster
                .as_ref()
                .map_or((0, 0), |m| (m.stations.len(), m.crew_stations.len()));
            (0..stations)
                .map(Destination::Station)
                .chain([Destination::AnyStation])
                .chain((0..posts).map(Destination::CrewPost))
                .collect()
        }
    };
    keys.sort();
    keys.dedup();
    keys
}

/// The route epochs of a damage case whose water closes parts of the decks.
fn water_routes(
    routes: &Routes,
    keys: &[Destination],
    motion: Option<&DeckMotion>,
) -> Option<Arc<WaterRoutes>> {
    let flooding = motion?.flooding.as_ref()?;
    WaterRoutes::of(routes, keys, flooding).map(Arc::new)
}
