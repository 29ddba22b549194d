//! A ship from its general-arrangement drawings (DXF): one deck per drawing, or per
//! region of one drawing's model space, from walkable outlines, obstacles, exits, doors
//! and stairs on their layers (`layer_map`). Pure: the caller reads the files and passes
//! their bytes. Every problem says where it is (file, layer, handle, drawing
//! coordinates); the ship made must then pass `check::check`, whose problems are traced
//! back to the entities too. `docs/ship-format.md`, "Importing DXF".

mod deck;
mod doors;
mod finding;
mod flatten;
pub mod layer_map;
mod outline;
mod read;
mod stairs;

use dxf::enums::Units;

pub use deck::EXIT_TOLERANCE;
pub use doors::MAX_DOOR_DEPTH;
pub use finding::{Finding, Findings};
pub use layer_map::LayerMap;
pub use outline::CLOSE_TOLERANCE;

use crate::geometry::Vec2;
use crate::ship::check;
use crate::ship::layout::Ship;
use crate::ship::validate::Problems;
use deck::{DeckDraft, DeckInfo};
use finding::Source;
use layer_map::{DeckSpec, Frame};
use read::Shape;

/// Largest distance between an arc (or circle, or polyline bulge) and its chords [m]: a
/// twentieth of a body's radius (0.25–0.35 m), so walls sit where drawn for the crowd,
/// and the walkable area of a 2 m radius lounge is short by < 0.7 %.
pub const CHORD_ERROR: f64 = 0.01;

/// A length unit a drawing may be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    Millimetre,
    Centimetre,
    Metre,
}

impl Unit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            Unit::Millimetre => 0.001,
            Unit::Centimetre => 0.01,
            Unit::Metre => 1.0,
        }
    }

    /// `mm`, `cm` or `m`.
    pub fn name(self) -> &'static str {
        match self {
            Unit::Millimetre => "mm",
            Unit::Centimetre => "cm",
            Unit::Metre => "m",
        }
    }

    /// From its name (`mm`, `cm` or `m`).
    pub fn parse(s: &str) -> Result<Unit, String> {
        match s {
            "mm" => Ok(Unit::Millimetre),
            "cm" => Ok(Unit::Centimetre),
            "m" => Ok(Unit::Metre),
            _ => Err(format!("units: mm, cm or m, got {s:?}")),
        }
    }

    /// The unit of `$INSUNITS`, if it is one of these.
    fn of(u: Units) -> Option<Unit> {
        match u {
            Units::Millimeters => Some(Unit::Millimetre),
            Units::Centimeters => Some(Unit::Centimetre),
            Units::Meters => Some(Unit::Metre),
            _ => None,
        }
    }
}

/// One drawing: its name (for the messages; the layer map's `decks[].file` matches its
/// last path component) and its bytes.
pub struct Drawing<'a> {
    pub name: &'a str,
    pub bytes: &'a [u8],
}

/// How to read the drawings.
#[derive(Clone, Debug, Default)]
pub struct Options {
    pub map: LayerMap,
    /// The unit of drawings whose `$INSUNITS` is 0 (unitless); given for a drawing that
    /// names its unit, it overrides it (with a note).
    pub units: Option<Unit>,
    /// Deck heights [m], one per deck in order: override the map's.
    pub deck_z: Vec<f64>,
}

/// A ship made from drawings, with the notes on what was mended.
#[derive(Debug)]
pub struct Imported {
    pub ship: Ship,
    pub summary: check::ShipSummary,
    pub notes: Vec<Finding>,
}

/// The last path component of a file name, without its extension.
fn stem(name: &str) -> &str {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    base.rsplit_once('.').map_or(base, |(s, _)| s)
}

fn base(name: &str) -> &str {
    name.rsplit(['/', '\\']).next().unwrap_or(name)
}

/// A deck to build: which drawing, which spec.
struct Planned {
    drawing: usize,
    /// Its index in the map's `decks`, if the map names it.
    index: Option<usize>,
    spec: DeckSpec,
}

impl Planned {
    /// Whether it is (a region of) the model space, not a block or a layout.
    fn in_model_space(&self) -> bool {
        self.spec.block.is_none() && self.spec.layout.is_none()
    }

    /// The layer map's path of one of its fields (`decks[1].block`).
    fn path(&self, field: &str) -> String {
        match self.index {
            Some(k) => format!("layer map decks[{k}].{field}"),
            None => format!("deck {:?}: {field}", self.spec.id),
        }
    }
}

