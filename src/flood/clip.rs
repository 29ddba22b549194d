//! Volume and centroid of a box below a plane, exactly.
//!
//! Stations along x: each section is the box's rectangle clipped by the plane's trace, a
//! line (Sutherland–Hodgman clip of a polygon against a half-plane), with area and
//! centroid by the shoelace formula. Between the stations where the line passes a corner
//! of the rectangle the clipped area is quadratic in x and its first moments cubic, so
//! three Gauss–Legendre points on each piece integrate them exactly.

use nalgebra::Vector3;

/// An axis-aligned box in the ship frame [m], `lo` ≤ `hi` component-wise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// Lowest (aft, starboard, bottom) corner [m].
    pub lo: Vector3<f64>,
    /// Highest (forward, port, top) corner [m].
    pub hi: Vector3<f64>,
}

/// A solid's volume and first moment about the ship origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solid {
    /// Volume [m³].
    pub volume_m3: f64,
    /// ∫ p dV [m⁴], ship axes.
    pub moment_m4: Vector3<f64>,
}

impl Solid {
    /// Centroid [m] (the origin for an empty solid).
    pub fn centroid_m(&self) -> Vector3<f64> {
        if self.volume_m3 > 0.0 {
            self.moment_m4 / self.volume_m3
        } else {
            Vector3::zeros()
        }
    }
}

impl Cuboid {
    /// Volume of the whole box [m³].
    pub fn volume_m3(&self) -> f64 {
        let d = self.hi - self.lo;
        d.x * d.y * d.z
    }

    /// Centre of the box [m].
    pub fn centre_m(&self) -> Vector3<f64> {
        0.5 * (self.lo + self.hi)
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vector3<f64>; 8] {
        let (l, h) = (self.lo, self.hi);
        std::array::from_fn(|i| {
            Vector3::new(
                if i & 1 == 0 { l.x } else { h.x },
                if i & 2 == 0 { l.y } else { h.y },
                if i & 4 == 0 { l.z } else { h.z },
            )
        })
    }

    /// Lowest and highest value of `n · p` over the box.
    pub fn height_range(&self, n: &Vector3<f64>) -> (f64, f64) {
        self.corners()
            .iter()
            .map(|c| n.dot(c))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), h| {
                (a.min(h), b.max(h))
            })
    }

    /// The part of the box where `n · p ≤ s`.
    pub fn below(&self, n: &Vector3<f64>, s: f64) -> Solid {
        let (lo, hi) = (self.lo, self.hi);
        // stations where the section's cut line passes a corner (only if it moves with x)
        let mut xs = vec![lo.x, hi.x];
        if n.x != 0.0 {
            for (y, z) in [(lo.y, lo.z), (hi.y, lo.z), (hi.y, hi.z), (lo.y, hi.z)] {
                let x = (s - n.y * y - n.z * z) / n.x;
                if x > lo.x && x < hi.x {
                    xs.push(x);
                }
            }
        }
        xs.sort_by(f64::total_cmp);
        // 3-point Gauss–Legendre (exact to degree 5)
        const XI: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
        const W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
        let mut out = Solid {
            volume_m3: 0.0,
            moment_m4: Vector3::zeros(),
        };
        for pair in xs.windows(2) {
            let (h, m) = (0.5 * (pair[1] - pair[0]), 0.5 * (pair[1] + pair[0]));
            if h <= 0.0 {
                continue;
            }
            for (xi, w) in XI.iter().zip(W) {
                let x = m + h * xi;
                let (a, ay, az) = clipped_rectangle(lo.y, hi.y, lo.z, hi.z, n.y, n.z, s - n.x * x);
                let wh = w * h;
                out.volume_m3 += wh * a;
                out.moment_m4 += wh * Vector3::new(a * x, ay, az);
            }
        }
        out
    }
}

