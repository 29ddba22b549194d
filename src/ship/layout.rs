//! The ship file format: decks (linked 2D planes), their walkable areas, obstacles, exits,
//! points of interest and handrails, and the stairs that join them. Documented with a
//! worked example in `docs/ship-format.md`; JSON Schema in `docs/ship.schema.json`.

use serde::{Deserialize, Serialize};

use crate::geometry::{Aabb, Segment, Vec2, ring_edges};
use crate::ship::muster::Muster;
use crate::ship::subdivision::Subdivision;

/// A ship: a set of decks in the ship frame (x forward, y to port, z up; metres) and
/// the stairs that link them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ship {
    pub name: String,
    pub decks: Vec<Deck>,
    #[serde(default)]
    pub stairs: Vec<Stair>,
    /// Main vertical zones (SOLAS II-2/9.2: fire zones ≤ 48 m long), as longitudinal
    /// ranges of the ship frame; drawn on plans, not used by the crowd.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vertical_zones: Vec<VerticalZone>,
    /// The watertight subdivision, for flooding (`docs/ship-format.md`, "Subdivision").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subdivision: Option<Subdivision>,
    /// The muster list: assembly stations, who musters where, survival craft, crew duty
    /// stations (`docs/ship-format.md`, "Muster list").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muster: Option<Muster>,
}

/// A main vertical zone: the part of every deck between two fire-zone bulkheads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerticalZone {
    pub id: String,
    /// Aft and forward bulkhead positions along x [m], aft first.
    pub x: [f64; 2],
}

/// One deck: a 2D plane at height `z` above the centre of rotation [m].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Deck {
    pub id: String,
    #[serde(default)]
    pub name: String,
    /// Height of the deck plane in the ship frame [m].
    pub z: f64,
    /// Where people may walk: the union of these areas, minus their holes.
    pub walkable: Vec<Area>,
    /// Furniture, casings, pillars: closed polygons nobody can enter.
    #[serde(default)]
    pub obstacles: Vec<Polygon>,
    #[serde(default)]
    pub exits: Vec<Exit>,
    #[serde(default)]
    pub pois: Vec<Poi>,
    /// Handrails as polylines (≥ 2 points); agents who lose their footing make for them.
    #[serde(default)]
    pub handrails: Vec<Vec<Vec2>>,
}

impl Deck {
    /// Bounding box of the walkable areas' outer boundaries.
    pub fn walkable_bounds(&self) -> Aabb {
        let mut b = Aabb::empty();
        for a in &self.walkable {
            for &p in &a.outer {
                b.include(p);
            }
        }
        b
    }

    /// Every ring: each walkable area's outer boundary and holes, then the obstacles.
    pub fn rings(&self) -> impl Iterator<Item = &Polygon> {
        self.walkable
            .iter()
            .flat_map(|a| std::iter::once(&a.outer).chain(a.holes.iter()))
            .chain(self.obstacles.iter())
    }

    /// The edges of every ring, in the order of `rings`.
    pub fn ring_edges(&self) -> Vec<Segment> {
        self.rings().flat_map(|r| ring_edges(r)).collect()
    }
}

/// A simple polygon (vertices in order, implicitly closed).
pub type Polygon = Vec<Vec2>;

/// An outer boundary with optional holes, and what its floor is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Area {
    pub outer: Polygon,
    #[serde(default)]
    pub holes: Vec<Polygon>,
    /// The floor, for its friction (`crowd::footing`): interior unless given.
    #[serde(default, skip_serializing_if = "Surface::is_interior")]
    pub surface: Surface,
}

/// What a floor is, for its friction (values in `crowd::footing::Surfaces`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    /// Dry carpet or vinyl inside the ship.
    #[default]
    Interior,
    /// Wet painted steel on open decks (lido, pool deck, promenade).
    OpenDeck,
    /// Stair treads.
    Stair,
}

impl Surface {
    pub fn is_interior(&self) -> bool {
        *self == Surface::Interior
    }
}

/// A segment that leads to safety (a door to a muster station or the open deck).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Exit {
    pub id: String,
    pub segment: Segment,
    /// Only agents whose route group is listed may use this exit; `None` = everyone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub groups: Option<Vec<String>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoiKind {
    /// A cabin; `berths` people sleep there.
    Cabin,
    /// A restaurant, lounge, shop …; `capacity` people at most.
    Public,
    /// A muster station (assembly area).
    Muster,
    /// Drawn on plans, never used for evacuation (SOLAS: no lifts).
    Lift,
}

/// A point of interest: a named region of a deck where people start or gather.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Poi {
    pub id: String,
    pub kind: PoiKind,
    pub polygon: Polygon,
    #[serde(default)]
    pub berths: u32,
    #[serde(default)]
    pub capacity: u32,
}

/// A flight of stairs from a segment on one deck to a segment on another.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stair {
    pub id: String,
    /// The lower end: the landing where one steps on.
    pub from: StairEnd,
    /// The upper end.
    pub to: StairEnd,
    /// Clear width [m]; limits the flow (IMO specific flow per metre).
    pub width: f64,
    /// Horizontal run [m].
    pub run: f64,
    /// Rise from `from` to `to` [m].
    pub rise: f64,
}

impl Stair {
    /// The upper (`to`) or the lower (`from`) end.
    pub fn end(&self, upper: bool) -> &StairEnd {
        if upper { &self.to } else { &self.from }
    }

    /// Walking distance along the incline [m].
    pub fn length(&self) -> f64 {
        self.run.hypot(self.rise)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StairEnd {
    /// Id of the deck.
    pub deck: String,
    pub segment: Segment,
}

impl Ship {
    pub fn deck_index(&self, id: &str) -> Option<usize> {
        self.decks.iter().position(|d| d.id == id)
    }

    /// Berths of all its cabins.
    pub fn berths(&self) -> usize {
        self.decks
            .iter()
            .flat_map(|d| &d.pois)
            .filter(|p| p.kind == PoiKind::Cabin)
            .map(|p| p.berths as usize)
            .sum()
    }
}
