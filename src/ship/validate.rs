//! Geometric validation of a ship file. Every problem is reported with the path of the
//! bad element (`decks[2].obstacles[5]: polygon intersects itself`), never a panic.

use std::collections::HashSet;
use std::fmt;

use crate::geometry::{Segment, Vec2, ring_contains, ring_problem};
use crate::ship::layout::{Area, Deck, PoiKind, Ship};
use crate::ship::spatial::{DeckIndex, RingIndex};

/// One thing wrong with a ship file, with the JSON path of the element.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Problem {
    pub path: String,
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

/// All problems of a ship, as a list. An empty list means the geometry is usable.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct Problems(pub Vec<Problem>);

impl fmt::Display for Problems {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{p}")?;
        }
        Ok(())
    }
}

/// How far a door or stair landing may lie outside the walkable area and still count as
/// on its edge [m].
const EDGE_TOLERANCE: f64 = 0.05;
/// Coordinates beyond this are surely a unit mistake [m].
const MAX_COORD: f64 = 10_000.0;

struct Report(Vec<Problem>);

impl Report {
    fn add(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.0.push(Problem {
            path: path.into(),
            message: message.into(),
        });
    }
    fn polygon(&mut self, path: String, ring: &[Vec2]) -> bool {
        if let Some(p) = ring
            .iter()
            .find(|p| p.x.abs() > MAX_COORD || p.y.abs() > MAX_COORD)
        {
            self.add(
                path,
                format!("coordinate ({}, {}) is beyond ±{MAX_COORD} m", p.x, p.y),
            );
            return false;
        }
        match ring_problem(ring) {
            Some(m) => {
                self.add(path, m);
                false
            }
            None => true,
        }
    }
}

/// Whether `p` is in the walkable area of the deck (inside an outer ring, not in a hole).
pub fn in_walkable(areas: &[Area], p: Vec2) -> bool {
    areas
        .iter()
        .any(|a| ring_contains(&a.outer, p) && !a.holes.iter().any(|h| ring_contains(h, p)))
}

/// Whether `p` is free: walkable and outside every obstacle.
pub fn is_free(deck: &Deck, p: Vec2) -> bool {
    in_walkable(&deck.walkable, p) && !deck.obstacles.iter().any(|o| ring_contains(o, p))
}

fn segment_on_deck(deck: &DeckIndex, s: &Segment) -> bool {
    [s.a, s.midpoint(), s.b]
        .iter()
        .all(|&p| deck.near_walkable(p, EDGE_TOLERANCE))
}

fn check_segment(r: &mut Report, path: String, s: &Segment, deck: &DeckIndex) {
    if !s.a.is_finite() || !s.b.is_finite() {
        r.add(path, "segment has a non-finite coordinate");
    } else if s.length() < 0.1 {
        r.add(
            path,
            format!("segment is {:.3} m long; at least 0.1 m needed", s.length()),
        );
    } else if !segment_on_deck(deck, s) {
        r.add(path, "segment is not on the walkable area of its deck");
    }
}

