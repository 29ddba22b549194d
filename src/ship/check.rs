//! Validation of a ship file beyond its geometry, and its summary: obstacles inside the
//! walkable area, every cabin and public space reachable from an exit (on the route
//! graph the crowd uses), stairs joining existing decks in the right order, capacities
//! consistent with floor areas. `shipevac ship validate` prints the result.

use std::collections::{BTreeSet, HashMap};

use serde::Serialize;

use crate::geometry::{Aabb, Vec2, ring_area, ring_contains};
use crate::ship::budget::ShipBudget;
use crate::ship::generator::MUSTER_M2_PER_PERSON;
use crate::ship::layout::{Deck, PoiKind, Ship};
use crate::ship::routes::{GridParams, Node, RouteField, Routes, aim_point};
use crate::ship::spatial::DeckIndex;
use crate::ship::targets::Destination;
use crate::ship::validate::{Problem, Problems, validate};

/// Least floor area per berth of a cabin [m²] (assumed: a berth is about 0.8 m × 1.9 m,
/// plus room to stand beside it).
pub const MIN_M2_PER_BERTH: f64 = 2.0;
/// Least floor area per person of a public space's capacity [m²] (4 persons/m² is
/// crush density, Fruin level of service F).
pub const MIN_M2_PER_PERSON: f64 = 0.25;
/// Largest difference between a stair's rise and the height between its decks [m].
const RISE_TOLERANCE: f64 = 0.5;

/// Summary of one deck.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeckSummary {
    pub id: String,
    pub name: String,
    /// Height above the centre of rotation [m].
    pub z_m: f64,
    /// Walkable area, holes taken out [m²] (areas assumed not to overlap).
    pub walkable_m2: f64,
    /// Walkable area minus obstacles [m²].
    pub free_m2: f64,
    pub cabins: usize,
    pub berths: u64,
    pub public_spaces: usize,
    pub public_capacity: u64,
    pub muster_stations: usize,
    pub muster_capacity: u64,
    pub lifts: usize,
    pub obstacles: usize,
    pub exits: usize,
    /// Stair flights leaving this deck upwards / downwards.
    pub stairs_up: usize,
    pub stairs_down: usize,
    /// Longest walk to safety from a cabin or public space on this deck [m].
    pub longest_route_m: Option<f64>,
}

/// The farthest start from safety.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LongestRoute {
    /// JSON path of the point of interest (`decks[0].pois[17]`).
    pub path: String,
    pub poi: String,
    pub deck: String,
    /// Walking distance along the route, stairs along their incline [m].
    pub length_m: f64,
    /// Route cost: stairs as equivalent flat distance, wall penalties [m].
    pub cost_m: f64,
    /// Stair flights on the way.
    pub stairs: usize,
}

/// What `shipevac ship validate` prints for a valid ship.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShipSummary {
    pub name: String,
    pub decks: Vec<DeckSummary>,
    pub cabins: usize,
    pub berths: u64,
    pub public_spaces: usize,
    pub public_capacity: u64,
    pub muster_stations: usize,
    pub muster_capacity: u64,
    pub lifts: usize,
    pub stairs: usize,
    pub exits: usize,
    pub vertical_zones: usize,
    pub walkable_m2: f64,
    /// Nodes of the route graph (quadtree leaves of all decks, exits, stair ends).
    pub route_nodes: usize,
    pub longest_route: Option<LongestRoute>,
    /// The watertight subdivision, when the file has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub subdivision: Option<SubdivisionSummary>,
}

/// What a ship's subdivision holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SubdivisionSummary {
    pub compartments: usize,
    /// The water they hold when full, Σ μ V [m³].
    pub capacity_m3: f64,
    pub openings: usize,
    pub breaches: Vec<String>,
}

fn subdivision_summary(ship: &Ship) -> Option<SubdivisionSummary> {
    let sub = ship.subdivision.as_ref()?;
    Some(SubdivisionSummary {
        compartments: sub.compartments.len(),
        capacity_m3: round1(
            sub.compartments
                .iter()
                .map(|c| c.permeability * (c.x[1] - c.x[0]) * (c.y[1] - c.y[0]) * (c.z[1] - c.z[0]))
                .sum(),
        ),
        openings: sub.openings.len(),
        breaches: sub.breaches.iter().map(|b| b.id.clone()).collect(),
    })
}

/// Check `ship` with the default quadtree resolution.
pub fn check(ship: &Ship) -> Result<ShipSummary, Problems> {
    check_with(ship, GridParams::default())
}

/// Check `ship` at `grid` within the default budget.
pub fn check_with(ship: &Ship, grid: GridParams) -> Result<ShipSummary, Problems> {
    check_within(ship, grid, &ShipBudget::default())
}

