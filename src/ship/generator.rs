//! A parametric cruise ship: decks of cabins along longitudinal corridors, public decks
//! with restaurants, lounges and shops, stair towers with lift shafts in every main
//! vertical zone, and exits to the open deck at every stair lobby. The defaults are the
//! seed paper's Costa Allegra (its Table 1: LOA 187.69 m, beam 25.75 m, 8 passenger
//! decks, 1,072 berths); the real ship's plans are not public, so the layout follows
//! the usual arrangement of a cruise ship of that size (see `docs/ship-format.md`).
//!
//! Plan of every deck, in the ship frame (x forward, y to port), one half shown:
//!
//! ```text
//!  y = +hb  ─────────── shell (hull half-breadth minus the shell allowance) ────────────
//!           │ outside cabins (or shops / bars on public decks) │     │ lobby: exits  │
//!           ├ door strips ─────────────────────────────────────┤     │ at both ends, │
//!           │ side corridor  (corridor_width_m)                │ ... │ lifts, stairs │
//!           ├ door strips ─────────────────────────────────────┤     │ at its fore   │
//!           │ inside cabins (or one centre room across the     │     │ edge          │
//!  y = 2.2  │ ship on public decks)                            │     │               │
//!  y = 0    centre casing (not walkable: uptakes, trunks, stair wells)
//! ```
//!
//! Stairs are half-turn (U) flights between each pair of decks in every tower: the up
//! flight starts at the port half of the lobby's forward edge and arrives on the deck
//! above at the starboard half, where that deck's own up flight starts from the port
//! half again, as in a real dog-leg stair.

use serde::{Deserialize, Serialize};

use crate::error::FieldError;
use crate::geometry::{Segment, Vec2, ring_area};
use crate::ship::layout::{
    Area, Deck, Exit, Poi, PoiKind, Polygon, Ship, Stair, StairEnd, Surface, VerticalZone,
};

/// What a deck holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeckUse {
    /// Cabins outboard of both side corridors and inside cabins between them.
    Cabins,
    /// Outside cabins only; the space between the corridors is not for passengers.
    OutsideCabins,
    /// Public deck: centre rooms (restaurant, lounges, show lounge) between the corridors
    /// and shops, bars and the information desk outboard.
    Public,
    /// Top deck: buffet, pool deck (the pool a hole in the walkable area), sun lounge.
    Lido,
}

/// Where people reach safety.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExitPlan {
    /// Doors to the open deck at both ends of every stair lobby on every deck, with a
    /// muster station inside each (the seed's assumption: an exit on each deck).
    EachDeck,
    /// Exits and muster stations on the embarkation deck only: everyone else climbs or
    /// descends the stair towers (SOLAS III/11: muster stations close to the embarkation
    /// stations).
    EmbarkationDeck,
}

/// Parameters of the generated ship. Lengths in metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShipParams {
    pub name: String,
    /// Length over all [m] (Costa Allegra: 187.69, seed Table 1).
    pub length_m: f64,
    /// Moulded beam [m] (25.75, seed Table 1).
    pub beam_m: f64,
    /// Forward end of the parallel middle body [m, x]; the bow tapers elliptically from
    /// here to the stem at x = length/2 (assumed typical fine cruise-ship bow).
    pub parallel_fwd_m: f64,
    /// Aft and forward ends of the passenger accommodation [m, x] (assumed: 14 m aft for
    /// the mooring deck, 20 m forward for the forecastle and bridge front).
    pub accommodation_m: [f64; 2],
    /// Inset of the outer walls from the hull side [m] (shell plating, frames, lining).
    pub shell_m: f64,
    /// Height of the lowest passenger deck above the centre of rotation (the waterline)
    /// [m] (assumed; draught 8.2 m, the lowest passenger deck just above the waterline).
    pub first_deck_z_m: f64,
    /// Deck-to-deck height [m] (typical of cruise ships: 2.8–3.0).
    pub deck_height_m: f64,
    /// The decks from the lowest up; their number is the number of passenger decks.
    pub decks: Vec<DeckUse>,
    /// Index in `decks` of the embarkation deck (lifeboats, muster stations).
    pub embarkation_deck: usize,
    /// Cabin pitch along the corridor, walls included [m] (a 15 m² standard cabin is
    /// about 3.5 m × 4.3 m).
    pub cabin_width_m: f64,
    /// Depth of outside cabins from the corridor wall to the shell, at most [m].
    pub outside_cabin_depth_m: f64,
    /// Depth of inside cabins [m].
    pub inside_cabin_depth_m: f64,
    /// Cabins per row on each side of each corridor on each cabin deck, at most; `None`
    /// fills the rows.
    pub cabins_per_side: Option<u32>,
    /// Berths per cabin (the seed: two persons per cabin).
    pub berths_per_cabin: u32,
    /// Clear width of the side corridors [m] (≥ 1.2: narrower jams two-way traffic).
    pub corridor_width_m: f64,
    /// Clear width of cabin doors [m] (≥ 0.9; narrower doors jam the social-force model).
    pub cabin_door_m: f64,
    /// Clear width of the doors of public rooms [m] (double doors).
    pub public_door_m: f64,
    /// Aft edge of each stair tower's lobby [m, x]; one tower per main vertical zone.
    pub stair_towers_x_m: Vec<f64>,
    /// Length of a stair lobby along x [m].
    pub lobby_m: f64,
    /// Clear width of each stair flight [m] (SOLAS plans: 1.2–1.8 m for this size).
    pub stair_width_m: f64,
    pub exits: ExitPlan,
    /// Clear width of each exit door to the open deck [m].
    pub exit_width_m: f64,
}

