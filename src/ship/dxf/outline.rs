//! Closed outlines: closing the nearly closed, finding where one crosses itself, and
//! nesting outlines into areas with holes. Ship-frame metres.

use crate::geometry::{Aabb, Segment, Vec2, ring_area, ring_contains, ring_edges, ring_problem};
use crate::ship::layout::{Area, Polygon};

/// An open outline whose ends are this close is closed (and a note says so) [m]: well
/// above a CAD snap miss (≈ 1 mm), well below a door strip (0.1 m) or a gap anyone
/// draws on purpose.
pub const CLOSE_TOLERANCE: f64 = 0.05;

/// Why a path is not a usable ring.
#[derive(Debug, PartialEq)]
pub enum RingError {
    /// Its ends are this far apart [m], at these points.
    Open(f64, Vec2, Vec2),
    /// It crosses itself (at about this point), or is degenerate (`ring_problem`).
    Bad(&'static str, Vec2),
}

/// A path as a ring: `closed` rings as they are, open ones whose ends are within
/// [`CLOSE_TOLERANCE`] closed (`Ok((ring, Some(gap)))`).
pub fn close(points: &[Vec2], closed: bool) -> Result<(Polygon, Option<f64>), RingError> {
    let mut ring = points.to_vec();
    let mut mended = None;
    if !closed {
        let (Some(&a), Some(&b)) = (ring.first(), ring.last()) else {
            return Err(RingError::Bad(
                "polygon needs at least 3 vertices",
                Vec2::ZERO,
            ));
        };
        let gap = (b - a).norm();
        if gap.is_nan() || gap > CLOSE_TOLERANCE {
            return Err(RingError::Open(gap, a, b));
        }
        ring.pop();
        if gap > 0.0 {
            mended = Some(gap);
        }
    }
    // A closed polyline whose last vertex repeats its first.
    while ring.len() > 1 && (ring[0] - ring[ring.len() - 1]).norm() < 1e-9 {
        ring.pop();
    }
    match ring_problem(&ring) {
        None => Ok((ring, mended)),
        Some(m) => Err(RingError::Bad(
            m,
            crossing(&ring).unwrap_or(ring.first().copied().unwrap_or(Vec2::ZERO)),
        )),
    }
}

/// Open pieces (lines, arcs, open polylines) joined end to end where an end meets
/// another's within [`CLOSE_TOLERANCE`]: each chain's points and its pieces' indexes, in
/// order. A chain is not closed here; [`close`] closes it or says it is open.
pub fn chain(pieces: &[Vec<Vec2>]) -> Vec<(Vec<Vec2>, Vec<usize>)> {
    let mut used = vec![false; pieces.len()];
    let mut out = Vec::new();
    for start in 0..pieces.len() {
        if used[start] || pieces[start].is_empty() {
            continue;
        }
        used[start] = true;
        let mut pts = pieces[start].clone();
        let mut members = vec![start];
        let mut turned = false;
        loop {
            let first = pts[0];
            let end = pts[pts.len() - 1];
            if pts.len() > 2 && (end - first).norm() <= CLOSE_TOLERANCE {
                break;
            }
            let near = |q: Vec2| (q - end).norm() <= CLOSE_TOLERANCE;
            let next = (0..pieces.len()).find_map(|k| {
                let p = &pieces[k];
                if used[k] || p.is_empty() {
                    None
                } else if near(p[0]) {
                    Some((k, false))
                } else if near(p[p.len() - 1]) {
                    Some((k, true))
                } else {
                    None
                }
            });
            match next {
                Some((k, rev)) => {
                    used[k] = true;
                    members.push(k);
                    let mut p = pieces[k].clone();
                    if rev {
                        p.reverse();
                    }
                    pts.extend_from_slice(&p[1..]);
                }
                // A dead end: go on from the chain's other end, once.
                None if !turned => {
                    turned = true;
                    pts.reverse();
                    members.reverse();
                }
                None => break,
            }
        }
        out.push((pts, members));
    }
    out
}

/// Rings with more edges are not searched for their crossing point (O(n²)); the first
/// vertex stands for it.
const MAX_CROSSING_SEARCH: usize = 4000;

/// Where two non-adjacent edges of `ring` meet, if any.
fn crossing(ring: &[Vec2]) -> Option<Vec2> {
    let n = ring.len();
    if n > MAX_CROSSING_SEARCH {
        return None;
    }
    let edges: Vec<Segment> = ring_edges(ring).collect();
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            if edges[i].intersects(&edges[j]) {
                return Some(meet(&edges[i], &edges[j]));
            }
        }
    }
    None
}

/// The meeting point of two intersecting segments (an end of one for collinear ones).
fn meet(e: &Segment, f: &Segment) -> Vec2 {
    let (d, g) = (e.b - e.a, f.b - f.a);
    let den = d.cross(g);
    if den.abs() < 1e-18 {
        return if f.distance_to(e.a) < 1e-9 { e.a } else { e.b };
    }
    e.point_at(((f.a - e.a).cross(g) / den).clamp(0.0, 1.0))
}

