//! Where people go besides the exits (issue 33, item 2): the muster list's assembly
//! stations and crew duty stations as targets of the route graph. A passenger has
//! arrived when their centre is inside their station's area (the circular's travel time
//! ends on arrival at the assembly station); a crew member when within `POST_REACH_M` of
//! where one can stand at their duty station.

use crate::geometry::{Aabb, Vec2, ring_contains};
use crate::ship::layout::{Polygon, Ship};

/// A crew member is at their duty station within this distance of where one can stand
/// at it [m].
pub const POST_REACH_M: f64 = 1.0;
/// Where one can stand at a duty station: the nearest route leaf whose centre keeps this
/// far from walls and obstacles (a large body, 0.35 m, and a margin) [m]; a station's
/// point may lie in the shell or behind a counter.
pub const STAND_CLEARANCE_M: f64 = 0.45;

/// What a route field leads to.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Destination {
    /// The exits open to a route group (`None`: the unrestricted ones): the ship's
    /// own escape model.
    Exits(Option<String>),
    /// Assembly station k of the muster list.
    Station(usize),
    /// The nearest assembly station: for people whose own cannot be reached, or who are
    /// assigned to none.
    AnyStation,
    /// Crew duty station k of the muster list.
    CrewPost(usize),
}

impl From<Option<String>> for Destination {
    fn from(group: Option<String>) -> Self {
        Destination::Exits(group)
    }
}

/// An assembly station's area on its deck.
#[derive(Clone, Debug)]
pub struct StationArea {
    pub id: String,
    pub deck: usize,
    pub polygon: Polygon,
    pub bounds: Aabb,
}

/// A crew duty station's point on its deck.
#[derive(Clone, Debug)]
pub struct CrewPost {
    pub id: String,
    pub deck: usize,
    pub at: Vec2,
    /// Where they stand (`STAND_CLEARANCE_M`): `at` until the route graph finds it.
    pub stand: Vec2,
    /// Crew the muster list puts there.
    pub crew: u32,
}

/// The muster list's places, by index as in the ship file (empty without a muster list).
#[derive(Clone, Debug, Default)]
pub struct Targets {
    pub stations: Vec<StationArea>,
    pub posts: Vec<CrewPost>,
}

impl Targets {
    /// The places of a validated ship's muster list (those on unknown decks left out, so
    /// indices match the file only for a valid ship).
    pub fn of(ship: &Ship) -> Targets {
        let Some(m) = &ship.muster else {
            return Targets::default();
        };
        Targets {
            stations: m
                .stations
                .iter()
                .filter_map(|s| {
                    Some(StationArea {
                        id: s.id.clone(),
                        deck: ship.deck_index(&s.deck)?,
                        polygon: s.polygon.clone(),
                        bounds: Aabb::of_points(&s.polygon),
                    })
                })
                .collect(),
            posts: m
                .crew_stations
                .iter()
                .filter_map(|c| {
                    Some(CrewPost {
                        id: c.id.clone(),
                        deck: ship.deck_index(&c.deck)?,
                        at: c.at,
                        stand: c.at,
                        crew: c.crew,
                    })
                })
                .collect(),
        }
    }

    /// Whether the area of station k holds `p` on deck `deck`.
    fn in_station(&self, k: usize, deck: usize, p: Vec2) -> bool {
        let s = &self.stations[k];
        s.deck == deck && s.bounds.contains(p) && ring_contains(&s.polygon, p)
    }

    /// The station or duty station someone heading for `dest` has reached at `p` on
    /// `deck`, by its id; `None` for the exits (reached through their openings) and short
    /// of the target.
    pub fn reached(&self, dest: &Destination, deck: usize, p: Vec2) -> Option<&str> {
        match *dest {
            Destination::Exits(_) => None,
            Destination::Station(k) => self
                .in_station(k, deck, p)
                .then(|| self.stations[k].id.as_str()),
            Destination::AnyStation => (0..self.stations.len())
                .find(|&k| self.in_station(k, deck, p))
                .map(|k| self.stations[k].id.as_str()),
            Destination::CrewPost(k) => {
                let c = &self.posts[k];
                (c.deck == deck && (p - c.stand).norm() <= POST_REACH_M).then_some(c.id.as_str())
            }
        }
    }
}
