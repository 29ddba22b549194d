//! The ship's watertight subdivision in the ship file (issue 32): the hull's shape, the
//! intact hydrostatics, the compartments, the openings between them and to the sea,
//! downflooding points and named breaches. Checked with paths like the rest of the file,
//! and turned into the flooding code's case ([`crate::flood::FloodCase`]).
//!
//! Everything here is in the ship frame of `DESIGN.md` (origin midships, centreline, at
//! the waterline; x forward, y to port, z up; metres). The flooding code measures z from
//! the keel: [`Subdivision::flood_case`] converts.

use std::collections::HashSet;

use serde::{Deserialize, Serialize};

use crate::flood::{self, BoxHull, FloodCase, IntactShip, Side, Station};
use crate::sea::hull::RHO_SEA;
use crate::ship::layout::Ship;
use crate::ship::validate::Problem;

/// The id that names the sea as an opening's other side.
pub const SEA: &str = "sea";

/// A horizontal hole (sill = top, e.g. in the bottom plating) is modelled as a vertical
/// slot of this height and the same area [m] (the flooding code's openings are vertical;
/// over a head of metres the slot's height changes the flow by well under 1 %).
pub const HORIZONTAL_HOLE_SLOT_M: f64 = 0.02;

/// How far the intact displacement may float the hull from the ship frame's waterline
/// before the file is inconsistent [m].
const WATERLINE_TOLERANCE_M: f64 = 0.05;

/// How far an opening may lie outside the compartments it joins [m].
const OPENING_TOLERANCE_M: f64 = 0.05;

/// How far a deck may lie from the floor of the compartment it is tied to [m].
const DECK_FLOOR_TOLERANCE_M: f64 = 0.5;

/// The subdivision block of a ship file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Subdivision {
    /// The hull's shape, for buoyancy at any heel and trim.
    pub hull: HullShape,
    /// The intact ship's displacement and centre of gravity.
    pub hydrostatics: Hydrostatics,
    /// The bulkhead deck (a deck id): reported when its edge goes under.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulkhead_deck: Option<String>,
    /// The embarkation deck (a deck id): reported when its edge goes under.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub embarkation_deck: Option<String>,
    /// Watertight compartments.
    pub compartments: Vec<CompartmentSpec>,
    /// Openings between compartments or to the sea (doors, ducts, damage holes).
    #[serde(default)]
    pub openings: Vec<OpeningSpec>,
    /// Points where water gets in once they are under (vents, air pipes, openings that
    /// cannot be closed weathertight).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub downflooding: Vec<DownfloodingPoint>,
    /// Named damage cases: the openings each opens.
    #[serde(default)]
    pub breaches: Vec<Breach>,
}

/// The hull's shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum HullShape {
    /// A box (a barge).
    Box(BoxShape),
    /// A stepped hull: lengths of rectangular section, each with its own beam, from the
    /// aft end to the bow (a ship's fine ends as narrower lengths).
    Stations(StationsShape),
}

/// A stepped hull, symmetric about the centreline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationsShape {
    /// Depth, keel to the watertight deck [m].
    pub depth: f64,
    /// The keel's height in the ship frame [m] (minus the intact draught).
    pub keel_z: f64,
    /// The lengths, aft to forward, each `{"x": [aft, fwd], "beam": B}`; together they
    /// run from −L/2 to L/2 (midships at x = 0).
    pub stations: Vec<StationSpec>,
}

/// One length of a stepped hull.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    /// Aft and forward ends [m].
    pub x: [f64; 2],
    /// Beam [m].
    pub beam: f64,
}

/// A box hull, symmetric about midships and the centreline.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxShape {
    /// Length [m].
    pub length: f64,
    /// Beam [m].
    pub beam: f64,
    /// Depth, keel to the watertight deck [m].
    pub depth: f64,
    /// The keel's height in the ship frame [m] (minus the intact draught).
    pub keel_z: f64,
}

