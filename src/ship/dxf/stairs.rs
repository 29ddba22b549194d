//! Stairs from their footprints: of a footprint's two lines, the foot is the one on the
//! walkable area of the deck it is drawn on and the head the one on the deck its label
//! names (the same x, y: decks share the ship frame); when both lines lie on both decks,
//! the head is the one nearer the label. The lower end is `from`.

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
                    // Both lines lie on both decks (stacked landings): the head is the
                    // line nearer the label.
                    let (d0, d1) = (l0.distance_to(s.label_at), l1.distance_to(s.label_at));
                    if (d0 - d1).abs() < EXIT_TOLERANCE {
                        f.problem(problem(format!(
                            "stair: both lines lie on the walkable areas of both decks and \
                             the label is as near to each; put it by the head (the end on \
                             deck {label:?})"
                        )));
                        continue;
                    }
                    if d0 < d1 { (l1, l0) } else { (l0, l1) }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;
    use crate::ship::dxf::deck::StairDraft;
    use crate::ship::layout::{Area, Deck};

    fn deck(id: &str, z: f64, stair: Option<StairDraft>) -> DeckDraft {
        let rect = |x0: f64, x1: f64| Area {
            outer: vec![
                Vec2::new(x0, -1.0),
                Vec2::new(x1, -1.0),
                Vec2::new(x1, 1.0),
                Vec2::new(x0, 1.0),
            ],
            holes: vec![],
            surface: Default::default(),
        };
        DeckDraft {
            // A landing and a corridor with the stair well between them, on every deck.
            deck: Deck {
                id: id.into(),
                name: String::new(),
                z,
                walkable: vec![rect(-8.0, -4.0), rect(0.0, 20.0)],
                obstacles: vec![],
                exits: vec![],
                pois: vec![],
                handrails: vec![],
            },
            sources: vec![],
            stairs: stair.into_iter().collect(),
        }
    }

    fn stair(label_x: f64) -> StairDraft {
        let line = |x: f64| Segment::new(Vec2::new(x, -0.9), Vec2::new(x, 0.9));
        StairDraft {
            src: Source {
                file: "a.dxf".into(),
                layer: "STAIR".into(),
                handle: "A1".into(),
            },
            at: Vec2::ZERO,
            lines: [line(0.0), line(-4.0)],
            to: "b".into(),
            label_at: Vec2::new(label_x, 0.0),
        }
    }

    #[test]
    fn on_stacked_landings_the_head_is_the_line_nearer_the_label() {
        for (label_x, head_x) in [(-3.5, -4.0), (-0.5, 0.0)] {
            let decks = [deck("a", 0.0, Some(stair(label_x))), deck("b", 2.9, None)];
            let mut f = Findings::default();
            let s = join(&decks, &mut f);
            assert!(f.problems.is_empty(), "{:?}", f.problems);
            assert_eq!(s[0].0.to.segment.a.x, head_x);
            assert_eq!(s[0].0.to.deck, "b");
        }
        let decks = [deck("a", 0.0, Some(stair(-2.0))), deck("b", 2.9, None)];
        let mut f = Findings::default();
        assert!(join(&decks, &mut f).is_empty());
        assert!(f.problems[0].message.contains("put it by the head"));
    }
}
