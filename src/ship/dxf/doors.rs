//! A door line across the wall between two walkable outlines becomes a door strip: the
//! rectangle from the line's width swept across the wall to the outline on either
//! side, touching both, so the ship file joins them (areas that touch join).

use crate::geometry::{Segment, Vec2};
use crate::ship::layout::Area;

/// The thickest wall a door line may cross [m]: steel and cabin bulkheads are well under
/// this; a deeper gap is a passage and should be drawn as walkable.
pub const MAX_DOOR_DEPTH: f64 = 1.0;

/// Distance along the ray from `o` in direction `d` (unit) to where it first enters the
/// walkable area, within [`MAX_DOOR_DEPTH`]: the nearest ring edge past which it is
/// walkable (a door line drawn on one room's edge enters that room at 0).
fn reach(areas: &[Area], o: Vec2, d: Vec2) -> Option<f64> {
    let ray = Segment::new(o, o + d * MAX_DOOR_DEPTH);
    let mut hits: Vec<f64> = Vec::new();
    for a in areas {
        for r in std::iter::once(&a.outer).chain(&a.holes) {
            for e in crate::geometry::ring_edges(r) {
                if !ray.intersects(&e) {
                    continue;
                }
                let g = e.b - e.a;
                let den = d.cross(g);
                if den.abs() > 1e-12 {
                    hits.push((e.a - o).cross(g) / den);
                }
            }
        }
    }
    hits.sort_by(f64::total_cmp);
    // 0.1 mm past the edge: inside the area beyond, far below any wall thickness.
    hits.into_iter()
        .find(|&t| crate::ship::validate::in_walkable(areas, o + d * (t + 1e-4)))
}

/// The door strip of `door` (a line across the opening, ship frame).
pub fn strip(areas: &[Area], door: &Segment) -> Result<Area, String> {
    let along = (door.b - door.a).normalized();
    if along == Vec2::ZERO {
        return Err("door line has no length".into());
    }
    let n = along.perp();
    let m = door.midpoint();
    let (Some(fwd), Some(back)) = (reach(areas, m, n), reach(areas, m, n * -1.0)) else {
        return Err(format!(
            "door line has no walkable outline within {MAX_DOOR_DEPTH} m on one of its sides"
        ));
    };
    let (p, q) = (n * fwd, n * -back);
    if fwd + back < 1e-6 {
        return Err("door line lies inside one walkable outline; it needs no door".into());
    }
    Ok(Area {
        outer: vec![door.a + q, door.b + q, door.b + p, door.a + p],
        holes: Vec::new(),
        surface: Default::default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Area {
        Area {
            outer: vec![
                Vec2::new(x0, y0),
                Vec2::new(x1, y0),
                Vec2::new(x1, y1),
                Vec2::new(x0, y1),
            ],
            holes: vec![],
            surface: Default::default(),
        }
    }

    #[test]
    fn a_door_in_a_wall_spans_the_wall_and_touches_both_rooms() {
        // Cabin below y = 4, corridor above y = 4.1; the door line in the wall's middle.
        let areas = [rect(0.0, 0.0, 3.0, 4.0), rect(0.0, 4.1, 12.0, 5.5)];
        let door = Segment::new(Vec2::new(1.0, 4.05), Vec2::new(2.0, 4.05));
        let s = strip(&areas, &door).unwrap();
        let area = crate::geometry::ring_area(&s.outer).abs();
        assert!((area - 0.1).abs() < 1e-9, "{area}");
        assert!(s.outer.iter().any(|p| (p.y - 4.0).abs() < 1e-9));
        assert!(s.outer.iter().any(|p| (p.y - 4.1).abs() < 1e-9));
        let far = Segment::new(Vec2::new(20.0, 4.05), Vec2::new(21.0, 4.05));
        assert!(strip(&areas, &far).is_err());
        // Drawn on the cabin's wall face instead: the same strip.
        let on_face = Segment::new(Vec2::new(1.0, 4.0), Vec2::new(2.0, 4.0));
        let s = strip(&areas, &on_face).unwrap();
        assert!((crate::geometry::ring_area(&s.outer).abs() - 0.1).abs() < 1e-9);
    }
}
