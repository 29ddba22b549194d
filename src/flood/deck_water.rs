//! The water on a deck over a flooding: for a compartment whose floor is a deck (the
//! ship file's `compartments[].deck`), how deep its water stands on that floor at any
//! point and time.
//!
//! Depth is measured along the earth's vertical, from the floor up to the free surface
//! (horizontal, [`super::compartment`]); zero where the floor stands above it. At one
//! attitude the floor is a plane in ship axes and the surface a plane in the earth's, so
//! the depth over the floor is linear in the deck's x and y: each sample of the history
//! keeps three numbers, and between samples they are interpolated linearly in time
//! (flooding is slow against a walker's step, as against the roll).

use nalgebra::Vector3;

use super::simulate::{FloodCase, FloodHistory};

/// The water of one compartment over the floor it is tied to, through a flooding.
#[derive(Clone, Debug, PartialEq)]
pub struct WaterArea {
    /// Index of the compartment in the flood case.
    pub compartment: usize,
    /// Plan extent of the floor, ship frame [m].
    pub x_m: [f64; 2],
    pub y_m: [f64; 2],
    /// Times of the samples [s], increasing.
    t_s: Vec<f64>,
    /// Depth over the floor at each sample: d(x, y) = a + b x + c y [m] (before clipping
    /// at zero).
    planes: Vec<[f64; 3]>,
}

/// Depth of the plane `p` at (x, y), zero where the floor is dry [m].
#[inline]
pub fn depth_m(p: &[f64; 3], x: f64, y: f64) -> f64 {
    (p[0] + p[1] * x + p[2] * y).max(0.0)
}

impl WaterArea {
    /// The water over the floor of compartment `index` of `case` through `history`.
    pub fn of(case: &FloodCase, history: &FloodHistory, index: usize) -> Self {
        let c = &case.compartments[index];
        let planes = history
            .samples
            .iter()
            .map(|s| {
                let att = s.attitude();
                let up = att.up();
                let level = c.water(&att, s.volumes_m3[index]).level_m;
                // d = level − u · (x, y, z_floor): the floor's earth height is linear in x, y
                let floor = Vector3::new(0.0, 0.0, c.z_from_m);
                [level - up.dot(&floor), -up.x, -up.y]
            })
            .collect();
        WaterArea {
            compartment: index,
            x_m: [c.x_from_m, c.x_to_m],
            y_m: [c.y_from_m, c.y_to_m],
            t_s: history.samples.iter().map(|s| s.t_s).collect(),
            planes,
        }
    }

    /// Times of the samples [s].
    pub fn times(&self) -> &[f64] {
        &self.t_s
    }

    /// The depth plane at each sample (as `times`).
    pub fn planes(&self) -> &[[f64; 3]] {
        &self.planes
    }

