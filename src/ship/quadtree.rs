//! Quadtree split of a deck's free space (the seed paper, §3.1: "recursively splitting
//! the space by quadrants with minimal and maximal step"). Leaves become route-graph
//! nodes; a raster at the minimum cell size locates points in leaves in O(1).

use crate::geometry::{Segment, Vec2};
use crate::ship::deck_map::{CLEARANCE_MARGIN, DeckMap};
use crate::ship::layout::Deck;
use crate::ship::spatial::DeckIndex;

/// One free leaf of the quadtree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Lower-left corner [m].
    pub min: Vec2,
    /// Side length [m].
    pub size: f64,
    /// Where routes pass through this cell: its centre [m].
    pub centre: Vec2,
}

#[derive(Clone, Debug)]
pub struct QuadTree {
    pub cells: Vec<Cell>,
    /// Neighbouring leaves (sharing an edge or a corner, with a clear straight line between
    /// their centres), with the cost of the step: the distance between the centres [m],
    /// raised near walls.
    pub neighbours: Vec<Vec<(u32, f64)>>,
    origin: Vec2,
    res: f64,
    nx: usize,
    ny: usize,
    raster: Vec<u32>,
}

const NONE: u32 = u32::MAX;
/// Distance from walls below which a route step is penalised [m]: a body radius plus a
/// margin.
const COMFORT: f64 = 0.6;
/// Extra relative cost of a step touching a wall.
const WALL_PENALTY: f64 = 3.0;

/// Distance from `p` to the nearest wall, capped at the wall reach [m]: `walls_near`
/// lists every wall within that reach.
fn clearance(map: &DeckMap, p: Vec2) -> f64 {
    map.walls_near(p)
        .iter()
        .map(|&w| map.walls[w as usize].seg.distance_to(p))
        .fold(crate::ship::deck_map::WALL_REACH, f64::min)
}

impl QuadTree {
    /// Split the free space of `deck`. `min_cell` and `max_cell` are side lengths [m].
    pub fn build(deck: &Deck, map: &DeckMap, min_cell: f64, max_cell: f64) -> Self {
        let bounds = deck.walkable_bounds();
        let side = bounds.width().max(bounds.height()).max(min_cell);
        let levels = (side / min_cell).log2().ceil().max(0.0) as u32;
        let root = min_cell * f64::from(1u32 << levels.min(24));
        let edges = deck.ring_edges();
        let all: Vec<u32> = (0..edges.len() as u32).collect();
        let mut leaves = FreeLeaves {
            index: DeckIndex::new(deck),
            pending: Vec::new(),
            free: Vec::new(),
        };
        split(
            &edges,
            &all,
            bounds.min,
            root,
            min_cell,
            max_cell,
            &mut |c| leaves.push(c),
        );
        let cells = leaves.finish();

        let nx = ((bounds.width() / min_cell).ceil() as usize).max(1);
        let ny = ((bounds.height() / min_cell).ceil() as usize).max(1);
        let mut raster = vec![NONE; nx * ny];
        for (i, c) in cells.iter().enumerate() {
            let i0 = ((c.min.x - bounds.min.x) / min_cell).round() as usize;
            let j0 = ((c.min.y - bounds.min.y) / min_cell).round() as usize;
            let n = (c.size / min_cell).round() as usize;
            for j in j0..(j0 + n).min(ny) {
                for ii in i0..(i0 + n).min(nx) {
                    raster[j * nx + ii] = i as u32;
                }
            }
        }
        let mut tree = QuadTree {
            cells,
            neighbours: Vec::new(),
            origin: bounds.min,
            res: min_cell,
            nx,
            ny,
            raster,
        };
        let clearances: Vec<f64> = tree
            .cells
            .iter()
            .map(|c| clearance(map, c.centre))
            .collect();
        tree.neighbours = (0..tree.cells.len())
            .map(|i| tree.find_neighbours(i, map, &clearances))
            .collect();
        tree
    }

    fn at_raster(&self, i: isize, j: isize) -> u32 {
        if i < 0 || j < 0 || i as usize >= self.nx || j as usize >= self.ny {
            NONE
        } else {
            self.raster[j as usize * self.nx + i as usize]
        }
    }

