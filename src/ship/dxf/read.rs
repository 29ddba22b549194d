//! A DXF drawing's bytes to flat shapes in the drawing's own coordinates and units:
//! polylines, lines, arcs and circles as point lists (arcs and bulges flattened), texts
//! and block attributes as labelled points. The `dxf` crate parses; this walks the model
//! space, the named blocks (moved by their one INSERT) and the paper-space layouts.

use dxf::entities::{Entity, EntityType};
use dxf::enums::Units;

use crate::geometry::Vec2;
use crate::ship::dxf::finding::{Finding, Source};
use crate::ship::dxf::flatten;

/// One entity of the model space, flattened.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    pub src: Source,
    pub kind: Kind,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// A polyline, line, arc or circle: its points (arcs flattened), and whether the
    /// drawing says it is closed (the last point then does not repeat the first).
    Path { points: Vec<Vec2>, closed: bool },
    /// A TEXT, MTEXT or a block's attribute: its insertion point and its words.
    Text { at: Vec2, text: String },
    /// A block reference (not expanded) and what it is called.
    Block { at: Vec2, name: String },
    /// Anything else (splines, hatches, dimensions, 3D entities …): what it is.
    Other { at: Vec2, what: &'static str },
}

impl Shape {
    /// A point of the shape to report it by.
    pub fn anchor(&self) -> Vec2 {
        match &self.kind {
            Kind::Path { points, .. } => points.first().copied().unwrap_or(Vec2::ZERO),
            Kind::Text { at, .. } | Kind::Block { at, .. } | Kind::Other { at, .. } => *at,
        }
    }
}

/// What a drawing holds for the import: its length unit, its model-space shapes, its
/// blocks and its paper-space layouts.
pub struct Read {
    /// `$INSUNITS`.
    pub units: Units,
    pub shapes: Vec<Shape>,
    /// The named blocks (not the anonymous `*…` ones), each in model-space coordinates
    /// when it is inserted once in the model space, else in its own.
    pub blocks: Vec<Part>,
    /// The paper-space layouts (not `Model`).
    pub layouts: Vec<Part>,
}

/// A block's or a layout's shapes.
pub struct Part {
    pub name: String,
    pub shapes: Vec<Shape>,
    /// For a block, its INSERTs in the model space: the entity and its insertion point.
    pub inserts: Vec<(Source, Vec2)>,
    /// Why the block's one INSERT cannot be applied (an array, a tilted extrusion, a zero
    /// scale), if it cannot.
    pub refusal: Option<String>,
}

/// An INSERT's transform: block point → model-space point (DXF: scale about the block's
/// base point, rotate, move to the insertion point; in the INSERT's OCS).
#[derive(Debug)]
struct Place {
    base: Vec2,
    at: Vec2,
    scale: Vec2,
    cos: f64,
    sin: f64,
    ocs: Ocs,
}

impl Place {
    fn map(&self, p: Vec2) -> Vec2 {
        let d = p - self.base;
        let (x, y) = (d.x * self.scale.x, d.y * self.scale.y);
        let q = Vec2::new(x * self.cos - y * self.sin, x * self.sin + y * self.cos);
        self.ocs.map(self.at + q)
    }

    fn of(i: &dxf::entities::Insert, base: Vec2) -> Result<Place, String> {
        if i.column_count > 1 || i.row_count > 1 {
            return Err(format!(
                "inserted as an array ({} × {}): a deck is one insert",
                i.column_count, i.row_count
            ));
        }
        let ocs = Ocs::new(&i.extrusion_direction)
            .ok_or("inserted with an extrusion off the plan's z axis")?;
        let scale = Vec2::new(i.x_scale_factor, i.y_scale_factor);
        if !(scale.x.is_finite() && scale.y.is_finite() && scale.x != 0.0 && scale.y != 0.0) {
            return Err(format!(
                "inserted with a zero or invalid scale ({}, {})",
                scale.x, scale.y
            ));
        }
        let (sin, cos) = i.rotation.to_radians().sin_cos();
        Ok(Place {
            base,
            at: pt(&i.location),
            scale,
            cos,
            sin,
            ocs,
        })
    }
}

