//! The muster list in the ship file (issue 33, item 1): assembly stations and who musters
//! at each, the survival craft each station embarks into, and the crew's duty stations.
//! Checked with paths like the rest of the file (`muster.stations[2]: …`); the
//! embarkation and launching model that reads it is `analysis::abandonment`.
//!
//! Ship frame of `DESIGN.md` (x forward, y to port, z up from the waterline; metres). A
//! craft's side is the sign of its embarkation point's y (port > 0, starboard < 0).

use std::collections::{HashMap, HashSet};

use serde::{Deserialize, Serialize};

use crate::geometry::{Vec2, ring_area, ring_contains, ring_problem};
use crate::ship::generator::MUSTER_M2_PER_PERSON;
use crate::ship::layout::{PoiKind, Polygon, Ship};
use crate::ship::spatial::DeckIndex;
use crate::ship::validate::Problem;

/// How far a station's corner, a craft's embarkation point or a crew station may lie
/// outside the walkable area of its deck [m] (an embarkation door is in the shell, the
/// craft just outside it).
const POINT_TOLERANCE_M: f64 = 1.0;

/// Largest craft capacity accepted [persons] (LSA Code 4.4.2.1 approves lifeboats for at
/// most 150; MES and alternative designs carry more, e.g. 370-person lifeboats).
const MAX_CRAFT_CAPACITY: u32 = 1000;

/// The muster block of a ship file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Muster {
    /// Assembly (muster) stations and the cabins and public spaces assigned to each.
    pub stations: Vec<AssemblyStation>,
    /// Survival craft (lifeboats, marine evacuation systems), each embarked from one
    /// station.
    #[serde(default)]
    pub craft: Vec<SurvivalCraft>,
    /// Crew duty stations: where crew go with `sim.evacuate_to: "assembly_stations"`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub crew_stations: Vec<CrewStation>,
}

/// An assembly station: an area of one deck.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssemblyStation {
    pub id: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// The deck id.
    pub deck: String,
    /// The area people assemble in; its clear area (minus the obstacles whose centre is
    /// inside it) at 0.35 m² a person is its capacity.
    pub polygon: Polygon,
    /// A declared capacity [persons], checked against the clear area's; the smaller
    /// counts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capacity: Option<u32>,
    /// The POI ids of the cabins (their berths) and public spaces (their capacity) whose
    /// people muster here.
    #[serde(default)]
    pub assigned: Vec<String>,
}

/// What a survival craft is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CraftKind {
    /// A davit-launched lifeboat, boarded at the embarkation deck and lowered full.
    Lifeboat,
    /// A marine evacuation system: a chute or slide to liferafts on the water.
    Mes,
}

/// Port (y > 0) or starboard (y < 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Port,
    Starboard,
}

impl Side {
    /// The side of a point at `y` (None on the centreline).
    pub fn of_y(y: f64) -> Option<Side> {
        if y > 0.0 {
            Some(Side::Port)
        } else if y < 0.0 {
            Some(Side::Starboard)
        } else {
            None
        }
    }
}

/// A survival craft.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurvivalCraft {
    pub id: String,
    pub kind: CraftKind,
    /// Persons it is certified for.
    pub capacity: u32,
    /// The assembly station whose people embark into it.
    pub station: String,
    /// The deck of its embarkation door (lifeboat) or chute entrance (MES).
    pub deck: String,
    /// The embarkation door or chute entrance [x, y] on that deck [m]; its y gives the
    /// side.
    pub at: Vec2,
    /// Height in the ship frame (above the waterline z = 0) of the davit head (lifeboat)
    /// or of the chute entrance (MES) [m]: H of LSA Code 6.1.2.8 when upright.
    pub davit_z: f64,
    /// Boarding rate through the door (lifeboat; default
    /// `abandonment::LIFEBOAT_BOARDING_PER_MIN`) or chute rate (MES, required)
    /// [persons/min].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_per_min: Option<f64>,
}

impl SurvivalCraft {
    /// Its side (None only for an invalid craft on the centreline).
    pub fn side(&self) -> Option<Side> {
        Side::of_y(self.at.y)
    }
}

/// A crew duty station.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrewStation {
    pub id: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    pub deck: String,
    /// Where the crew stand [x, y] [m].
    pub at: Vec2,
    /// Crew at this station.
    pub crew: u32,
    /// The assembly station whose craft these crew embark in; counted against those
    /// craft (not against the station's area: crew stand at their duty stations).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub embarks_at: Option<String>,
}

