//! One deck from the shapes of its drawing (or its region of one): walkable areas with
//! holes, obstacles, exits, door strips; stairs are gathered here and joined to their
//! other deck by `stairs`.

use crate::geometry::{Segment, Vec2, ring_contains};
use crate::ship::dxf::doors;
use crate::ship::dxf::finding::{Finding, Findings, Source};
use crate::ship::dxf::layer_map::{Frame, LayerMap, Role};
use crate::ship::dxf::outline::{self, CLOSE_TOLERANCE, RingError};
use crate::ship::dxf::read::{Kind, Shape};
use crate::ship::layout::{Deck, Exit, Polygon};
use crate::ship::spatial::DeckIndex;

/// How far an exit's ends and middle may lie off the walkable area and still be on its
/// edge [m]: the ship check's own edge tolerance, so what passes here passes there.
pub const EXIT_TOLERANCE: f64 = 0.05;
/// How far a stair's foot or head line may lie outside its footprint and still be its
/// own [m] (as for exits).
const STAIR_TOLERANCE: f64 = 0.05;

/// A deck being built, with where each element came from.
pub struct DeckDraft {
    pub deck: Deck,
    /// Path inside the deck (`exits[2]`) → the entity it was made of.
    pub sources: Vec<(String, Source, Vec2)>,
    pub stairs: Vec<StairDraft>,
}

/// A stair footprint on this deck with its two lines and the deck it leads to.
pub struct StairDraft {
    pub src: Source,
    /// A point of the footprint, drawing coordinates.
    pub at: Vec2,
    /// The foot and head lines, in either order, ship frame.
    pub lines: [Segment; 2],
    pub to: String,
    /// Where the label is, ship frame: the head is the line nearer it when both lines
    /// would do.
    pub label_at: Vec2,
}

/// The deck's id, name and height.
pub struct DeckInfo {
    pub id: String,
    pub name: String,
    pub z: f64,
}

struct Ring {
    ring: Polygon,
    src: Source,
    at: Vec2,
}