/// Parse `bytes` as a DXF drawing (ASCII or binary) named `file`, flattening arcs to
/// `chord` (drawing units). Refuses a truncated ASCII file (no `0 / EOF` at its end).
pub fn read(
    file: &str,
    bytes: &[u8],
    mut chord: impl FnMut(Units) -> f64,
) -> Result<Read, Box<Finding>> {
    let binary = bytes.starts_with(b"AutoCAD Binary DXF");
    if !binary && !ends_with_eof(bytes) {
        return Err(Box::new(Finding::file(
            file,
            "not a whole DXF file: it does not end with the 0/EOF pair (truncated?)",
        )));
    }
    let drawing = dxf::Drawing::load(&mut &bytes[..])
        .map_err(|e| Box::new(Finding::file(file, format!("not a readable DXF file: {e}"))))?;
    let units = drawing.header.default_drawing_units;
    let tol = chord(units);
    let (paper, model): (Vec<&Entity>, Vec<&Entity>) =
        drawing.entities().partition(|e| e.common.is_in_paper_space);
    let shapes = flat(file, model.iter().copied(), tol, None, None);
    let mut blocks = Vec::new();
    for b in drawing.blocks().filter(|b| !b.name.starts_with('*')) {
        let inserts: Vec<(&Entity, &dxf::entities::Insert)> = model
            .iter()
            .filter_map(|e| match &e.specific {
                EntityType::Insert(i) if i.name.eq_ignore_ascii_case(&b.name) => Some((*e, i)),
                _ => None,
            })
            .collect();
        let mut refusal = None;
        let mut place = None;
        if let [(e, i)] = inserts[..] {
            match Place::of(i, pt(&b.base_point)) {
                Ok(p) => place = Some((p, e.common.layer.as_str())),
                Err(m) => refusal = Some(m),
            }
        }
        // Chords short enough after the insert's scale.
        let tol_here = place.as_ref().map_or(tol, |(p, _)| {
            tol / p.scale.x.abs().max(p.scale.y.abs()).max(1e-12)
        });
        let shapes = flat(
            file,
            b.entities.iter(),
            tol_here,
            place.as_ref().map(|(p, _)| p),
            place.as_ref().map(|(_, l)| *l),
        );
        blocks.push(Part {
            name: b.name.clone(),
            shapes,
            inserts: inserts
                .iter()
                .map(|(e, i)| {
                    let src = Source {
                        file: file.to_string(),
                        layer: e.common.layer.clone(),
                        handle: e.common.handle.as_string(),
                    };
                    (src, pt(&i.location))
                })
                .collect(),
            refusal,
        });
    }
    let mut layouts = Vec::new();
    for o in drawing.objects() {
        let dxf::objects::ObjectType::Layout(l) = &o.specific else {
            continue;
        };
        let record = drawing
            .block_records()
            .find(|r| r.handle == l.__table_record_handle || r.__layout_handle == o.common.handle);
        let Some(record) = record else { continue };
        if record.name.eq_ignore_ascii_case("*Model_Space") {
            continue;
        }
        let mut entities: Vec<&Entity> = drawing
            .blocks()
            .filter(|b| b.name.eq_ignore_ascii_case(&record.name))
            .flat_map(|b| b.entities.iter())
            .collect();
        if record.name.eq_ignore_ascii_case("*Paper_Space") {
            entities.extend(paper.iter().copied());
        }
        layouts.push(Part {
            name: l.layout_name.clone(),
            shapes: flat(file, entities.into_iter(), tol, None, None),
            inserts: Vec::new(),
            refusal: None,
        });
    }
    Ok(Read {
        units,
        shapes,
        blocks,
        layouts,
    })
}