/// Which decks the drawings hold, in ship order.
fn plan(drawings: &[Drawing], opts: &Options, f: &mut Findings) -> Vec<Planned> {
    let first = drawings.first().map_or("", |d| d.name);
    let mut out: Vec<Planned> = if opts.map.decks.is_empty() {
        drawings
            .iter()
            .enumerate()
            .map(|(i, d)| Planned {
                drawing: i,
                index: None,
                spec: DeckSpec {
                    id: stem(d.name).to_string(),
                    name: String::new(),
                    z: (drawings.len() == 1).then_some(0.0),
                    file: None,
                    region: None,
                    block: None,
                    layout: None,
                    origin: None,
                },
            })
            .collect()
    } else {
        let mut v = Vec::new();
        for (k, s) in opts.map.decks.iter().enumerate() {
            let drawing = match &s.file {
                None if drawings.len() == 1 => Some(0),
                None => None,
                Some(file) => drawings.iter().position(|d| base(d.name) == base(file)),
            };
            let given = [
                ("region", s.region.is_some()),
                ("block", s.block.is_some()),
                ("layout", s.layout.is_some()),
            ];
            if given.iter().filter(|(_, g)| *g).count() > 1 {
                let keys: Vec<&str> = given.iter().filter(|(_, g)| *g).map(|(k, _)| *k).collect();
                f.problem(
                    Finding::file(
                        first,
                        format!(
                            "layer map decks[{k}] ({:?}): give one of \"region\", \"block\" \
                             and \"layout\", not {}",
                            s.id,
                            keys.join(" and ")
                        ),
                    )
                    .mended_by("layers"),
                );
                continue;
            }
            match drawing {
                Some(drawing) => v.push(Planned {
                    drawing,
                    index: Some(k),
                    spec: s.clone(),
                }),
                None => f.problem(
                    Finding::file(
                        first,
                        format!(
                            "layer map decks[{k}] ({:?}): {}",
                            s.id,
                            match &s.file {
                                None =>
                                    "name its drawing in \"file\" (several drawings given)".into(),
                                Some(file) => format!("no drawing {file:?} given"),
                            }
                        ),
                    )
                    .mended_by("layers"),
                ),
            }
        }
        v
    };
    if !opts.deck_z.is_empty() {
        if opts.deck_z.len() != out.len() {
            f.problem(
                Finding::file(
                    first,
                    format!(
                        "--deck-z: {} heights for {} decks (one per deck, in order)",
                        opts.deck_z.len(),
                        out.len()
                    ),
                )
                .mended_by("deck_z"),
            );
        } else {
            for (p, &z) in out.iter_mut().zip(&opts.deck_z) {
                p.spec.z = Some(z);
            }
        }
    }
    for (i, d) in drawings.iter().enumerate() {
        let n = out.iter().filter(|p| p.drawing == i).count();
        let ms = |p: &&Planned| p.drawing == i && p.in_model_space();
        let n_ms = out.iter().filter(ms).count();
        if n == 0 {
            f.problem(
                Finding::file(d.name, "the layer map names no deck in this drawing")
                    .mended_by("layers"),
            );
        } else if n_ms > 1 && out.iter().filter(ms).any(|p| p.spec.region.is_none()) {
            let n = n_ms;
            f.problem(
                Finding::file(
                    d.name,
                    format!(
                        "{n} decks in this drawing's model space: give each a \"region\" (or \
                         a \"block\" or \"layout\") in the layer map"
                    ),
                )
                .mended_by("layers"),
            );
        }
    }
    for p in &out {
        if p.spec.z.is_none() {
            f.problem(
                Finding::file(
                    drawings[p.drawing].name,
                    format!(
                        "deck {:?} has no height: give --deck-z (one per deck) or the map's \
                     decks[].z",
                        p.spec.id
                    ),
                )
                .mended_by("deck_z"),
            );
        }
    }
    out.retain(|p| p.spec.z.is_some());
    out
}

/// The block or layout `name` (compared without case, as CAD does) of the drawing
/// `file`; or a problem at the layer map's `path`, listing the ones there are.
fn find_part<'a>(
    parts: &'a [read::Part],
    name: &str,
    file: &str,
    path: &str,
    f: &mut Findings,
) -> Option<&'a read::Part> {
    let found = parts.iter().find(|p| p.name.eq_ignore_ascii_case(name));
    if found.is_none() {
        let names: Vec<String> = parts.iter().map(|p| format!("{:?}", p.name)).collect();
        f.problem(
            Finding::file(
                file,
                format!(
                    "{path}: no {} {name:?} in this drawing (it has {})",
                    if path.ends_with("block") {
                        "block"
                    } else {
                        "layout"
                    },
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                ),
            )
            .mended_by("layers"),
        );
    }
    found
}

