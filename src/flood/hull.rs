//! A box hull and its immersed volume and centre of buoyancy at any draught, heel and trim.

use super::attitude::Attitude;
use super::clip::{Cuboid, Solid};
use super::error::{FloodError, check_open_low};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A box hull (a barge): x from −L/2 to L/2, y from −B/2 to B/2, z from the keel (0) to
/// the deck (D), in this module's ship frame (origin midships, centreline, keel). The
/// deck is watertight: at most the whole box is immersed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxHull {
    /// Length L [m].
    pub length_m: f64,
    /// Beam B [m].
    pub beam_m: f64,
    /// Depth D, keel to deck [m].
    pub depth_m: f64,
}

impl BoxHull {
    /// Check the dimensions; the error names the field.
    pub fn validate(&self) -> Result<(), FloodError> {
        check_open_low("hull.length_m", self.length_m, 0.0, 500.0)?;
        check_open_low("hull.beam_m", self.beam_m, 0.0, 100.0)?;
        check_open_low("hull.depth_m", self.depth_m, 0.0, 100.0)
    }

    /// The hull as a box in ship axes.
    pub fn cuboid(&self) -> Cuboid {
        let (l, b) = (0.5 * self.length_m, 0.5 * self.beam_m);
        Cuboid {
            lo: Vector3::new(-l, -b, 0.0),
            hi: Vector3::new(l, b, self.depth_m),
        }
    }

    /// Volume of the whole hull, keel to deck [m³].
    pub fn volume_m3(&self) -> f64 {
        self.length_m * self.beam_m * self.depth_m
    }

    /// Immersed volume and its first moment (centre of buoyancy = centroid) at `att`:
    /// the hull below the sea surface u · p = u · (0, 0, T).
    pub fn immersed(&self, att: &Attitude) -> Solid {
        self.cuboid().below(&att.up(), att.sea_level_m())
    }

    /// Whether the reserve buoyancy is gone at `att`: the deck under water across the
    /// whole beam at midships (what is left is at the ends, and a real ship floods down
    /// through them), or everywhere.
    pub fn deck_submerged(&self, att: &Attitude) -> bool {
        let sea = att.sea_level_m();
        let under = |p: &Vector3<f64>| att.height_m(p) < sea;
        let (b, d) = (0.5 * self.beam_m, self.depth_m);
        let midships = [Vector3::new(0.0, -b, d), Vector3::new(0.0, b, d)];
        midships.iter().all(under)
            || self
                .cuboid()
                .corners()
                .iter()
                .filter(|p| p.z == d)
                .all(under)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The box barge of issue 32's reference case (L 100, B 20, depth 12 m).
    pub(crate) const HULL: BoxHull = BoxHull {
        length_m: 100.0,
        beam_m: 20.0,
        depth_m: 12.0,
    };

    #[test]
    fn upright_box_volume_and_kb() {
        let t = 5.0;
        let s = HULL.immersed(&Attitude::upright(t));
        // V = L B T, KB = T/2, on the centreline and midships
        assert!((s.volume_m3 - 100.0 * 20.0 * t).abs() < 1e-9);
        let b = s.centroid_m();
        assert!((b.z - t / 2.0).abs() < 1e-12 && b.x.abs() < 1e-12 && b.y.abs() < 1e-12);
    }

    #[test]
    fn heeled_wall_sided_shift() {
        // wall-sided box heeled about the centreline: same volume, B moves to the low
        // (starboard, −y) side by B² tan φ /(12 T) in ship axes and up by B² tan² φ /(24 T)
        let (t, phi) = (5.0, 5.0_f64.to_radians());
        let att = Attitude {
            heel_rad: phi,
            ..Attitude::upright(t)
        };
        let s = HULL.immersed(&att);
        assert!((s.volume_m3 / (100.0 * 20.0 * t) - 1.0).abs() < 1e-13);
        let b = s.centroid_m();
        let shift = 20.0_f64.powi(2) * phi.tan() / (12.0 * t);
        assert!((b.y + shift).abs() < 1e-12, "{} vs {}", b.y, -shift);
        let rise = 20.0_f64.powi(2) * phi.tan().powi(2) / (24.0 * t);
        assert!((b.z - (t / 2.0 + rise)).abs() < 1e-12);
    }

    #[test]
    fn trimmed_box_shift_forward() {
        // bow down ψ: B moves forward by L² tan ψ /(12 T), volume unchanged
        let (t, psi) = (5.0, 0.02_f64);
        let att = Attitude {
            trim_rad: psi,
            ..Attitude::upright(t)
        };
        let s = HULL.immersed(&att);
        assert!((s.volume_m3 / (100.0 * 20.0 * t) - 1.0).abs() < 1e-13);
        let want = 100.0_f64.powi(2) * psi.tan() / (12.0 * t);
        assert!((s.centroid_m().x - want).abs() < 1e-10);
        assert!(!HULL.deck_submerged(&att));
        assert!(HULL.deck_submerged(&Attitude::upright(12.5)));
        // the bow deck under but midships dry, or one deck edge under at a large heel: not yet
        assert!(!HULL.deck_submerged(&Attitude {
            trim_rad: 0.2,
            ..Attitude::upright(8.0)
        }));
        assert!(!HULL.deck_submerged(&Attitude {
            heel_rad: 1.0,
            ..Attitude::upright(13.0)
        }));
    }
}
