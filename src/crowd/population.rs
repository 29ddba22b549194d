//! Who is on board and where: IMO population groups with their walking speeds, response
//! (pre-movement) times and initial placement.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, LogNormal};
use serde::{Deserialize, Serialize};

use crate::error::FieldError;
use crate::geometry::{Aabb, Vec2, ring_contains};
use crate::ship::layout::{PoiKind, Polygon, Ship};
use crate::ship::routes::Routes;
use crate::ship::targets::Destination;
use crate::ship::validate::is_free;

/// IMO MSC.1/Circ.1533 Annex 3 population groups.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ImoGroup {
    #[serde(rename = "female_under_30")]
    FemaleUnder30,
    #[serde(rename = "female_30_to_50")]
    Female30To50,
    #[serde(rename = "female_over_50")]
    FemaleOver50,
    #[serde(rename = "female_over_50_impaired_1")]
    FemaleOver50Impaired1,
    #[serde(rename = "female_over_50_impaired_2")]
    FemaleOver50Impaired2,
    #[serde(rename = "male_under_30")]
    MaleUnder30,
    #[serde(rename = "male_30_to_50")]
    Male30To50,
    #[serde(rename = "male_over_50")]
    MaleOver50,
    #[serde(rename = "male_over_50_impaired_1")]
    MaleOver50Impaired1,
    #[serde(rename = "male_over_50_impaired_2")]
    MaleOver50Impaired2,
    #[serde(rename = "crew_female")]
    CrewFemale,
    #[serde(rename = "crew_male")]
    CrewMale,
}

/// A speed range [m/s], drawn uniformly (IMO: "attributes drawn uniformly").
pub type SpeedRange = [f64; 2];

/// Walking speeds of a group: on the flat, down and up stairs [m/s].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Speeds {
    pub flat: SpeedRange,
    pub stairs_down: SpeedRange,
    pub stairs_up: SpeedRange,
}

impl ImoGroup {
    pub const PASSENGERS: [ImoGroup; 10] = [
        ImoGroup::FemaleUnder30,
        ImoGroup::Female30To50,
        ImoGroup::FemaleOver50,
        ImoGroup::FemaleOver50Impaired1,
        ImoGroup::FemaleOver50Impaired2,
        ImoGroup::MaleUnder30,
        ImoGroup::Male30To50,
        ImoGroup::MaleOver50,
        ImoGroup::MaleOver50Impaired1,
        ImoGroup::MaleOver50Impaired2,
    ];

    /// Share of the passenger population (Circ.1533 Annex 3: per sex 7, 7, 16, 10, 10 %).
    pub fn passenger_share(self) -> f64 {
        match self {
            ImoGroup::FemaleUnder30 | ImoGroup::MaleUnder30 => 0.07,
            ImoGroup::Female30To50 | ImoGroup::Male30To50 => 0.07,
            ImoGroup::FemaleOver50 | ImoGroup::MaleOver50 => 0.16,
            ImoGroup::CrewFemale | ImoGroup::CrewMale => 0.0,
            _ => 0.10,
        }
    }

    /// Speed ranges (Circ.1533 Annex 3 tables; crew walk as passengers under 30).
    pub fn speeds(self) -> Speeds {
        let s = |f: [f64; 2], d: [f64; 2], u: [f64; 2]| Speeds {
            flat: f,
            stairs_down: d,
            stairs_up: u,
        };
        match self {
            ImoGroup::FemaleUnder30 | ImoGroup::CrewFemale => {
                s([0.93, 1.55], [0.56, 0.94], [0.47, 0.79])
            }
            ImoGroup::Female30To50 => s([0.71, 1.19], [0.49, 0.81], [0.44, 0.74]),
            ImoGroup::FemaleOver50 => s([0.56, 0.94], [0.45, 0.75], [0.37, 0.61]),
            ImoGroup::FemaleOver50Impaired1 => s([0.43, 0.71], [0.34, 0.56], [0.28, 0.46]),
            ImoGroup::FemaleOver50Impaired2 => s([0.37, 0.61], [0.29, 0.49], [0.23, 0.39]),
            ImoGroup::MaleUnder30 | ImoGroup::CrewMale => {
                s([1.11, 1.85], [0.76, 1.26], [0.50, 0.84])
            }
            ImoGroup::Male30To50 => s([0.97, 1.62], [0.64, 1.07], [0.47, 0.79]),
            ImoGroup::MaleOver50 => s([0.84, 1.40], [0.50, 0.84], [0.38, 0.64]),
            ImoGroup::MaleOver50Impaired1 => s([0.64, 1.06], [0.38, 0.64], [0.29, 0.49]),
            ImoGroup::MaleOver50Impaired2 => s([0.55, 0.91], [0.33, 0.55], [0.25, 0.41]),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ImoGroup::FemaleUnder30 => "female_under_30",
            ImoGroup::Female30To50 => "female_30_to_50",
            ImoGroup::FemaleOver50 => "female_over_50",
            ImoGroup::FemaleOver50Impaired1 => "female_over_50_impaired_1",
            ImoGroup::FemaleOver50Impaired2 => "female_over_50_impaired_2",
            ImoGroup::MaleUnder30 => "male_under_30",
            ImoGroup::Male30To50 => "male_30_to_50",
            ImoGroup::MaleOver50 => "male_over_50",
            ImoGroup::MaleOver50Impaired1 => "male_over_50_impaired_1",
            ImoGroup::MaleOver50Impaired2 => "male_over_50_impaired_2",
            ImoGroup::CrewFemale => "crew_female",
            ImoGroup::CrewMale => "crew_male",
        }
    }
}

