//! The floating attitude (draught, heel, trim) and the earth's vertical in ship axes.
//!
//! Ship frame of this module: origin midships, on the centreline, at the KEEL; x forward,
//! y to port, z up. Heel φ > 0 is starboard down, trim ψ > 0 bow down.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Where the ship floats: the sea surface relative to the ship.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Attitude {
    /// Draught at midships on the centreline [m]: the height above the keel, along the
    /// ship's z axis, at which the sea surface crosses that axis.
    pub draught_m: f64,
    /// Heel φ [rad], the rotation about the ship's x axis (keel line); > 0 starboard down.
    pub heel_rad: f64,
    /// Trim ψ [rad], the angle of the keel line below the horizontal; > 0 bow down.
    pub trim_rad: f64,
}

impl Attitude {
    /// Upright and even keel at `draught_m`.
    pub fn upright(draught_m: f64) -> Self {
        Self {
            draught_m,
            heel_rad: 0.0,
            trim_rad: 0.0,
        }
    }

    /// The earth's up in ship axes, u = (−sin ψ, sin φ cos ψ, cos φ cos ψ): heel about the
    /// ship's x axis, then trim about the earth-horizontal transverse axis.
    pub fn up(&self) -> Vector3<f64> {
        let (sp, cp) = self.heel_rad.sin_cos();
        let (st, ct) = self.trim_rad.sin_cos();
        // rotate (0,0,1) by the heel about x, then by the trim about e_transverse
        Vector3::new(-st, sp * ct, cp * ct)
    }

    /// Two earth-horizontal unit vectors in ship axes: forward (in the keel's vertical
    /// plane) and transverse (to port when upright); with [`Attitude::up`] a right-handed set.
    pub fn horizontal_axes(&self) -> (Vector3<f64>, Vector3<f64>) {
        let (sp, cp) = self.heel_rad.sin_cos();
        let (st, ct) = self.trim_rad.sin_cos();
        // the same rotation as `up`, applied to (1,0,0) and (0,1,0)
        (
            Vector3::new(ct, sp * st, cp * st),
            Vector3::new(0.0, cp, -sp),
        )
    }

    /// Earth-frame height of a ship point above the keel origin, u · p [m].
    pub fn height_m(&self, p: &Vector3<f64>) -> f64 {
        self.up().dot(p)
    }

    /// Earth-frame height of the sea surface above the keel origin, u · (0, 0, T) [m]; a
    /// point is under water where [`Attitude::height_m`] is below this.
    pub fn sea_level_m(&self) -> f64 {
        self.up().z * self.draught_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_orthonormal_and_signs() {
        let a = Attitude {
            draught_m: 5.0,
            heel_rad: 0.3,
            trim_rad: -0.2,
        };
        let u = a.up();
        let (f, t) = a.horizontal_axes();
        for (p, q) in [(u, f), (u, t), (f, t)] {
            assert!(p.dot(&q).abs() < 1e-15);
        }
        assert!((u.norm() - 1.0).abs() < 1e-15 && (f.norm() - 1.0).abs() < 1e-15);
        assert!((f.cross(&t) - u).norm() < 1e-15);
        // heel > 0: the starboard side (y < 0) is lower
        let h = Attitude {
            heel_rad: 0.1,
            ..Attitude::upright(5.0)
        };
        assert!(
            h.height_m(&Vector3::new(0.0, -1.0, 0.0)) < h.height_m(&Vector3::new(0.0, 1.0, 0.0))
        );
        // trim > 0: the bow (x > 0) is lower, by exactly sin ψ per metre along the keel
        let t = Attitude {
            trim_rad: 0.1,
            ..Attitude::upright(5.0)
        };
        assert!((t.height_m(&Vector3::new(1.0, 0.0, 0.0)) + 0.1_f64.sin()).abs() < 1e-15);
    }
}
