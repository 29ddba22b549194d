//! The four cases of an IMO advanced evacuation analysis (MSC.1/Circ.1533, after
//! MSC/Circ.1238): who is aboard, where they start, when they respond, and which escape
//! route is taken away in the secondary cases. Pure functions of the ship.
//!
//! The circular's own text is not at hand here (`../shared/reference` has its outline:
//! the day and night cases and their secondary cases with part of the escape routes
//! unavailable, at least 50 runs a case). What is used, and from where:
//!
//! - night: passengers in cabins at full berthing (Circ.1238's primary night case);
//! - day: the same passengers in the public spaces, spread in proportion to their
//!   capacity (the day case's public spaces; the rest in cabins if they hold fewer);
//! - crew: the muster list's duty-station crew, starting in the public spaces in both
//!   cases (the ship files draw no crew accommodation or service spaces; the circular
//!   puts most crew in their cabins at night), walking to their duty stations;
//! - response: the scenario presets `night` (uniform 420–700 s) and `day` (uniform
//!   300–500 s), which span Circ.1238's night and day ranges, for passengers and crew
//!   alike (Circ.1533's revision from SAFEGUARD's trials is not reproduced);
//! - secondary: the primary case with one complete run of the widest stairway
//!   unavailable (of the widest, the one that carried the most people in the primary
//!   case), every flight of it removed.

use serde::{Deserialize, Serialize};

use crate::crowd::population::{Demographic, GroupSpec, Placement, ResponseTime};
use crate::geometry::Vec2;
use crate::scenario::ResponsePreset;
use crate::ship::layout::{PoiKind, Ship};

/// One of the circular's four cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Case {
    Night,
    Day,
    NightSecondary,
    DaySecondary,
}

impl Case {
    pub const ALL: [Case; 4] = [
        Case::Night,
        Case::Day,
        Case::NightSecondary,
        Case::DaySecondary,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Case::Night => "night",
            Case::Day => "day",
            Case::NightSecondary => "night, secondary",
            Case::DaySecondary => "day, secondary",
        }
    }

    pub fn is_night(self) -> bool {
        matches!(self, Case::Night | Case::NightSecondary)
    }

    pub fn is_secondary(self) -> bool {
        matches!(self, Case::NightSecondary | Case::DaySecondary)
    }

    /// The primary case a secondary one takes its stairway from (itself if primary).
    pub fn primary(self) -> Case {
        if self.is_night() {
            Case::Night
        } else {
            Case::Day
        }
    }

    fn response(self) -> ResponseTime {
        if self.is_night() {
            ResponsePreset::Night.distribution()
        } else {
            ResponsePreset::Day.distribution()
        }
    }
}

/// Passengers (full berthing) and crew (the duty stations') of a ship.
pub fn head_count(ship: &Ship) -> (usize, usize) {
    let berths = ship.berths();
    let crew = ship
        .muster
        .as_ref()
        .map_or(0, |m| m.crew_stations.iter().map(|c| c.crew as usize).sum());
    (berths, crew)
}

/// The population of `case` on `ship`.
pub fn population(ship: &Ship, case: Case) -> Vec<GroupSpec> {
    let (passengers, crew) = head_count(ship);
    let response = case.response();
    let public: Vec<(&str, usize)> = ship
        .decks
        .iter()
        .flat_map(|d| &d.pois)
        .filter(|p| p.kind == PoiKind::Public && p.capacity > 0)
        .map(|p| (p.id.as_str(), p.capacity as usize))
        .collect();
    let group = |name: String, count, demographic, placement| GroupSpec {
        name: Some(name),
        count,
        demographic,
        placement,
        response,
        route_group: None,
    };
    let mut groups = Vec::new();
    if case.is_night() {
        groups.push(group(
            "passengers in cabins".into(),
            passengers,
            Demographic::ImoPassengers,
            Placement::Cabins,
        ));
    } else {
        let shares = spread(passengers, &public.iter().map(|p| p.1).collect::<Vec<_>>());
        for ((id, _), n) in public.iter().zip(&shares) {
            if *n > 0 {
                groups.push(group(
                    format!("passengers in {id}"),
                    *n,
                    Demographic::ImoPassengers,
                    Placement::Pois(vec![id.to_string()]),
                ));
            }
        }
        let placed: usize = shares.iter().sum();
        if placed < passengers {
            groups.push(group(
                "passengers in cabins".into(),
                passengers - placed,
                Demographic::ImoPassengers,
                Placement::Cabins,
            ));
        }
    }
    if crew > 0 && !public.is_empty() {
        groups.push(group(
            "crew".into(),
            crew,
            Demographic::Crew,
            Placement::Pois(public.iter().map(|p| p.0.to_string()).collect()),
        ));
    }
    groups
}