/// Check `ship`: every problem with its path, or the summary. A ship over `budget` is
/// refused first (one problem naming the field and the limit), before anything is built.
pub fn check_within(
    ship: &Ship,
    grid: GridParams,
    budget: &ShipBudget,
) -> Result<ShipSummary, Problems> {
    budget.check(ship, grid).map_err(|e| {
        Problems(vec![Problem {
            path: e.path,
            message: e.message,
        }])
    })?;
    let mut problems: Vec<Problem> = match validate(ship) {
        Ok(()) => Vec::new(),
        Err(p) => p.0,
    };
    // The muster list's stations are route targets once its own checks passed (its
    // indices are then the targets').
    let muster_ok = !problems.iter().any(|p| p.path.starts_with("muster"));
    let mut add = |path: String, message: String| {
        if !problems.iter().any(|p| p.path == path) {
            problems.push(Problem { path, message });
        }
    };
    let indexes: Vec<DeckIndex> = ship.decks.iter().map(DeckIndex::new).collect();
    for (i, deck) in ship.decks.iter().enumerate() {
        for (o, ob) in deck.obstacles.iter().enumerate() {
            if !ob.iter().all(|&p| indexes[i].near_walkable(p, 0.05)) {
                add(
                    format!("decks[{i}].obstacles[{o}]"),
                    "obstacle is not inside the walkable area".into(),
                );
            }
        }
        for (j, poi) in deck.pois.iter().enumerate() {
            let path = format!("decks[{i}].pois[{j}]");
            let area = ring_area(&poi.polygon).abs();
            if poi.kind != PoiKind::Cabin && poi.berths > 0 {
                add(
                    format!("{path}.berths"),
                    format!("only cabins have berths; this is a {:?} space", poi.kind),
                );
            }
            let limit = match poi.kind {
                PoiKind::Cabin => Some((f64::from(poi.berths), MIN_M2_PER_BERTH, "berths")),
                PoiKind::Public => Some((f64::from(poi.capacity), MIN_M2_PER_PERSON, "capacity")),
                PoiKind::Muster => {
                    Some((f64::from(poi.capacity), MUSTER_M2_PER_PERSON, "capacity"))
                }
                PoiKind::Lift => None,
            };
            if let Some((n, per, field)) = limit
                && n * per > area + 1e-9
            {
                add(
                    format!("{path}.{field}"),
                    format!("{n} in {area:.1} m² is more than one per {per} m²"),
                );
            }
            if poi.kind == PoiKind::Muster && poi.capacity == 0 {
                add(
                    format!("{path}.capacity"),
                    "a muster station needs a capacity of at least 1".into(),
                );
            }
        }
    }
    for (s, st) in ship.stairs.iter().enumerate() {
        if let (Some(a), Some(b)) = (ship.deck_index(&st.from.deck), ship.deck_index(&st.to.deck)) {
            let dz = ship.decks[b].z - ship.decks[a].z;
            if dz <= 0.0 {
                add(
                    format!("stairs[{s}].to.deck"),
                    format!(
                        "deck {:?} (z {}) is not above the lower end's deck {:?} (z {})",
                        st.to.deck, ship.decks[b].z, st.from.deck, ship.decks[a].z
                    ),
                );
            } else if (dz - st.rise).abs() > RISE_TOLERANCE {
                add(
                    format!("stairs[{s}].rise"),
                    format!("rise {} m but its decks are {dz:.2} m apart", st.rise),
                );
            }
        }
    }
    let totals = totals(ship);
    if totals.muster_stations > 0 && totals.muster_capacity < totals.berths {
        add(
            "decks".into(),
            format!(
                "muster stations hold {} people but the cabins have {} berths",
                totals.muster_capacity, totals.berths
            ),
        );
    }
    if !ship.decks.iter().any(|d| !d.exits.is_empty()) {
        add("decks".into(), "no deck has an exit".into());
    }
    let mut longest: Vec<Option<f64>> = vec![None; ship.decks.len()];
    let mut farthest: Option<LongestRoute> = None;
    let mut route_nodes = 0;
    if routable(ship) {
        let mut groups: BTreeSet<Option<String>> = BTreeSet::new();
        groups.insert(None);
        for d in &ship.decks {
            for e in &d.exits {
                for g in e.groups.iter().flatten() {
                    groups.insert(Some(g.clone()));
                }
            }
        }
        let groups: Vec<Option<String>> = groups.into_iter().collect();
        let stations = match &ship.muster {
            Some(m) if muster_ok => m.stations.len(),
            _ => 0,
        };
        let dests: Vec<Destination> = groups
            .iter()
            .cloned()
            .map(Destination::Exits)
            .chain((0..stations).map(Destination::Station))
            .collect();
        let routes = Routes::build_to(ship, grid, &dests);
        route_nodes = routes.nodes.len();
        let station_of: HashMap<&str, (usize, usize)> = ship
            .muster
            .iter()
            .flat_map(|m| m.stations.iter().take(stations).enumerate())
            .flat_map(|(k, st)| {
                st.assigned
                    .iter()
                    .enumerate()
                    .map(move |(a, id)| (id.as_str(), (k, a)))
            })
            .collect();
        let fields: Vec<&RouteField> = groups.iter().filter_map(|g| routes.field(g)).collect();
        for (i, deck) in ship.decks.iter().enumerate() {
            for (j, poi) in deck.pois.iter().enumerate() {
                if !matches!(poi.kind, PoiKind::Cabin | PoiKind::Public) {
                    continue;
                }
                let path = format!("decks[{i}].pois[{j}]");
                let what = if poi.kind == PoiKind::Cabin {
                    "cabin"
                } else {
                    "public space"
                };
                let Some(p) = free_point(&indexes[i], &poi.polygon) else {
                    add(
                        path,
                        format!("{what} {:?} has no free floor inside", poi.id),
                    );
                    continue;
                };
                if let Some(&(k, a)) = station_of.get(poi.id.as_str()) {
                    let field = routes.field_to(&Destination::Station(k)).expect("built");
                    if routes.cost_at(field, i, p).is_none() {
                        let station = &ship.muster.as_ref().expect("assigned").stations[k];
                        add(
                            format!("muster.stations[{k}].assigned[{a}]"),
                            format!(
                                "{what} {:?} has no route to its assembly station {:?}",
                                poi.id, station.id
                            ),
                        );
                    }
                }
                let best = fields
                    .iter()
                    .filter_map(|f| routes.cost_at(f, i, p).map(|c| (c, *f)))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                let Some((cost, field)) = best else {
                    add(path, format!("{what} {:?} has no route to an exit", poi.id));
                    continue;
                };
                let Some((length, stairs)) = route_length(&routes, field, ship, i, p) else {
                    continue;
                };
                longest[i] = Some(longest[i].map_or(length, |l: f64| l.max(length)));
                if farthest.as_ref().is_none_or(|f| length > f.length_m) {
                    farthest = Some(LongestRoute {
                        path: path.clone(),
                        poi: poi.id.clone(),
                        deck: deck.id.clone(),
                        length_m: round1(length),
                        cost_m: round1(cost),
                        stairs,
                    });
                }
            }
        }
    }
    if !problems.is_empty() {
        return Err(Problems(problems));
    }
    let decks: Vec<DeckSummary> = ship
        .decks
        .iter()
        .enumerate()
        .map(|(i, d)| deck_summary(ship, d, longest[i]))
        .collect();
    Ok(ShipSummary {
        name: ship.name.clone(),
        walkable_m2: round1(decks.iter().map(|d| d.walkable_m2).sum()),
        decks,
        stairs: ship.stairs.len(),
        exits: ship.decks.iter().map(|d| d.exits.len()).sum(),
        vertical_zones: ship.vertical_zones.len(),
        route_nodes,
        longest_route: farthest,
        subdivision: subdivision_summary(ship),
        ..totals
    })
}