/// The intact ship's mass and centre of gravity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hydrostatics {
    /// Displacement [t].
    pub displacement_t: f64,
    /// Centre of gravity above the keel, KG [m].
    pub kg: f64,
    /// Longitudinal centre of gravity from midships, forward positive [m].
    #[serde(default)]
    pub lcg: f64,
    /// Transverse centre of gravity from the centreline, to port positive [m].
    #[serde(default)]
    pub tcg: f64,
}

/// A watertight compartment, a box in the ship frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompartmentSpec {
    pub id: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// Aft and forward ends [m].
    pub x: [f64; 2],
    /// Starboard and port sides [m] (y to port: starboard first).
    pub y: [f64; 2],
    /// Floor and ceiling [m].
    pub z: [f64; 2],
    /// The share of the volume water can fill (SOLAS II-1 Reg. 7-3: accommodation and
    /// voids 0.95, machinery 0.85, stores 0.60).
    pub permeability: f64,
    /// The deck whose floor this compartment is (the part of that deck inside x and y):
    /// people on it stand in this compartment's water.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deck: Option<String>,
}

/// An opening: a door, a duct, a hole.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpeningSpec {
    pub id: String,
    /// The compartment on one side.
    pub from: String,
    /// The other side: a compartment or `"sea"`.
    pub to: String,
    /// Centre [x, y] [m], where it opens out of `from` (for a duct, its `from` end).
    pub at: [f64; 2],
    /// Sill and top [m]; equal for a horizontal hole (modelled as a thin vertical slot).
    pub z: [f64; 2],
    /// Area [m²].
    pub area: f64,
    /// Discharge coefficient (default 0.6, Ruponen 2007).
    #[serde(default = "default_cd")]
    pub cd: f64,
    /// Open from the start (ducts, open doors); a breach opens the others.
    #[serde(default = "default_open")]
    pub open: bool,
    /// A closed door gives way once the head of water across it reaches this [m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collapse_head: Option<f64>,
    /// A duct's far end [x, y] in `to` [m] (a cross-flooding duct); absent for doors
    /// and holes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_at: Option<[f64; 2]>,
}

fn default_cd() -> f64 {
    flood::DEFAULT_CD
}

fn default_open() -> bool {
    true
}

/// A downflooding point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DownfloodingPoint {
    pub id: String,
    /// [x, y, z] [m].
    pub at: [f64; 3],
    /// The compartment it leads into, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub into: Option<String>,
}

/// A named damage case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Breach {
    pub id: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// The openings the damage opens (ids).
    pub opens: Vec<String>,
    /// The damage-extent rule the case follows, named (e.g. "SOLAS II-1/8 minor damage").
    pub extent_rule: String,
}

impl Subdivision {
    /// The hull in the flooding code's terms.
    pub fn box_hull(&self) -> BoxHull {
        match &self.hull {
            HullShape::Box(b) => BoxHull::new(b.length, b.beam, b.depth),
            HullShape::Stations(s) => {
                let (aft, fwd) = match (s.stations.first(), s.stations.last()) {
                    (Some(a), Some(f)) => (a.x[0], f.x[1]),
                    _ => (0.0, 0.0),
                };
                BoxHull {
                    length_m: fwd - aft,
                    beam_m: s.stations.iter().map(|st| st.beam).fold(0.0, f64::max),
                    depth_m: s.depth,
                    stations: s
                        .stations
                        .iter()
                        .map(|st| Station {
                            x_from_m: st.x[0],
                            x_to_m: st.x[1],
                            beam_m: st.beam,
                        })
                        .collect(),
                }
            }
        }
    }

    /// The keel's height in the ship frame [m]: flooding-code z = ship z − this.
    pub fn keel_z(&self) -> f64 {
        match &self.hull {
            HullShape::Box(b) => b.keel_z,
            HullShape::Stations(s) => s.keel_z,
        }
    }

    fn depth(&self) -> f64 {
        match &self.hull {
            HullShape::Box(b) => b.depth,
            HullShape::Stations(s) => s.depth,
        }
    }