impl Default for ShipParams {
    fn default() -> Self {
        use DeckUse::*;
        ShipParams {
            name: "Costa Allegra (generated)".into(),
            length_m: 187.69,
            beam_m: 25.75,
            parallel_fwd_m: 40.0,
            accommodation_m: [-80.0, 74.0],
            shell_m: 0.4,
            first_deck_z_m: 2.8,
            deck_height_m: 2.9,
            decks: vec![
                Cabins,
                Cabins,
                OutsideCabins,
                Public,
                Public,
                Cabins,
                OutsideCabins,
                Lido,
            ],
            embarkation_deck: 3,
            cabin_width_m: 3.6,
            outside_cabin_depth_m: 4.4,
            inside_cabin_depth_m: 3.9,
            cabins_per_side: None,
            berths_per_cabin: 2,
            corridor_width_m: 1.4,
            cabin_door_m: 0.9,
            public_door_m: 1.8,
            stair_towers_x_m: vec![-68.0, -30.0, 8.0, 46.0],
            lobby_m: 5.0,
            stair_width_m: 1.6,
            exits: ExitPlan::EachDeck,
            exit_width_m: 1.8,
        }
    }
}

/// Half-width of the centre casing [m] (uptakes, trunks, stair wells; not walkable).
const CASING: f64 = 2.2;
/// Wall thickness between rooms [m].
const WALL: f64 = 0.1;
/// Cabins shallower than this (where the bow narrows) are not built [m].
const MIN_CABIN_DEPTH: f64 = 2.6;
/// Length of the stair well forward of the lobby [m]: two flights of 1.45 m rise at
/// 0.18 m / 0.26 m steps (34.7°, SOLAS-class accommodation stair) plus the half landing.
const WELL: f64 = 3.8;
/// Area per seat of restaurants and lounges [m²] (assumed design figure 1.3–1.5).
const M2_PER_SEAT: f64 = 1.5;
/// Muster station space per person [m²] (SOLAS III/11.5: at least 0.35).
pub const MUSTER_M2_PER_PERSON: f64 = 0.35;
/// Outboard public rooms (shops, bars) pitch along x [m].
const UNIT_ROOM: f64 = 7.2;

fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
    let (x0, x1) = (mm(x0.min(x1)), mm(x0.max(x1)));
    let (y0, y1) = (mm(y0.min(y1)), mm(y0.max(y1)));
    vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ]
}

fn seg(a: (f64, f64), b: (f64, f64)) -> Segment {
    Segment::new(Vec2::new(mm(a.0), mm(a.1)), Vec2::new(mm(b.0), mm(b.1)))
}

impl ShipParams {
    /// Hull half-breadth at `x` [m]: the parallel body aft of `parallel_fwd_m`, an
    /// elliptical waterline forward of it to the stem.
    pub fn half_breadth(&self, x: f64) -> f64 {
        let hb = self.beam_m * 0.5;
        let stem = self.length_m * 0.5;
        if x <= self.parallel_fwd_m {
            hb
        } else if x >= stem {
            0.0
        } else {
            let u = (x - self.parallel_fwd_m) / (stem - self.parallel_fwd_m);
            hb * (1.0 - u * u).sqrt()
        }
    }