/// Unknown layers of a drawing: one problem per layer, at its first entity.
fn unknown_layers<'a>(shapes: impl Iterator<Item = &'a Shape>, map: &LayerMap, f: &mut Findings) {
    let mut seen: Vec<(&str, usize, &Shape)> = Vec::new();
    for s in shapes {
        if map.role(&s.src.layer).is_some() || map.ignored(&s.src.layer) {
            continue;
        }
        match seen.iter_mut().find(|(l, _, _)| *l == s.src.layer) {
            Some(e) => e.1 += 1,
            None => seen.push((&s.src.layer, 1, s)),
        }
    }
    for (layer, n, s) in seen {
        f.problem(Finding::entity(
            &s.src,
            s.anchor(),
            format!(
                "unknown layer {layer:?} ({n} entities): rename it to a role in the layer map, \
                 or list it in the map's \"ignore\""
            ),
        ));
    }
}

/// Make a ship from `drawings`. Fails with every problem found (and the notes so far);
/// succeeds only with a ship that passes `check::check`.
pub fn import(drawings: &[Drawing], opts: &Options) -> Result<Imported, Findings> {
    import_checked(drawings, opts, check::check)
}

/// [`import`] with the ship check of the caller's choice (the service's, within its
/// budget).
pub fn import_checked(
    drawings: &[Drawing],
    opts: &Options,
    check: impl FnOnce(&Ship) -> Result<check::ShipSummary, Problems>,
) -> Result<Imported, Findings> {
    let mut f = Findings::default();
    let first = drawings.first().map_or("", |d| d.name);
    if drawings.is_empty() {
        f.problem(Finding::file("", "no drawings given"));
        return Err(f);
    }
    let (bow, port) = match opts.map.axes() {
        Ok(a) => a,
        Err(m) => {
            f.problem(Finding::file(first, format!("layer map: {m}")).mended_by("layers"));
            return Err(f);
        }
    };
    let planned = plan(drawings, opts, &mut f);
    let mut drafts: Vec<DeckDraft> = Vec::new();
    for (i, d) in drawings.iter().enumerate() {
        let mut unit = None;
        let got = read::read(d.name, d.bytes, |u| {
            unit = opts.units.or(Unit::of(u));
            CHORD_ERROR / unit.map_or(1.0, Unit::metres)
        });
        let r = match got {
            Ok(r) => r,
            Err(e) => {
                f.problem(*e);
                continue;
            }
        };
        let Some(unit) = unit else {
            f.problem(
                Finding::file(
                    d.name,
                    format!(
                        "the drawing's $INSUNITS is {:?} ({}): give --units mm, cm or m",
                        r.units, r.units as i32
                    ),
                )
                .mended_by("units"),
            );
            continue;
        };
        if let Some(given) = opts.units
            && Unit::of(r.units).is_some_and(|own| own != given)
        {
            f.note(Finding::file(
                d.name,
                format!(
                    "--units {given:?} overrides the drawing's $INSUNITS ({:?})",
                    r.units
                ),
            ));
        }
        let mine: Vec<&Planned> = planned.iter().filter(|p| p.drawing == i).collect();
        // The INSERTs of the decks' blocks (and their attributes) are those decks, not
        // model-space entities.
        let deck_block = |s: &Shape| {
            r.blocks.iter().any(|b| {
                b.inserts.iter().any(|(src, _)| src.handle == s.src.handle)
                    && mine.iter().any(|p| {
                        p.spec
                            .block
                            .as_ref()
                            .is_some_and(|n| n.eq_ignore_ascii_case(&b.name))
                    })
            })
        };
        let model: Vec<&Shape> = r.shapes.iter().filter(|s| !deck_block(s)).collect();
        unknown_layers(model.iter().copied(), &opts.map, &mut f);
        let mut placed = vec![false; model.len()];
        for p in &mine {
            let origin = p.spec.origin.unwrap_or(opts.map.origin);
            let frame = Frame {
                scale: unit.metres(),
                origin: Vec2::from(origin),
                bow,
                port,
            };
            let shapes: Vec<&Shape> = if let Some(name) = &p.spec.block {
                let Some(part) = find_part(&r.blocks, name, d.name, &p.path("block"), &mut f)
                else {
                    continue;
                };
                if part.inserts.len() > 1 {
                    let (src, at) = &part.inserts[1];
                    f.problem(
                        Finding::entity(
                            src,
                            *at,
                            format!(
                                "{}: block {:?} is inserted {} times in the model space; a \
                                 deck is one INSERT of its block (or none)",
                                p.path("block"),
                                part.name,
                                part.inserts.len()
                            ),
                        )
                        .mended_by("layers"),
                    );
                    continue;
                }
                if let Some(why) = &part.refusal {
                    let (src, at) = &part.inserts[0];
                    f.problem(Finding::entity(
                        src,
                        *at,
                        format!("block {:?} {why}", part.name),
                    ));
                    continue;
                }
                unknown_layers(part.shapes.iter(), &opts.map, &mut f);
                part.shapes.iter().collect()
            } else if let Some(name) = &p.spec.layout {
                let Some(part) = find_part(&r.layouts, name, d.name, &p.path("layout"), &mut f)
                else {
                    continue;
                };
                unknown_layers(part.shapes.iter(), &opts.map, &mut f);
                part.shapes.iter().collect()
            } else {
                model
                    .iter()
                    .enumerate()
                    .filter(|(k, s)| {
                        let inside = p.spec.region.is_none_or(|[a, b]| {
                            let q = s.anchor();
                            (q.x - a[0]) * (q.x - b[0]) <= 0.0 && (q.y - a[1]) * (q.y - b[1]) <= 0.0
                        });
                        if inside {
                            placed[*k] = true;
                        }
                        inside
                    })
                    .map(|(_, s)| *s)
                    .collect()
            };
            let info = DeckInfo {
                id: p.spec.id.clone(),
                name: p.spec.name.clone(),
                z: p.spec.z.unwrap_or(0.0),
            };
            drafts.push(deck::build(info, &shapes, &opts.map, frame, &mut f));
        }
        if !mine.is_empty() {
            let regions = mine.iter().any(|p| p.in_model_space());
            for (s, _) in model.iter().zip(&placed).filter(|(_, p)| !**p) {
                if opts.map.role(&s.src.layer).is_some() {
                    f.problem(Finding::entity(
                        &s.src,
                        s.anchor(),
                        if regions {
                            "entity lies in no deck's region (its first point decides)"
                        } else {
                            "entity lies in the model space, where no deck is (the decks of \
                             this drawing are blocks or layouts)"
                        },
                    ));
                }
            }
        }
    }
    let stairs = stairs::join(&drafts, &mut f);
    if !f.problems.is_empty() {
        return Err(f);
    }
    let mut sources: Vec<(String, Source, Vec2)> = Vec::new();
    for (i, d) in drafts.iter().enumerate() {
        for (path, src, at) in &d.sources {
            sources.push((format!("decks[{i}].{path}"), src.clone(), *at));
        }
    }
    for (k, (_, src, at)) in stairs.iter().enumerate() {
        sources.push((format!("stairs[{k}]"), src.clone(), *at));
    }
    let ship = Ship {
        name: opts
            .map
            .name
            .clone()
            .unwrap_or_else(|| stem(first).to_string()),
        decks: drafts.into_iter().map(|d| d.deck).collect(),
        stairs: stairs.into_iter().map(|(s, _, _)| s).collect(),
        vertical_zones: Vec::new(),
        subdivision: None,
        muster: None,
    };
    match check(&ship) {
        Ok(summary) => Ok(Imported {
            ship,
            summary,
            notes: f.notes,
        }),
        Err(problems) => {
            for p in problems.0 {
                f.problem(traced(&p, &sources, first));
            }
            Err(f)
        }
    }
}

