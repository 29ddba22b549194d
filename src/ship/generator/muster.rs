//! The built-in ship's muster list (issue 33): assembly stations in the centre rooms of
//! the embarkation deck, a lifeboat at each end of every stair lobby of that deck, an MES
//! on each side aft, the cabins assigned from aft in blocks sized to each station's
//! craft. Costa Allegra's muster list is not public; every figure here is stated in
//! `docs/abandonment.md` ("The built-in muster list") with its source or as assumed.

use crate::geometry::Vec2;
use crate::ship::layout::{PoiKind, Ship};
use crate::ship::muster::{AssemblyStation, CraftKind, CrewStation, Muster, SurvivalCraft};

use super::builder::mm;
use super::params::ShipParams;
use super::tower_name;

/// Crew aboard (assumed: the "about 400" for a ship of her class).
pub const CREW: u32 = 400;
/// Persons a lifeboat carries (LSA Code 4.4.2.1: at most 150, the size large cruise
/// ships fit).
pub const LIFEBOAT_PERSONS: u32 = 150;
/// Persons an MES (chute and its liferafts) carries (assumed: two 100-person rafts).
pub const MES_PERSONS: u32 = 200;
/// MES chute rate [persons/min] (full-scale trials quoted in an IMO worked example: 100
/// persons embarked in 330 s, 150 s of it deploying and inflating: 100 / 180 s).
pub const MES_CHUTE_PER_MIN: f64 = 100.0 / 3.0;
/// Davit head above the embarkation deck [m] (assumed: boats stowed at the embarkation
/// deck under davits about 4 m high).
pub const DAVIT_ABOVE_DECK_M: f64 = 4.0;