    /// Hull outline of a deck for plans: (x, y) points, counter-clockwise.
    pub fn hull_outline(&self) -> Vec<Vec2> {
        let stem = self.length_m * 0.5;
        let mut up: Vec<Vec2> = vec![Vec2::new(-stem, self.beam_m * 0.5)];
        for k in 0..=24 {
            let x = self.parallel_fwd_m + (stem - self.parallel_fwd_m) * f64::from(k) / 24.0;
            up.push(Vec2::new(x, self.half_breadth(x)));
        }
        let mut ring: Vec<Vec2> = up.iter().map(|p| Vec2::new(p.x, -p.y)).collect();
        ring.extend(up.iter().rev().skip(1));
        ring
    }

    /// Clear half-width inside the shell over [x0, x1] [m] (the narrowest point).
    fn inner(&self, x0: f64, x1: f64) -> f64 {
        self.half_breadth(x0.max(x1))
            .min(self.half_breadth(x0.min(x1)))
            - self.shell_m
    }

    /// Positions across the ship (port half; starboard mirrors).
    fn across(&self) -> Across {
        let in0 = CASING + WALL;
        let in1 = in0 + self.inside_cabin_depth_m;
        let c0 = in1 + WALL;
        let c1 = c0 + self.corridor_width_m;
        Across {
            in0,
            in1,
            c0,
            c1,
            out0: c1 + WALL,
        }
    }

    /// Check the parameters; messages name the parameter and its allowed range.
    pub fn validate(&self) -> Result<(), FieldError> {
        let range = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(FieldError::new(
                    name,
                    format!("must be between {lo} and {hi}, got {v}"),
                ))
            }
        };
        range("length_m", self.length_m, 40.0, 400.0)?;
        range("beam_m", self.beam_m, 12.0, 70.0)?;
        range("deck_height_m", self.deck_height_m, 2.4, 6.0)?;
        range("first_deck_z_m", self.first_deck_z_m, -20.0, 60.0)?;
        range("shell_m", self.shell_m, 0.0, 2.0)?;
        range("cabin_width_m", self.cabin_width_m, 2.4, 10.0)?;
        range(
            "outside_cabin_depth_m",
            self.outside_cabin_depth_m,
            MIN_CABIN_DEPTH,
            10.0,
        )?;
        range("inside_cabin_depth_m", self.inside_cabin_depth_m, 2.4, 10.0)?;
        range("corridor_width_m", self.corridor_width_m, 1.2, 5.0)?;
        range(
            "cabin_door_m",
            self.cabin_door_m,
            0.9,
            self.cabin_width_m - 0.5,
        )?;
        range("public_door_m", self.public_door_m, 0.9, 4.0)?;
        range("lobby_m", self.lobby_m, 4.0, 20.0)?;
        range("stair_width_m", self.stair_width_m, 0.9, CASING - 0.3)?;
        range("exit_width_m", self.exit_width_m, 0.9, self.lobby_m - 0.4)?;
        if self.decks.is_empty() || self.decks.len() > 20 {
            return Err(FieldError::new(
                "decks",
                format!("between 1 and 20 decks, got {}", self.decks.len()),
            ));
        }
        if self.embarkation_deck >= self.decks.len() {
            return Err(FieldError::new(
                "embarkation_deck",
                format!(
                    "must be an index into `decks` (0–{}), got {} (the default, 3, is the \
                     built-in ship's; give it with fewer decks)",
                    self.decks.len() - 1,
                    self.embarkation_deck
                ),
            ));
        }
        if !(1..=16).contains(&self.berths_per_cabin) {
            return Err(FieldError::new(
                "berths_per_cabin",
                format!("must be between 1 and 16, got {}", self.berths_per_cabin),
            ));
        }
        let [xa, xf] = self.accommodation_m;
        let stem = self.length_m * 0.5;
        if !(xa.is_finite() && xf.is_finite() && -stem < xa && xa + 20.0 < xf && xf < stem) {
            return Err(FieldError::new(
                "accommodation_m",
                format!("need -{stem} < aft < aft + 20 < fwd < {stem}, got [{xa}, {xf}]"),
            ));
        }
        range("parallel_fwd_m", self.parallel_fwd_m, xa, stem - 1.0)?;
        if self.stair_towers_x_m.is_empty() {
            return Err(FieldError::new(
                "stair_towers_x_m",
                "at least one stair tower",
            ));
        }
        let mut last = xa;
        for (i, &t) in self.stair_towers_x_m.iter().enumerate() {
            if !(t.is_finite() && t >= last && t + self.lobby_m + WELL <= xf) {
                return Err(FieldError::new(
                    format!("stair_towers_x_m[{i}]"),
                    format!(
                        "towers must be in order, apart, inside the accommodation with room \
                         for the lobby and well, got {t}"
                    ),
                ));
            }
            last = t + self.lobby_m + WELL;
        }
        let a = self.across();
        let tightest = self.stair_towers_x_m.iter().fold(f64::INFINITY, |m, &t| {
            m.min(self.inner(t, t + self.lobby_m))
        });
        if a.c1 + WALL + MIN_CABIN_DEPTH > tightest {
            return Err(FieldError::new(
                "beam_m",
                format!(
                    "corridors and cabins need a clear half-width of {:.2} m at every stair \
                     tower, the hull gives {tightest:.2} m",
                    a.c1 + WALL + MIN_CABIN_DEPTH
                ),
            ));
        }
        Ok(())
    }
}

