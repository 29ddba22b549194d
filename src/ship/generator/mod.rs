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
//!
//! By job: `params` the parameters, their defaults and checks and the hull form;
//! `builder` the drawing primitives of a deck; `deck` one deck's lobbies, corridors and
//! cabins; `public_rooms` the restaurants, lounges, shops and their furniture;
//! `subdivision` and `muster` the built-in ship's stand-in subdivision and muster list;
//! this file puts the decks, stairs and fire zones together.

mod builder;
mod deck;
mod muster;
mod params;
mod public_rooms;
mod subdivision;

use crate::error::FieldError;
use crate::ship::layout::{Deck, Ship, Stair, StairEnd, VerticalZone};

use builder::{DeckBuilder, mm, seg};
use deck::build_deck;
use params::WALL;

pub use muster::costa_allegra as costa_allegra_muster;
pub use params::{DeckUse, ExitPlan, MUSTER_M2_PER_PERSON, ShipParams};
pub use subdivision::costa_allegra as costa_allegra_subdivision;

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
        subdivision: None,
        muster: None,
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