/// The shapes of `entities`, moved by `place` (an INSERT's transform), the ones on layer
/// `0` taking the layer `layer0` (the INSERT's), as CAD draws them.
fn flat<'a>(
    file: &str,
    entities: impl Iterator<Item = &'a Entity>,
    tol: f64,
    place: Option<&Place>,
    layer0: Option<&str>,
) -> Vec<Shape> {
    let mut shapes = Vec::new();
    for e in entities {
        let layer = match layer0 {
            Some(l) if e.common.layer == "0" => l.to_string(),
            _ => e.common.layer.clone(),
        };
        let src = Source {
            file: file.to_string(),
            layer,
            handle: e.common.handle.as_string(),
        };
        let kinds =
            shape(e, tol).unwrap_or_else(|(at, what)| vec![(None, Kind::Other { at, what })]);
        shapes.extend(kinds.into_iter().map(|(layer, kind)| Shape {
            src: Source {
                layer: layer.unwrap_or_else(|| src.layer.clone()),
                ..src.clone()
            },
            kind: match place {
                Some(p) => moved(kind, p),
                None => kind,
            },
        }));
    }
    shapes
}

fn moved(kind: Kind, p: &Place) -> Kind {
    match kind {
        Kind::Path { points, closed } => Kind::Path {
            points: points.into_iter().map(|q| p.map(q)).collect(),
            closed,
        },
        Kind::Text { at, text } => Kind::Text {
            at: p.map(at),
            text,
        },
        Kind::Block { at, name } => Kind::Block {
            at: p.map(at),
            name,
        },
        Kind::Other { at, what } => Kind::Other {
            at: p.map(at),
            what,
        },
    }
}

/// Whether the last code/value pair of an ASCII DXF is `0` / `EOF`.
fn ends_with_eof(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(&bytes[bytes.len().saturating_sub(64)..]);
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty()).rev();
    lines.next() == Some("EOF") && lines.next() == Some("0")
}

/// Maps points of an entity's object coordinate system to the plan (world x, y). Plans
/// are drawn in the x–y plane, extruded along +z or, mirrored, along −z; anything else is
/// not a plan.
#[derive(Debug)]
struct Ocs {
    mirrored: bool,
}

impl Ocs {
    fn new(normal: &dxf::Vector) -> Option<Self> {
        // Flat within 1e-6 rad: a normal tilted further is a 3D entity, not a plan.
        let flat = normal.x.abs() < 1e-6 && normal.y.abs() < 1e-6;
        (flat && normal.z != 0.0).then_some(Ocs {
            mirrored: normal.z < 0.0,
        })
    }
    /// The arbitrary-axis rule for a normal of (0, 0, −1) gives x_ocs = −x_world.
    fn map(&self, p: Vec2) -> Vec2 {
        if self.mirrored {
            Vec2::new(-p.x, p.y)
        } else {
            p
        }
    }
}

type Flat = Vec<(Option<String>, Kind)>;

fn pt(p: &dxf::Point) -> Vec2 {
    Vec2::new(p.x, p.y)
}

fn not_plan(at: Vec2) -> (Vec2, &'static str) {
    (at, "entity extruded off the plan's z axis")
}