    /// Whether (x, y) lies over this floor.
    #[inline]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x_m[0]..=self.x_m[1]).contains(&x) && (self.y_m[0]..=self.y_m[1]).contains(&y)
    }

    /// The depth plane at time t (the first sample's before it, the last's after).
    pub fn plane_at(&self, t: f64) -> [f64; 3] {
        let (ts, p) = (&self.t_s, &self.planes);
        let Some(&last) = p.last() else {
            return [0.0; 3];
        };
        let k = ts.partition_point(|&s| s <= t);
        if k == 0 {
            return p[0];
        }
        if k == ts.len() {
            return last;
        }
        let s = (t - ts[k - 1]) / (ts[k] - ts[k - 1]);
        std::array::from_fn(|j| p[k - 1][j] + s * (p[k][j] - p[k - 1][j]))
    }

    /// The depth at (x, y) at time t [m].
    pub fn depth_at(&self, t: f64, x: f64, y: f64) -> f64 {
        depth_m(&self.plane_at(t), x, y)
    }

    /// The deepest water on the floor at the plane `p` (at one of its corners) [m].
    pub fn deepest_m(&self, p: &[f64; 3]) -> f64 {
        let [x0, x1] = self.x_m;
        let [y0, y1] = self.y_m;
        [(x0, y0), (x0, y1), (x1, y0), (x1, y1)]
            .iter()
            .map(|&(x, y)| depth_m(p, x, y))
            .fold(0.0, f64::max)
    }

    /// The deepest water on the floor over the whole history [m].
    pub fn max_depth_m(&self) -> f64 {
        self.planes
            .iter()
            .map(|p| self.deepest_m(p))
            .fold(0.0, f64::max)
    }

    /// The first sample time the water stands at least `depth_m` deep somewhere on the
    /// floor [s]; `None` if it never does.
    pub fn first_reaching_s(&self, depth: f64) -> Option<f64> {
        self.planes
            .iter()
            .zip(&self.t_s)
            .find(|(p, _)| self.deepest_m(p) >= depth)
            .map(|(_, &t)| t)
    }

    /// The share of the floor's area where the water stands at least `depth` deep at the
    /// plane `p`, from a 20 × 20 grid of points (for reports) [0–1].
    pub fn share_deeper_than(&self, p: &[f64; 3], depth: f64) -> f64 {
        const N: usize = 20;
        let at = |r: [f64; 2], k: usize| r[0] + (r[1] - r[0]) * (k as f64 + 0.5) / N as f64;
        let wet = (0..N * N)
            .filter(|k| depth_m(p, at(self.x_m, k / N), at(self.y_m, k % N)) >= depth)
            .count();
        wet as f64 / (N * N) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flood::{Attitude, BoxHull, Compartment, FloodOutcome, FloodSample, IntactShip};

    fn room() -> Compartment {
        Compartment {
            name: "deck-1 lounge".into(),
            x_from_m: -10.0,
            x_to_m: 10.0,
            y_from_m: -8.0,
            y_to_m: 8.0,
            z_from_m: 8.0,
            z_to_m: 11.0,
            permeability: 0.9,
        }
    }

    fn history(samples: &[(f64, f64, f64)]) -> (FloodCase, FloodHistory) {
        let case = FloodCase {
            ship: IntactShip {
                hull: BoxHull::new(100.0, 20.0, 12.0),
                mass_kg: 1.025e7,
                kg_m: 6.0,
                lcg_m: 0.0,
                tcg_m: 0.0,
            },
            compartments: vec![room()],
            openings: vec![],
            initial_volumes_m3: vec![0.0],
        };
        let samples = samples
            .iter()
            .map(|&(t, heel, v)| FloodSample {
                t_s: t,
                heel_rad: heel,
                trim_rad: 0.0,
                draught_m: 5.0,
                volumes_m3: vec![v],
                sea_inflow_m3: v,
            })
            .collect();
        let h = FloodHistory {
            samples,
            outcome: FloodOutcome::Settled,
            collapses: vec![],
        };
        (case, h)
    }

    #[test]
    fn upright_depth_is_volume_over_floor_area() {
        let (case, h) = history(&[(0.0, 0.0, 0.0), (100.0, 0.0, 144.0)]);
        let a = WaterArea::of(&case, &h, 0);
        // d = V / (μ S) = 144 / (0.9 · 320) = 0.5 m, everywhere on the floor
        for (x, y) in [(0.0, 0.0), (-9.0, 7.0), (9.5, -7.5)] {
            assert!((a.depth_at(100.0, x, y) - 0.5).abs() < 1e-9);
            assert!(a.depth_at(0.0, x, y) == 0.0);
            // halfway in time, half the depth (linear between samples)
            assert!((a.depth_at(50.0, x, y) - 0.25).abs() < 1e-9);
        }
        assert_eq!(a.first_reaching_s(0.1), Some(100.0));
        assert_eq!(a.first_reaching_s(0.6), None);
    }

    #[test]
    fn heeled_depth_at_the_centre_and_its_slope_across() {
        // Water over the whole floor of a box heeled by φ, its surface H above the floor's
        // centreline: a point y along the floor is y sin φ high and its water reaches
        // (H − y sin φ) / cos φ up the box's walls, so V = μ L b H / cos φ and the vertical
        // depth at the centre is H = V cos φ / (μ L b); it grows by sin φ a metre to
        // starboard.
        let phi = 0.1_f64;
        let v = 0.9 * 20.0 * 16.0 * 1.5;
        let (case, h) = history(&[(0.0, phi, v)]);
        let a = WaterArea::of(&case, &h, 0);
        let centre = a.depth_at(0.0, 0.0, 0.0);
        assert!((centre - 1.5 * phi.cos()).abs() < 1e-9, "{centre}");
        let slope = a.depth_at(0.0, 0.0, -1.0) - centre;
        assert!((slope - phi.sin()).abs() < 1e-9, "{slope}");
        assert!(a.share_deeper_than(&a.plane_at(0.0), 1.5 * phi.cos()) > 0.45);
        assert!(a.deepest_m(&a.plane_at(0.0)) > centre);
        let att = Attitude {
            draught_m: 5.0,
            heel_rad: phi,
            trim_rad: 0.0,
        };
        assert!(att.up().y > 0.0);
    }

    #[test]
    fn a_dry_floor_has_no_depth_however_heeled() {
        let (case, h) = history(&[(0.0, 0.3, 0.0)]);
        let a = WaterArea::of(&case, &h, 0);
        assert_eq!(a.deepest_m(&a.plane_at(0.0)), 0.0);
        assert!(a.contains(0.0, 0.0) && !a.contains(10.5, 0.0));
    }
}
