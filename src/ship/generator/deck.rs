//! One deck's plan: stair lobbies with lifts, exits and muster stations, side corridors, cabins.

use crate::geometry::ring_area;
use crate::ship::layout::{Exit, PoiKind};

use super::builder::{DeckBuilder, rect, seg};
use super::params::{
    Across, DeckUse, MIN_CABIN_DEPTH, MUSTER_M2_PER_PERSON, ShipParams, WALL, WELL,
};
use super::public_rooms::public;
use super::tower_name;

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

pub(super) fn build_deck(
    p: &ShipParams,
    k: usize,
    u: DeckUse,
    exits_here: bool,
    b: &mut DeckBuilder,
) {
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