/// A ship check's problem, said of the entity its element was made of.
fn traced(
    p: &crate::ship::validate::Problem,
    sources: &[(String, Source, Vec2)],
    first: &str,
) -> Finding {
    let owner = sources
        .iter()
        .filter(|(path, _, _)| {
            p.path == *path
                || p.path.starts_with(&format!("{path}."))
                || p.path.starts_with(&format!("{path}["))
        })
        .max_by_key(|(path, _, _)| path.len());
    let mut out = match owner {
        Some((_, src, at)) => Finding::entity(src, *at, p.message.clone()),
        None => Finding::file(first, p.message.clone()),
    };
    out.path = Some(p.path.clone());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_units() {
        assert_eq!(stem("/a/b/deck3.dxf"), "deck3");
        assert_eq!(base("C:\\plans\\deck3.dxf"), "deck3.dxf");
        assert_eq!(Unit::parse("mm"), Ok(Unit::Millimetre));
        assert!(Unit::parse("ft").is_err());
    }

    #[test]
    fn garbage_and_empty_input_are_problems_not_panics() {
        for bytes in [
            &b""[..],
            b"\0\0\0",
            b"0\nEOF\n",
            b"  0\nSECTION\n  2\nHEADER\n  0\nEOF\n",
        ] {
            let d = Drawing {
                name: "x.dxf",
                bytes,
            };
            let r = import(&[d], &Options::default());
            assert!(r.is_err());
        }
    }
}