/// Who a group is made of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Demographic {
    /// The IMO passenger mix (ten groups with their shares).
    ImoPassengers,
    /// Crew: half female, half male, speeds as passengers under 30.
    Crew,
    /// One IMO group.
    Group(ImoGroup),
    /// Explicit speed ranges (verification tests: `[1.0, 1.0]` for exactly 1 m/s).
    Custom(Speeds),
}

/// Response (pre-movement) time: how long after the alarm a person starts to move [s].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ResponseTime {
    Fixed(f64),
    /// Uniform between the two bounds.
    Uniform([f64; 2]),
    /// Log-normal of the underlying normal's `mu`, `sigma`, truncated to [min, max]
    /// (IMO uses truncated distributions; night longer than day).
    Lognormal {
        mu: f64,
        sigma: f64,
        min: f64,
        max: f64,
    },
}

impl Default for ResponseTime {
    /// The seed paper's scenario: everyone starts at once.
    fn default() -> Self {
        ResponseTime::Fixed(0.0)
    }
}

impl ResponseTime {
    fn validate(&self) -> Result<(), FieldError> {
        let ok = |v: f64| v.is_finite() && (0.0..=7200.0).contains(&v);
        match *self {
            ResponseTime::Fixed(v) if !ok(v) => Err(FieldError::new(
                "",
                format!("fixed response time must be within 0–7200 s, got {v}"),
            )),
            ResponseTime::Uniform([a, b]) if !(ok(a) && ok(b) && a <= b) => Err(FieldError::new(
                "",
                format!("uniform bounds must satisfy 0 ≤ min ≤ max ≤ 7200 s, got [{a}, {b}]"),
            )),
            ResponseTime::Lognormal {
                mu,
                sigma,
                min,
                max,
            } if !(mu.is_finite()
                && sigma.is_finite()
                && sigma > 0.0
                && ok(min)
                && ok(max)
                && min < max) =>
            {
                Err(FieldError::new(
                    "",
                    "lognormal needs finite mu, sigma > 0 and 0 ≤ min < max ≤ 7200 s",
                ))
            }
            _ => Ok(()),
        }
    }

    fn sample(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            ResponseTime::Fixed(v) => v,
            ResponseTime::Uniform([a, b]) => {
                if a == b {
                    a
                } else {
                    rng.random_range(a..=b)
                }
            }
            ResponseTime::Lognormal {
                mu,
                sigma,
                min,
                max,
            } => {
                let d = LogNormal::new(mu, sigma).expect("validated sigma > 0");
                // Truncation by rejection; the clamp only guards a pathological window.
                (0..1000)
                    .map(|_| d.sample(rng))
                    .find(|v| (min..=max).contains(v))
                    .unwrap_or_else(|| d.sample(rng).clamp(min, max))
            }
        }
    }
}

/// Where a group starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// In cabins, two per cabin on average (the seed's assumption), never above berths.
    Cabins,
    /// Uniformly in the named points of interest.
    Pois(Vec<String>),
    /// Uniformly in a polygon of a deck.
    Region { deck: String, polygon: Polygon },
    /// At exact points, one agent each (`count` must equal their number).
    Points(Vec<PlacedPoint>),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacedPoint {
    pub deck: String,
    pub at: Vec2,
}