    /// The intact ship in the flooding code's terms.
    pub fn intact(&self) -> IntactShip {
        let h = &self.hydrostatics;
        IntactShip {
            hull: self.box_hull(),
            mass_kg: 1000.0 * h.displacement_t,
            lcg_m: h.lcg,
            tcg_m: h.tcg,
            kg_m: h.kg,
        }
    }

    /// The index of compartment `id`.
    pub fn compartment_index(&self, id: &str) -> Option<usize> {
        self.compartments.iter().position(|c| c.id == id)
    }

    /// The breach `id`.
    pub fn breach(&self, id: &str) -> Option<&Breach> {
        self.breaches.iter().find(|b| b.id == id)
    }

    /// The flooding case with `breach` open (None: the intact ship with her open
    /// openings), no water aboard at the start. Call on a validated subdivision;
    /// otherwise the error names what is missing.
    pub fn flood_case(&self, breach: Option<&str>) -> Result<FloodCase, String> {
        let opened: HashSet<&str> = match breach {
            None => HashSet::new(),
            Some(id) => match self.breach(id) {
                Some(b) => b.opens.iter().map(String::as_str).collect(),
                None => {
                    let known: Vec<&str> = self.breaches.iter().map(|b| b.id.as_str()).collect();
                    return Err(format!(
                        "no breach {id:?} in the ship's subdivision (it has {})",
                        if known.is_empty() {
                            "none".to_string()
                        } else {
                            known.join(", ")
                        }
                    ));
                }
            },
        };
        let keel = self.keel_z();
        let compartments = self
            .compartments
            .iter()
            .map(|c| flood::Compartment {
                name: c.id.clone(),
                x_from_m: c.x[0],
                x_to_m: c.x[1],
                y_from_m: c.y[0],
                y_to_m: c.y[1],
                z_from_m: c.z[0] - keel,
                z_to_m: c.z[1] - keel,
                permeability: c.permeability,
            })
            .collect::<Vec<_>>();
        let index = |id: &str, at: &str| {
            self.compartment_index(id)
                .ok_or_else(|| format!("{at}: no compartment {id:?}"))
        };
        let mut openings = Vec::with_capacity(self.openings.len());
        for (i, o) in self.openings.iter().enumerate() {
            let at = format!("subdivision.openings[{i}]");
            let from = index(&o.from, &at)?;
            let to = if o.to == SEA {
                Side::Sea
            } else {
                Side::Compartment(index(&o.to, &at)?)
            };
            let (sill, top) = slot(o.z, self.depth() + keel);
            let height = top - sill;
            openings.push(flood::Opening {
                name: o.id.clone(),
                from,
                to,
                x_m: o.at[0],
                y_m: o.at[1],
                width_m: o.area / height,
                z_sill_m: sill - keel,
                z_top_m: top - keel,
                discharge_coefficient: o.cd,
                open: o.open || opened.contains(o.id.as_str()),
                collapse_head_m: o.collapse_head,
                far_end_m: o.to_at,
            });
        }
        let case = FloodCase {
            ship: self.intact(),
            initial_volumes_m3: vec![0.0; compartments.len()],
            compartments,
            openings,
        };
        case.validate().map_err(|e| format!("subdivision: {e}"))?;
        Ok(case)
    }
}

/// An opening's sill and top in the ship frame; a horizontal hole becomes a thin slot
/// above its height (below it at the deck, `deck_z`).
fn slot(z: [f64; 2], deck_z: f64) -> (f64, f64) {
    if z[1] > z[0] {
        (z[0], z[1])
    } else if z[0] + HORIZONTAL_HOLE_SLOT_M <= deck_z {
        (z[0], z[0] + HORIZONTAL_HOLE_SLOT_M)
    } else {
        (z[0] - HORIZONTAL_HOLE_SLOT_M, z[0])
    }
}