#[derive(Clone, Copy)]
struct Across {
    /// Inside cabins from `in0` to `in1`, door strips to `c0`.
    in0: f64,
    in1: f64,
    /// The corridor from `c0` to `c1`.
    c0: f64,
    c1: f64,
    /// Outside cabins from `out0` (door strips below it) to the shell.
    out0: f64,
}

/// A deck under construction.
struct DeckBuilder {
    deck: Deck,
}

impl DeckBuilder {
    fn walk(&mut self, ring: Polygon) {
        self.deck.walkable.push(Area {
            outer: ring,
            holes: Vec::new(),
            surface: Surface::Interior,
        });
    }
    fn poi(&mut self, id: String, kind: PoiKind, polygon: Polygon, berths: u32, capacity: u32) {
        self.deck.pois.push(Poi {
            id,
            kind,
            polygon,
            berths,
            capacity,
        });
    }
    /// A door strip joining a room (its wall at `y_room`) to a corridor (at `y_corr`),
    /// centred at `x`, `w` wide.
    fn door_y(&mut self, x: f64, w: f64, y_room: f64, y_corr: f64) {
        self.walk(rect(x - w * 0.5, y_room, x + w * 0.5, y_corr));
    }
    fn door_x(&mut self, y: f64, w: f64, x_room: f64, x_lobby: f64) {
        self.walk(rect(x_room, y - w * 0.5, x_lobby, y + w * 0.5));
    }
    fn obstacle(&mut self, ring: Polygon) {
        self.deck.obstacles.push(ring);
    }
    fn rail(&mut self, a: (f64, f64), b: (f64, f64)) {
        self.deck.handrails.push(vec![
            Vec2::new(mm(a.0), mm(a.1)),
            Vec2::new(mm(b.0), mm(b.1)),
        ]);
    }
}

/// Tables (1 m square, 2.6 m pitch: 1.6 m aisles) over a room, clear of its walls by
/// 1.3 m so that doors on any side stay free.
fn tables(b: &mut DeckBuilder, x0: f64, y0: f64, x1: f64, y1: f64) {
    const PITCH: f64 = 2.6;
    const SIDE: f64 = 1.0;
    const CLEAR: f64 = 1.3;
    let nx = ((x1 - x0 - 2.0 * CLEAR - SIDE) / PITCH).floor();
    let ny = ((y1 - y0 - 2.0 * CLEAR - SIDE) / PITCH).floor();
    if nx < 0.0 || ny < 0.0 {
        return;
    }
    let ox = (x0 + x1) * 0.5 - nx * PITCH * 0.5;
    let oy = (y0 + y1) * 0.5 - ny * PITCH * 0.5;
    for i in 0..=(nx as i32) {
        for j in 0..=(ny as i32) {
            let cx = ox + f64::from(i) * PITCH;
            let cy = oy + f64::from(j) * PITCH;
            b.obstacle(rect(
                cx - SIDE * 0.5,
                cy - SIDE * 0.5,
                cx + SIDE * 0.5,
                cy + SIDE * 0.5,
            ));
        }
    }
}