    /// Leaves next to leaf `i` in clear sight of it, with the step's cost; `clearances`
    /// holds each leaf centre's `clearance`.
    fn find_neighbours(&self, i: usize, map: &DeckMap, clearances: &[f64]) -> Vec<(u32, f64)> {
        let c = self.cells[i];
        let i0 = ((c.min.x - self.origin.x) / self.res).round() as isize;
        let j0 = ((c.min.y - self.origin.y) / self.res).round() as isize;
        let n = (c.size / self.res).round() as isize;
        let mut found: Vec<u32> = Vec::new();
        let mut look = |ii: isize, jj: isize| {
            let l = self.at_raster(ii, jj);
            if l != NONE && l as usize != i && !found.contains(&l) {
                found.push(l);
            }
        };
        for k in -1..=n {
            look(i0 + k, j0 - 1);
            look(i0 + k, j0 + n);
            look(i0 - 1, j0 + k);
            look(i0 + n, j0 + k);
        }
        let own = clearances[i];
        found
            .into_iter()
            .filter_map(|l| {
                let o = self.cells[l as usize].centre;
                let tight = own.min(clearances[l as usize]);
                // Routes keep off walls: a step between cells closer than COMFORT to a
                // wall costs up to 1 + WALL_PENALTY times its length, so paths run
                // through the middle of doors instead of brushing their posts.
                let factor = 1.0 + WALL_PENALTY * (1.0 - tight / COMFORT).max(0.0);
                let dist = (o - c.centre).norm();
                // No wall comes within either centre's clearance, so a step shorter than
                // the larger one crosses none: no sight test (a tenth of the tree's build).
                let clear = dist < own.max(clearances[l as usize]) - CLEARANCE_MARGIN;
                (clear || map.line_of_sight(c.centre, o, 0.0)).then_some((l, dist * factor))
            })
            .collect()
    }

    /// Side of the largest leaf [m] (0 without leaves).
    pub fn largest_cell(&self) -> f64 {
        self.cells.iter().map(|c| c.size).fold(0.0, f64::max)
    }

    /// Leaves with a raster cell in the box `lo`–`hi` (every leaf whose centre is in it,
    /// and some more), in leaf order.
    pub fn leaves_in_box(&self, lo: Vec2, hi: Vec2) -> Vec<u32> {
        let cell = |v: f64, o: f64, n: usize| {
            (((v - o) / self.res).floor().max(0.0) as usize).min(n.saturating_sub(1))
        };
        if !(lo.is_finite() && hi.is_finite()) || self.nx == 0 || self.ny == 0 {
            return Vec::new();
        }
        let (i0, i1) = (
            cell(lo.x, self.origin.x, self.nx),
            cell(hi.x, self.origin.x, self.nx),
        );
        let (j0, j1) = (
            cell(lo.y, self.origin.y, self.ny),
            cell(hi.y, self.origin.y, self.ny),
        );
        let mut out: Vec<u32> = Vec::new();
        for j in j0..=j1 {
            for i in i0..=i1 {
                let l = self.raster[j * self.nx + i];
                if l != NONE {
                    out.push(l);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The leaf containing `p`, if `p` is in a free leaf.
    pub fn locate(&self, p: Vec2) -> Option<u32> {
        let i = ((p.x - self.origin.x) / self.res).floor() as isize;
        let j = ((p.y - self.origin.y) / self.res).floor() as isize;
        let l = self.at_raster(i, j);
        (l != NONE).then_some(l)
    }

    /// The leaf containing `p`, or else the leaf with the nearest centre within `search`
    /// raster cells (for points pressed against a wall, whose own cell was not free).
    pub fn locate_near(&self, p: Vec2, search: isize) -> Option<u32> {
        if let Some(l) = self.locate(p) {
            return Some(l);
        }
        let i = ((p.x - self.origin.x) / self.res).floor() as isize;
        let j = ((p.y - self.origin.y) / self.res).floor() as isize;
        let mut best: Option<(f64, u32)> = None;
        for dj in -search..=search {
            for di in -search..=search {
                let l = self.at_raster(i + di, j + dj);
                if l != NONE {
                    let d = (self.cells[l as usize].centre - p).norm2();
                    if best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, l));
                    }
                }
            }
        }
        best.map(|b| b.1)
    }
}

/// Whether a segment meets an axis-aligned box.
fn segment_meets_box(s: &Segment, min: Vec2, size: f64) -> bool {
    let max = min + Vec2::new(size, size);
    let inside = |p: Vec2| p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
    if inside(s.a) || inside(s.b) {
        return true;
    }
    if s.a.x.max(s.b.x) < min.x
        || s.a.x.min(s.b.x) > max.x
        || s.a.y.max(s.b.y) < min.y
        || s.a.y.min(s.b.y) > max.y
    {
        return false;
    }
    let c = [min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)];
    (0..4).any(|k| s.intersects(&Segment::new(c[k], c[(k + 1) % 4])))
}