/// Check the subdivision of `ship`; every problem with its path.
pub fn check(ship: &Ship, sub: &Subdivision, out: &mut Vec<Problem>) {
    let mut r = Checker {
        out,
        at: "subdivision",
    };
    let (depth, keel_z) = (sub.depth(), sub.keel_z());
    let hull_path = match &sub.hull {
        HullShape::Box(b) => {
            r.range("hull.box.length", b.length, 1.0, 500.0);
            r.range("hull.box.beam", b.beam, 1.0, 100.0);
            r.range("hull.box.depth", b.depth, 1.0, 100.0);
            "hull.box"
        }
        HullShape::Stations(s) => {
            r.range("hull.stations.depth", s.depth, 1.0, 100.0);
            if s.stations.is_empty() {
                r.add(
                    "hull.stations.stations",
                    "a stepped hull needs at least one length",
                );
            }
            for (i, st) in s.stations.iter().enumerate() {
                let at = format!("hull.stations.stations[{i}]");
                r.interval(&format!("{at}.x"), st.x, -250.0, 250.0);
                r.range(&format!("{at}.beam"), st.beam, 0.0, 100.0);
                if i > 0 && (st.x[0] - s.stations[i - 1].x[1]).abs() > 1e-6 {
                    r.add(
                        format!("{at}.x"),
                        "must start where the length before it ends",
                    );
                }
            }
            if let (Some(a), Some(f)) = (s.stations.first(), s.stations.last())
                && (a.x[0] + f.x[1]).abs() > 1e-6
            {
                r.add(
                    "hull.stations.stations",
                    format!(
                        "must run from −L/2 to L/2 about midships (x = 0), got {} to {}",
                        a.x[0], f.x[1]
                    ),
                );
            }
            "hull.stations"
        }
    };
    if !(keel_z.is_finite() && keel_z < 0.0 && keel_z + depth > 0.0) {
        r.add(
            format!("{hull_path}.keel_z"),
            format!(
                "the keel must lie below the waterline (z = 0) and the deck above it, got {keel_z}"
            ),
        );
    }
    let h = &sub.hydrostatics;
    let hull_ok = r.count() == 0;
    let hull = sub.box_hull();
    r.range("hydrostatics.displacement_t", h.displacement_t, 1.0, 1e7);
    r.range("hydrostatics.kg", h.kg, 0.0, 3.0 * depth);
    r.range(
        "hydrostatics.lcg",
        h.lcg,
        -0.5 * hull.length_m,
        0.5 * hull.length_m,
    );
    r.range(
        "hydrostatics.tcg",
        h.tcg,
        -0.5 * hull.beam_m,
        0.5 * hull.beam_m,
    );
    if hull_ok && h.displacement_t.is_finite() {
        let box_t = RHO_SEA * hull.volume_m3() / 1000.0;
        let draught = 1000.0 * h.displacement_t / (RHO_SEA * hull.waterplane_m2());
        if h.displacement_t >= box_t {
            r.add(
                "hydrostatics.displacement_t",
                format!("{} t sinks the whole hull ({box_t:.0} t)", h.displacement_t),
            );
        } else if (draught + keel_z).abs() > WATERLINE_TOLERANCE_M {
            r.add(
                "hydrostatics.displacement_t",
                format!(
                    "floats the hull at a draught of {draught:.3} m, but the ship frame's \
                     waterline is {:.3} m above the keel ({hull_path}.keel_z)",
                    -keel_z
                ),
            );
        }
    }
    let deck_z = |id: &str| ship.decks.iter().find(|d| d.id == id).map(|d| d.z);
    for (name, deck) in [
        ("bulkhead_deck", &sub.bulkhead_deck),
        ("embarkation_deck", &sub.embarkation_deck),
    ] {
        if let Some(id) = deck
            && deck_z(id).is_none()
        {
            r.add(name, format!("no deck with id {id:?}"));
        }
    }
    let (lx, ly) = (0.5 * hull.length_m, 0.5 * hull.beam_m);
    let (z0, z1) = (keel_z, keel_z + depth);
    let mut ids = HashSet::new();
    if sub.compartments.is_empty() {
        r.add(
            "compartments",
            "a subdivision needs at least one compartment",
        );
    }
    for (i, c) in sub.compartments.iter().enumerate() {
        let at = format!("compartments[{i}]");
        if c.id == SEA || c.id.is_empty() {
            r.add(
                format!("{at}.id"),
                format!("{:?} cannot name a compartment", c.id),
            );
        } else if !ids.insert(c.id.as_str()) {
            r.add(
                format!("{at}.id"),
                format!("duplicate compartment id {:?}", c.id),
            );
        }
        r.interval(&format!("{at}.x"), c.x, -lx, lx);
        r.interval(&format!("{at}.y"), c.y, -ly, ly);
        r.interval(&format!("{at}.z"), c.z, z0, z1);
        let (lo, hi) = (
            nalgebra::Vector3::new(c.x[0], c.y[0], c.z[0] - keel_z),
            nalgebra::Vector3::new(c.x[1], c.y[1], c.z[1] - keel_z),
        );
        if hull_ok && !hull.contains(&lo, &hi, 1e-6) {
            r.add(
                format!("{at}.y"),
                "reaches outside the hull (a length of the stepped hull is narrower)",
            );
        }
        if !(c.permeability.is_finite() && c.permeability > 0.0 && c.permeability <= 1.0) {
            r.add(
                format!("{at}.permeability"),
                format!("must be > 0 and <= 1, got {}", c.permeability),
            );
        }
        if let Some(id) = &c.deck {
            match deck_z(id) {
                None => r.add(format!("{at}.deck"), format!("no deck with id {id:?}")),
                Some(z) if (z - c.z[0]).abs() > DECK_FLOOR_TOLERANCE_M => r.add(
                    format!("{at}.deck"),
                    format!(
                        "deck {id:?} at z = {z} m is not this compartment's floor (z = {} m)",
                        c.z[0]
                    ),
                ),
                Some(_) => {}
            }
        }
        for (j, d) in sub.compartments.iter().enumerate().take(i) {
            if overlap(c, d) > 1e-6 {
                r.add(
                    at.clone(),
                    format!("overlaps compartment {:?} (compartments[{j}])", d.id),
                );
            }
        }
    }
    let find = |id: &str| sub.compartments.iter().find(|c| c.id == id);
    let mut opening_ids = HashSet::new();
    for (i, o) in sub.openings.iter().enumerate() {
        let at = format!("openings[{i}]");
        if !opening_ids.insert(o.id.as_str()) {
            r.add(
                format!("{at}.id"),
                format!("duplicate opening id {:?}", o.id),
            );
        }
        let from = find(&o.from);
        if from.is_none() {
            r.add(format!("{at}.from"), format!("no compartment {:?}", o.from));
        }
        let to = if o.to == SEA { None } else { find(&o.to) };
        if o.to != SEA && to.is_none() {
            r.add(
                format!("{at}.to"),
                format!("no compartment {:?} (or \"sea\")", o.to),
            );
        }
        if o.to == o.from {
            r.add(format!("{at}.to"), "an opening joins two different sides");
        }
        r.range(&format!("{at}.area"), o.area, 0.0, 100.0);
        r.range(&format!("{at}.cd"), o.cd, 0.0, 1.0);
        if !(o.z.iter().all(|z| z.is_finite() && *z >= z0 && *z <= z1) && o.z[0] <= o.z[1]) {
            r.add(
                format!("{at}.z"),
                format!(
                    "must be [sill, top] with {z0} <= sill <= top <= {z1}, got [{}, {}]",
                    o.z[0], o.z[1]
                ),
            );
        }
        if let Some(hc) = o.collapse_head {
            r.range(&format!("{at}.collapse_head"), hc, 0.0, 100.0);
        }
        let far = o.to_at.unwrap_or(o.at);
        for (c, point, field) in [(from, o.at, "at"), (to, far, "to_at")] {
            if let Some(c) = c
                && !touches(c, point, o.z)
            {
                let field = if o.to_at.is_none() { "at" } else { field };
                r.add(
                    format!("{at}.{field}"),
                    format!("lies outside compartment {:?}", c.id),
                );
            }
        }
        if o.to_at.is_some() && o.to == SEA {
            r.add(format!("{at}.to_at"), "a duct joins two compartments");
        }
    }
    for (i, p) in sub.downflooding.iter().enumerate() {
        let at = format!("downflooding[{i}]");
        let [x, y, z] = p.at;
        if !(x.abs() <= lx && y.abs() <= ly && z.is_finite() && z > 0.0 && z <= z1 + 50.0) {
            r.add(
                format!("{at}.at"),
                "must lie over the hull and above the waterline",
            );
        }
        if let Some(id) = &p.into
            && find(id).is_none()
        {
            r.add(format!("{at}.into"), format!("no compartment {id:?}"));
        }
    }
    let mut breach_ids = HashSet::new();
    for (i, b) in sub.breaches.iter().enumerate() {
        let at = format!("breaches[{i}]");
        if !breach_ids.insert(b.id.as_str()) {
            r.add(
                format!("{at}.id"),
                format!("duplicate breach id {:?}", b.id),
            );
        }
        if b.opens.is_empty() {
            r.add(format!("{at}.opens"), "a breach opens at least one opening");
        }
        for (k, id) in b.opens.iter().enumerate() {
            if !sub.openings.iter().any(|o| &o.id == id) {
                r.add(format!("{at}.opens[{k}]"), format!("no opening {id:?}"));
            }
        }
        if b.extent_rule.trim().is_empty() {
            r.add(
                format!("{at}.extent_rule"),
                "name the damage-extent rule the breach follows",
            );
        }
    }
    if r.count() == 0
        && let Err(e) = sub.flood_case(None)
    {
        r.add("", e);
    }
}