fn round1(v: f64) -> f64 {
    (v * 10.0).round() / 10.0
}

/// Whether routes can be built at all: coordinates finite and sane, every deck with a
/// walkable area of at least one proper ring.
fn routable(ship: &Ship) -> bool {
    let ok = |r: &Vec<Vec2>| {
        r.len() >= 3
            && r.iter()
                .all(|p| p.is_finite() && p.x.abs() <= 10_000.0 && p.y.abs() <= 10_000.0)
    };
    ship.decks.iter().all(|d| {
        !d.walkable.is_empty()
            && d.walkable
                .iter()
                .all(|a| ok(&a.outer) && a.holes.iter().all(ok))
            && d.obstacles.iter().all(ok)
            && d.pois.iter().all(|p| ok(&p.polygon))
    })
}

/// A free point inside `poly`: its vertex centroid, else the first free point of a 9 × 9
/// grid over its box.
fn free_point(deck: &DeckIndex, poly: &[Vec2]) -> Option<Vec2> {
    let c = crate::geometry::vertex_mean(poly);
    if ring_contains(poly, c) && deck.is_free(c) {
        return Some(c);
    }
    let b = Aabb::of_points(poly);
    (1..10)
        .flat_map(|i| (1..10).map(move |j| (i, j)))
        .map(|(i, j)| {
            b.min
                + Vec2::new(
                    b.width() * f64::from(i) / 10.0,
                    b.height() * f64::from(j) / 10.0,
                )
        })
        .find(|&p| ring_contains(poly, p) && deck.is_free(p))
}

