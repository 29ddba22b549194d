//! Spatial indexes over a deck's polygons (R*-trees from the `rstar` crate), so that the
//! checks and the compilation of a ship cost O(n log n) in its vertices instead of
//! O(n²): "is this point free", "is it near the walkable area", "which vertices lie on
//! this edge", "does this ring cross itself".
//!
//! Every query gives exactly the answer of the brute-force function it replaces
//! (`validate::is_free`, `geometry::ring_contains` …): the tree only narrows the
//! candidates, the same exact test decides.

use rstar::primitives::GeomWithData;
use rstar::{AABB, RTree};

use crate::geometry::{SegmentIndex, Vec2, ring_edges};
use crate::ship::layout::Deck;

/// What a ring of a deck is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum RingKind {
    Outer(usize),
    Hole(usize),
    Obstacle,
}

/// A deck's rings (walkable outers, holes, obstacles) with their edges in an R*-tree.
pub struct DeckIndex {
    kinds: Vec<RingKind>,
    /// Ring of each indexed edge.
    ring_of: Vec<u32>,
    edges: SegmentIndex,
    /// Number of walkable areas.
    areas: usize,
    /// Ring of each walkable area's outer boundary.
    outer_of: Vec<u32>,
    /// Edges of the walkable areas (outers and holes) only, for distances.
    walkable_edges: SegmentIndex,
}

impl DeckIndex {
    pub fn new(deck: &Deck) -> Self {
        let mut kinds = Vec::new();
        let mut ring_of = Vec::new();
        let mut segments = Vec::new();
        let mut walkable = Vec::new();
        let mut add = |ring: &[Vec2], kind: RingKind| -> u32 {
            let r = kinds.len() as u32;
            kinds.push(kind);
            for e in ring_edges(ring) {
                ring_of.push(r);
                segments.push(e);
                if kind != RingKind::Obstacle {
                    walkable.push(e);
                }
            }
            r
        };
        let mut outer_of = Vec::new();
        for (a, area) in deck.walkable.iter().enumerate() {
            outer_of.push(add(&area.outer, RingKind::Outer(a)));
            for h in &area.holes {
                add(h, RingKind::Hole(a));
            }
        }
        for o in &deck.obstacles {
            add(o, RingKind::Obstacle);
        }
        DeckIndex {
            kinds,
            ring_of,
            edges: SegmentIndex::new(segments),
            areas: deck.walkable.len(),
            outer_of,
            walkable_edges: SegmentIndex::new(walkable),
        }
    }

    /// Rings that contain `p` (even-odd crossing rule, exactly as `ring_contains`).
    fn containing(&self, p: Vec2) -> Vec<u32> {
        let mut hits: Vec<u32> = self
            .edges
            .in_box(p, Vec2::new(f64::MAX, p.y))
            .filter(|&i| crosses_right(&self.edges.segments[i as usize], p))
            .map(|i| self.ring_of[i as usize])
            .collect();
        hits.sort_unstable();
        let mut inside = Vec::new();
        let mut k = 0;
        while k < hits.len() {
            let mut m = k;
            while m < hits.len() && hits[m] == hits[k] {
                m += 1;
            }
            if (m - k) % 2 == 1 {
                inside.push(hits[k]);
            }
            k = m;
        }
        inside
    }

    /// `validate::in_walkable` and `validate::is_free` at once.
    fn walkable_and_free(&self, p: Vec2) -> (bool, bool) {
        let inside = self.containing(p);
        let mut in_outer = vec![false; self.areas];
        let mut in_hole = vec![false; self.areas];
        let mut in_obstacle = false;
        for r in inside {
            match self.kinds[r as usize] {
                RingKind::Outer(a) => in_outer[a] = true,
                RingKind::Hole(a) => in_hole[a] = true,
                RingKind::Obstacle => in_obstacle = true,
            }
        }
        let walkable = (0..self.areas).any(|a| in_outer[a] && !in_hole[a]);
        (walkable, walkable && !in_obstacle)
    }

