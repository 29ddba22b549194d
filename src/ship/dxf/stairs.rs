//! Stairs from their footprints: of a footprint's two lines, the foot is the one on the
//! walkable area of the deck it is drawn on and the head the one on the deck its label
//! names (the same x, y: decks share the ship frame). The lower end is `from`.

use crate::geometry::Segment;
use crate::ship::dxf::deck::{DeckDraft, EXIT_TOLERANCE};
use crate::ship::dxf::finding::{Finding, Findings, Source};
use crate::ship::layout::{Stair, StairEnd};
use crate::ship::spatial::DeckIndex;

/// The stairs of all decks, with the path (`stairs[3]`) and source of each.
pub fn join(decks: &[DeckDraft], f: &mut Findings) -> Vec<(Stair, Source, crate::geometry::Vec2)> {
    let index: Vec<DeckIndex> = decks.iter().map(|d| DeckIndex::new(&d.deck)).collect();
    let on = |k: usize, s: &Segment| {
        [s.a, s.midpoint(), s.b]
            .iter()
            .all(|&p| index[k].near_walkable(p, EXIT_TOLERANCE))
    };
    let mut out = Vec::new();
    for (i, d) in decks.iter().enumerate() {
        for s in &d.stairs {
            let problem = |m: String| Finding::entity(&s.src, s.at, m);
            let label = s.to.trim();
            let label = label
                .strip_prefix("TO ")
                .or_else(|| label.strip_prefix("to "))
                .unwrap_or(label)
                .trim();
            let Some(j) = decks.iter().position(|o| o.deck.id == label) else {
                let ids: Vec<&str> = decks.iter().map(|o| o.deck.id.as_str()).collect();
                f.problem(problem(format!(
                    "stair leads to deck {label:?}, which is not imported (decks: {})",
                    ids.join(", ")
                )));
                continue;
            };
            if j == i {
                f.problem(problem(format!("stair leads to its own deck {label:?}")));
                continue;
            }
            let [l0, l1] = s.lines;
            let ways: Vec<(Segment, Segment)> = [(l0, l1), (l1, l0)]
                .into_iter()
                .filter(|(foot, head)| on(i, foot) && on(j, head))
                .collect();
            let (foot, head) = match ways.as_slice() {
                [one] => *one,
                [] => {
                    f.problem(problem(format!(
                        "stair: neither line is on deck {:?}'s walkable area with the other on \
                         deck {label:?}'s (within {EXIT_TOLERANCE} m)",
                        d.deck.id
                    )));
                    continue;
                }
                _ => {
                    f.problem(problem(format!(
                        "stair: both lines lie on the walkable areas of both decks; cannot \
                         tell its foot (on deck {:?}) from its head (on deck {label:?})",
                        d.deck.id
                    )));
                    continue;
                }
            };
            let here = StairEnd {
                deck: d.deck.id.clone(),
                segment: foot,
            };
            let there = StairEnd {
                deck: label.to_string(),
                segment: head,
            };
            let up = decks[j].deck.z >= d.deck.z;
            let (from, to) = if up { (here, there) } else { (there, here) };
            out.push((
                Stair {
                    id: format!("stair-{}-{}", d.deck.id, s.src.handle),
                    from,
                    to,
                    width: foot.length().min(head.length()),
                    run: (foot.midpoint() - head.midpoint()).norm(),
                    rise: (decks[j].deck.z - d.deck.z).abs(),
                },
                s.src.clone(),
                s.at,
            ));
        }
    }
    out
}