/// Build the deck `info` from `shapes` (drawing coordinates; their layers have roles).
pub fn build(
    info: DeckInfo,
    shapes: &[&Shape],
    map: &LayerMap,
    frame: Frame,
    f: &mut Findings,
) -> DeckDraft {
    let ship = |p: &Vec2| frame.to_ship(*p);
    let mut walk: Vec<Ring> = Vec::new();
    let mut obstacles: Vec<Ring> = Vec::new();
    let mut exits: Vec<(Segment, &Shape)> = Vec::new();
    let mut doors: Vec<(Segment, &Shape)> = Vec::new();
    let mut footprints: Vec<Ring> = Vec::new();
    let mut stair_lines: Vec<(Segment, &Shape)> = Vec::new();
    let mut labels: Vec<(Vec2, String, &Shape)> = Vec::new();
    // Open pieces of obstacle [0] and walkable [1] outlines, to chain.
    let mut open: [Vec<(Vec<Vec2>, &Shape)>; 2] = [Vec::new(), Vec::new()];
    for &s in shapes {
        let Some(role) = map.role(&s.src.layer) else {
            continue;
        };
        let at = s.anchor();
        let wrong = |what: &str| Finding::entity(&s.src, at, what.to_string());
        match (role, &s.kind) {
            (Role::Walkable | Role::Obstacle, Kind::Path { points, closed }) => {
                let pts: Vec<Vec2> = points.iter().map(ship).collect();
                let walkable = role == Role::Walkable;
                if !closed {
                    open[usize::from(walkable)].push((pts, s));
                } else if let Some(ring) = to_ring(s, &pts, true, frame, f) {
                    if walkable { &mut walk } else { &mut obstacles }.push(ring);
                }
            }
            (Role::Exit | Role::Door | Role::Stair, Kind::Path { points, closed })
                if points.len() == 2 && !closed =>
            {
                let seg = Segment::new(ship(&points[0]), ship(&points[1]));
                match role {
                    Role::Exit => exits.push((seg, s)),
                    Role::Door => doors.push((seg, s)),
                    _ => stair_lines.push((seg, s)),
                }
            }
            (Role::Stair, Kind::Path { points, closed }) => {
                let pts: Vec<Vec2> = points.iter().map(ship).collect();
                if let Some(ring) = to_ring(s, &pts, *closed, frame, f) {
                    footprints.push(ring);
                }
            }
            (Role::Exit | Role::Door, Kind::Path { points, .. }) => f.problem(wrong(&format!(
                "{} is a line across an opening (2 points), not a polyline of {}",
                if role == Role::Exit {
                    "an exit"
                } else {
                    "a door"
                },
                points.len()
            ))),
            (Role::StairTo, Kind::Text { at, text }) => labels.push((ship(at), text.clone(), s)),
            // A block on STAIR_TO is its attributes (texts, listed after it).
            (Role::StairTo, Kind::Block { .. }) => {}
            (_, Kind::Block { name, .. }) => f.problem(wrong(&format!(
                "block {name:?} on a {} layer: blocks are not expanded; explode it, or draw \
                 the outline as a closed polyline",
                role.default_layer()
            ))),
            (_, Kind::Text { .. }) if role != Role::StairTo => {} // labels on plans are fine
            (_, kind) => f.problem(wrong(&format!(
                "a {} cannot be on a {} layer",
                kind_name(kind),
                role.default_layer()
            ))),
        }
    }
    for (k, pieces) in open.iter().enumerate() {
        let pts: Vec<Vec<Vec2>> = pieces.iter().map(|(p, _)| p.clone()).collect();
        for (chain, members) in outline::chain(&pts) {
            let s = pieces[members[0]].1;
            if members.len() > 1 {
                let handles: Vec<&str> = members
                    .iter()
                    .map(|&m| pieces[m].1.src.handle.as_str())
                    .collect();
                f.note(Finding::entity(
                    &s.src,
                    s.anchor(),
                    format!(
                        "{} entities joined into one outline (handles {})",
                        members.len(),
                        handles.join(", ")
                    ),
                ));
            }
            if let Some(ring) = to_ring(s, &chain, false, frame, f) {
                if k == 1 { &mut walk } else { &mut obstacles }.push(ring);
            }
        }
    }
    let mut d = DeckDraft {
        deck: Deck {
            id: info.id,
            name: info.name,
            z: info.z,
            walkable: Vec::new(),
            obstacles: Vec::new(),
            exits: Vec::new(),
            pois: Vec::new(),
            handrails: Vec::new(),
        },
        sources: Vec::new(),
        stairs: Vec::new(),
    };
    let rings: Vec<Polygon> = walk.iter().map(|r| r.ring.clone()).collect();
    for (k, (area, j)) in outline::nest(&rings).into_iter().enumerate() {
        let r = &walk[j];
        d.sources
            .push((format!("walkable[{k}]"), r.src.clone(), r.at));
        d.deck.walkable.push(area);
    }
    for (o, r) in obstacles.into_iter().enumerate() {
        d.sources.push((format!("obstacles[{o}]"), r.src, r.at));
        d.deck.obstacles.push(r.ring);
    }
    // Door strips join the outlines first, so exits and stairs may lie on them.
    for (seg, s) in doors {
        match doors::strip(&d.deck.walkable, &seg) {
            Ok(area) => {
                let k = d.deck.walkable.len();
                d.sources
                    .push((format!("walkable[{k}]"), s.src.clone(), s.anchor()));
                d.deck.walkable.push(area);
            }
            Err(m) => f.problem(Finding::entity(&s.src, s.anchor(), m)),
        }
    }
    let index = DeckIndex::new(&d.deck);
    for (seg, s) in exits {
        if let Some(p) = off_walkable(&index, &seg) {
            f.problem(Finding::entity(
                &s.src,
                frame.to_drawing(p),
                format!(
                    "exit is off the walkable boundary: this point is farther than \
                     {EXIT_TOLERANCE} m from every walkable outline"
                ),
            ));
            continue;
        }
        let e = d.deck.exits.len();
        d.sources
            .push((format!("exits[{e}]"), s.src.clone(), s.anchor()));
        d.deck.exits.push(Exit {
            id: format!("exit-{}", s.src.handle),
            segment: seg,
            groups: None,
        });
    }
    d.stairs = gather_stairs(footprints, stair_lines, labels, frame, f);
    d
}

fn kind_name(k: &Kind) -> String {
    match k {
        Kind::Path { .. } => "line or polyline".into(),
        Kind::Text { .. } => "text".into(),
        Kind::Block { .. } => "block".into(),
        Kind::Other { what, .. } => what.to_string(),
    }
}