    /// `is_free` of every point, the same answers a point at a time would give, in
    /// O((n + k) log(n + k)) per horizontal line for k points and n edges crossing it
    /// instead of a ray query per point: the points are grouped by their y, the edges
    /// crossing each line are found once, and a sweep from the right counts the
    /// crossings of each ring beyond each point (the quadtree asks for tens of thousands
    /// of cell centres on a few hundred lines).
    pub fn free_at(&self, points: &[Vec2]) -> Vec<bool> {
        // A point with a non-finite coordinate is in no ring (`crosses_right` is false).
        let mut order: Vec<u32> = (0..points.len() as u32)
            .filter(|&i| points[i as usize].is_finite())
            .collect();
        // By line, then right to left along it.
        order.sort_by(|&i, &j| {
            let (p, q) = (points[i as usize], points[j as usize]);
            p.y.total_cmp(&q.y).then(q.x.total_cmp(&p.x))
        });
        let mut free = vec![false; points.len()];
        let mut crossings: Vec<(f64, bool, u32)> = Vec::new();
        let mut parity = vec![false; self.kinds.len()];
        let mut holes_in = vec![0u32; self.areas];
        let mut line = order.as_slice();
        while let Some(&first) = line.first() {
            let y = points[first as usize].y;
            let n = line
                .iter()
                .position(|&i| points[i as usize].y.total_cmp(&y).is_ne())
                .unwrap_or(line.len());
            let (here, rest) = line.split_at(n);
            line = rest;
            let min_x = here
                .iter()
                .map(|&i| points[i as usize].x)
                .fold(f64::MAX, f64::min);
            // `containing` counts an edge for p when its box reaches p.x (the tree's
            // query) and the ray crosses it right of p.x (`crosses_right`): both at once
            // are "p.x < x" when x ≤ the box's right side (always, but for rounding),
            // else "p.x ≤ right side".
            crossings.clear();
            let probe = Vec2::new(min_x, y);
            for e in self.edges.in_box(probe, Vec2::new(f64::MAX, y)) {
                let s = &self.edges.segments[e as usize];
                if (s.a.y > y) != (s.b.y > y) {
                    let x = s.a.x + (y - s.a.y) / (s.b.y - s.a.y) * (s.b.x - s.a.x);
                    let right = s.a.x.max(s.b.x);
                    let (at, strict) = if x <= right {
                        (x, true)
                    } else {
                        (right, false)
                    };
                    crossings.push((at, strict, self.ring_of[e as usize]));
                }
            }
            // Right to left; at one abscissa the non-strict (reached when p.x equals it)
            // before the strict (not reached).
            crossings.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            parity.fill(false);
            holes_in.fill(0);
            let (mut walkable_areas, mut obstacles_in) = (0usize, 0usize);
            let mut next = 0;
            for &i in here {
                let x = points[i as usize].x;
                while let Some(&(at, strict, r)) = crossings.get(next) {
                    if !(at > x || (at == x && !strict)) {
                        break;
                    }
                    next += 1;
                    let r = r as usize;
                    parity[r] = !parity[r];
                    match self.kinds[r] {
                        RingKind::Obstacle => {
                            if parity[r] {
                                obstacles_in += 1;
                            } else {
                                obstacles_in -= 1;
                            }
                        }
                        RingKind::Outer(a) => {
                            // Toggling the outer flips the area when it has no hole around p.
                            if holes_in[a] == 0 {
                                if parity[r] {
                                    walkable_areas += 1;
                                } else {
                                    walkable_areas -= 1;
                                }
                            }
                        }
                        RingKind::Hole(a) => {
                            let outer = self.outer_of[a] as usize;
                            let before = parity[outer] && holes_in[a] == 0;
                            if parity[r] {
                                holes_in[a] += 1;
                            } else {
                                holes_in[a] -= 1;
                            }
                            let after = parity[outer] && holes_in[a] == 0;
                            walkable_areas =
                                walkable_areas + usize::from(after) - usize::from(before);
                        }
                    }
                }
                free[i as usize] = walkable_areas > 0 && obstacles_in == 0;
            }
        }
        free
    }

    /// Same as `validate::in_walkable(&deck.walkable, p)`.
    pub fn in_walkable(&self, p: Vec2) -> bool {
        self.walkable_and_free(p).0
    }

    /// Same as `validate::is_free(deck, p)`.
    pub fn is_free(&self, p: Vec2) -> bool {
        self.walkable_and_free(p).1
    }

    /// Whether `p` is in the walkable area or within `tol` of one of its edges (outer or
    /// hole).
    pub fn near_walkable(&self, p: Vec2, tol: f64) -> bool {
        if self.in_walkable(p) {
            return true;
        }
        let d = Vec2::new(tol, tol);
        self.walkable_edges
            .in_box(p - d, p + d)
            .any(|i| self.walkable_edges.segments[i as usize].distance_to(p) <= tol)
    }
}

/// One ring with its edges in an R*-tree: `contains` is `geometry::ring_contains`.
pub struct RingIndex {
    edges: SegmentIndex,
}