/// The shapes of one entity (an INSERT gives itself and its attributes, on its layer),
/// each with its own layer when it is not the entity's; or, for what is not plan
/// geometry, a point and what it is.
fn shape(e: &Entity, tol: f64) -> Result<Flat, (Vec2, &'static str)> {
    let path = |points: Vec<Vec2>, closed| vec![(None, Kind::Path { points, closed })];
    Ok(match &e.specific {
        EntityType::Line(l) => path(vec![pt(&l.p1), pt(&l.p2)], false),
        EntityType::LwPolyline(p) => {
            let ocs = Ocs::new(&p.extrusion_direction)
                .ok_or_else(|| not_plan(first_lw(p).unwrap_or(Vec2::ZERO)))?;
            let v: Vec<(Vec2, f64)> = p
                .vertices
                .iter()
                .map(|v| (Vec2::new(v.x, v.y), v.bulge))
                .collect();
            let pts = with_bulges(&v, p.is_closed(), tol);
            path(pts.into_iter().map(|q| ocs.map(q)).collect(), p.is_closed())
        }
        EntityType::Polyline(p) => {
            let v: Vec<(Vec2, f64)> = p.vertices().map(|v| (pt(&v.location), v.bulge)).collect();
            let at = v.first().map_or(Vec2::ZERO, |v| v.0);
            if p.is_3d_polyline() || p.is_3d_polygon_mesh() || p.is_polyface_mesh() {
                return Err((at, "3D polyline or mesh"));
            }
            let ocs = Ocs::new(&p.normal).ok_or_else(|| not_plan(at))?;
            let pts = with_bulges(&v, p.is_closed(), tol);
            path(pts.into_iter().map(|q| ocs.map(q)).collect(), p.is_closed())
        }
        EntityType::Circle(c) => {
            let ocs = Ocs::new(&c.normal).ok_or_else(|| not_plan(pt(&c.center)))?;
            let ring = flatten::circle(pt(&c.center), c.radius, tol);
            path(ring.into_iter().map(|q| ocs.map(q)).collect(), true)
        }
        EntityType::Arc(a) => {
            let ocs = Ocs::new(&a.normal).ok_or_else(|| not_plan(pt(&a.center)))?;
            let (a0, a1) = (a.start_angle.to_radians(), a.end_angle.to_radians());
            let mut sweep = (a1 - a0).rem_euclid(std::f64::consts::TAU);
            if sweep < 1e-12 {
                sweep = std::f64::consts::TAU;
            }
            let pts = flatten::arc(pt(&a.center), a.radius, a0, sweep, tol);
            path(pts.into_iter().map(|q| ocs.map(q)).collect(), false)
        }
        EntityType::Text(t) => vec![(
            None,
            Kind::Text {
                at: pt(&t.location),
                text: t.value.trim().to_string(),
            },
        )],
        EntityType::MText(t) => vec![(
            None,
            Kind::Text {
                at: pt(&t.insertion_point),
                text: plain_mtext(&t.text),
            },
        )],
        EntityType::Insert(i) => {
            let mut out = vec![(
                None,
                Kind::Block {
                    at: pt(&i.location),
                    name: i.name.clone(),
                },
            )];
            out.extend(i.attributes().map(|a| {
                (
                    None,
                    Kind::Text {
                        at: pt(&a.location),
                        text: a.value.trim().to_string(),
                    },
                )
            }));
            out
        }
        other => vec![(
            None,
            Kind::Other {
                at: Vec2::ZERO,
                what: type_name(other),
            },
        )],
    })
}

fn first_lw(p: &dxf::entities::LwPolyline) -> Option<Vec2> {
    p.vertices.first().map(|v| Vec2::new(v.x, v.y))
}

/// A polyline's points with its bulges flattened; a closed one's closing segment (from
/// the last vertex back to the first, with the last vertex's bulge) is flattened too,
/// without repeating the first point.
fn with_bulges(v: &[(Vec2, f64)], closed: bool, tol: f64) -> Vec<Vec2> {
    let Some(&(first, _)) = v.first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    let n = v.len();
    let segments = if closed { n } else { n - 1 };
    for i in 0..segments {
        let (p0, b) = v[i];
        let p1 = v[(i + 1) % n].0;
        out.extend(flatten::bulge(p0, p1, b, tol));
    }
    if closed && out.len() > 1 {
        out.pop(); // the first point again
    }
    out
}

