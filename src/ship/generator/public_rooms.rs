//! Public rooms: the centre rooms between the corridors, shops and bars outboard, their furniture.

use crate::geometry::ring_area;
use crate::ship::layout::{Area, PoiKind, Surface};

use super::builder::{DeckBuilder, rect};
use super::params::{
    Across, DeckUse, ExitPlan, MIN_CABIN_DEPTH, MUSTER_M2_PER_PERSON, ShipParams, WALL,
};

/// Area per seat of restaurants and lounges [m²] (assumed design figure 1.3–1.5).
const M2_PER_SEAT: f64 = 1.5;
/// Outboard public rooms (shops, bars) pitch along x [m].
const UNIT_ROOM: f64 = 7.2;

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
pub(super) fn public(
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