/// Rows of theatre seating across the room (0.8 m deep, 1.2 m row spacing clear), with
/// aisles of 1.4 m at both sides and in the middle.
fn seating(b: &mut DeckBuilder, x0: f64, y0: f64, x1: f64, y1: f64) {
    const DEPTH: f64 = 0.8;
    const ROW: f64 = 2.0;
    const AISLE: f64 = 1.4;
    let mut x = x0 + 1.6;
    while x + DEPTH <= x1 - 3.0 {
        let (ya, yb) = (y0 + AISLE, (y0 + y1) * 0.5 - AISLE * 0.5);
        let (yc, yd) = ((y0 + y1) * 0.5 + AISLE * 0.5, y1 - AISLE);
        if yb - ya > 1.0 {
            b.obstacle(rect(x, ya, x + DEPTH, yb));
            b.obstacle(rect(x, yc, x + DEPTH, yd));
        }
        x += ROW;
    }
}

/// Build the ship of `p`.
pub fn generate(p: &ShipParams) -> Result<Ship, FieldError> {
    p.validate()?;
    let n = p.decks.len();
    let ids: Vec<String> = (1..=n).map(|k| k.to_string()).collect();
    let mut decks = Vec::with_capacity(n);
    for (k, &use_) in p.decks.iter().enumerate() {
        let mut b = DeckBuilder {
            deck: Deck {
                id: ids[k].clone(),
                name: deck_name(p, k, use_),
                z: mm(p.first_deck_z_m + p.deck_height_m * k as f64),
                walkable: Vec::new(),
                obstacles: Vec::new(),
                exits: Vec::new(),
                pois: Vec::new(),
                handrails: Vec::new(),
            },
        };
        let exits_here = match p.exits {
            ExitPlan::EachDeck => true,
            ExitPlan::EmbarkationDeck => k == p.embarkation_deck,
        };
        build_deck(p, k, use_, exits_here, &mut b);
        decks.push(b.deck);
    }
    let mut stairs = Vec::new();
    let rise = p.deck_height_m;
    // Two flights of rise/2 at 34.7° (0.18 m / 0.26 m steps) plus about 1.6 m walked
    // round the half landing.
    let run = mm(rise / (0.18f64 / 0.26).atan().tan() + 1.6);
    for (t, &tx) in p.stair_towers_x_m.iter().enumerate() {
        let xe = tx + p.lobby_m;
        let w = p.stair_width_m;
        for k in 0..n.saturating_sub(1) {
            stairs.push(Stair {
                id: format!("stair-{}-{}-{}", tower_name(t, p), ids[k], ids[k + 1]),
                from: StairEnd {
                    deck: ids[k].clone(),
                    segment: seg((xe, WALL), (xe, WALL + w)),
                },
                to: StairEnd {
                    deck: ids[k + 1].clone(),
                    segment: seg((xe, -WALL - w), (xe, -WALL)),
                },
                width: w,
                run,
                rise: mm(rise),
            });
        }
    }
    Ok(Ship {
        name: p.name.clone(),
        decks,
        stairs,
        vertical_zones: vertical_zones(p),
    })
}

/// Zone bulkheads half-way between neighbouring stair towers, so each zone has its own
/// tower (SOLAS II-2/13.3: each zone with its own escape stair).
fn vertical_zones(p: &ShipParams) -> Vec<VerticalZone> {
    let [xa, xf] = p.accommodation_m;
    let centres: Vec<f64> = p
        .stair_towers_x_m
        .iter()
        .map(|t| t + p.lobby_m * 0.5)
        .collect();
    let mut bounds = vec![xa];
    bounds.extend(centres.windows(2).map(|w| mm((w[0] + w[1]) * 0.5)));
    bounds.push(xf);
    bounds
        .windows(2)
        .enumerate()
        .map(|(i, w)| VerticalZone {
            id: format!("MVZ {}", i + 1),
            x: [w[0], w[1]],
        })
        .collect()
}