/// One group of people of the scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// Label in the outcome (default "group N").
    #[serde(default)]
    pub name: Option<String>,
    pub count: usize,
    #[serde(default = "default_demographic")]
    pub demographic: Demographic,
    #[serde(default = "default_placement")]
    pub placement: Placement,
    #[serde(default)]
    pub response: ResponseTime,
    /// Route group: lets these agents use exits restricted to it (and unrestricted ones).
    #[serde(default)]
    pub route_group: Option<String>,
}

fn default_demographic() -> Demographic {
    Demographic::ImoPassengers
}
fn default_placement() -> Placement {
    Placement::Cabins
}

/// Body diameter 2r uniform in 0.5–0.7 m (HFV 2000).
pub const RADIUS_RANGE: [f64; 2] = [0.25, 0.35];
/// Mass [kg] (HFV 2000 mean).
pub const MASS: f64 = 80.0;
/// Most agents a scenario may hold (service limit too).
pub const MAX_AGENTS: usize = 20_000;

/// One person as drawn for a replication.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentSpec {
    pub group: usize,
    pub demographic: &'static str,
    pub route_group: Option<String>,
    /// Where they go: the exits of their route group, unless the scenario sends people
    /// to the muster list's stations (`World::draw_population`).
    pub destination: Destination,
    /// The cabin or public space they start in: (deck, POI index), if any.
    pub poi: Option<(usize, usize)>,
    pub deck: usize,
    pub pos: Vec2,
    pub radius: f64,
    pub v_flat: f64,
    pub v_down: f64,
    pub v_up: f64,
    /// How much more than the young this person slows on a slope (`gait::slope_sensitivity`).
    pub slope_sensitivity: f64,
    pub response: f64,
}