impl Muster {
    /// The station `id`'s index.
    pub fn station_index(&self, id: &str) -> Option<usize> {
        self.stations.iter().position(|s| s.id == id)
    }
}

/// Who musters at one station and what it holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StationLoad {
    pub id: String,
    pub deck: String,
    /// Polygon area [m²].
    pub area_m2: f64,
    /// Area minus the obstacles inside it [m²].
    pub clear_m2: f64,
    /// Clear area at 0.35 m² a person (IMO muster-station guidance, SOLAS III/11.5)
    /// [persons].
    pub area_capacity: u64,
    /// The capacity that counts: the declared one if smaller.
    pub capacity: u64,
    /// Passengers assigned: berths of its cabins plus capacity of its public spaces.
    pub passengers: u64,
    /// Crew embarking in its craft.
    pub crew: u64,
    /// Places in its craft.
    pub craft_places: u64,
    /// Polygon centroid [x, y] [m] (for the nearest other station).
    pub centre: Vec2,
}

impl StationLoad {
    /// Everyone embarking from this station.
    pub fn persons(&self) -> u64 {
        self.passengers + self.crew
    }
}

/// Area of `polygon` minus the obstacles of the deck whose vertex mean lies inside it
/// [m²].
fn clear_area(ship: &Ship, deck: &str, polygon: &Polygon) -> f64 {
    let area = ring_area(polygon).abs();
    let Some(d) = ship.deck_index(deck).map(|i| &ship.decks[i]) else {
        return area;
    };
    let taken: f64 = d
        .obstacles
        .iter()
        .filter(|o| !o.is_empty() && ring_contains(polygon, mean(o)))
        .map(|o| ring_area(o).abs())
        .sum();
    (area - taken).max(0.0)
}

fn mean(points: &[Vec2]) -> Vec2 {
    let n = points.len().max(1) as f64;
    let s = points
        .iter()
        .fold(Vec2::ZERO, |a, p| Vec2::new(a.x + p.x, a.y + p.y));
    Vec2::new(s.x / n, s.y / n)
}

/// Every POI of the ship by id: (deck index, POI index); ids on two decks map to None.
fn poi_lookup(ship: &Ship) -> HashMap<&str, Option<(usize, usize)>> {
    let mut m: HashMap<&str, Option<(usize, usize)>> = HashMap::new();
    for (d, deck) in ship.decks.iter().enumerate() {
        for (p, poi) in deck.pois.iter().enumerate() {
            m.entry(poi.id.as_str())
                .and_modify(|e| *e = None)
                .or_insert(Some((d, p)));
        }
    }
    m
}

/// The station each assigned cabin and public space musters at: (deck index, POI index)
/// → station index. Ids naming nothing (or two decks' POIs) are left out; the check
/// reports them.
pub fn station_of_poi(ship: &Ship, m: &Muster) -> HashMap<(usize, usize), usize> {
    let pois = poi_lookup(ship);
    let mut out = HashMap::new();
    for (k, s) in m.stations.iter().enumerate() {
        for at in s
            .assigned
            .iter()
            .filter_map(|id| pois.get(id.as_str()).copied().flatten())
        {
            out.entry(at).or_insert(k);
        }
    }
    out
}

/// The people, capacity and craft places of every station, in file order. Unknown POIs
/// and stations count nothing (the check reports them).
pub fn loads(ship: &Ship, muster: &Muster) -> Vec<StationLoad> {
    let pois = poi_lookup(ship);
    let mut out: Vec<StationLoad> = muster
        .stations
        .iter()
        .map(|s| {
            let clear = clear_area(ship, &s.deck, &s.polygon);
            let area_capacity = (clear / MUSTER_M2_PER_PERSON + 1e-9).floor() as u64;
            let passengers = s
                .assigned
                .iter()
                .filter_map(|id| pois.get(id.as_str()).copied().flatten())
                .map(|(d, p)| {
                    let poi = &ship.decks[d].pois[p];
                    match poi.kind {
                        PoiKind::Cabin => u64::from(poi.berths),
                        PoiKind::Public => u64::from(poi.capacity),
                        PoiKind::Muster | PoiKind::Lift => 0,
                    }
                })
                .sum();
            StationLoad {
                id: s.id.clone(),
                deck: s.deck.clone(),
                area_m2: ring_area(&s.polygon).abs(),
                clear_m2: clear,
                area_capacity,
                capacity: s
                    .capacity
                    .map_or(area_capacity, |c| u64::from(c).min(area_capacity)),
                passengers,
                crew: 0,
                craft_places: 0,
                centre: mean(&s.polygon),
            }
        })
        .collect();
    for c in &muster.crew_stations {
        if let Some(i) = c
            .embarks_at
            .as_deref()
            .and_then(|id| muster.station_index(id))
        {
            out[i].crew += u64::from(c.crew);
        }
    }
    for c in &muster.craft {
        if let Some(i) = muster.station_index(&c.station) {
            out[i].craft_places += u64::from(c.capacity);
        }
    }
    out
}