fn tower_name(t: usize, p: &ShipParams) -> String {
    let n = p.stair_towers_x_m.len();
    match (n, t) {
        (1, _) => "mid".into(),
        (_, 0) => "aft".into(),
        (_, t) if t + 1 == n => "fwd".into(),
        (3, 1) => "mid".into(),
        (_, t) => format!("mid{t}"),
    }
}

fn deck_name(p: &ShipParams, k: usize, u: DeckUse) -> String {
    let what = match u {
        DeckUse::Cabins => "cabins",
        DeckUse::OutsideCabins => "outside cabins",
        DeckUse::Public => {
            if k == p.embarkation_deck {
                "embarkation deck: restaurant, reception, shops, show lounge"
            } else {
                "lounges, casino, bars, library"
            }
        }
        DeckUse::Lido => "lido: buffet, pool deck, observation lounge",
    };
    let emb = if k == p.embarkation_deck && u != DeckUse::Public {
        ", embarkation deck"
    } else {
        ""
    };
    format!("Deck {} ({what}{emb})", k + 1)
}

/// Stretches of the accommodation between stair lobbies: (x0, x1, whether a stair
/// well lies at the aft end of the stretch, i.e. it starts at a lobby).
fn stretches(p: &ShipParams) -> Vec<(f64, f64, bool)> {
    let [xa, xf] = p.accommodation_m;
    let mut out = Vec::new();
    let mut x = xa;
    let mut after_lobby = false;
    for &t in &p.stair_towers_x_m {
        if t - x > 0.5 {
            out.push((x, t, after_lobby));
        }
        x = t + p.lobby_m;
        after_lobby = true;
    }
    out.push((x, xf, after_lobby));
    out
}

fn build_deck(p: &ShipParams, k: usize, u: DeckUse, exits_here: bool, b: &mut DeckBuilder) {
    let a = p.across();
    let [xa, xf] = p.accommodation_m;
    // Stair lobbies: the full clear width, exits at both ends, two lift cars at the aft
    // wall, the stair flights at the forward edge of the centre casing.
    for (t, &tx) in p.stair_towers_x_m.iter().enumerate() {
        let (x0, x1) = (tx, tx + p.lobby_m);
        let hb = p.inner(x0, x1);
        let name = tower_name(t, p);
        b.walk(rect(x0, -hb, x1, hb));
        for (side, sy) in [("p", 1.0), ("s", -1.0)] {
            let car = rect(x0 + 0.05, sy * 0.05, x0 + 2.0, sy * 2.0);
            b.obstacle(car.clone());
            b.poi(
                format!("{}-lift-{name}-{side}", b.deck.id),
                PoiKind::Lift,
                car,
                0,
                0,
            );
            if exits_here {
                let xm = (x0 + x1) * 0.5;
                let w = p.exit_width_m;
                b.deck.exits.push(Exit {
                    id: format!("exit-{}-{name}-{side}", b.deck.id),
                    segment: seg((xm - w * 0.5, sy * hb), (xm + w * 0.5, sy * hb)),
                    groups: None,
                });
                let muster = rect(x0, sy * (hb - 3.0), x1, sy * hb);
                let cap = (ring_area(&muster).abs() / MUSTER_M2_PER_PERSON).floor() as u32;
                b.poi(
                    format!("{}-muster-{name}-{side}", b.deck.id),
                    PoiKind::Muster,
                    muster,
                    0,
                    cap,
                );
            }
        }
        // Handrail across the stair mouths (the newel rail of both flights).
        b.rail(
            (x1, -WALL - p.stair_width_m - 0.1),
            (x1, WALL + p.stair_width_m + 0.1),
        );
    }
    for (s, &(x0, x1, well)) in stretches(p).iter().enumerate() {
        // Side corridors run the whole stretch, with handrails on both walls.
        for sy in [1.0, -1.0] {
            b.walk(rect(x0, sy * a.c0, x1, sy * a.c1));
            b.rail((x0, sy * a.c0), (x1, sy * a.c0));
            b.rail((x0, sy * a.c1), (x1, sy * a.c1));
        }
        let centre_x0 = if well { x0 + WELL + WALL } else { x0 + WALL };
        let is_aft_end = s == 0 && x0 == xa;
        let is_fwd_end = x1 == xf;
        match u {
            DeckUse::Cabins | DeckUse::OutsideCabins => {
                cabins(p, &a, b, x0, x1, u == DeckUse::Cabins);
            }
            DeckUse::Public | DeckUse::Lido => {
                public(
                    p,
                    &a,
                    b,
                    k,
                    u,
                    (x0, x1, centre_x0),
                    (is_aft_end, is_fwd_end),
                    s,
                );
            }
        }
    }
}

