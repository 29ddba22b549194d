//! What compiling a ship will cost, counted before anything is allocated: vertices,
//! obstacles, openings, the wall grid (`DeckMap`, 1 m cells over each deck's box), the
//! quadtree's raster (cells of `min_cell` over the box) and an upper bound on the
//! quadtree's nodes. `ShipBudget::check` refuses a ship over any limit with the field
//! and the limit, so validation and route building never allocate more than the budget
//! allows, whatever the file says (a 20 km × 20 km deck is 4·10⁸ wall cells: refused
//! before one is made).

use serde::{Deserialize, Serialize};

use crate::error::FieldError;
use crate::geometry::{Aabb, ring_edges};
use crate::ship::layout::{Deck, Ship};
use crate::ship::routes::GridParams;

/// Limits on one ship. Defaults fit the built-in Costa Allegra (8 decks, 11,492
/// vertices, 598 obstacles, 30,738 m² of deck boxes, 0.3 M quadtree nodes) many times
/// over at the default grid, and keep the compiled ship within a few hundred MB.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShipBudget {
    /// Decks.
    pub decks: usize,
    /// Vertices of one polygon (walkable outline, hole, obstacle, point of interest,
    /// handrail).
    pub ring_vertices: usize,
    /// Vertices of all polygons and handrails together.
    pub vertices: usize,
    /// Obstacles on all decks.
    pub obstacles: usize,
    /// Points of interest on all decks.
    pub pois: usize,
    /// Exits plus stair ends (every one is joined to the route graph).
    pub openings: usize,
    /// Sum over decks of the box around the walkable area, 1 m margin [m²]: the wall
    /// grid's cells (1 m each).
    pub deck_area_m2: f64,
    /// Quadtree raster cells (`min_cell` side) over all decks.
    pub raster_cells: u64,
    /// Upper bound on the quadtree nodes visited over all decks (see `ShipCost`).
    pub route_nodes: u64,
}

impl Default for ShipBudget {
    fn default() -> Self {
        ShipBudget {
            decks: 64,
            ring_vertices: 10_000,
            vertices: 200_000,
            obstacles: 10_000,
            pois: 20_000,
            openings: 2_000,
            deck_area_m2: 1_000_000.0,
            raster_cells: 20_000_000,
            route_nodes: 6_000_000,
        }
    }
}

/// What a ship will cost to check and compile at a grid resolution.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ShipCost {
    pub decks: usize,
    /// The largest polygon: its vertex count and JSON path.
    pub ring_vertices: usize,
    pub ring_path: String,
    pub vertices: usize,
    pub obstacles: usize,
    pub pois: usize,
    pub openings: usize,
    pub deck_area_m2: f64,
    pub raster_cells: u64,
    /// Upper bound on quadtree nodes visited: 1 + 4 × internal nodes, where a node of
    /// side s is split when s > max_cell (all (root/s)² of them) or when an edge meets
    /// it (at most 4L/s + 8E per level for edges of total length L, count E).
    pub route_nodes: u64,
    /// Walkable area inside the outer rings minus holes [m²] (for densities).
    pub walkable_m2: f64,
}

fn deck_box(d: &Deck) -> Aabb {
    let mut b = Aabb::empty();
    for a in &d.walkable {
        for &p in a.outer.iter().filter(|p| p.is_finite()) {
            b.include(p);
        }
    }
    b
}

/// Upper bound on the quadtree nodes `QuadTree::build` visits on one deck.
fn quadtree_nodes(d: &Deck, b: &Aabb, grid: GridParams) -> u64 {
    let (m, big) = (grid.min_cell, grid.max_cell);
    if !(m.is_finite() && m > 0.0 && big.is_finite() && big > 0.0) || b.width() < 0.0 {
        return 0;
    }
    let side = b.width().max(b.height()).max(m);
    let levels = ((side / m).log2().ceil().max(0.0) as u32).min(24);
    let root = m * f64::from(1u32 << levels);
    let (mut length, mut count) = (0.0, 0.0);
    for e in d.rings().flat_map(|r| ring_edges(r)) {
        if e.a.is_finite() && e.b.is_finite() {
            length += e.length();
            count += 1.0;
        }
    }
    let mut internal = 0.0;
    for k in 0..levels {
        let s = root / f64::from(1u32 << k);
        let all = 4f64.powi(k as i32);
        internal += if s > big * 1.000_001 {
            all
        } else {
            all.min(4.0 * length / s + 8.0 * count)
        };
    }
    let nodes = 1.0 + 4.0 * internal;
    if nodes > u64::MAX as f64 {
        u64::MAX
    } else {
        nodes as u64
    }
}