/// Walking length of the route from `p` on `deck` [m] and its number of stair flights:
/// cell centre to cell centre down the field's next pointers, stairs along the incline.
fn route_length(
    routes: &Routes,
    field: &RouteField,
    ship: &Ship,
    deck: usize,
    p: Vec2,
) -> Option<(f64, usize)> {
    let dr = &routes.decks[deck];
    let leaf = dr.tree.locate_near(p, 2)?;
    let mut node = dr.first_node + leaf as usize;
    let mut pos = p;
    let mut len = 0.0;
    let mut stairs = 0;
    for _ in 0..routes.nodes.len() {
        let nx = field.next[node] as usize;
        if nx == node || nx >= routes.nodes.len() {
            break;
        }
        match routes.nodes[nx] {
            Node::Cell { deck, leaf } => {
                let q = routes.decks[deck as usize].tree.cells[leaf as usize].centre;
                len += (q - pos).norm();
                pos = q;
            }
            Node::Exit { deck, exit } => {
                let s = ship.decks[deck as usize].exits[exit as usize].segment;
                len += (aim_point(&s, pos, 0.0) - pos).norm();
                break;
            }
            Node::StairEntry { stair, upper } => {
                let st = &ship.stairs[stair as usize];
                let q = st.end(upper).segment.closest_point(pos);
                len += (q - pos).norm();
                pos = q;
            }
            Node::StairLanding { stair, upper } => {
                let st = &ship.stairs[stair as usize];
                len += st.length();
                stairs += 1;
                pos = st.end(upper).segment.midpoint();
            }
        }
        node = nx;
    }
    Some((len, stairs))
}

struct Totals {
    cabins: usize,
    berths: u64,
    public_spaces: usize,
    public_capacity: u64,
    muster_stations: usize,
    muster_capacity: u64,
    lifts: usize,
}

fn count(decks: &[&Deck]) -> Totals {
    let pois = || decks.iter().flat_map(|d| d.pois.iter());
    let of = |k: PoiKind| pois().filter(move |p| p.kind == k);
    Totals {
        cabins: of(PoiKind::Cabin).count(),
        berths: of(PoiKind::Cabin).map(|p| u64::from(p.berths)).sum(),
        public_spaces: of(PoiKind::Public).count(),
        public_capacity: of(PoiKind::Public).map(|p| u64::from(p.capacity)).sum(),
        muster_stations: of(PoiKind::Muster).count(),
        muster_capacity: of(PoiKind::Muster).map(|p| u64::from(p.capacity)).sum(),
        lifts: of(PoiKind::Lift).count(),
    }
}

fn totals(ship: &Ship) -> ShipSummary {
    let t = count(&ship.decks.iter().collect::<Vec<_>>());
    ShipSummary {
        name: String::new(),
        decks: Vec::new(),
        cabins: t.cabins,
        berths: t.berths,
        public_spaces: t.public_spaces,
        public_capacity: t.public_capacity,
        muster_stations: t.muster_stations,
        muster_capacity: t.muster_capacity,
        lifts: t.lifts,
        stairs: 0,
        exits: 0,
        vertical_zones: 0,
        walkable_m2: 0.0,
        route_nodes: 0,
        longest_route: None,
        subdivision: None,
    }
}

fn deck_summary(ship: &Ship, d: &Deck, longest: Option<f64>) -> DeckSummary {
    let t = count(&[d]);
    let walkable: f64 = d
        .walkable
        .iter()
        .map(|a| {
            ring_area(&a.outer).abs() - a.holes.iter().map(|h| ring_area(h).abs()).sum::<f64>()
        })
        .sum();
    let blocked: f64 = d.obstacles.iter().map(|o| ring_area(o).abs()).sum();
    DeckSummary {
        id: d.id.clone(),
        name: d.name.clone(),
        z_m: d.z,
        walkable_m2: round1(walkable),
        free_m2: round1(walkable - blocked),
        cabins: t.cabins,
        berths: t.berths,
        public_spaces: t.public_spaces,
        public_capacity: t.public_capacity,
        muster_stations: t.muster_stations,
        muster_capacity: t.muster_capacity,
        lifts: t.lifts,
        obstacles: d.obstacles.len(),
        exits: d.exits.len(),
        stairs_up: ship.stairs.iter().filter(|s| s.from.deck == d.id).count(),
        stairs_down: ship.stairs.iter().filter(|s| s.to.deck == d.id).count(),
        longest_route_m: longest.map(round1),
    }
}