fn cabins(p: &ShipParams, a: &Across, b: &mut DeckBuilder, x0: f64, x1: f64, inside: bool) {
    let pitch = p.cabin_width_m;
    let count = ((x1 - x0) / pitch).floor() as u32;
    let count = p.cabins_per_side.map_or(count, |m| count.min(m));
    let offset = x0 + ((x1 - x0) - f64::from(count) * pitch) * 0.5;
    let berths = p.berths_per_cabin;
    for i in 0..count {
        let cx0 = offset + f64::from(i) * pitch + WALL * 0.5;
        let cx1 = cx0 + pitch - WALL;
        let xm = (cx0 + cx1) * 0.5;
        for (side, sy) in [("p", 1.0), ("s", -1.0)] {
            let outer = (a.out0 + p.outside_cabin_depth_m).min(p.inner(cx0, cx1));
            if outer - a.out0 >= MIN_CABIN_DEPTH {
                let cabin = rect(cx0, sy * a.out0, cx1, sy * outer);
                b.walk(cabin.clone());
                b.door_y(xm, p.cabin_door_m, sy * a.c1, sy * a.out0);
                let id = format!("{}{side}{:03}", b.deck.id, cabin_no(b));
                b.poi(id, PoiKind::Cabin, cabin, berths, 0);
            }
            if inside {
                let cabin = rect(cx0, sy * a.in0, cx1, sy * a.in1);
                b.walk(cabin.clone());
                b.door_y(xm, p.cabin_door_m, sy * a.in1, sy * a.c0);
                let id = format!("{}{side}{:03}", b.deck.id, cabin_no(b));
                b.poi(id, PoiKind::Cabin, cabin, berths, 0);
            }
        }
    }
}

fn cabin_no(b: &DeckBuilder) -> usize {
    b.deck
        .pois
        .iter()
        .filter(|q| q.kind == PoiKind::Cabin)
        .count()
        + 1
}

/// Names of the centre rooms of a public deck, stretch by stretch from aft.
fn centre_room(p: &ShipParams, k: usize, u: DeckUse, s: usize, fwd_end: bool) -> &'static str {
    match u {
        DeckUse::Lido => match (s, fwd_end) {
            (0, _) => "Pool deck",
            (_, true) => "Observation lounge",
            (1, _) => "Lido buffet",
            _ => "Sun lounge",
        },
        _ if k == p.embarkation_deck => match (s, fwd_end) {
            (0, _) => "Main restaurant",
            (_, true) => "Show lounge",
            (1, _) => "Second restaurant",
            _ => "Atrium lounge",
        },
        _ => match (s, fwd_end) {
            (0, _) => "Grand bar",
            (_, true) => "Discotheque",
            (1, _) => "Casino",
            _ => "Card room and library",
        },
    }
}

fn outboard_room(p: &ShipParams, k: usize, u: DeckUse, s: usize, i: usize) -> &'static str {
    if k == p.embarkation_deck && s == 2 && i == 0 {
        return "Information desk";
    }
    match (u, i % 3) {
        (DeckUse::Lido, _) => "Bar",
        (_, 0) => "Boutique",
        (_, 1) => "Bar",
        _ => "Shop",
    }
}

