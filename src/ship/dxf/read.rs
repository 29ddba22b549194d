//! A DXF drawing's bytes to flat shapes in the drawing's own coordinates and units:
//! polylines, lines, arcs and circles as point lists (arcs and bulges flattened), texts
//! and block attributes as labelled points. The `dxf` crate parses; this only walks the
//! model space.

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

/// What a drawing holds for the import: its length unit and its model-space shapes.
pub struct Read {
    /// `$INSUNITS`.
    pub units: Units,
    pub shapes: Vec<Shape>,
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
    let mut shapes = Vec::new();
    for e in drawing.entities() {
        if e.common.is_in_paper_space {
            continue;
        }
        let src = Source {
            file: file.to_string(),
            layer: e.common.layer.clone(),
            handle: e.common.handle.as_string(),
        };
        let kinds =
            shape(e, tol).unwrap_or_else(|(at, what)| vec![(None, Kind::Other { at, what })]);
        shapes.extend(kinds.into_iter().map(|(layer, kind)| Shape {
            src: Source {
                layer: layer.unwrap_or_else(|| src.layer.clone()),
                ..src.clone()
            },
            kind,
        }));
    }
    Ok(Read { units, shapes })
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