/// Nest rings (each simple, none crossing another) into areas: a ring inside an even
/// number of others is an outer boundary, inside an odd number a hole of the smallest
/// ring around it. Returns the areas and, per area, the input index of its outer ring.
pub fn nest(rings: &[Polygon]) -> Vec<(Area, usize)> {
    let area: Vec<f64> = rings.iter().map(|r| ring_area(r).abs()).collect();
    let bounds: Vec<Aabb> = rings.iter().map(|r| Aabb::of_points(r)).collect();
    // Ring j is inside ring i when all its vertices are (rings that only touch, a door
    // strip and its room, have vertices outside each other), and i is the larger.
    let inside = |j: usize, i: usize| {
        i != j
            && area[i] > area[j]
            && bounds[i].contains(bounds[j].min)
            && bounds[i].contains(bounds[j].max)
            && rings[j].iter().all(|&p| ring_contains(&rings[i], p))
    };
    let parents: Vec<Vec<usize>> = (0..rings.len())
        .map(|j| (0..rings.len()).filter(|&i| inside(j, i)).collect())
        .collect();
    let mut out: Vec<(Area, usize)> = Vec::new();
    let mut slot = vec![None; rings.len()];
    let mut order: Vec<usize> = (0..rings.len()).collect();
    order.sort_by_key(|&j| parents[j].len());
    for j in order {
        if parents[j].len().is_multiple_of(2) {
            slot[j] = Some(out.len());
            out.push((
                Area {
                    outer: rings[j].clone(),
                    holes: Vec::new(),
                    surface: Default::default(),
                },
                j,
            ));
        } else if let Some(&p) = parents[j]
            .iter()
            .min_by(|&&a, &&b| area[a].total_cmp(&area[b]))
            && let Some(s) = slot[p]
        {
            out[s].0.holes.push(rings[j].clone());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sq(x: f64, y: f64, s: f64) -> Polygon {
        vec![
            Vec2::new(x, y),
            Vec2::new(x + s, y),
            Vec2::new(x + s, y + s),
            Vec2::new(x, y + s),
        ]
    }

    #[test]
    fn a_nearly_closed_outline_is_closed_and_a_gap_is_refused() {
        let mut p = sq(0.0, 0.0, 10.0);
        p.push(Vec2::new(0.0, 0.02));
        let (ring, gap) = close(&p, false).unwrap();
        assert_eq!(ring.len(), 4);
        assert!((gap.unwrap() - 0.02).abs() < 1e-12);
        let mut q = sq(0.0, 0.0, 10.0);
        q.push(Vec2::new(0.0, 0.5));
        assert!(
            matches!(close(&q, false), Err(RingError::Open(g, _, _)) if (g - 0.5).abs() < 1e-12)
        );
    }

    #[test]
    fn lines_and_arcs_in_any_order_and_direction_chain_into_one_outline() {
        let sq = sq(0.0, 0.0, 4.0);
        let pieces = vec![
            vec![sq[2], sq[3]],
            vec![sq[1], sq[0]], // reversed
            vec![sq[3], sq[0]],
            vec![sq[1], Vec2::new(4.0, 2.0), sq[2] + Vec2::new(0.01, 0.0)], // a slip
            vec![Vec2::new(9.0, 9.0), Vec2::new(9.0, 10.0)],                // apart
        ];
        let chains = chain(&pieces);
        assert_eq!(chains.len(), 2);
        let (pts, members) = &chains[0];
        assert_eq!(members.len(), 4);
        let (ring, gap) = close(pts, false).unwrap();
        assert_eq!(ring.len(), 5);
        assert!(
            (gap.unwrap() - 0.01).abs() < 1e-9,
            "the slip is the closing gap"
        );
        assert!((ring_area(&ring).abs() - 16.0).abs() < 0.05);
        assert!(matches!(
            close(&chains[1].0, false),
            Err(RingError::Open(..))
        ));
    }

    #[test]
    fn a_bow_tie_is_reported_where_it_crosses() {
        let p = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(0.0, 2.0),
        ];
        assert_eq!(
            close(&p, true),
            Err(RingError::Bad(
                "polygon intersects itself",
                Vec2::new(1.0, 1.0)
            ))
        );
    }

    #[test]
    fn an_island_in_a_hole_is_an_area_of_its_own() {
        let rings = vec![sq(0.0, 0.0, 10.0), sq(2.0, 2.0, 6.0), sq(4.0, 4.0, 2.0)];
        let areas = nest(&rings);
        assert_eq!(areas.len(), 2);
        assert_eq!(areas[0].0.holes, vec![sq(2.0, 2.0, 6.0)]);
        assert_eq!(areas[1].0.outer, sq(4.0, 4.0, 2.0));
        assert_eq!(areas[1].1, 2);
    }
}
