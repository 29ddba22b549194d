//! Arcs, circles and polyline bulges as chords whose sagitta stays within a given chord
//! error. The chord points lie on the arc (the polygon is inscribed).

use std::f64::consts::TAU;

use crate::geometry::Vec2;

/// Most chords for one arc: bounds the work on a huge radius or a tiny tolerance.
const MAX_CHORDS: usize = 1024;

/// Chords needed for `sweep` [rad] of a circle of radius `r` so that no chord's sagitta
/// r (1 − cos(φ/2)) exceeds `tol` (same units as `r`).
fn chords(r: f64, sweep: f64, tol: f64) -> usize {
    let sweep = sweep.abs();
    if !(r.is_finite() && sweep.is_finite() && tol > 0.0) || r <= tol {
        return 4.max((sweep / TAU * 4.0).ceil() as usize).min(MAX_CHORDS);
    }
    let phi = 2.0 * (1.0 - tol / r).acos();
    ((sweep / phi).ceil() as usize).clamp(1, MAX_CHORDS)
}

/// Points of the arc from angle `a0` through `sweep` (radians, > 0 counter-clockwise),
/// both ends included.
pub fn arc(center: Vec2, r: f64, a0: f64, sweep: f64, tol: f64) -> Vec<Vec2> {
    let n = chords(r, sweep, tol);
    (0..=n)
        .map(|k| {
            let a = a0 + sweep * k as f64 / n as f64;
            center + Vec2::new(a.cos(), a.sin()) * r
        })
        .collect()
}

/// A full circle as a ring (no repeated end point), counter-clockwise.
pub fn circle(center: Vec2, r: f64, tol: f64) -> Vec<Vec2> {
    let mut pts = arc(center, r, 0.0, TAU, tol);
    pts.pop();
    pts
}

/// The points after `p0` of the polyline segment `p0`→`p1` with `bulge` (tan of a
/// quarter of the included angle; > 0 counter-clockwise), `p1` included.
pub fn bulge(p0: Vec2, p1: Vec2, bulge: f64, tol: f64) -> Vec<Vec2> {
    let d = p1 - p0;
    let c = d.norm();
    // A bulge this small is a straight segment to far below any tolerance here
    // (sagitta = bulge · c / 2).
    if !bulge.is_finite() || bulge.abs() * c < 1e-12 || c < 1e-12 {
        return vec![p1];
    }
    let theta = 4.0 * bulge.atan();
    // Centre on the left of p0→p1 for a counter-clockwise arc of less than half a turn.
    let center = (p0 + p1) * 0.5 + (d * (1.0 / c)).perp() * (c / 2.0 / (theta / 2.0).tan());
    let r = (p0 - center).norm();
    let a0 = (p0.y - center.y).atan2(p0.x - center.x);
    let mut pts = arc(center, r, a0, theta, tol);
    pts.remove(0);
    // The last point is p1 up to rounding; use the drawing's own.
    if let Some(last) = pts.last_mut() {
        *last = p1;
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::ring_area;

    #[test]
    fn a_circle_keeps_its_chord_error_and_its_area_within_it() {
        let tol = 0.01;
        let r = 2.0;
        let ring = circle(Vec2::ZERO, r, tol);
        let n = ring.len() as f64;
        let sagitta = r * (1.0 - (std::f64::consts::PI / n).cos());
        assert!(sagitta <= tol && sagitta > tol / 2.0, "{sagitta}");
        let exact = std::f64::consts::PI * r * r;
        // Lost area ≤ perimeter × sagitta.
        assert!(exact - ring_area(&ring) <= TAU * r * tol);
        assert!(ring_area(&ring) > 0.0);
    }

    #[test]
    fn a_half_circle_bulge_goes_the_way_its_sign_says() {
        // bulge 1 = half a turn; counter-clockwise from (0,0) to (2,0) passes below.
        let ccw = bulge(Vec2::ZERO, Vec2::new(2.0, 0.0), 1.0, 0.001);
        let mid = ccw[ccw.len() / 2 - 1];
        assert!(mid.y < -0.9, "{mid:?}");
        let cw = bulge(Vec2::ZERO, Vec2::new(2.0, 0.0), -1.0, 0.001);
        assert!(cw[cw.len() / 2 - 1].y > 0.9);
        assert_eq!(*cw.last().unwrap(), Vec2::new(2.0, 0.0));
        for p in &ccw {
            assert!(((*p - Vec2::new(1.0, 0.0)).norm() - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_nan_or_zero_bulge_is_a_straight_segment() {
        let p1 = Vec2::new(1.0, 1.0);
        assert_eq!(bulge(Vec2::ZERO, p1, 0.0, 0.01), vec![p1]);
        assert_eq!(bulge(Vec2::ZERO, p1, f64::NAN, 0.01), vec![p1]);
        assert!(arc(Vec2::ZERO, f64::INFINITY, 0.0, 1.0, 0.01).len() <= MAX_CHORDS + 1);
    }
}