impl RingIndex {
    pub fn new(ring: &[Vec2]) -> Self {
        RingIndex {
            edges: SegmentIndex::new(ring_edges(ring).collect()),
        }
    }

    pub fn contains(&self, p: Vec2) -> bool {
        self.edges
            .in_box(p, Vec2::new(f64::MAX, p.y))
            .filter(|&i| crosses_right(&self.edges.segments[i as usize], p))
            .count()
            % 2
            == 1
    }
}

/// Whether the ray from `p` towards +x crosses `s` (the test of `ring_contains`).
fn crosses_right(s: &crate::geometry::Segment, p: Vec2) -> bool {
    if (s.a.y > p.y) != (s.b.y > p.y) {
        let x = s.a.x + (p.y - s.a.y) / (s.b.y - s.a.y) * (s.b.x - s.a.x);
        p.x < x
    } else {
        false
    }
}

/// An R*-tree of points with their index.
pub struct PointIndex {
    points: Vec<Vec2>,
    tree: RTree<GeomWithData<[f64; 2], u32>>,
}

impl PointIndex {
    pub fn new(points: Vec<Vec2>) -> Self {
        let items = points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.is_finite())
            .map(|(i, p)| GeomWithData::new([p.x, p.y], i as u32))
            .collect();
        PointIndex {
            points,
            tree: RTree::bulk_load(items),
        }
    }

    /// The points inside the box `lo`–`hi` (closed), in index order.
    pub fn in_box(&self, lo: Vec2, hi: Vec2) -> Vec<Vec2> {
        let env = AABB::from_corners([lo.x, lo.y], [hi.x, hi.y]);
        let mut ids: Vec<u32> = self.tree.locate_in_envelope(env).map(|g| g.data).collect();
        ids.sort_unstable();
        ids.into_iter().map(|i| self.points[i as usize]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::ring_contains;
    use crate::ship::layout::Area;
    use crate::ship::validate::{in_walkable, is_free};

    fn sq(x0: f64, y0: f64, s: f64) -> Vec<Vec2> {
        vec![
            Vec2::new(x0, y0),
            Vec2::new(x0 + s, y0),
            Vec2::new(x0 + s, y0 + s),
            Vec2::new(x0, y0 + s),
        ]
    }

    #[test]
    fn indexed_queries_agree_with_the_brute_force_ones() {
        let deck = Deck {
            id: "d".into(),
            name: String::new(),
            z: 0.0,
            walkable: vec![
                Area {
                    outer: sq(0.0, 0.0, 10.0),
                    holes: vec![sq(2.0, 2.0, 2.0)],
                    surface: Default::default(),
                },
                Area {
                    outer: sq(10.0, 0.0, 5.0),
                    holes: vec![],
                    surface: Default::default(),
                },
            ],
            obstacles: vec![sq(6.0, 6.0, 1.0), sq(11.0, 1.0, 1.0)],
            exits: vec![],
            pois: vec![],
            handrails: vec![],
        };
        let idx = DeckIndex::new(&deck);
        for i in -5..80 {
            for j in -5..60 {
                let p = Vec2::new(f64::from(i) * 0.25 + 0.013, f64::from(j) * 0.25 + 0.007);
                assert_eq!(idx.in_walkable(p), in_walkable(&deck.walkable, p), "{p:?}");
                assert_eq!(idx.is_free(p), is_free(&deck, p), "{p:?}");
            }
        }
        // The batch answers are the point-by-point ones, on grid lines through the
        // vertices too (x and y on the rings' corners and edges).
        let mut pts = Vec::new();
        for i in -5..80 {
            for j in -5..60 {
                pts.push(Vec2::new(
                    f64::from(i) * 0.25 + 0.013,
                    f64::from(j) * 0.25 + 0.007,
                ));
                pts.push(Vec2::new(f64::from(i) * 0.25, f64::from(j) * 0.25));
            }
        }
        pts.push(Vec2::new(f64::NAN, 1.0));
        pts.reverse();
        let batch = idx.free_at(&pts);
        for (p, b) in pts.iter().zip(batch) {
            assert_eq!(b, idx.is_free(*p), "{p:?}");
        }
        assert!(pts.iter().any(|&p| idx.is_free(p)) && pts.iter().any(|&p| !idx.is_free(p)));
        assert!(ring_contains(&sq(0.0, 0.0, 1.0), Vec2::new(0.5, 0.5)));
        assert!(idx.near_walkable(Vec2::new(-0.04, 5.0), 0.05));
        assert!(!idx.near_walkable(Vec2::new(-0.06, 5.0), 0.05));
    }
}
