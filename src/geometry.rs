//! Plane geometry on a deck: points, segments, simple polygons. Metres, deck frame.

use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{AABB, RTree};
use serde::{Deserialize, Serialize};

/// A point or vector in a deck plane [m].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "[f64; 2]", into = "[f64; 2]")]
pub struct Vec2 {
    pub x: f64,
    pub y: f64,
}

impl Vec2 {
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };
    pub const fn new(x: f64, y: f64) -> Self {
        Vec2 { x, y }
    }
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
    /// Unit vector, or zero for a (near-)zero vector.
    pub fn normalized(self) -> Vec2 {
        let n = self.norm();
        if n > 1e-12 {
            self * (1.0 / n)
        } else {
            Vec2::ZERO
        }
    }
    /// Rotated +90° (counter-clockwise).
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl From<[f64; 2]> for Vec2 {
    fn from([x, y]: [f64; 2]) -> Self {
        Vec2 { x, y }
    }
}
impl From<Vec2> for [f64; 2] {
    fn from(v: Vec2) -> Self {
        [v.x, v.y]
    }
}
impl From<[Vec2; 2]> for Segment {
    fn from([a, b]: [Vec2; 2]) -> Self {
        Segment { a, b }
    }
}
impl From<Segment> for [Vec2; 2] {
    fn from(s: Segment) -> Self {
        [s.a, s.b]
    }
}

impl std::ops::Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}
impl std::ops::AddAssign for Vec2 {
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}
impl std::ops::Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl std::ops::Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, s: f64) -> Vec2 {
        Vec2::new(self.x * s, self.y * s)
    }
}
impl std::ops::Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

/// A straight segment from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "[Vec2; 2]", into = "[Vec2; 2]")]
pub struct Segment {
    pub a: Vec2,
    pub b: Vec2,
}

impl Segment {
    pub const fn new(a: Vec2, b: Vec2) -> Self {
        Segment { a, b }
    }
    pub fn length(&self) -> f64 {
        (self.b - self.a).norm()
    }
    pub fn midpoint(&self) -> Vec2 {
        (self.a + self.b) * 0.5
    }
    /// Parameter in [0, 1] of the point of the segment closest to `p`.
    pub fn closest_t(&self, p: Vec2) -> f64 {
        let d = self.b - self.a;
        let l2 = d.norm2();
        if l2 < 1e-18 {
            0.0
        } else {
            ((p - self.a).dot(d) / l2).clamp(0.0, 1.0)
        }
    }
    pub fn point_at(&self, t: f64) -> Vec2 {
        self.a + (self.b - self.a) * t
    }
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        self.point_at(self.closest_t(p))
    }
    pub fn distance_to(&self, p: Vec2) -> f64 {
        (p - self.closest_point(p)).norm()
    }
    /// The segment's bounding box.
    #[inline]
    pub fn bounds(&self) -> Aabb {
        Aabb {
            min: Vec2::new(self.a.x.min(self.b.x), self.a.y.min(self.b.y)),
            max: Vec2::new(self.a.x.max(self.b.x), self.a.y.max(self.b.y)),
        }
    }
    /// Whether the two closed segments share a point (touching counts).
    pub fn intersects(&self, o: &Segment) -> bool {
        self.intersects_bounded(&self.bounds(), o, &o.bounds())
    }
    /// `intersects`, with both segments' `bounds` given: a wall's are computed once, not
    /// at every test (a deck's walls are tested millions of times a run).
    #[inline]
    pub fn intersects_bounded(&self, own: &Aabb, o: &Segment, other: &Aabb) -> bool {
        // Disjoint bounding boxes share no point (most wall tests end here, exactly).
        if own.max.x < other.min.x
            || other.max.x < own.min.x
            || own.max.y < other.min.y
            || other.max.y < own.min.y
        {
            return false;
        }
        let d1 = orient(o.a, o.b, self.a);
        let d2 = orient(o.a, o.b, self.b);
        let d3 = orient(self.a, self.b, o.a);
        let d4 = orient(self.a, self.b, o.b);
        if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
            && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
        {
            return true;
        }
        (d1 == 0.0 && on_segment(o.a, o.b, self.a))
            || (d2 == 0.0 && on_segment(o.a, o.b, self.b))
            || (d3 == 0.0 && on_segment(self.a, self.b, o.a))
            || (d4 == 0.0 && on_segment(self.a, self.b, o.b))
    }
    /// Whether the segments cross at a single interior point of both (no touching).
    pub fn crosses_properly(&self, o: &Segment) -> bool {
        let d1 = orient(o.a, o.b, self.a);
        let d2 = orient(o.a, o.b, self.b);
        let d3 = orient(self.a, self.b, o.a);
        let d4 = orient(self.a, self.b, o.b);
        d1 * d2 < 0.0 && d3 * d4 < 0.0
    }
    /// Smallest distance between two segments.
    pub fn distance_to_segment(&self, o: &Segment) -> f64 {
        self.distance_to_segment_bounded(&self.bounds(), o, &o.bounds())
    }
    /// `distance_to_segment`, with both segments' `bounds` given.
    #[inline]
    pub fn distance_to_segment_bounded(&self, own: &Aabb, o: &Segment, other: &Aabb) -> f64 {
        if self.intersects_bounded(own, o, other) {
            return 0.0;
        }
        self.distance_to(o.a)
            .min(self.distance_to(o.b))
            .min(o.distance_to(self.a))
            .min(o.distance_to(self.b))
    }
}

