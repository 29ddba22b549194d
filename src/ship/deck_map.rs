//! A deck compiled for simulation: wall segments with the door and stair openings cut
//! out, a uniform grid for "walls near this point", and line-of-sight queries.

use crate::geometry::{Aabb, Segment, Vec2, ring_edges};
use crate::ship::keyed::KeyedLists;
use crate::ship::layout::{Deck, Ship};
use crate::ship::spatial::{DeckIndex, PointIndex};

/// Grid cell size for wall look-ups [m].
const WALL_CELL: f64 = 1.0;
/// Every wall within this distance of a point is listed for it [m]. Wall forces beyond
/// it are below 1 N (A e^{-(d-r)/B} with A = 2000 N, B = 0.08 m).
pub const WALL_REACH: f64 = 1.0;
/// Taken off a computed wall clearance before a segment shorter than it is let through
/// without a wall test: far above the rounding of distances and crossing tests [m].
pub const CLEARANCE_MARGIN: f64 = 1e-6;
/// Largest clearance the sight lines of the close lists serve [m]: the largest body
/// (r ≤ 0.35 m, `RADIUS_RANGE`) and its 0.02 m margin.
const SIGHT_CLEARANCE: f64 = 0.4;
/// A cell's close list holds the walls within this distance of its centre [m]: half its
/// diagonal, the clearance, and 1 cm for rounding in the cell walk.
const CLOSE_REACH: f64 = WALL_CELL * std::f64::consts::FRAC_1_SQRT_2 + SIGHT_CLEARANCE + 0.01;
/// An opening lies on a wall edge when both its ends are this close to the edge's line [m].
const COLLINEAR_TOLERANCE: f64 = 0.02;

/// An opening in the walls: an exit door or a stair landing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Opening {
    Exit(usize),
    StairFrom(usize),
    StairTo(usize),
}

/// A wall and its bounding box, side by side: a test reads the box first and the
/// segment when the box lets it through.
#[derive(Clone, Copy, Debug)]
pub struct Wall {
    pub seg: Segment,
    /// `Segment::bounds` of `seg`.
    pub bounds: Aabb,
}

#[derive(Clone, Debug)]
pub struct DeckMap {
    /// Boundary edges of walkable areas, holes and obstacles, minus openings.
    pub walls: Vec<Wall>,
    /// Segments one may leave the deck through, with what they are.
    pub openings: Vec<(Segment, Opening)>,
    pub bounds: Aabb,
    nx: usize,
    ny: usize,
    /// For each grid cell, the walls within `WALL_REACH` of any point of the cell.
    cell_walls: KeyedLists<u32>,
    /// For each grid cell, the walls within `SIGHT_CLEARANCE` of any point of the cell
    /// (`CLOSE_REACH` of its centre): what a sight line through the cell can touch.
    cell_walls_close: KeyedLists<u32>,
    /// For each grid cell, the openings within `WALL_REACH` of any point of the cell.
    cell_openings: KeyedLists<u32>,
}

/// A sight line p → q of a body of `clearance`, with what every wall test along it reads.
struct Sight {
    seg: Segment,
    bounds: Aabb,
    /// The line's bounding box grown by the clearance (and 1 nm for rounding).
    lo: Vec2,
    hi: Vec2,
    clearance: f64,
    /// |q − p| × (clearance + 1 nm): a wall end whose twice-area with the line is beyond
    /// this lies further than the clearance from the line's extension. The nanometre is
    /// far above the rounding of the areas (≈ 1e-15 of the distances) at any length.
    side: f64,
}

impl Sight {
    fn new(p: Vec2, q: Vec2, clearance: f64) -> Self {
        let seg = Segment::new(p, q);
        let margin = clearance.max(0.0) + 1e-9;
        Sight {
            seg,
            bounds: seg.bounds(),
            lo: Vec2::new(p.x.min(q.x) - margin, p.y.min(q.y) - margin),
            hi: Vec2::new(p.x.max(q.x) + margin, p.y.max(q.y) + margin),
            clearance,
            side: (q - p).norm() * margin,
        }
    }
}