/// Check a population against the ship; messages start with the JSON path.
pub fn validate(groups: &[GroupSpec], ship: &Ship) -> Result<(), FieldError> {
    let total: usize = groups.iter().map(|g| g.count).sum();
    if total == 0 {
        return Err(FieldError::new(
            "population",
            "at least one person is needed",
        ));
    }
    if total > MAX_AGENTS {
        return Err(FieldError::new(
            "population",
            format!("{total} people exceed the limit of {MAX_AGENTS}"),
        ));
    }
    let berths = ship.berths();
    let in_cabins: usize = groups
        .iter()
        .filter(|g| g.placement == Placement::Cabins)
        .map(|g| g.count)
        .sum();
    if in_cabins > berths {
        return Err(FieldError::new(
            "population",
            format!("{in_cabins} people placed in cabins but the ship has {berths} berths"),
        ));
    }
    for (i, g) in groups.iter().enumerate() {
        let at = format!("population.groups[{i}]");
        g.response
            .validate()
            .map_err(|e| e.under(&format!("{at}.response")))?;
        if let Demographic::Custom(s) = &g.demographic {
            for (name, r) in [
                ("flat", s.flat),
                ("stairs_down", s.stairs_down),
                ("stairs_up", s.stairs_up),
            ] {
                if !(r[0].is_finite()
                    && r[1].is_finite()
                    && r[0] >= 0.05
                    && r[0] <= r[1]
                    && r[1] <= 5.0)
                {
                    return Err(FieldError::new(
                        format!("{at}.demographic.custom.{name}"),
                        format!("need 0.05 ≤ min ≤ max ≤ 5 m/s, got {r:?}"),
                    ));
                }
            }
        }
        match &g.placement {
            Placement::Cabins => {}
            Placement::Pois(ids) => {
                if ids.is_empty() {
                    return Err(FieldError::new(
                        format!("{at}.placement.pois"),
                        "name at least one point of interest",
                    ));
                }
                for id in ids {
                    if !ship
                        .decks
                        .iter()
                        .any(|d| d.pois.iter().any(|p| &p.id == id))
                    {
                        return Err(FieldError::new(
                            format!("{at}.placement.pois"),
                            format!("no point of interest {id:?}"),
                        ));
                    }
                }
            }
            Placement::Region { deck, polygon } => {
                if ship.deck_index(deck).is_none() {
                    return Err(FieldError::new(
                        format!("{at}.placement.region.deck"),
                        format!("no deck {deck:?}"),
                    ));
                }
                if let Some(m) = crate::geometry::ring_problem(polygon) {
                    return Err(FieldError::new(
                        format!("{at}.placement.region.polygon"),
                        m.to_string(),
                    ));
                }
            }
            Placement::Points(pts) => {
                if pts.len() != g.count {
                    return Err(FieldError::new(
                        format!("{at}.placement.points"),
                        format!("{} points for {} people", pts.len(), g.count),
                    ));
                }
                for (k, p) in pts.iter().enumerate() {
                    let Some(d) = ship.deck_index(&p.deck) else {
                        return Err(FieldError::new(
                            format!("{at}.placement.points[{k}].deck"),
                            format!("no deck {:?}", p.deck),
                        ));
                    };
                    if !is_free(&ship.decks[d], p.at) {
                        return Err(FieldError::new(
                            format!("{at}.placement.points[{k}].at"),
                            "not in free walkable space",
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// Draw the people of one replication. `rng` is the replication's population stream.
pub fn draw(
    groups: &[GroupSpec],
    ship: &Ship,
    routes: &Routes,
    rng: &mut ChaCha8Rng,
) -> Vec<AgentSpec> {
    let mut placer = Placer::new(ship, routes);
    let mut cabin_queue = cabin_slots(ship, groups, rng);
    let mut agents = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        for k in 0..g.count {
            let group = match &g.demographic {
                Demographic::ImoPassengers => Some(pick_passenger_group(rng)),
                Demographic::Crew => Some(if rng.random_bool(0.5) {
                    ImoGroup::CrewFemale
                } else {
                    ImoGroup::CrewMale
                }),
                Demographic::Group(grp) => Some(*grp),
                Demographic::Custom(_) => None,
            };
            let speeds = match &g.demographic {
                Demographic::Custom(s) => *s,
                _ => group.map(ImoGroup::speeds).expect("IMO group"),
            };
            let radius = draw_range(rng, RADIUS_RANGE);
            let (deck, pos, poi) = match &g.placement {
                Placement::Points(pts) => {
                    let d = ship.deck_index(&pts[k].deck).expect("validated deck");
                    (d, pts[k].at, poi_at(ship, d, pts[k].at))
                }
                Placement::Cabins => {
                    let (d, poi) = cabin_queue.pop().expect("validated berth count");
                    let at = placer.place(d, &[&ship.decks[d].pois[poi].polygon], radius, rng);
                    (d, at, Some((d, poi)))
                }
                Placement::Pois(ids) => {
                    let regions: Vec<(usize, usize, &Polygon)> = ship
                        .decks
                        .iter()
                        .enumerate()
                        .flat_map(|(d, deck)| {
                            deck.pois
                                .iter()
                                .enumerate()
                                .filter(|(_, p)| ids.contains(&p.id))
                                .map(move |(i, p)| (d, i, &p.polygon))
                        })
                        .collect();
                    let (d, i, poly) = regions[rng.random_range(0..regions.len())];
                    (d, placer.place(d, &[poly], radius, rng), Some((d, i)))
                }
                Placement::Region { deck, polygon } => {
                    let d = ship.deck_index(deck).expect("validated deck");
                    let at = placer.place(d, &[polygon], radius, rng);
                    (d, at, poi_at(ship, d, at))
                }
            };
            placer.occupy(deck, pos, radius);
            agents.push(AgentSpec {
                group: gi,
                demographic: group.map_or("custom", ImoGroup::name),
                route_group: g.route_group.clone(),
                destination: Destination::Exits(g.route_group.clone()),
                poi,
                deck,
                pos,
                radius,
                v_flat: draw_range(rng, speeds.flat),
                v_down: draw_range(rng, speeds.stairs_down),
                v_up: draw_range(rng, speeds.stairs_up),
                slope_sensitivity: crate::crowd::gait::slope_sensitivity(group),
                response: g.response.sample(rng),
            });
        }
    }
    agents
}

/// The cabin or public space of deck `d` holding `p`, if any.
fn poi_at(ship: &Ship, d: usize, p: Vec2) -> Option<(usize, usize)> {
    ship.decks[d]
        .pois
        .iter()
        .position(|q| {
            matches!(q.kind, PoiKind::Cabin | PoiKind::Public) && ring_contains(&q.polygon, p)
        })
        .map(|i| (d, i))
}

fn draw_range(rng: &mut ChaCha8Rng, [a, b]: [f64; 2]) -> f64 {
    if a >= b { a } else { rng.random_range(a..b) }
}

fn pick_passenger_group(rng: &mut ChaCha8Rng) -> ImoGroup {
    let u: f64 = rng.random();
    let mut acc = 0.0;
    for g in ImoGroup::PASSENGERS {
        acc += g.passenger_share();
        if u < acc {
            return g;
        }
    }
    ImoGroup::MaleOver50Impaired2
}

/// Cabin slots for everyone placed in cabins: cabins in random order, two people each
/// (one where a cabin has one berth); remaining people then fill the spare berths.
/// Returned as a stack (popped from the end).
fn cabin_slots(ship: &Ship, groups: &[GroupSpec], rng: &mut ChaCha8Rng) -> Vec<(usize, usize)> {
    let need: usize = groups
        .iter()
        .filter(|g| g.placement == Placement::Cabins)
        .map(|g| g.count)
        .sum();
    if need == 0 {
        return Vec::new();
    }
    let mut cabins: Vec<(usize, usize, u32)> = ship
        .decks
        .iter()
        .enumerate()
        .flat_map(|(d, deck)| {
            deck.pois
                .iter()
                .enumerate()
                .filter(|(_, p)| p.kind == PoiKind::Cabin)
                .map(move |(i, p)| (d, i, p.berths))
        })
        .collect();
    // Fisher–Yates with the replication's stream, so placement is seeded.
    for i in (1..cabins.len()).rev() {
        let j = rng.random_range(0..=i);
        cabins.swap(i, j);
    }
    let mut slots = Vec::with_capacity(need);
    let mut used = vec![0u32; cabins.len()];
    for pass_cap in [2u32, u32::MAX] {
        for (c, &(d, i, berths)) in cabins.iter().enumerate() {
            while used[c] < berths.min(pass_cap) && slots.len() < need {
                used[c] += 1;
                slots.push((d, i));
            }
        }
    }
    slots.reverse();
    slots
}

/// Rejection sampling of non-overlapping positions, with a spatial hash of placed bodies.
struct Placer<'a> {
    ship: &'a Ship,
    routes: &'a Routes,
    placed: std::collections::HashMap<(usize, i64, i64), Vec<(Vec2, f64)>>,
}

impl<'a> Placer<'a> {
    fn new(ship: &'a Ship, routes: &'a Routes) -> Self {
        Placer {
            ship,
            routes,
            placed: Default::default(),
        }
    }

    fn key(deck: usize, p: Vec2) -> (usize, i64, i64) {
        (deck, p.x.floor() as i64, p.y.floor() as i64)
    }

    fn occupy(&mut self, deck: usize, p: Vec2, r: f64) {
        self.placed
            .entry(Self::key(deck, p))
            .or_default()
            .push((p, r));
    }

    /// Smallest gap between a body at p and its walls and neighbours [m] (< 0: overlap).
    fn gap(&self, deck: usize, p: Vec2, r: f64) -> f64 {
        let map = &self.routes.decks[deck].map;
        let mut gap = map
            .walls_near(p)
            .iter()
            .map(|&w| map.walls[w as usize].seg.distance_to(p) - r)
            .fold(f64::INFINITY, f64::min);
        let (_, kx, ky) = Self::key(deck, p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(v) = self.placed.get(&(deck, kx + dx, ky + dy)) {
                    for &(q, rq) in v {
                        gap = gap.min((q - p).norm() - r - rq);
                    }
                }
            }
        }
        gap
    }

    fn place(&self, deck: usize, regions: &[&Polygon], r: f64, rng: &mut ChaCha8Rng) -> Vec2 {
        let d = &self.ship.decks[deck];
        let mut best: Option<(f64, Vec2)> = None;
        for _ in 0..300 {
            let poly = regions[rng.random_range(0..regions.len())];
            let b = Aabb::of_points(poly);
            let p = Vec2::new(
                rng.random_range(b.min.x..=b.max.x),
                rng.random_range(b.min.y..=b.max.y),
            );
            if !ring_contains(poly, p) || !is_free(d, p) {
                continue;
            }
            let g = self.gap(deck, p, r);
            if g >= 0.0 {
                return p;
            }
            if best.is_none_or(|(bg, _)| g > bg) {
                best = Some((g, p));
            }
        }
        // A crowded region: the least overlapping spot; the body forces spread them out.
        best.map(|b| b.1)
            .unwrap_or_else(|| centroid_fallback(d, regions[0]))
    }
}

/// The free vertex-average of a region, or its first free vertex-ward point.
fn centroid_fallback(deck: &crate::ship::layout::Deck, poly: &Polygon) -> Vec2 {
    let c = crate::geometry::vertex_mean(poly);
    if is_free(deck, c) {
        return c;
    }
    poly.iter()
        .map(|&v| v + (c - v) * 0.1)
        .find(|&p| is_free(deck, p))
        .unwrap_or(c)
}