/// Area A and first moments (∫y dA, ∫z dA) of the rectangle [y0, y1] × [z0, z1] where
/// a·y + b·z ≤ c: Sutherland–Hodgman against one half-plane, then the shoelace formula.
pub fn clipped_rectangle(
    y0: f64,
    y1: f64,
    z0: f64,
    z1: f64,
    a: f64,
    b: f64,
    c: f64,
) -> (f64, f64, f64) {
    // local coordinates about the centre keep the shoelace sums well conditioned
    let (yc, zc) = (0.5 * (y0 + y1), 0.5 * (z0 + z1));
    let (hy, hz) = (0.5 * (y1 - y0), 0.5 * (z1 - z0));
    let c = c - a * yc - b * zc;
    let rect = [(-hy, -hz), (hy, -hz), (hy, hz), (-hy, hz)]; // counter-clockwise
    let mut poly = [(0.0, 0.0); 8];
    let mut n = 0;
    for i in 0..4 {
        let (p, q) = (rect[i], rect[(i + 1) % 4]);
        let (dp, dq) = (a * p.0 + b * p.1 - c, a * q.0 + b * q.1 - c);
        if dp <= 0.0 {
            poly[n] = p;
            n += 1;
        }
        if (dp <= 0.0) != (dq <= 0.0) {
            // Sutherland–Hodgman: the edge crosses the line at t = dp / (dp − dq)
            let t = dp / (dp - dq);
            poly[n] = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
            n += 1;
        }
    }
    let (mut area2, mut sy6, mut sz6) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        // shoelace: A = ½ Σ cross, ∫y dA = ⅙ Σ (y_i + y_{i+1}) cross, likewise z
        let cross = p.0 * q.1 - q.0 * p.1;
        area2 += cross;
        sy6 += (p.0 + q.0) * cross;
        sz6 += (p.1 + q.1) * cross;
    }
    let area = 0.5 * area2;
    (area, sy6 / 6.0 + yc * area, sz6 / 6.0 + zc * area)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Cuboid {
        Cuboid {
            lo: Vector3::new(-1.0, -2.0, 0.5),
            hi: Vector3::new(3.0, 1.0, 2.5),
        }
    }

    /// Volume of {p in box : n·p ≤ s} by inclusion–exclusion over the corners,
    /// Σ (−1)^k max(0, s − n·v)³ / (6 n_x n_y n_z), valid when no component of n is 0.
    fn corner_formula(b: &Cuboid, n: &Vector3<f64>, s: f64) -> f64 {
        let mut v = 0.0;
        for (i, c) in b.corners().iter().enumerate() {
            // the sign counts the corner's "high" coordinates, reflected where n_i < 0
            let mut k = 0;
            for (bit, ni) in [(1, n.x), (2, n.y), (4, n.z)] {
                if ((i & bit) != 0) == (ni > 0.0) {
                    k += 1;
                }
            }
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            v += sign * (s - n.dot(c)).max(0.0).powi(3);
        }
        v / (6.0 * (n.x * n.y * n.z).abs())
    }

    #[test]
    fn general_plane_matches_corner_formula() {
        let b = unit_box();
        let n = Vector3::new(-0.3, 0.5, 0.8).normalize();
        let (lo, hi) = b.height_range(&n);
        for k in 0..=20 {
            let s = lo + (hi - lo) * k as f64 / 20.0;
            let got = b.below(&n, s).volume_m3;
            let want = corner_formula(&b, &n, s);
            assert!(
                (got - want).abs() < 1e-12 * b.volume_m3(),
                "s {s}: {got} vs {want}"
            );
        }
        assert!((b.below(&n, hi + 1.0).volume_m3 - b.volume_m3()).abs() < 1e-12);
        assert_eq!(b.below(&n, lo - 1.0).volume_m3, 0.0);
    }

    #[test]
    fn centroid_of_half_by_symmetry() {
        // a plane through the centre cuts the box into two halves symmetric about it
        let b = unit_box();
        let n = Vector3::new(0.2, -0.4, 0.9).normalize();
        let s = n.dot(&b.centre_m());
        let lower = b.below(&n, s);
        assert!((lower.volume_m3 - 0.5 * b.volume_m3()).abs() < 1e-12);
        let upper_moment = b.volume_m3() * b.centre_m() - lower.moment_m4;
        let mirrored = 2.0 * b.centre_m() - upper_moment / lower.volume_m3;
        assert!((lower.centroid_m() - mirrored).norm() < 1e-12);
    }

    #[test]
    fn clipped_rectangle_triangle() {
        // y + z ≤ 1 on the unit square: the triangle (0,0),(1,0),(0,1), centroid (1/3, 1/3)
        let (a, ay, az) = clipped_rectangle(0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0);
        assert!((a - 0.5).abs() < 1e-15 && (ay / a - 1.0 / 3.0).abs() < 1e-15);
        assert!((az / a - 1.0 / 3.0).abs() < 1e-15);
    }
}