/// Count what `ship` costs at `grid`, in one pass over its vertices (no allocation that
/// grows with the deck's size or the grid's resolution).
pub fn cost(ship: &Ship, grid: GridParams) -> ShipCost {
    let mut c = ShipCost {
        decks: ship.decks.len(),
        ..ShipCost::default()
    };
    let ring = |n: usize, path: &dyn Fn() -> String, c: &mut ShipCost| {
        c.vertices = c.vertices.saturating_add(n);
        if n > c.ring_vertices {
            c.ring_vertices = n;
            c.ring_path = path();
        }
    };
    for (i, d) in ship.decks.iter().enumerate() {
        for (a, area) in d.walkable.iter().enumerate() {
            ring(
                area.outer.len(),
                &|| format!("decks[{i}].walkable[{a}].outer"),
                &mut c,
            );
            for (h, hole) in area.holes.iter().enumerate() {
                ring(
                    hole.len(),
                    &|| format!("decks[{i}].walkable[{a}].holes[{h}]"),
                    &mut c,
                );
            }
        }
        for (o, ob) in d.obstacles.iter().enumerate() {
            ring(ob.len(), &|| format!("decks[{i}].obstacles[{o}]"), &mut c);
        }
        for (p, poi) in d.pois.iter().enumerate() {
            ring(
                poi.polygon.len(),
                &|| format!("decks[{i}].pois[{p}].polygon"),
                &mut c,
            );
        }
        for (h, rail) in d.handrails.iter().enumerate() {
            ring(rail.len(), &|| format!("decks[{i}].handrails[{h}]"), &mut c);
        }
        c.obstacles += d.obstacles.len();
        c.pois += d.pois.len();
        c.openings += d.exits.len();
        let b = deck_box(d);
        if b.width() >= 0.0 {
            c.deck_area_m2 += (b.width() + 2.0) * (b.height() + 2.0);
            let m = grid.min_cell;
            if m.is_finite() && m > 0.0 {
                let cells = (b.width() / m).ceil().max(1.0) * (b.height() / m).ceil().max(1.0);
                c.raster_cells = c
                    .raster_cells
                    .saturating_add(cells.min(u64::MAX as f64) as u64);
            }
            c.route_nodes = c.route_nodes.saturating_add(quadtree_nodes(d, &b, grid));
        }
        c.walkable_m2 += d
            .walkable
            .iter()
            .map(|a| {
                crate::geometry::ring_area(&a.outer).abs()
                    - a.holes
                        .iter()
                        .map(|h| crate::geometry::ring_area(h).abs())
                        .sum::<f64>()
            })
            .sum::<f64>();
    }
    c.openings += 2 * ship.stairs.len();
    c
}

impl ShipBudget {
    /// Refuse a ship over the budget: the error names the field (`decks`,
    /// `decks[0].walkable[0].outer`, `sim.grid.min_cell` …) and the limit.
    pub fn check(&self, ship: &Ship, grid: GridParams) -> Result<ShipCost, FieldError> {
        let c = cost(ship, grid);
        let over = |path: &str, what: &str, got: String, limit: String| {
            Err(FieldError::new(
                path,
                format!("{what}: {got} is over the budget of {limit}"),
            ))
        };
        if c.decks > self.decks {
            return over(
                "decks",
                "decks",
                c.decks.to_string(),
                self.decks.to_string(),
            );
        }
        if c.ring_vertices > self.ring_vertices {
            return over(
                &c.ring_path,
                "vertices of one polygon",
                c.ring_vertices.to_string(),
                self.ring_vertices.to_string(),
            );
        }
        if c.vertices > self.vertices {
            return over(
                "decks",
                "vertices of all polygons",
                c.vertices.to_string(),
                self.vertices.to_string(),
            );
        }
        if c.obstacles > self.obstacles {
            return over(
                "decks",
                "obstacles",
                c.obstacles.to_string(),
                self.obstacles.to_string(),
            );
        }
        if c.pois > self.pois {
            return over(
                "decks",
                "points of interest",
                c.pois.to_string(),
                self.pois.to_string(),
            );
        }
        if c.openings > self.openings {
            return over(
                "decks",
                "exits and stair ends",
                c.openings.to_string(),
                self.openings.to_string(),
            );
        }
        if !fits(c.deck_area_m2, self.deck_area_m2) {
            return over(
                "decks",
                "deck area (boxes around the walkable areas, 1 m margin)",
                format!("{:.0} m²", c.deck_area_m2),
                format!("{:.0} m²", self.deck_area_m2),
            );
        }
        if c.raster_cells > self.raster_cells {
            return over(
                "sim.grid.min_cell",
                &format!(
                    "route raster cells at min_cell {} m over {:.0} m² of decks",
                    grid.min_cell, c.deck_area_m2
                ),
                c.raster_cells.to_string(),
                self.raster_cells.to_string(),
            );
        }
        if c.route_nodes > self.route_nodes {
            return over(
                "sim.grid",
                &format!(
                    "quadtree nodes (bound) at min_cell {} m, max_cell {} m",
                    grid.min_cell, grid.max_cell
                ),
                c.route_nodes.to_string(),
                self.route_nodes.to_string(),
            );
        }
        Ok(c)
    }
}

/// `v ≤ limit`, and false for a NaN (a count that is not a number is over any budget).
pub(crate) fn fits(v: f64, limit: f64) -> bool {
    matches!(
        v.partial_cmp(&limit),
        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
    )
}