/// MTEXT without its inline formatting: `{\fArial;D4}` → `D4`, `\P` (paragraph) → space.
fn plain_mtext(s: &str) -> String {
    let mut out = String::new();
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '{' | '}' => {}
            '\\' => match chars.next() {
                Some('P') => out.push(' '),
                Some('\\') => out.push('\\'),
                Some('{') => out.push('{'),
                Some('}') => out.push('}'),
                // \f…; \H…; \C…; and the like run to a semicolon.
                Some(c) if c.is_ascii_alphabetic() && "fFHCcTQAWp".contains(c) => {
                    for d in chars.by_ref() {
                        if d == ';' {
                            break;
                        }
                    }
                }
                _ => {}
            },
            c => out.push(c),
        }
    }
    out.trim().to_string()
}

fn type_name(e: &EntityType) -> &'static str {
    match e {
        EntityType::Spline(_) => "SPLINE",
        EntityType::Ellipse(_) => "ELLIPSE",
        EntityType::Solid(_) => "SOLID",
        EntityType::ModelPoint(_) => "POINT",
        EntityType::MLine(_) => "MLINE",
        EntityType::Leader(_) => "LEADER",
        EntityType::RotatedDimension(_)
        | EntityType::RadialDimension(_)
        | EntityType::DiameterDimension(_)
        | EntityType::AngularThreePointDimension(_)
        | EntityType::OrdinateDimension(_) => "DIMENSION",
        EntityType::Face3D(_) => "3DFACE",
        _ => "entity of another type",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_insert_scales_about_the_base_point_turns_and_moves() {
        let i = dxf::entities::Insert {
            location: dxf::Point::new(100.0, 50.0, 0.0),
            rotation: 90.0,
            x_scale_factor: 2.0,
            y_scale_factor: -1.0,
            ..Default::default()
        };
        let p = Place::of(&i, Vec2::new(5.0, 5.0)).unwrap();
        // (6, 7) − base = (1, 2); scaled (2, −2); turned 90° (2, 2); moved (102, 52).
        let q = p.map(Vec2::new(6.0, 7.0));
        assert!((q - Vec2::new(102.0, 52.0)).norm() < 1e-12, "{q:?}");
        let array = dxf::entities::Insert {
            column_count: 3,
            ..Default::default()
        };
        assert!(Place::of(&array, Vec2::ZERO).unwrap_err().contains("array"));
        let flat = dxf::entities::Insert {
            y_scale_factor: 0.0,
            ..Default::default()
        };
        assert!(Place::of(&flat, Vec2::ZERO).is_err());
    }

    #[test]
    fn mtext_loses_its_formatting() {
        assert_eq!(plain_mtext(r"{\fArial|b0;D4}"), "D4");
        assert_eq!(plain_mtext(r"TO\PD5"), "TO D5");
    }

    #[test]
    fn a_truncated_file_is_refused_with_a_reason() {
        let e = read("x.dxf", b"  0\nSECTION\n  2\nENTITIES\n  0\nLINE\n", |_| {
            1.0
        })
        .err();
        assert!(e.unwrap().message.contains("truncated"));
        assert!(ends_with_eof(b"  0\r\nEOF\r\n"));
        assert!(!ends_with_eof(b""));
    }

    #[test]
    fn a_closed_polyline_with_bulges_does_not_repeat_its_first_point() {
        let sq = [
            (Vec2::new(0.0, 0.0), 0.0),
            (Vec2::new(1.0, 0.0), 0.0),
            (Vec2::new(1.0, 1.0), 0.0),
        ];
        assert_eq!(with_bulges(&sq, true, 0.01).len(), 3);
        assert_eq!(with_bulges(&sq, false, 0.01).len(), 3);
        let round_end = [(Vec2::new(0.0, 0.0), 0.0), (Vec2::new(1.0, 0.0), 1.0)];
        let pts = with_bulges(&round_end, true, 0.01);
        assert!(pts.len() > 4 && pts[0] == Vec2::ZERO);
    }
}