/// Check the muster list of `ship`; every problem with its path.
pub fn check(ship: &Ship, muster: &Muster, out: &mut Vec<Problem>) {
    let mut add = |path: String, message: String| {
        out.push(Problem {
            path: if path.is_empty() {
                "muster".into()
            } else {
                format!("muster.{path}")
            },
            message,
        })
    };
    let index = |deck: &str| {
        ship.deck_index(deck)
            .map(|i| DeckIndex::new(&ship.decks[i]))
    };
    let mut indexes: HashMap<String, Option<DeckIndex>> = HashMap::new();
    let mut on_deck = |deck: &str, p: Vec2| -> Option<bool> {
        let ix = indexes
            .entry(deck.to_string())
            .or_insert_with(|| index(deck));
        ix.as_ref().map(|ix| ix.near_walkable(p, POINT_TOLERANCE_M))
    };
    if muster.stations.is_empty() {
        add(
            "stations".into(),
            "a muster list needs at least one station".into(),
        );
    }
    let pois = poi_lookup(ship);
    let mut ids = HashSet::new();
    let mut assigned_at: HashMap<&str, String> = HashMap::new();
    for (i, s) in muster.stations.iter().enumerate() {
        let at = format!("stations[{i}]");
        if s.id.trim().is_empty() {
            add(format!("{at}.id"), "must not be empty".into());
        } else if !ids.insert(s.id.as_str()) {
            add(
                format!("{at}.id"),
                format!("duplicate station id {:?}", s.id),
            );
        }
        if let Some(m) = ring_problem(&s.polygon) {
            add(format!("{at}.polygon"), m.into());
        } else {
            match s
                .polygon
                .iter()
                .map(|&p| on_deck(&s.deck, p))
                .collect::<Option<Vec<_>>>()
            {
                None => add(
                    format!("{at}.deck"),
                    format!("no deck with id {:?}", s.deck),
                ),
                Some(v) if v.iter().any(|ok| !ok) => add(
                    format!("{at}.polygon"),
                    format!("is not on the walkable area of deck {:?}", s.deck),
                ),
                Some(_) => {}
            }
        }
        if s.capacity == Some(0) {
            add(format!("{at}.capacity"), "must be at least 1".into());
        }
        for (k, id) in s.assigned.iter().enumerate() {
            let path = format!("{at}.assigned[{k}]");
            match pois.get(id.as_str()) {
                None => add(path, format!("no cabin or public space {id:?}")),
                Some(None) => add(
                    path,
                    format!("{id:?} names a point of interest on two decks; make the ids unique"),
                ),
                Some(Some((d, p))) => {
                    let kind = ship.decks[*d].pois[*p].kind;
                    if !matches!(kind, PoiKind::Cabin | PoiKind::Public) {
                        add(
                            path.clone(),
                            format!("{id:?} is a {kind:?} point, not a cabin or public space"),
                        );
                    }
                    if let Some(first) = assigned_at.get(id.as_str()) {
                        add(path, format!("{id:?} is already assigned at {first}"));
                    } else {
                        assigned_at.insert(id.as_str(), format!("muster.{at} ({:?})", s.id));
                    }
                }
            }
        }
    }
    let unassigned: Vec<&str> = ship
        .decks
        .iter()
        .flat_map(|d| d.pois.iter())
        .filter(|p| p.kind == PoiKind::Cabin && !assigned_at.contains_key(p.id.as_str()))
        .map(|p| p.id.as_str())
        .collect();
    if !unassigned.is_empty() {
        add(
            "stations".into(),
            format!(
                "{} cabin(s) are assigned to no station (first: {})",
                unassigned.len(),
                unassigned[..unassigned.len().min(5)].join(", ")
            ),
        );
    }
    let mut craft_ids = HashSet::new();
    for (i, c) in muster.craft.iter().enumerate() {
        let at = format!("craft[{i}]");
        if c.id.trim().is_empty() {
            add(format!("{at}.id"), "must not be empty".into());
        } else if !craft_ids.insert(c.id.as_str()) {
            add(format!("{at}.id"), format!("duplicate craft id {:?}", c.id));
        }
        if c.capacity == 0 || c.capacity > MAX_CRAFT_CAPACITY {
            add(
                format!("{at}.capacity"),
                format!(
                    "must be between 1 and {MAX_CRAFT_CAPACITY}, got {}",
                    c.capacity
                ),
            );
        }
        if muster.station_index(&c.station).is_none() {
            add(
                format!("{at}.station"),
                format!("no station {:?}", c.station),
            );
        }
        if !c.at.is_finite() {
            add(format!("{at}.at"), "must be finite".into());
        } else {
            match on_deck(&c.deck, c.at) {
                None => add(
                    format!("{at}.deck"),
                    format!("no deck with id {:?}", c.deck),
                ),
                Some(false) => add(
                    format!("{at}.at"),
                    format!(
                        "is more than {POINT_TOLERANCE_M} m from the walkable area of deck {:?}",
                        c.deck
                    ),
                ),
                Some(true) => {}
            }
            if c.side().is_none() {
                add(
                    format!("{at}.at"),
                    "a craft is on one side: y must not be 0 (y > 0 port, y < 0 starboard)".into(),
                );
            }
        }
        if !(c.davit_z.is_finite() && c.davit_z > 0.0 && c.davit_z <= 100.0) {
            add(
                format!("{at}.davit_z"),
                format!(
                    "must be above the waterline (> 0) and <= 100 m, got {}",
                    c.davit_z
                ),
            );
        }
        match c.rate_per_min {
            Some(r) if !(r.is_finite() && r > 0.0 && r <= 1000.0) => add(
                format!("{at}.rate_per_min"),
                format!("must be > 0 and <= 1000 persons/min, got {r}"),
            ),
            None if c.kind == CraftKind::Mes => add(
                format!("{at}.rate_per_min"),
                "an MES needs its chute rate (persons/min, from its timed deployment)".into(),
            ),
            _ => {}
        }
    }
    let mut crew_ids = HashSet::new();
    for (i, c) in muster.crew_stations.iter().enumerate() {
        let at = format!("crew_stations[{i}]");
        if !crew_ids.insert(c.id.as_str()) {
            add(
                format!("{at}.id"),
                format!("duplicate crew station id {:?}", c.id),
            );
        }
        if c.crew == 0 {
            add(format!("{at}.crew"), "must be at least 1".into());
        }
        match on_deck(&c.deck, c.at) {
            None => add(
                format!("{at}.deck"),
                format!("no deck with id {:?}", c.deck),
            ),
            Some(false) => add(
                format!("{at}.at"),
                format!("is not on the walkable area of deck {:?}", c.deck),
            ),
            Some(true) => {}
        }
        if let Some(id) = &c.embarks_at
            && muster.station_index(id).is_none()
        {
            add(format!("{at}.embarks_at"), format!("no station {id:?}"));
        }
    }
    for (i, l) in loads(ship, muster).iter().enumerate() {
        let at = format!("stations[{i}]");
        if l.passengers > l.capacity {
            add(
                at.clone(),
                format!(
                    "station {:?} holds {} (clear area {:.1} m² at {MUSTER_M2_PER_PERSON} m² a \
                     person{}) but {} passengers are assigned to it",
                    l.id,
                    l.capacity,
                    l.clear_m2,
                    if l.capacity < l.area_capacity {
                        ", declared less"
                    } else {
                        ""
                    },
                    l.passengers
                ),
            );
        }
        if let Some(c) = muster.stations[i].capacity
            && u64::from(c) > l.area_capacity
        {
            add(
                format!("{at}.capacity"),
                format!(
                    "declared {c}, but the clear area {:.1} m² at {MUSTER_M2_PER_PERSON} m² a \
                     person holds {}",
                    l.clear_m2, l.area_capacity
                ),
            );
        }
        if l.persons() > l.craft_places {
            add(
                at,
                format!(
                    "the craft of station {:?} hold {} but {} persons embark there ({} \
                     passengers, {} crew)",
                    l.id,
                    l.craft_places,
                    l.persons(),
                    l.passengers,
                    l.crew
                ),
            );
        }
    }
}