/// A path as a ring (closed within [`CLOSE_TOLERANCE`], with a note), or a problem.
fn to_ring(s: &Shape, pts: &[Vec2], closed: bool, frame: Frame, f: &mut Findings) -> Option<Ring> {
    match outline::close(pts, closed) {
        Ok((ring, gap)) => {
            if let Some(g) = gap {
                f.note(Finding::entity(
                    &s.src,
                    s.anchor(),
                    format!("outline was open by {g:.4} m; closed (tolerance {CLOSE_TOLERANCE} m)"),
                ));
            }
            Some(Ring {
                ring,
                src: s.src.clone(),
                at: s.anchor(),
            })
        }
        Err(RingError::Open(gap, a, b)) => {
            let b = frame.to_drawing(b);
            f.problem(Finding::entity(
                &s.src,
                frame.to_drawing(a),
                format!(
                    "open outline: its ends are {gap:.3} m apart (the other end at ({}, {})), \
                     more than the {CLOSE_TOLERANCE} m it may be closed across",
                    b.x, b.y
                ),
            ));
            None
        }
        Err(RingError::Bad(m, at)) => {
            let message = if m.contains("intersects") {
                "outline intersects itself here (self-intersection)".to_string()
            } else {
                format!("outline: {m}")
            };
            f.problem(Finding::entity(&s.src, frame.to_drawing(at), message));
            None
        }
    }
}

/// The first of a segment's ends and middle that is off the walkable area, if any.
fn off_walkable(index: &DeckIndex, s: &Segment) -> Option<Vec2> {
    [s.a, s.midpoint(), s.b]
        .into_iter()
        .find(|&p| !index.near_walkable(p, EXIT_TOLERANCE))
}

/// Each footprint with the two lines on it and the one label inside it.
fn gather_stairs(
    footprints: Vec<Ring>,
    lines: Vec<(Segment, &Shape)>,
    labels: Vec<(Vec2, String, &Shape)>,
    frame: Frame,
    f: &mut Findings,
) -> Vec<StairDraft> {
    let near = |ring: &Polygon, p: Vec2| {
        ring_contains(ring, p)
            || crate::geometry::ring_edges(ring).any(|e| e.distance_to(p) <= STAIR_TOLERANCE)
    };
    let mut used_lines = vec![false; lines.len()];
    let mut used_labels = vec![false; labels.len()];
    let mut out = Vec::new();
    for fp in footprints {
        let mine: Vec<usize> = (0..lines.len())
            .filter(|&i| {
                let s = &lines[i].0;
                near(&fp.ring, s.a) && near(&fp.ring, s.b)
            })
            .collect();
        let texts: Vec<usize> = (0..labels.len())
            .filter(|&i| ring_contains(&fp.ring, labels[i].0))
            .collect();
        mine.iter().for_each(|&i| used_lines[i] = true);
        texts.iter().for_each(|&i| used_labels[i] = true);
        let problem = |m: String| Finding::entity(&fp.src, fp.at, m);
        if mine.len() != 2 {
            f.problem(problem(format!(
                "a stair footprint needs 2 lines on it (its foot and its head), found {}",
                mine.len()
            )));
            continue;
        }
        let [to] = texts.as_slice() else {
            f.problem(problem(format!(
                "a stair footprint needs one text on the STAIR_TO layer inside it (the id of \
                 the deck it leads to), found {}",
                texts.len()
            )));
            continue;
        };
        out.push(StairDraft {
            src: fp.src.clone(),
            at: fp.at,
            lines: [lines[mine[0]].0, lines[mine[1]].0],
            to: labels[*to].1.clone(),
            label_at: labels[*to].0,
        });
    }
    for (i, (seg, s)) in lines.iter().enumerate() {
        if !used_lines[i] {
            f.problem(Finding::entity(
                &s.src,
                frame.to_drawing(seg.a),
                "stair line lies on no stair footprint (a closed polyline on the same layer)",
            ));
        }
    }
    for (i, (at, text, s)) in labels.iter().enumerate() {
        if !used_labels[i] {
            f.problem(Finding::entity(
                &s.src,
                frame.to_drawing(*at),
                format!("stair label {text:?} lies in no stair footprint"),
            ));
        }
    }
    out
}