impl DeckMap {
    pub fn new(ship: &Ship, deck_index: usize) -> Self {
        let deck = &ship.decks[deck_index];
        let mut openings: Vec<(Segment, Opening)> = deck
            .exits
            .iter()
            .enumerate()
            .map(|(i, e)| (e.segment, Opening::Exit(i)))
            .collect();
        for (s, stair) in ship.stairs.iter().enumerate() {
            if stair.from.deck == deck.id {
                openings.push((stair.from.segment, Opening::StairFrom(s)));
            }
            if stair.to.deck == deck.id {
                openings.push((stair.to.segment, Opening::StairTo(s)));
            }
        }
        let cuts: Vec<Segment> = openings.iter().map(|o| o.0).collect();
        let walls: Vec<Segment> = boundary_edges(deck)
            .into_iter()
            .flat_map(|e| cut_openings(e, &cuts))
            .collect();
        let mut bounds = deck.walkable_bounds();
        bounds.min = bounds.min - Vec2::new(WALL_CELL, WALL_CELL);
        bounds.max += Vec2::new(WALL_CELL, WALL_CELL);
        let nx = ((bounds.width() / WALL_CELL).ceil() as usize).max(1);
        let ny = ((bounds.height() / WALL_CELL).ceil() as usize).max(1);
        let walls = walls
            .into_iter()
            .map(|seg| Wall {
                seg,
                bounds: seg.bounds(),
            })
            .collect();
        let mut map = DeckMap {
            walls,
            openings,
            bounds,
            nx,
            ny,
            cell_walls: KeyedLists::default(),
            cell_walls_close: KeyedLists::default(),
            cell_openings: KeyedLists::default(),
        };
        // (cell, wall) in wall order, so each cell lists its walls by index.
        let (mut wide, mut close, mut open) = (Vec::new(), Vec::new(), Vec::new());
        for (w, wall) in map.walls.iter().enumerate() {
            map.register(&wall.seg, |c, to_centre| {
                wide.push((c as u32, w as u32));
                if to_centre <= CLOSE_REACH {
                    close.push((c as u32, w as u32));
                }
            });
        }
        for (o, (seg, _)) in map.openings.iter().enumerate() {
            map.register(seg, |c, _| open.push((c as u32, o as u32)));
        }
        let cells = nx * ny;
        map.cell_walls = KeyedLists::from_pairs(cells, wide.iter().copied());
        map.cell_walls_close = KeyedLists::from_pairs(cells, close.iter().copied());
        map.cell_openings = KeyedLists::from_pairs(cells, open.iter().copied());
        map
    }