/// The volume two compartments share [m³].
fn overlap(a: &CompartmentSpec, b: &CompartmentSpec) -> f64 {
    let side = |p: [f64; 2], q: [f64; 2]| (p[1].min(q[1]) - p[0].max(q[0])).max(0.0);
    side(a.x, b.x) * side(a.y, b.y) * side(a.z, b.z)
}

/// Whether an opening at `p` over heights `z` lies in (or on) the compartment.
fn touches(c: &CompartmentSpec, p: [f64; 2], z: [f64; 2]) -> bool {
    let within =
        |v: f64, r: [f64; 2]| v >= r[0] - OPENING_TOLERANCE_M && v <= r[1] + OPENING_TOLERANCE_M;
    within(p[0], c.x)
        && within(p[1], c.y)
        && z[1] >= c.z[0] - OPENING_TOLERANCE_M
        && z[0] <= c.z[1] + OPENING_TOLERANCE_M
}

/// Collects problems under the `subdivision.` prefix.
struct Checker<'a> {
    out: &'a mut Vec<Problem>,
    at: &'static str,
}

impl Checker<'_> {
    fn add(&mut self, path: impl AsRef<str>, message: impl Into<String>) {
        let path = path.as_ref();
        self.out.push(Problem {
            path: if path.is_empty() {
                self.at.to_string()
            } else {
                format!("{}.{path}", self.at)
            },
            message: message.into(),
        });
    }

    fn count(&self) -> usize {
        self.out
            .iter()
            .filter(|p| p.path.starts_with(self.at))
            .count()
    }

    /// `lo < v <= hi`.
    fn range(&mut self, path: &str, v: f64, lo: f64, hi: f64) {
        if !(v.is_finite() && v > lo && v <= hi) {
            self.add(path, format!("must be > {lo} and <= {hi}, got {v}"));
        }
    }

    /// `lo <= v[0] < v[1] <= hi`.
    fn interval(&mut self, path: &str, v: [f64; 2], lo: f64, hi: f64) {
        let ok = v.iter().all(|x| x.is_finite()) && v[0] >= lo && v[0] < v[1] && v[1] <= hi;
        if !ok {
            self.add(
                path,
                format!(
                    "must be [low, high] with {lo} <= low < high <= {hi}, got [{}, {}]",
                    v[0], v[1]
                ),
            );
        }
    }
}
