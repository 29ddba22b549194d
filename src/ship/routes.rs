//! The route graph of a whole ship: quadtree leaves of every deck as nodes, exits as
//! sinks, stairs as directed edges between decks; a multi-source Dijkstra from the exits
//! gives every node its cost to safety, and agents steer to the furthest waypoint down
//! that cost they can see.

use std::cmp::Ordering;
use std::collections::{BTreeMap, BinaryHeap};

use crate::geometry::{Segment, Vec2};
use crate::ship::deck_map::{DeckMap, Opening};
use crate::ship::layout::Ship;
use crate::ship::quadtree::QuadTree;
use crate::ship::targets::{Destination, STAND_CLEARANCE_M, Targets};
use rayon::prelude::*;

use crate::ship::keyed::KeyedLists;

/// Reference speeds that turn stair length into equivalent flat distance (IMO
/// MSC.1/Circ.1533 Annex 2: 1.2 m/s flat, 1.0 m/s stairs down, 0.8 m/s stairs up).
const FLAT_REF: f64 = 1.2;
const STAIR_UP_REF: f64 = 0.8;
const STAIR_DOWN_REF: f64 = 1.0;
/// How many nodes down the route an agent looks for a visible waypoint.
const LOOKAHEAD: usize = 10;

/// Quadtree resolution (the seed's "minimal and maximal step").
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridParams {
    /// Smallest quadtree cell side [m]; must resolve the narrowest door.
    pub min_cell: f64,
    /// Largest quadtree cell side [m].
    pub max_cell: f64,
}