#[allow(clippy::too_many_arguments)]
fn public(
    p: &ShipParams,
    a: &Across,
    b: &mut DeckBuilder,
    k: usize,
    u: DeckUse,
    (x0, x1, centre_x0): (f64, f64, f64),
    (aft_end, fwd_end): (bool, bool),
    s: usize,
) {
    let did = b.deck.id.clone();
    // The centre room between the corridors, with two doors to each corridor and, at
    // the ends of the ship, doors to the neighbouring lobby too.
    let (rx0, rx1) = (centre_x0, x1 - WALL);
    let (ry0, ry1) = (-a.in1, a.in1);
    if rx1 - rx0 > 6.0 {
        let name = centre_room(p, k, u, s, fwd_end);
        let room = rect(rx0, ry0, rx1, ry1);
        let mut area = Area {
            outer: room.clone(),
            holes: Vec::new(),
            surface: Surface::Interior,
        };
        let cap = (ring_area(&room).abs() / M2_PER_SEAT).floor() as u32;
        if name == "Pool deck" {
            // The open deck round the pool: wet painted steel (`crowd::footing`).
            area.surface = Surface::OpenDeck;
            let (cx, w, h) = ((rx0 + rx1) * 0.5, (rx1 - rx0 - 6.0).min(10.0), 4.0);
            area.holes
                .push(rect(cx - w * 0.5, -h * 0.5, cx + w * 0.5, h * 0.5));
        }
        b.deck.walkable.push(area);
        let id = format!("{did}-{}-{}", name.to_lowercase().replace(' ', "-"), s + 1);
        b.poi(id.clone(), PoiKind::Public, room.clone(), 0, cap);
        if k == p.embarkation_deck && p.exits == ExitPlan::EmbarkationDeck {
            // Indoor muster stations in the public rooms of the embarkation deck, as on
            // cruise ships; 70 % of the floor counted clear of furniture.
            let clear = 0.7 * ring_area(&room).abs();
            let cap = (clear / MUSTER_M2_PER_PERSON).floor() as u32;
            b.poi(format!("{id}-muster"), PoiKind::Muster, room, 0, cap);
        }
        for xm in [rx0 + (rx1 - rx0) * 0.25, rx0 + (rx1 - rx0) * 0.75] {
            b.door_y(xm, p.public_door_m, ry1, a.c0);
            b.door_y(xm, p.public_door_m, ry0, -a.c0);
        }
        if aft_end && x1 < p.accommodation_m[1] {
            for ym in [3.5, -3.5] {
                b.door_x(ym, p.public_door_m, rx1, x1);
            }
        }
        match name {
            "Show lounge" | "Discotheque" => seating(b, rx0, ry0, rx1, ry1),
            "Pool deck" => {}
            _ => tables(b, rx0, ry0, rx1, ry1),
        }
    }
    // Outboard rooms on both sides.
    let count = ((x1 - x0) / UNIT_ROOM).floor() as u32;
    let pitch = if count > 0 {
        (x1 - x0) / f64::from(count)
    } else {
        0.0
    };
    for i in 0..count {
        let ox0 = x0 + f64::from(i) * pitch + WALL * 0.5;
        let ox1 = ox0 + pitch - WALL;
        let outer = (a.out0 + p.outside_cabin_depth_m).min(p.inner(ox0, ox1));
        if outer - a.out0 < MIN_CABIN_DEPTH {
            continue;
        }
        for (side, sy) in [("p", 1.0), ("s", -1.0)] {
            let name = outboard_room(p, k, u, s, i as usize);
            let room = rect(ox0, sy * a.out0, ox1, sy * outer);
            b.walk(room.clone());
            b.door_y((ox0 + ox1) * 0.5, p.public_door_m, sy * a.c1, sy * a.out0);
            let cap = (ring_area(&room).abs() / M2_PER_SEAT).floor() as u32;
            let id = format!(
                "{did}-{}-{side}{}",
                name.to_lowercase().replace(' ', "-"),
                s * 10 + i as usize + 1
            );
            b.poi(id, PoiKind::Public, room, 0, cap);
            // Counter along the outer wall (the information desk in the middle).
            let (cx0, cx1) = (ox0 + 1.2, ox1 - 1.2);
            let cy = if name == "Information desk" {
                sy * (a.out0 + outer) * 0.5
            } else {
                sy * (outer - 0.5)
            };
            if cx1 - cx0 > 1.0 {
                b.obstacle(rect(cx0, cy - 0.3, cx1, cy + 0.3));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_taper() {
        let p = ShipParams::default();
        p.validate().unwrap();
        assert_eq!(p.half_breadth(0.0), 25.75 / 2.0);
        assert!(p.half_breadth(80.0) < 10.0);
        assert_eq!(p.half_breadth(p.length_m * 0.5), 0.0);
    }

    #[test]
    fn narrow_corridor_is_refused() {
        let p = ShipParams {
            corridor_width_m: 1.0,
            ..ShipParams::default()
        };
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .starts_with("corridor_width_m")
        );
    }
}