/// Twice the signed area of triangle (a, b, c): > 0 when c is left of a→b.
pub fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b - a).cross(c - a)
}

fn on_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec2,
    pub max: Vec2,
}

impl Aabb {
    pub fn empty() -> Self {
        Aabb {
            min: Vec2::new(f64::INFINITY, f64::INFINITY),
            max: Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        }
    }
    pub fn include(&mut self, p: Vec2) {
        self.min.x = self.min.x.min(p.x);
        self.min.y = self.min.y.min(p.y);
        self.max.x = self.max.x.max(p.x);
        self.max.y = self.max.y.max(p.y);
    }
    pub fn of_points(pts: &[Vec2]) -> Self {
        let mut b = Aabb::empty();
        for &p in pts {
            b.include(p);
        }
        b
    }
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
    pub fn width(&self) -> f64 {
        self.max.x - self.min.x
    }
    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }
}

/// Edges of a closed ring (last vertex joined to the first).
pub fn ring_edges(ring: &[Vec2]) -> impl Iterator<Item = Segment> + '_ {
    let n = ring.len();
    (0..n).map(move |i| Segment::new(ring[i], ring[(i + 1) % n]))
}

/// The mean of a ring's vertices [m] (the origin for none).
pub fn vertex_mean(ring: &[Vec2]) -> Vec2 {
    let n = ring.len().max(1) as f64;
    ring.iter().fold(Vec2::ZERO, |a, &p| a + p) * (1.0 / n)
}

/// Signed area of a ring [m²], > 0 counter-clockwise (shoelace formula).
pub fn ring_area(ring: &[Vec2]) -> f64 {
    ring_edges(ring).map(|s| s.a.cross(s.b)).sum::<f64>() * 0.5
}