impl Default for GridParams {
    fn default() -> Self {
        GridParams {
            min_cell: 0.25,
            max_cell: 2.0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Node {
    Cell {
        deck: u32,
        leaf: u32,
    },
    Exit {
        deck: u32,
        exit: u32,
    },
    /// Stepping onto stair `stair` at its `from` (upper = false) or `to` (upper = true) end.
    StairEntry {
        stair: u32,
        upper: bool,
    },
    /// Stepping off stair `stair` at one of its ends.
    StairLanding {
        stair: u32,
        upper: bool,
    },
}

/// Where an agent is heading now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steer {
    /// The point to walk towards [m].
    pub target: Vec2,
    /// The opening this route leaves the deck by.
    pub goal: Option<Opening>,
    /// Remaining route cost from the agent's cell [equivalent flat m].
    pub cost: f64,
}

/// Cost to safety and next node, for one set of usable exits.
#[derive(Clone, Debug)]
pub struct RouteField {
    pub cost: Vec<f64>,
    pub next: Vec<u32>,
    /// The exit or stair entry by which the route from each node leaves its deck.
    pub leaves_by: Vec<u32>,
}

pub struct DeckRoutes {
    pub map: DeckMap,
    pub tree: QuadTree,
    /// Index of this deck's first leaf in the node list.
    pub first_node: usize,
}

pub struct Routes {
    pub decks: Vec<DeckRoutes>,
    pub nodes: Vec<Node>,
    /// Reverse edges: for each node v, the (u, cost) with an edge u → v, in the order
    /// the edges were made (Dijkstra relaxes them in that order).
    incoming: KeyedLists<(u32, f64)>,
    stair_nodes: Vec<[u32; 4]>,
    /// Node of each exit, per deck.
    exit_nodes: Vec<Vec<u32>>,
    /// Route groups the ship's exits are restricted to.
    exit_groups: Vec<Vec<Option<Vec<String>>>>,
    /// The muster list's assembly and duty stations, and the leaves each is reached in.
    pub targets: Targets,
    station_seeds: Vec<Vec<u32>>,
    post_seeds: Vec<Vec<u32>>,
    fields: BTreeMap<Destination, RouteField>,
}

const UNREACHED: u32 = u32::MAX;

impl Routes {
    /// Build the graph for a validated ship, and a field for each route group in `groups`
    /// (`None` is the field for agents with no group, who may use unrestricted exits only).
    pub fn build(ship: &Ship, grid: GridParams, groups: &[Option<String>]) -> Self {
        let dests: Vec<Destination> = groups.iter().cloned().map(Destination::from).collect();
        Self::build_to(ship, grid, &dests)
    }

    /// Build the graph for a validated ship, and a field for each destination in `dests`.
    pub fn build_to(ship: &Ship, grid: GridParams, dests: &[Destination]) -> Self {
        // Each deck's map and quadtree depend on that deck alone: built on all cores,
        // collected in deck order.
        let built: Vec<(DeckMap, QuadTree)> = (0..ship.decks.len())
            .into_par_iter()
            .map(|d| {
                let map = DeckMap::new(ship, d);
                let tree = QuadTree::build(&ship.decks[d], &map, grid.min_cell, grid.max_cell);
                (map, tree)
            })
            .collect();
        let mut decks = Vec::new();
        let mut nodes = Vec::new();
        for (d, (map, tree)) in built.into_iter().enumerate() {
            let first_node = nodes.len();
            nodes.extend((0..tree.cells.len() as u32).map(|leaf| Node::Cell {
                deck: d as u32,
                leaf,
            }));
            decks.push(DeckRoutes {
                map,
                tree,
                first_node,
            });
        }
        let leaf_edges = decks
            .iter()
            .flat_map(|dr| &dr.tree.neighbours)
            .map(Vec::len)
            .sum();
        let mut edges: Vec<(u32, u32, f64)> = Vec::with_capacity(leaf_edges);
        for dr in &decks {
            for (i, ns) in dr.tree.neighbours.iter().enumerate() {
                for &(j, w) in ns {
                    edges.push((
                        (dr.first_node + i) as u32,
                        (dr.first_node + j as usize) as u32,
                        w,
                    ));
                }
            }
        }
        let mut exit_nodes = Vec::new();
        let mut exit_groups = Vec::new();
        for (d, deck) in ship.decks.iter().enumerate() {
            let mut ids = Vec::new();
            for (e, exit) in deck.exits.iter().enumerate() {
                let n = nodes.len() as u32;
                nodes.push(Node::Exit {
                    deck: d as u32,
                    exit: e as u32,
                });
                for (cell, w) in cells_touching(&decks[d], &exit.segment) {
                    edges.push((cell, n, w));
                }
                ids.push(n);
            }
            exit_nodes.push(ids);
            exit_groups.push(deck.exits.iter().map(|e| e.groups.clone()).collect());
        }
        let mut stair_nodes = Vec::new();
        for (s, stair) in ship.stairs.iter().enumerate() {
            let base = nodes.len() as u32;
            for (upper, entry) in [(false, true), (true, true), (false, false), (true, false)] {
                nodes.push(if entry {
                    Node::StairEntry {
                        stair: s as u32,
                        upper,
                    }
                } else {
                    Node::StairLanding {
                        stair: s as u32,
                        upper,
                    }
                });
            }
            let [entry_lo, entry_hi, land_lo, land_hi] = [base, base + 1, base + 2, base + 3];
            let length = stair.length();
            edges.push((entry_lo, land_hi, length * FLAT_REF / STAIR_UP_REF));
            edges.push((entry_hi, land_lo, length * FLAT_REF / STAIR_DOWN_REF));
            for (end, entry, landing) in [
                (&stair.from, entry_lo, land_lo),
                (&stair.to, entry_hi, land_hi),
            ] {
                if let Some(d) = ship.deck_index(&end.deck) {
                    for (cell, w) in cells_touching(&decks[d], &end.segment) {
                        edges.push((cell, entry, w));
                        edges.push((landing, cell, w));
                    }
                }
            }
            stair_nodes.push([entry_lo, entry_hi, land_lo, land_hi]);
        }
        let incoming =
            KeyedLists::from_pairs(nodes.len(), edges.iter().map(|&(u, v, w)| (v, (u, w))));
        let targets = Targets::of(ship);
        let station_seeds = targets
            .stations
            .iter()
            .map(|s| area_seeds(&decks[s.deck], s))
            .collect();
        let mut targets = targets;
        let post_seeds = targets
            .posts
            .iter_mut()
            .map(|c| {
                let dr = &decks[c.deck];
                let leaf = standing_leaf(dr, c.at);
                if let Some(l) = leaf {
                    c.stand = dr.tree.cells[l as usize].centre;
                }
                leaf.map(|l| (dr.first_node + l as usize) as u32)
                    .into_iter()
                    .collect()
            })
            .collect();
        let mut routes = Routes {
            decks,
            nodes,
            incoming,
            stair_nodes,
            exit_nodes,
            exit_groups,
            targets,
            station_seeds,
            post_seeds,
            fields: BTreeMap::new(),
        };
        for d in dests {
            if !routes.fields.contains_key(d) {
                let f = routes.dijkstra_with(d, None);
                routes.fields.insert(d.clone(), f);
            }
        }
        routes
    }

    /// The field for a route group built by `build`.
    pub fn field(&self, group: &Option<String>) -> Option<&RouteField> {
        self.fields.get(&Destination::Exits(group.clone()))
    }

    /// The field for a destination built by `build_to`.
    pub fn field_to(&self, dest: &Destination) -> Option<&RouteField> {
        self.fields.get(dest)
    }

    /// The field for `dest` with the nodes marked in `blocked` (by node index) closed:
    /// no route passes through them (a deck area under water too deep to walk in).
    pub fn field_avoiding(&self, dest: &Destination, blocked: &[bool]) -> RouteField {
        debug_assert_eq!(blocked.len(), self.nodes.len());
        self.dijkstra_with(dest, Some(blocked))
    }

    /// The nodes a destination's routes end in: its open exits, or the leaves of its
    /// stations.
    fn sinks(&self, dest: &Destination) -> Vec<u32> {
        match dest {
            Destination::Exits(group) => {
                let mut out = Vec::new();
                for (d, ids) in self.exit_nodes.iter().enumerate() {
                    for (e, &node) in ids.iter().enumerate() {
                        let open = match &self.exit_groups[d][e] {
                            None => true,
                            Some(gs) => group.as_ref().is_some_and(|g| gs.contains(g)),
                        };
                        if open {
                            out.push(node);
                        }
                    }
                }
                out
            }
            Destination::Station(k) => self.station_seeds.get(*k).cloned().unwrap_or_default(),
            Destination::AnyStation => self.station_seeds.concat(),
            Destination::CrewPost(k) => self.post_seeds.get(*k).cloned().unwrap_or_default(),
        }
    }

    /// Index in the node list of leaf `leaf` of deck `deck`.
    pub fn cell_node(&self, deck: usize, leaf: usize) -> usize {
        self.decks[deck].first_node + leaf
    }

    fn dijkstra_with(&self, dest: &Destination, blocked: Option<&[bool]>) -> RouteField {
        let n = self.nodes.len();
        let mut cost = vec![f64::INFINITY; n];
        let mut next = vec![UNREACHED; n];
        let mut leaves_by = vec![UNREACHED; n];
        let mut heap = BinaryHeap::new();
        for node in self.sinks(dest) {
            // A station's leaf under deep water is no place to assemble.
            if blocked.is_some_and(|b| b[node as usize]) || cost[node as usize] == 0.0 {
                continue;
            }
            cost[node as usize] = 0.0;
            next[node as usize] = node;
            leaves_by[node as usize] = node;
            heap.push(Item(0.0, node));
        }
        while let Some(Item(c, v)) = heap.pop() {
            if c > cost[v as usize] {
                continue;
            }
            for &(u, w) in self.incoming.get(v as usize) {
                if blocked.is_some_and(|b| b[u as usize]) {
                    continue;
                }
                let nc = c + w;
                if nc < cost[u as usize] {
                    cost[u as usize] = nc;
                    next[u as usize] = v;
                    leaves_by[u as usize] = match self.nodes[u as usize] {
                        Node::StairEntry { .. } => u,
                        _ => leaves_by[v as usize],
                    };
                    heap.push(Item(nc, u));
                }
            }
        }
        RouteField {
            cost,
            next,
            leaves_by,
        }
    }

    /// Node of a stair's entry (`upper` = at its `to` end) or landing.
    pub fn stair_node(&self, stair: usize, entry: bool, upper: bool) -> u32 {
        self.stair_nodes[stair][usize::from(!entry) * 2 + usize::from(upper)]
    }

    /// Cost to safety from a point of a deck [equivalent flat m], or None if no route.
    pub fn cost_at(&self, field: &RouteField, deck: usize, p: Vec2) -> Option<f64> {
        let dr = &self.decks[deck];
        let leaf = dr.tree.locate_near(p, 2)?;
        let c = field.cost[dr.first_node + leaf as usize];
        c.is_finite().then_some(c)
    }

    /// Where a point keeping `clearance` off walls at `p` on `deck` should walk now: the
    /// furthest node down its route that it can see with that clearance.
    pub fn steer(
        &self,
        field: &RouteField,
        ship: &Ship,
        deck: usize,
        p: Vec2,
        clearance: f64,
    ) -> Option<Steer> {
        self.steer_with(field, ship, deck, p, &[clearance])
    }

    /// Where a person of `radius` should walk now: the furthest node they can reach with
    /// their whole body clear of walls and door posts; failing that, with half of it
    /// (bodies are soft, HFV), which lets them aim through doors a little wider than they
    /// are. Aiming past a door post with half the body over it makes the post's repulsion
    /// push the walker back, and slow walkers then dither in the doorway.
    pub fn steer_body(
        &self,
        field: &RouteField,
        ship: &Ship,
        deck: usize,
        p: Vec2,
        radius: f64,
    ) -> Option<Steer> {
        self.steer_with(field, ship, deck, p, &[radius + BODY_MARGIN, 0.5 * radius])
    }

    /// `steer` trying each clearance in turn, the most comfortable first.
    fn steer_with(
        &self,
        field: &RouteField,
        ship: &Ship,
        deck: usize,
        p: Vec2,
        clearances: &[f64],
    ) -> Option<Steer> {
        let clearance = *clearances.last().expect("a clearance");
        let dr = &self.decks[deck];
        let leaf = dr.tree.locate_near(p, 2)?;
        let start = (dr.first_node + leaf as usize) as u32;
        let cost = field.cost[start as usize];
        if !cost.is_finite() {
            return None;
        }
        let goal = match self.nodes[field.leaves_by[start as usize] as usize] {
            Node::Exit { exit, .. } => Some(Opening::Exit(exit as usize)),
            Node::StairEntry {
                stair,
                upper: false,
            } => Some(Opening::StairFrom(stair as usize)),
            Node::StairEntry { stair, upper: true } => Some(Opening::StairTo(stair as usize)),
            _ => None,
        };
        // The route's next nodes (on the stack: this runs for every walker every re-plan).
        let mut chain = [Vec2::ZERO; LOOKAHEAD];
        let mut len = 0;
        let mut node = start;
        for _ in 0..LOOKAHEAD {
            match self.nodes[node as usize] {
                Node::Cell { leaf, .. } => {
                    chain[len] = dr.tree.cells[leaf as usize].centre;
                    len += 1;
                }
                Node::Exit { exit, .. } => {
                    let seg = ship.decks[deck].exits[exit as usize].segment;
                    chain[len] = aim_point(&seg, p, clearance);
                    len += 1;
                    break;
                }
                Node::StairEntry { stair, upper } => {
                    let seg = ship.stairs[stair as usize].end(upper).segment;
                    chain[len] = aim_point(&seg, p, clearance);
                    len += 1;
                    break;
                }
                Node::StairLanding { .. } => break,
            }
            let nx = field.next[node as usize];
            if nx == UNREACHED || nx == node {
                break;
            }
            node = nx;
        }
        let chain = &chain[..len];
        // The furthest node the body can walk to in a straight line; else the next node if
        // it is in sight at all; else the centre of its own cell.
        let target = *clearances
            .iter()
            .find_map(|&c| {
                chain
                    .iter()
                    .skip(1)
                    .rev()
                    .find(|q| dr.map.line_of_sight(p, **q, c))
            })
            .or_else(|| chain.get(1).filter(|q| dr.map.line_of_sight(p, **q, 0.0)))
            .or(chain.first())?;
        Some(Steer { target, goal, cost })
    }
}

impl Routes {
    /// The polyline a point (a body of `clearance`) follows from `from` on `deck` to the
    /// opening its route leaves the deck by, steering as agents do; `None` if no route.
    pub fn path(
        &self,
        field: &RouteField,
        ship: &Ship,
        deck: usize,
        from: Vec2,
        clearance: f64,
    ) -> Option<Vec<Vec2>> {
        let mut points = vec![from];
        let mut p = from;
        for _ in 0..10_000 {
            let s = self.steer(field, ship, deck, p, clearance)?;
            let goal_seg = s.goal.map(|g| opening_segment(ship, deck, g));
            if (s.target - p).norm() < 1e-9 {
                return None; // stuck: no progress possible
            }
            points.push(s.target);
            if goal_seg.is_some_and(|seg| seg.distance_to(s.target) < 1e-9) {
                return Some(points);
            }
            p = s.target;
        }
        None
    }
}

/// Search radius for where one can stand at a duty station [m].
const STAND_SEARCH_M: f64 = 5.0;

/// The leaf one stands in at a duty station at `at`: the nearest whose centre keeps
/// `STAND_CLEARANCE_M` from every wall within the search radius, else the nearest leaf.
fn standing_leaf(dr: &DeckRoutes, at: Vec2) -> Option<u32> {
    let r = Vec2::new(STAND_SEARCH_M, STAND_SEARCH_M);
    let clear = |p: Vec2| {
        dr.map
            .walls_near(p)
            .iter()
            .all(|&w| dr.map.walls[w as usize].seg.distance_to(p) >= STAND_CLEARANCE_M)
    };
    let mut near: Vec<(f64, u32)> = dr
        .tree
        .leaves_in_box(at - r, at + r)
        .into_iter()
        .map(|l| ((dr.tree.cells[l as usize].centre - at).norm(), l))
        .filter(|&(d, _)| d <= STAND_SEARCH_M)
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    near.iter()
        .find(|&&(_, l)| clear(dr.tree.cells[l as usize].centre))
        .or(near.first())
        .map(|&(_, l)| l)
        .or_else(|| dr.tree.locate_near(at, 4))
}

/// The leaves of a station's area: those whose centre is inside it, or else the leaf
/// nearest its vertex mean (a station smaller than the leaves around it).
fn area_seeds(dr: &DeckRoutes, s: &crate::ship::targets::StationArea) -> Vec<u32> {
    let inside: Vec<u32> = dr
        .tree
        .leaves_in_box(s.bounds.min, s.bounds.max)
        .into_iter()
        .filter(|&l| crate::geometry::ring_contains(&s.polygon, dr.tree.cells[l as usize].centre))
        .map(|l| (dr.first_node + l as usize) as u32)
        .collect();
    if !inside.is_empty() {
        return inside;
    }
    dr.tree
        .locate_near(crate::geometry::vertex_mean(&s.polygon), 4)
        .map(|l| (dr.first_node + l as usize) as u32)
        .into_iter()
        .collect()
}

/// What a body keeps off walls beyond its radius when it can [m].
const BODY_MARGIN: f64 = 0.02;

/// The segment of an opening of a deck.
fn opening_segment(ship: &Ship, deck: usize, op: Opening) -> Segment {
    match op {
        Opening::Exit(e) => ship.decks[deck].exits[e].segment,
        Opening::StairFrom(s) => ship.stairs[s].from.segment,
        Opening::StairTo(s) => ship.stairs[s].to.segment,
    }
}

/// Length of a polyline [m].
pub fn polyline_length(points: &[Vec2]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The point of an opening an agent at `p` aims for: the closest point, kept `clearance`
/// away from the door posts.
pub fn aim_point(seg: &Segment, p: Vec2, clearance: f64) -> Vec2 {
    let len = seg.length();
    let margin = if len > 2.0 * clearance {
        clearance / len
    } else {
        0.5
    };
    seg.point_at(seg.closest_t(p).clamp(margin, 1.0 - margin))
}

/// Leaves of a deck that touch `seg` and see it, with the distance from their centre.
/// Candidates come from the quadtree's raster around the segment (not every leaf of the
/// deck), in leaf order as before.
fn cells_touching(dr: &DeckRoutes, seg: &Segment) -> Vec<(u32, f64)> {
    let reach = dr.tree.largest_cell() * 0.75 + 0.3;
    let lo = Vec2::new(seg.a.x.min(seg.b.x) - reach, seg.a.y.min(seg.b.y) - reach);
    let hi = Vec2::new(seg.a.x.max(seg.b.x) + reach, seg.a.y.max(seg.b.y) + reach);
    dr.tree
        .leaves_in_box(lo, hi)
        .into_iter()
        .filter_map(|i| {
            let c = &dr.tree.cells[i as usize];
            let q = aim_point(seg, c.centre, 0.05);
            let d = (q - c.centre).norm();
            (seg.distance_to(c.centre) <= c.size * 0.75 + 0.3
                && dr.map.line_of_sight(c.centre, q, 0.0))
            .then_some(((dr.first_node + i as usize) as u32, d))
        })
        .collect()
}

#[derive(PartialEq)]
struct Item(f64, u32);
impl Eq for Item {}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