    /// Add `seg` to every cell it comes within `WALL_REACH` of: `add(cell, distance from
    /// seg to the cell's centre)`.
    fn register(&self, seg: &Segment, mut add: impl FnMut(usize, f64)) {
        let half_diag = WALL_CELL * std::f64::consts::FRAC_1_SQRT_2;
        let lo = Vec2::new(seg.a.x.min(seg.b.x), seg.a.y.min(seg.b.y))
            - Vec2::new(WALL_REACH, WALL_REACH);
        let hi = Vec2::new(seg.a.x.max(seg.b.x), seg.a.y.max(seg.b.y))
            + Vec2::new(WALL_REACH, WALL_REACH);
        let (x0, y0) = self.cell_xy(lo);
        let (x1, y1) = self.cell_xy(hi);
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let centre = self.bounds.min
                    + Vec2::new((cx as f64 + 0.5) * WALL_CELL, (cy as f64 + 0.5) * WALL_CELL);
                let to_centre = seg.distance_to(centre);
                if to_centre <= half_diag + WALL_REACH {
                    add(cy * self.nx + cx, to_centre);
                }
            }
        }
    }

    #[inline]
    fn cell_xy(&self, p: Vec2) -> (usize, usize) {
        // `as usize` truncates, which is the floor here: it takes negatives (and NaN) to
        // 0, where the clamp would (and `floor` is a libm call at the x86-64 baseline).
        let fx = (p.x - self.bounds.min.x) / WALL_CELL;
        let fy = (p.y - self.bounds.min.y) / WALL_CELL;
        (
            (fx as usize).min(self.nx - 1),
            (fy as usize).min(self.ny - 1),
        )
    }

    #[inline]
    fn cell(&self, p: Vec2) -> usize {
        let (x, y) = self.cell_xy(p);
        y * self.nx + x
    }

    /// Indices of the walls that may lie within `WALL_REACH` of `p`.
    #[inline]
    pub fn walls_near(&self, p: Vec2) -> &[u32] {
        self.cell_walls.get(self.cell(p))
    }

    /// Indices of the openings that may lie within `WALL_REACH` of `p`.
    #[inline]
    pub fn openings_near(&self, p: Vec2) -> &[u32] {
        self.cell_openings.get(self.cell(p))
    }

    /// Whether the straight move p → q (short, ≤ `WALL_REACH`) crosses or touches a wall.
    pub fn move_hits_wall(&self, p: Vec2, q: Vec2) -> bool {
        self.hits_any(self.walls_near(p), p, q)
    }

    /// Whether the segment p → q crosses or touches one of `walls` (indices, as
    /// `walls_near` gives them: a caller testing many segments from one point looks the
    /// cell up once).
    #[inline]
    pub fn hits_any(&self, walls: &[u32], p: Vec2, q: Vec2) -> bool {
        let m = Segment::new(p, q);
        let mb = m.bounds();
        walls.iter().any(|&w| self.wall_meets(w, &m, &mb))
    }

    /// Whether wall `w` shares a point with `seg`, whose bounds are `seg_bounds`.
    #[inline]
    pub fn wall_meets(&self, w: u32, seg: &Segment, seg_bounds: &Aabb) -> bool {
        let w = w as usize;
        let wall = &self.walls[w];
        wall.seg.intersects_bounded(&wall.bounds, seg, seg_bounds)
    }

    /// The first wall (in index order) that the short move p → q crosses or touches.
    pub fn wall_hit(&self, p: Vec2, q: Vec2) -> Option<Segment> {
        let m = Segment::new(p, q);
        let mb = m.bounds();
        self.walls_near(p)
            .iter()
            .find(|&&w| self.wall_meets(w, &m, &mb))
            .map(|&w| self.walls[w as usize].seg)
    }

    /// Whether a disc of radius `clearance` can slide from p to q without touching a wall.
    pub fn line_of_sight(&self, p: Vec2, q: Vec2, clearance: f64) -> bool {
        if clearance <= SIGHT_CLEARANCE && self.bounds.contains(p) && self.bounds.contains(q) {
            self.sight_through_close_lists(p, q, clearance)
        } else {
            self.sight_through_wide_lists(p, q, clearance)
        }
    }

    /// Whether wall `w` comes within the sight line's clearance of it (for 0: touches it).
    #[inline]
    fn blocks(&self, w: u32, sight: &Sight) -> bool {
        let Wall {
            seg: wall,
            bounds: wb,
        } = &self.walls[w as usize];
        let (lo, hi) = (sight.lo, sight.hi);
        // Bounding boxes further apart than the clearance cannot come closer.
        if wb.min.x > hi.x || wb.max.x < lo.x || wb.min.y > hi.y || wb.max.y < lo.y {
            return false;
        }
        if sight.clearance <= 0.0 {
            // A distance is never below a clearance ≤ 0: touching is what blocks.
            return wall.intersects_bounded(wb, &sight.seg, &sight.bounds);
        }
        // A wall wholly to one side of the line's extension, further than the clearance,
        // is further from the line (twice-areas d × (a − p) are |d| × the distance).
        let d = sight.seg.b - sight.seg.a;
        let (ca, cb) = (d.cross(wall.a - sight.seg.a), d.cross(wall.b - sight.seg.a));
        if (ca > sight.side && cb > sight.side) || (ca < -sight.side && cb < -sight.side) {
            return false;
        }
        wall.distance_to_segment_bounded(wb, &sight.seg, &sight.bounds) < sight.clearance
    }

    /// `line_of_sight` over every cell the line crosses, with the walls close to it (both
    /// ends in the grid, clearance ≤ `SIGHT_CLEARANCE`): a wall within the clearance of
    /// the line is within `CLOSE_REACH` of the centre of a cell the line crosses, so the
    /// answer is the wide lists' with fewer walls a cell to test.
    fn sight_through_close_lists(&self, p: Vec2, q: Vec2, clearance: f64) -> bool {
        let sight = Sight::new(p, q, clearance);
        let mut clear = true;
        self.walk_cells(p, q, |c| {
            clear = !self
                .cell_walls_close
                .get(c)
                .iter()
                .any(|&w| self.blocks(w, &sight));
            clear
        });
        clear
    }

    /// `line_of_sight` sampling the line every half `WALL_REACH`, with the walls within
    /// `WALL_REACH` of each sample's cell: any clearance, any ends.
    fn sight_through_wide_lists(&self, p: Vec2, q: Vec2, clearance: f64) -> bool {
        let sight = Sight::new(p, q, clearance);
        let seg = sight.seg;
        let steps = ((seg.length() / (WALL_REACH * 0.5)).ceil() as usize).max(1);
        let mut last_cell = usize::MAX;
        for i in 0..=steps {
            let c = self.cell(seg.point_at(i as f64 / steps as f64));
            if c == last_cell {
                continue;
            }
            last_cell = c;
            if self
                .cell_walls
                .get(c)
                .iter()
                .any(|&w| self.blocks(w, &sight))
            {
                return false;
            }
        }
        true
    }

    /// Visit the cells the segment p → q crosses, from p's to q's, while `visit` returns
    /// true (Amanatides & Woo 1987, "A fast voxel traversal algorithm"). Both ends lie in
    /// the grid. Rounding can only swap the order of two cells met at a corner or stray by
    /// a hair into a neighbour at a cell boundary, which `CLOSE_REACH`'s 1 cm covers.
    fn walk_cells(&self, p: Vec2, q: Vec2, mut visit: impl FnMut(usize) -> bool) {
        let g = |v: Vec2| {
            (
                (v.x - self.bounds.min.x) / WALL_CELL,
                (v.y - self.bounds.min.y) / WALL_CELL,
            )
        };
        let ((gx, gy), (hx, hy)) = (g(p), g(q));
        let (dx, dy) = (hx - gx, hy - gy);
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        // Truncation is the floor once clamped to 0 (and a libm call less).
        let clamp = |v: f64, n: i64| (v as i64).clamp(0, n - 1);
        let (mut ix, mut iy) = (clamp(gx, nx), clamp(gy, ny));
        let end = (clamp(hx, nx), clamp(hy, ny));
        // Parameter t along p → q at the next x and y cell boundary, and per cell.
        let axis = |d: f64, g: f64, i: i64| {
            if d > 0.0 {
                (1, ((i + 1) as f64 - g) / d, 1.0 / d)
            } else if d < 0.0 {
                (-1, (g - i as f64) / -d, -1.0 / d)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        let (sx, mut tx, dtx) = axis(dx, gx, ix);
        let (sy, mut ty, dty) = axis(dy, gy, iy);
        loop {
            if !visit((iy * nx + ix) as usize) || (ix, iy) == end {
                return;
            }
            if tx.min(ty) > 1.0 {
                // Rounding ended the walk a cell short of q's.
                visit((end.1 * nx + end.0) as usize);
                return;
            }
            if tx < ty {
                ix = (ix + sx).clamp(0, nx - 1);
                tx += dtx;
            } else {
                iy = (iy + sy).clamp(0, ny - 1);
                ty += dty;
            }
        }
    }
}

/// Where free space ends: the edges of all rings, split where other rings' vertices
/// lie on them, keeping only pieces with free space on exactly one side. So areas that
/// touch (a room and its corridor) join without a wall between them.
fn boundary_edges(deck: &Deck) -> Vec<Segment> {
    let rings: Vec<&Vec<Vec2>> = deck.rings().collect();
    let vertices = PointIndex::new(rings.iter().flat_map(|r| r.iter().copied()).collect());
    let index = DeckIndex::new(deck);
    let tol = Vec2::new(COLLINEAR_TOLERANCE, COLLINEAR_TOLERANCE);
    let mut out = Vec::new();
    for e in rings.iter().flat_map(|r| ring_edges(r)) {
        let d = e.b - e.a;
        let len2 = d.norm2();
        if len2 < 1e-18 {
            continue;
        }
        let len = len2.sqrt();
        let mut ts: Vec<f64> = vec![0.0, 1.0];
        // Only vertices in the edge's box grown by the tolerance can lie on it.
        let lo = Vec2::new(e.a.x.min(e.b.x), e.a.y.min(e.b.y)) - tol;
        let hi = Vec2::new(e.a.x.max(e.b.x), e.a.y.max(e.b.y)) + tol;
        ts.extend(
            vertices
                .in_box(lo, hi)
                .iter()
                .filter(|&&v| (d.cross(v - e.a)).abs() / len < COLLINEAR_TOLERANCE)
                .map(|&v| (v - e.a).dot(d) / len2)
                .filter(|&t| t > 1e-9 && t < 1.0 - 1e-9),
        );
        ts.sort_by(f64::total_cmp);
        ts.dedup_by(|a, b| (*a - *b).abs() * len < 1e-6);
        let n = d.perp() * (0.01 / len);
        for w in ts.windows(2) {
            let piece = Segment::new(e.point_at(w[0]), e.point_at(w[1]));
            let m = piece.midpoint();
            if index.is_free(m + n) != index.is_free(m - n) {
                out.push(piece);
            }
        }
    }
    // Two rings sharing an edge the same way round would list it twice.
    out.sort_by(|a, b| {
        let key = |s: &Segment| {
            let (p, q) = if (s.a.x, s.a.y) <= (s.b.x, s.b.y) {
                (s.a, s.b)
            } else {
                (s.b, s.a)
            };
            [p.x, p.y, q.x, q.y]
        };
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out.dedup_by(|a, b| (a.a == b.a && a.b == b.b) || (a.a == b.b && a.b == b.a));
    out
}

/// The parts of edge `e` not covered by any collinear opening.
fn cut_openings(e: Segment, cuts: &[Segment]) -> Vec<Segment> {
    let d = e.b - e.a;
    let len2 = d.norm2();
    if len2 < 1e-18 {
        return Vec::new();
    }
    let line_dist = |p: Vec2| (d.cross(p - e.a)).abs() / len2.sqrt();
    let mut removed: Vec<(f64, f64)> = cuts
        .iter()
        .filter(|c| line_dist(c.a) < COLLINEAR_TOLERANCE && line_dist(c.b) < COLLINEAR_TOLERANCE)
        .map(|c| {
            let ta = (c.a - e.a).dot(d) / len2;
            let tb = (c.b - e.a).dot(d) / len2;
            (ta.min(tb).max(0.0), ta.max(tb).min(1.0))
        })
        .filter(|(a, b)| b > a)
        .collect();
    removed.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut pieces = Vec::new();
    let mut t = 0.0;
    for (a, b) in removed {
        if a > t {
            pieces.push(Segment::new(e.point_at(t), e.point_at(a)));
        }
        t = t.max(b);
    }
    if t < 1.0 {
        pieces.push(Segment::new(e.point_at(t), e.b));
    }
    pieces.retain(|s| s.length() > 1e-6);
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opening_is_cut_out_of_its_wall() {
        let e = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0));
        let door = Segment::new(Vec2::new(4.0, 0.0), Vec2::new(5.0, 0.0));
        let pieces = cut_openings(e, &[door]);
        assert_eq!(pieces.len(), 2);
        assert!((pieces[0].length() - 4.0).abs() < 1e-12);
        assert!((pieces[1].length() - 5.0).abs() < 1e-12);
    }

    #[test]
    fn close_lists_give_the_wide_lists_sight_lines() {
        use rand::{Rng, SeedableRng};
        let ship = crate::ship::builtin::get("costa-allegra").unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut blocked, mut clear) = (0, 0);
        for d in 0..ship.decks.len() {
            let map = DeckMap::new(&ship, d);
            let b = map.bounds;
            let mut point = || {
                Vec2::new(
                    rng.random_range(b.min.x..=b.max.x),
                    rng.random_range(b.min.y..=b.max.y),
                )
            };
            for k in 0..4000 {
                let p = point();
                // Short lines as people steer, and long ones across the deck.
                let q = if k % 2 == 0 {
                    p + (point() - p) * 0.05
                } else {
                    point()
                };
                for c in [0.0, 0.1, 0.27, SIGHT_CLEARANCE] {
                    let close = map.sight_through_close_lists(p, q, c);
                    assert_eq!(
                        close,
                        map.sight_through_wide_lists(p, q, c),
                        "{p:?} {q:?} {c}"
                    );
                    if close { clear += 1 } else { blocked += 1 }
                }
            }
        }
        // Both answers occur often enough to mean something.
        assert!(
            blocked > 1000 && clear > 1000,
            "{blocked} blocked, {clear} clear"
        );
    }
}