/// The leaves of a split whose centre is free, in the order they come: their centres
/// are asked in batches (`DeckIndex::free_at`: one sweep a line instead of a ray query
/// a point), of `FREE_BATCH` so the blocked ones (most of the square around a long
/// ship) are never all held at once.
struct FreeLeaves {
    index: DeckIndex,
    pending: Vec<Cell>,
    free: Vec<Cell>,
}

/// Leaves asked at once.
const FREE_BATCH: usize = 8192;

impl FreeLeaves {
    fn push(&mut self, c: Cell) {
        self.pending.push(c);
        if self.pending.len() >= FREE_BATCH {
            self.flush();
        }
    }

    fn flush(&mut self) {
        let centres: Vec<Vec2> = self.pending.iter().map(|c| c.centre).collect();
        let free = self.index.free_at(&centres);
        self.free.extend(
            self.pending
                .drain(..)
                .zip(free)
                .filter_map(|(c, f)| f.then_some(c)),
        );
    }

    fn finish(mut self) -> Vec<Cell> {
        self.flush();
        self.free
    }
}

/// Split the box at `min` of side `size` down to its leaves: uniform cells (no edge
/// meets them) up to `max_cell`, mixed ones at `min_cell`. Every leaf goes to `out`,
/// free or not (the caller keeps those whose centre is free).
fn split(
    edges: &[Segment],
    candidates: &[u32],
    min: Vec2,
    size: f64,
    min_cell: f64,
    max_cell: f64,
    out: &mut impl FnMut(Cell),
) {
    let inside: Vec<u32> = candidates
        .iter()
        .copied()
        .filter(|&e| segment_meets_box(&edges[e as usize], min, size))
        .collect();
    let centre = min + Vec2::new(size * 0.5, size * 0.5);
    let leaf_size = size <= min_cell * 1.000_001;
    // A uniform cell is entirely free or entirely blocked; a mixed cell at the finest
    // level is kept when its centre is free, so that narrow doors stay connected.
    if (inside.is_empty() && size <= max_cell * 1.000_001) || leaf_size {
        out(Cell { min, size, centre });
        return;
    }
    let h = size * 0.5;
    for (dx, dy) in [(0.0, 0.0), (h, 0.0), (0.0, h), (h, h)] {
        split(
            edges,
            &inside,
            min + Vec2::new(dx, dy),
            h,
            min_cell,
            max_cell,
            out,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The leaves' centres asked all at once get the answers asked one at a time would
    /// (every deck of the built-in ship, at the default grid and a finer one).
    #[test]
    fn batch_free_space_is_the_point_by_point_answer_on_the_built_in_ship() {
        let ship = crate::ship::builtin::get("costa-allegra").unwrap();
        for deck in &ship.decks {
            let index = DeckIndex::new(deck);
            let edges = deck.ring_edges();
            let all: Vec<u32> = (0..edges.len() as u32).collect();
            let bounds = deck.walkable_bounds();
            for (min_cell, max_cell) in [(0.25, 4.0), (0.125, 2.0)] {
                let mut leaves = Vec::new();
                let root = min_cell * 2f64.powi(12);
                split(
                    &edges,
                    &all,
                    bounds.min,
                    root,
                    min_cell,
                    max_cell,
                    &mut |c| leaves.push(c),
                );
                let centres: Vec<Vec2> = leaves.iter().map(|c| c.centre).collect();
                let batch = index.free_at(&centres);
                let one_by_one: Vec<bool> = centres.iter().map(|&p| index.is_free(p)).collect();
                assert_eq!(batch, one_by_one, "deck {}", deck.id);
                let n_free = batch.iter().filter(|&&f| f).count();
                assert!(
                    n_free > 100 && n_free < centres.len(),
                    "deck {}: {n_free}",
                    deck.id
                );
            }
        }
    }
}