/// `n` spread over places of these capacities in proportion to them, none over its
/// capacity (largest remainders, then file order).
fn spread(n: usize, capacity: &[usize]) -> Vec<usize> {
    let total: usize = capacity.iter().sum();
    if total == 0 {
        return vec![0; capacity.len()];
    }
    let n = n.min(total);
    let exact: Vec<f64> = capacity
        .iter()
        .map(|&c| n as f64 * c as f64 / total as f64)
        .collect();
    let mut out: Vec<usize> = exact.iter().map(|e| e.floor() as usize).collect();
    let mut order: Vec<usize> = (0..capacity.len()).collect();
    order.sort_by(|&a, &b| (exact[b] - exact[b].floor()).total_cmp(&(exact[a] - exact[a].floor())));
    let mut left = n - out.iter().sum::<usize>();
    for &k in order.iter().cycle().take(capacity.len() * 2) {
        if left == 0 {
            break;
        }
        if out[k] < capacity[k] {
            out[k] += 1;
            left -= 1;
        }
    }
    out
}

/// The flights of each stairway: stairs joined end to end, a flight's upper landing on
/// the deck the next flight leaves from, within `STAIRWAY_JOIN_M` in plan. In file order
/// of their first flight.
pub fn stairways(ship: &Ship) -> Vec<Vec<usize>> {
    let n = ship.stairs.len();
    let mut root: Vec<usize> = (0..n).collect();
    fn find(root: &mut [usize], k: usize) -> usize {
        let mut k = k;
        while root[k] != k {
            root[k] = root[root[k]];
            k = root[k];
        }
        k
    }
    let mid = |a: Vec2, b: Vec2| (a + b) * 0.5;
    for i in 0..n {
        for j in 0..n {
            let (lower, upper) = (&ship.stairs[i], &ship.stairs[j]);
            let top = mid(lower.to.segment.a, lower.to.segment.b);
            let foot = mid(upper.from.segment.a, upper.from.segment.b);
            if i != j && lower.to.deck == upper.from.deck && (top - foot).norm() <= STAIRWAY_JOIN_M
            {
                let (a, b) = (find(&mut root, i), find(&mut root, j));
                root[a.max(b)] = a.min(b);
            }
        }
    }
    let mut ways: Vec<Vec<usize>> = Vec::new();
    let mut index = std::collections::HashMap::new();
    for k in 0..n {
        let r = find(&mut root, k);
        let w = *index.entry(r).or_insert_with(|| {
            ways.push(Vec::new());
            ways.len() - 1
        });
        ways[w].push(k);
    }
    ways
}

/// Flights whose landings are this close in plan belong to one stairway [m].
const STAIRWAY_JOIN_M: f64 = 5.0;

/// The stairway a secondary case loses: of the widest, the one whose flights carried the
/// most people (`carried[k]` for flight k) in the primary case; `None` for a ship without
/// stairs.
pub fn lost_stairway(ship: &Ship, carried: &[f64]) -> Option<Vec<usize>> {
    let ways = stairways(ship);
    let width = |w: &Vec<usize>| w.iter().map(|&k| ship.stairs[k].width).fold(0.0, f64::max);
    let widest = ways.iter().map(width).fold(0.0, f64::max);
    let load = |w: &Vec<usize>| {
        w.iter()
            .map(|&k| carried.get(k).copied().unwrap_or(0.0))
            .sum::<f64>()
    };
    ways.iter()
        .filter(|w| width(w) >= widest - 1e-9)
        .max_by(|a, b| load(a).total_cmp(&load(b)))
        .cloned()
}

/// `ship` without the flights `lost`.
pub fn without_stairs(ship: &Ship, lost: &[usize]) -> Ship {
    let mut s = ship.clone();
    s.stairs = ship
        .stairs
        .iter()
        .enumerate()
        .filter(|(k, _)| !lost.contains(k))
        .map(|(_, st)| st.clone())
        .collect();
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_is_proportional_and_never_over_capacity() {
        assert_eq!(spread(10, &[10, 30]), vec![3, 7]); // 2.5 + 7.5: remainders tie, file order
        assert_eq!(spread(5, &[1, 1, 100]), vec![0, 0, 5]);
        assert_eq!(spread(50, &[10, 20]), vec![10, 20]); // more than they hold: full
        assert_eq!(spread(3, &[1, 1, 1]), vec![1, 1, 1]);
        assert_eq!(spread(0, &[]), Vec::<usize>::new());
    }

    #[test]
    fn the_built_in_ship_has_four_stairways_of_seven_flights() {
        let ship = crate::ship::builtin::get("costa-allegra").unwrap();
        let ways = stairways(&ship);
        assert_eq!(ways.len(), 4);
        for w in &ways {
            assert_eq!(
                w.len(),
                7,
                "{:?}",
                w.iter().map(|&k| &ship.stairs[k].id).collect::<Vec<_>>()
            );
            let prefix = |k: usize| {
                ship.stairs[k]
                    .id
                    .rsplitn(3, '-')
                    .nth(2)
                    .unwrap()
                    .to_string()
            };
            assert!(w.iter().all(|&k| prefix(k) == prefix(w[0])));
        }
        // All as wide: the busiest goes.
        let mut carried = vec![0.0; ship.stairs.len()];
        carried[ways[2][3]] = 10.0;
        assert_eq!(lost_stairway(&ship, &carried), Some(ways[2].clone()));
        let (pax, crew) = head_count(&ship);
        assert_eq!((pax, crew), (1112, 400));
        let day: usize = population(&ship, Case::Day).iter().map(|g| g.count).sum();
        assert_eq!(day, 1512);
    }
}