/// The muster list of the generated ship `ship` of `p`.
pub fn costa_allegra(p: &ShipParams, ship: &Ship) -> Muster {
    let k = p.embarkation_deck.min(ship.decks.len().saturating_sub(1));
    let deck = &ship.decks[k];
    let did = deck.id.clone();
    // The centre rooms: public spaces across the centreline, aft to forward.
    let mut rooms: Vec<_> = deck
        .pois
        .iter()
        .filter(|q| {
            q.kind == PoiKind::Public
                && q.polygon.iter().any(|v| v.y > 0.0)
                && q.polygon.iter().any(|v| v.y < 0.0)
        })
        .collect();
    rooms.sort_by(|a, b| x_min(&a.polygon).total_cmp(&x_min(&b.polygon)));
    let mut stations: Vec<AssemblyStation> = rooms
        .iter()
        .enumerate()
        .map(|(i, r)| AssemblyStation {
            id: format!("station-{}", i + 1),
            name: format!("in {}", r.id),
            deck: did.clone(),
            polygon: r.polygon.clone(),
            capacity: None,
            assigned: Vec::new(),
        })
        .collect();
    if stations.is_empty() {
        return Muster::default();
    }
    // The station a point on the deck belongs to: the first room forward of it (the
    // aft-most one for points aft of all rooms).
    let station_at = |x: f64| {
        rooms
            .iter()
            .position(|r| x_min(&r.polygon) >= x)
            .unwrap_or(rooms.len() - 1)
    };
    let davit_z = mm(deck.z + DAVIT_ABOVE_DECK_M);
    let mut craft = Vec::new();
    for (t, &tx) in p.stair_towers_x_m.iter().enumerate() {
        let (x0, x1) = (tx, tx + p.lobby_m);
        let xm = mm((x0 + x1) * 0.5);
        let hb = mm(p.inner(x0, x1));
        let s = station_at(xm);
        for (side, sy) in [("p", 1.0), ("s", -1.0)] {
            craft.push(SurvivalCraft {
                id: format!("lifeboat-{}-{side}", tower_name(t, p)),
                kind: CraftKind::Lifeboat,
                capacity: LIFEBOAT_PERSONS,
                station: stations[s].id.clone(),
                deck: did.clone(),
                at: Vec2::new(xm, sy * hb),
                davit_z,
                rate_per_min: None,
            });
        }
    }
    // The MES aft, beside the aft-most room, from the shell at the embarkation deck.
    let aft = &rooms[0].polygon;
    let xm = mm((x_min(aft) + aft.iter().map(|v| v.x).fold(f64::MIN, f64::max)) * 0.5);
    let hb = mm(p.inner(xm, xm));
    for (side, sy) in [("p", 1.0), ("s", -1.0)] {
        craft.push(SurvivalCraft {
            id: format!("mes-aft-{side}"),
            kind: CraftKind::Mes,
            capacity: MES_PERSONS,
            station: stations[0].id.clone(),
            deck: did.clone(),
            at: Vec2::new(xm, sy * hb),
            davit_z: mm(deck.z),
            rate_per_min: Some(MES_CHUTE_PER_MIN),
        });
    }
    // Places per station, and the crew shared out by places (one crew party at each
    // craft's embarkation point).
    let places: Vec<u64> = stations
        .iter()
        .map(|s| {
            craft
                .iter()
                .filter(|c| c.station == s.id)
                .map(|c| u64::from(c.capacity))
                .sum()
        })
        .collect();
    let total: u64 = places.iter().sum();
    let crew_shares = shares(
        u64::from(CREW),
        &craft
            .iter()
            .map(|c| u64::from(c.capacity))
            .collect::<Vec<_>>(),
    );
    let crew_stations = craft
        .iter()
        .zip(&crew_shares)
        .filter(|(_, n)| **n > 0)
        .map(|(c, &n)| CrewStation {
            id: format!("crew-{}", c.id),
            name: format!("embarkation party of {}", c.id),
            deck: did.clone(),
            at: c.at,
            crew: n as u32,
            embarks_at: Some(c.station.clone()),
        })
        .collect();
    // Cabins from aft (then by deck, then by id) in blocks, each station taking its
    // share of the berths by its places.
    let mut cabins: Vec<(f64, usize, &str, u64)> = ship
        .decks
        .iter()
        .enumerate()
        .flat_map(|(d, deck)| {
            deck.pois
                .iter()
                .filter(|q| q.kind == PoiKind::Cabin)
                .map(move |q| (x_min(&q.polygon), d, q.id.as_str(), u64::from(q.berths)))
        })
        .collect();
    cabins.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(b.2)));
    let berths: u64 = cabins.iter().map(|c| c.3).sum();
    let mut cum_target = 0u64;
    let mut cum_places = 0u64;
    let mut taken = 0u64;
    let mut next = cabins.iter().peekable();
    for (i, st) in stations.iter_mut().enumerate() {
        cum_places += places[i];
        cum_target = if i + 1 == places.len() || total == 0 {
            berths
        } else {
            (berths * cum_places + total / 2) / total
        }
        .max(cum_target);
        while let Some(c) = next.peek() {
            if taken + c.3 > cum_target && i + 1 < places.len() {
                break;
            }
            st.assigned.push(c.2.to_string());
            taken += c.3;
            next.next();
        }
    }
    Muster {
        stations,
        craft,
        crew_stations,
    }
}

/// `n` shared out in proportion to `weights` (largest remainder; sums to `n`).
fn shares(n: u64, weights: &[u64]) -> Vec<u64> {
    let w: u64 = weights.iter().sum();
    if w == 0 {
        return vec![0; weights.len()];
    }
    let mut out: Vec<u64> = weights.iter().map(|x| n * x / w).collect();
    let mut rem: Vec<(u64, usize)> = weights
        .iter()
        .enumerate()
        .map(|(i, x)| (n * x % w, i))
        .collect();
    rem.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let left = n - out.iter().sum::<u64>();
    for &(_, i) in rem.iter().take(left as usize) {
        out[i] += 1;
    }
    out
}

fn x_min(polygon: &[Vec2]) -> f64 {
    polygon.iter().map(|v| v.x).fold(f64::MAX, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_sum_and_follow_the_weights() {
        let s = shares(400, &[150, 150, 200, 200]);
        assert_eq!(s.iter().sum::<u64>(), 400);
        assert_eq!(s, vec![86, 86, 114, 114]);
    }
}