/// Even-odd point-in-ring test (crossing number).
pub fn ring_contains(ring: &[Vec2], p: Vec2) -> bool {
    let mut inside = false;
    for s in ring_edges(ring) {
        if (s.a.y > p.y) != (s.b.y > p.y) {
            let x = s.a.x + (p.y - s.a.y) / (s.b.y - s.a.y) * (s.b.x - s.a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

type Boxed = GeomWithData<Rectangle<[f64; 2]>, u32>;

/// An R*-tree of segments by their bounding boxes.
pub struct SegmentIndex {
    pub segments: Vec<Segment>,
    tree: RTree<Boxed>,
}

fn finite(s: &Segment) -> bool {
    s.a.is_finite() && s.b.is_finite()
}

impl SegmentIndex {
    /// Index `segments`; segments with a non-finite coordinate are left out (validation
    /// reports them).
    pub fn new(segments: Vec<Segment>) -> Self {
        let items = segments
            .iter()
            .enumerate()
            .filter(|(_, s)| finite(s))
            .map(|(i, s)| {
                GeomWithData::new(
                    Rectangle::from_corners([s.a.x, s.a.y], [s.b.x, s.b.y]),
                    i as u32,
                )
            })
            .collect();
        SegmentIndex {
            segments,
            tree: RTree::bulk_load(items),
        }
    }

    /// Indices of the segments whose bounding box meets the box `lo`–`hi`.
    pub fn in_box(&self, lo: Vec2, hi: Vec2) -> impl Iterator<Item = u32> + '_ {
        let env = AABB::from_corners([lo.x, lo.y], [hi.x, hi.y]);
        self.tree
            .locate_in_envelope_intersecting(env)
            .map(|g| g.data)
    }
}

/// Whether two non-adjacent edges of a ring touch, with the candidate pairs from an
/// R*-tree (O(n log n) for a deck outline, not O(n²)). `edges` are the ring's edges in
/// order.
fn ring_self_intersects(edges: &[Segment]) -> bool {
    let n = edges.len();
    let index = SegmentIndex::new(edges.to_vec());
    for (i, e) in edges.iter().enumerate() {
        if !finite(e) {
            continue;
        }
        let lo = Vec2::new(e.a.x.min(e.b.x), e.a.y.min(e.b.y));
        let hi = Vec2::new(e.a.x.max(e.b.x), e.a.y.max(e.b.y));
        for j in index.in_box(lo, hi) {
            let j = j as usize;
            if j <= i {
                continue;
            }
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if !adjacent && e.intersects(&edges[j]) {
                return true;
            }
        }
    }
    false
}

/// Whether a ring is simple: at least 3 distinct vertices, non-zero area and no two
/// non-adjacent edges touching. O(n log n) for deck polygons (the pairs of edges to test
/// come from an R*-tree), so a large ship file is checked in bounded time.
pub fn ring_problem(ring: &[Vec2]) -> Option<&'static str> {
    let n = ring.len();
    if n < 3 {
        return Some("polygon needs at least 3 vertices");
    }
    if ring.iter().any(|p| !p.is_finite()) {
        return Some("polygon has a non-finite coordinate");
    }
    let edges: Vec<Segment> = ring_edges(ring).collect();
    if edges.iter().any(|e| e.length() < 1e-9) {
        return Some("polygon has a repeated vertex");
    }
    // Adjacent edges share one vertex; they must not fold back onto each other.
    let folds = |i: usize, j: usize| {
        let (e, f) = (&edges[i], &edges[j]);
        let next = j == i + 1;
        let shared = if next { e.b } else { e.a };
        let other_e = if next { e.a } else { e.b };
        let other_f = if next { f.b } else { f.a };
        orient(other_e, shared, other_f).abs() < 1e-12
            && (other_e - shared).dot(other_f - shared) > 0.0
    };
    if (0..n - 1).any(|i| folds(i, i + 1)) || folds(0, n - 1) {
        return Some("polygon intersects itself");
    }
    if ring_self_intersects(&edges) {
        return Some("polygon intersects itself");
    }
    if ring_area(ring).abs() < 1e-9 {
        return Some("polygon has zero area");
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sq(x0: f64, y0: f64, s: f64) -> Vec<Vec2> {
        vec![
            Vec2::new(x0, y0),
            Vec2::new(x0 + s, y0),
            Vec2::new(x0 + s, y0 + s),
            Vec2::new(x0, y0 + s),
        ]
    }

    #[test]
    fn square_area_and_containment() {
        let r = sq(0.0, 0.0, 2.0);
        assert!((ring_area(&r) - 4.0).abs() < 1e-12);
        assert!(ring_contains(&r, Vec2::new(1.0, 1.0)));
        assert!(!ring_contains(&r, Vec2::new(3.0, 1.0)));
        assert!(ring_problem(&r).is_none());
    }

    #[test]
    fn bow_tie_is_self_intersecting() {
        let r = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        assert_eq!(ring_problem(&r), Some("polygon intersects itself"));
    }

    #[test]
    fn segment_distances() {
        let s = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0));
        assert!((s.distance_to(Vec2::new(5.0, 3.0)) - 3.0).abs() < 1e-12);
        assert!((s.distance_to(Vec2::new(-4.0, 3.0)) - 5.0).abs() < 1e-12);
        let o = Segment::new(Vec2::new(5.0, -1.0), Vec2::new(5.0, 1.0));
        assert!(s.crosses_properly(&o));
        assert_eq!(s.distance_to_segment(&o), 0.0);
    }
}