fn check_deck(r: &mut Report, i: usize, deck: &Deck, index: &DeckIndex) {
    let at = format!("decks[{i}]");
    if deck.id.trim().is_empty() {
        r.add(format!("{at}.id"), "must not be empty");
    }
    if !deck.z.is_finite() || deck.z.abs() > 200.0 {
        r.add(
            format!("{at}.z"),
            format!("must be a finite height within ±200 m, got {}", deck.z),
        );
    }
    if deck.walkable.is_empty() {
        r.add(
            format!("{at}.walkable"),
            "a deck needs at least one walkable area",
        );
    }
    let mut areas_ok = true;
    for (a, area) in deck.walkable.iter().enumerate() {
        areas_ok &= r.polygon(format!("{at}.walkable[{a}].outer"), &area.outer);
        let outer = RingIndex::new(&area.outer);
        for (h, hole) in area.holes.iter().enumerate() {
            let path = format!("{at}.walkable[{a}].holes[{h}]");
            if r.polygon(path.clone(), hole) && !hole.iter().all(|&p| outer.contains(p)) {
                r.add(path, "hole is not inside its outer boundary");
            }
        }
    }
    if !areas_ok {
        return; // containment checks below would be meaningless
    }
    for (o, obstacle) in deck.obstacles.iter().enumerate() {
        let path = format!("{at}.obstacles[{o}]");
        if r.polygon(path.clone(), obstacle)
            && !obstacle
                .iter()
                .any(|&p| index.near_walkable(p, EDGE_TOLERANCE))
        {
            r.add(path, "obstacle lies outside the walkable area");
        }
    }
    let mut ids = HashSet::new();
    for (e, exit) in deck.exits.iter().enumerate() {
        let path = format!("{at}.exits[{e}]");
        if !ids.insert(exit.id.as_str()) {
            r.add(
                format!("{path}.id"),
                format!("duplicate exit id {:?}", exit.id),
            );
        }
        check_segment(r, format!("{path}.segment"), &exit.segment, index);
        if exit.groups.as_ref().is_some_and(|g| g.is_empty()) {
            r.add(
                format!("{path}.groups"),
                "an empty list would close the exit to everyone; omit it instead",
            );
        }
    }
    let mut poi_ids = HashSet::new();
    for (p, poi) in deck.pois.iter().enumerate() {
        let path = format!("{at}.pois[{p}]");
        if !poi_ids.insert(poi.id.as_str()) {
            r.add(
                format!("{path}.id"),
                format!("duplicate poi id {:?}", poi.id),
            );
        }
        if r.polygon(format!("{path}.polygon"), &poi.polygon)
            && !poi
                .polygon
                .iter()
                .all(|&q| index.near_walkable(q, EDGE_TOLERANCE))
        {
            r.add(
                format!("{path}.polygon"),
                "point of interest is not inside the walkable area",
            );
        }
        if poi.kind == PoiKind::Cabin && poi.berths == 0 {
            r.add(format!("{path}.berths"), "a cabin needs at least one berth");
        }
        if poi.kind == PoiKind::Public && poi.capacity == 0 {
            r.add(
                format!("{path}.capacity"),
                "a public space needs a capacity of at least 1",
            );
        }
    }
    for (h, rail) in deck.handrails.iter().enumerate() {
        let path = format!("{at}.handrails[{h}]");
        if rail.len() < 2 {
            r.add(path, "a handrail needs at least 2 points");
        } else if rail.iter().any(|p| !p.is_finite()) {
            r.add(path, "handrail has a non-finite coordinate");
        }
    }
}

/// Check the geometry of a ship. Returns every problem found, in file order.
pub fn validate(ship: &Ship) -> Result<(), Problems> {
    let mut r = Report(Vec::new());
    if ship.decks.is_empty() {
        r.add("decks", "a ship needs at least one deck");
    }
    let indexes: Vec<DeckIndex> = ship.decks.iter().map(DeckIndex::new).collect();
    let mut deck_ids = HashSet::new();
    for (i, deck) in ship.decks.iter().enumerate() {
        if !deck_ids.insert(deck.id.as_str()) {
            r.add(
                format!("decks[{i}].id"),
                format!("duplicate deck id {:?}", deck.id),
            );
        }
        check_deck(&mut r, i, deck, &indexes[i]);
    }
    let mut stair_ids = HashSet::new();
    for (s, stair) in ship.stairs.iter().enumerate() {
        let at = format!("stairs[{s}]");
        if !stair_ids.insert(stair.id.as_str()) {
            r.add(
                format!("{at}.id"),
                format!("duplicate stair id {:?}", stair.id),
            );
        }
        if !(stair.width.is_finite() && (0.5..=10.0).contains(&stair.width)) {
            r.add(
                format!("{at}.width"),
                format!("must be between 0.5 and 10 m, got {}", stair.width),
            );
        }
        if !(stair.run.is_finite() && (0.0..=100.0).contains(&stair.run)) {
            r.add(
                format!("{at}.run"),
                format!("must be between 0 and 100 m, got {}", stair.run),
            );
        }
        if !(stair.rise.is_finite() && stair.rise > 0.0 && stair.rise <= 50.0) {
            r.add(
                format!("{at}.rise"),
                format!("must be above 0 and at most 50 m, got {}", stair.rise),
            );
        }
        if stair.length() < 0.5 {
            r.add(at.clone(), "stair is shorter than 0.5 m along its incline");
        }
        for (end_name, end) in [("from", &stair.from), ("to", &stair.to)] {
            let path = format!("{at}.{end_name}");
            match ship.deck_index(&end.deck) {
                None => r.add(
                    format!("{path}.deck"),
                    format!("no deck with id {:?}", end.deck),
                ),
                Some(d) => {
                    check_segment(&mut r, format!("{path}.segment"), &end.segment, &indexes[d])
                }
            }
        }
        if stair.from.deck == stair.to.deck {
            r.add(
                format!("{at}.to.deck"),
                "a stair must join two different decks",
            );
        }
    }
    if let Some(sub) = &ship.subdivision {
        crate::ship::subdivision::check(ship, sub, &mut r.0);
    }
    if let Some(m) = &ship.muster {
        crate::ship::muster::check(ship, m, &mut r.0);
    }
    if r.0.is_empty() {
        Ok(())
    } else {
        Err(Problems(r.0))
    }
}
