//! A compartment (a box with a permeability) and the floodwater in it: the level of its
//! horizontal free surface for a given volume at the present heel and trim, and its
//! centroid, which moves with the free surface as the ship inclines.

use super::attitude::Attitude;
use super::clip::Cuboid;
use super::error::{FloodError, check_closed, check_open_low};
use super::hull::BoxHull;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A watertight compartment, a box in the ship frame (origin midships, centreline, keel).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Compartment {
    /// Name, for reports.
    pub name: String,
    /// Aft end [m].
    pub x_from_m: f64,
    /// Forward end [m].
    pub x_to_m: f64,
    /// Starboard side [m] (y to port).
    pub y_from_m: f64,
    /// Port side [m].
    pub y_to_m: f64,
    /// Floor above the keel [m].
    pub z_from_m: f64,
    /// Ceiling above the keel [m].
    pub z_to_m: f64,
    /// Permeability μ: the share of the volume water can fill (SOLAS II-1 Reg. 7-3:
    /// accommodation 0.95, machinery 0.85, stores 0.60).
    pub permeability: f64,
}

/// The floodwater of one compartment at one attitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Floodwater {
    /// Water volume [m³].
    pub volume_m3: f64,
    /// Earth-frame height of its free surface above the keel origin [m] (comparable with
    /// [`Attitude::sea_level_m`]); the compartment's lowest point when dry.
    pub level_m: f64,
    /// Centroid of the water in ship axes [m] (the box centre when dry).
    pub centroid_m: Vector3<f64>,
    /// Whether the compartment is full (it takes no more water).
    pub full: bool,
}

/// Relative volume below which a compartment counts as full [-].
pub const FULL_TOLERANCE: f64 = 1e-9;

impl Compartment {
    /// The compartment's box.
    pub fn cuboid(&self) -> Cuboid {
        Cuboid {
            lo: Vector3::new(self.x_from_m, self.y_from_m, self.z_from_m),
            hi: Vector3::new(self.x_to_m, self.y_to_m, self.z_to_m),
        }
    }

    /// Check the box lies in the hull and μ is in (0, 1]; `at` is the field prefix
    /// (`compartments[3]`).
    pub fn validate(&self, hull: &BoxHull, at: &str) -> Result<(), FloodError> {
        let (l, b, d) = (0.5 * hull.length_m, 0.5 * hull.beam_m, hull.depth_m);
        let f = |name: &str| format!("{at}.{name}");
        check_closed(&f("x_from_m"), self.x_from_m, -l, l)?;
        check_closed(&f("x_to_m"), self.x_to_m, self.x_from_m, l)?;
        check_closed(&f("y_from_m"), self.y_from_m, -b, b)?;
        check_closed(&f("y_to_m"), self.y_to_m, self.y_from_m, b)?;
        check_closed(&f("z_from_m"), self.z_from_m, 0.0, d)?;
        check_closed(&f("z_to_m"), self.z_to_m, self.z_from_m, d)?;
        check_open_low(&f("permeability"), self.permeability, 0.0, 1.0)?;
        if self.capacity_m3() <= 0.0 {
            return Err(FloodError::invalid(
                f("x_to_m"),
                "the box must have a volume",
                self.x_to_m,
            ));
        }
        let c = self.cuboid();
        if !hull.contains(&c.lo, &c.hi, 1e-6) {
            return Err(FloodError::invalid(
                f("y_from_m"),
                "the box must lie inside the hull (a length of the stepped hull is narrower)",
                self.y_from_m,
            ));
        }
        Ok(())
    }

    /// The most water it holds, μ × box volume [m³].
    pub fn capacity_m3(&self) -> f64 {
        self.permeability * self.cuboid().volume_m3()
    }

    /// Water volume below a free surface at earth height `level_m`, μ × clipped box [m³].
    pub fn volume_below_m3(&self, att: &Attitude, level_m: f64) -> f64 {
        self.permeability * self.cuboid().below(&att.up(), level_m).volume_m3
    }

    /// The water of `volume_m3` at `att`: the free-surface level holding that volume
    /// (bracketed root of volume(level) − V, Illinois false position) and its centroid.
    pub fn water(&self, att: &Attitude, volume_m3: f64) -> Floodwater {
        let b = self.cuboid();
        let up = att.up();
        let (mut lo, mut hi) = b.height_range(&up);
        let cap = self.capacity_m3();
        let dry = Floodwater {
            volume_m3,
            level_m: lo,
            centroid_m: b.centre_m(),
            full: false,
        };
        if volume_m3 <= 0.0 {
            return dry;
        }
        if volume_m3 >= cap * (1.0 - FULL_TOLERANCE) {
            return Floodwater {
                level_m: hi,
                full: true,
                ..dry
            };
        }
        let f = |s: f64| self.permeability * b.below(&up, s).volume_m3 - volume_m3;
        let (mut flo, mut fhi) = (-volume_m3, cap - volume_m3);
        let mut side = 0;
        let mut s = lo;
        for _ in 0..200 {
            // Illinois false position: halve the stale end's value so both ends move
            s = (lo * fhi - hi * flo) / (fhi - flo);
            if !(s > lo && s < hi) {
                s = 0.5 * (lo + hi);
            }
            let fs = f(s);
            if fs.abs() <= 1e-14 * cap || hi - lo <= 1e-14 * (1.0 + s.abs()) {
                break;
            }
            if fs < 0.0 {
                (lo, flo) = (s, fs);
                if side == -1 {
                    fhi *= 0.5;
                }
                side = -1;
            } else {
                (hi, fhi) = (s, fs);
                if side == 1 {
                    flo *= 0.5;
                }
                side = 1;
            }
        }
        Floodwater {
            level_m: s,
            centroid_m: b.below(&up, s).centroid_m(),
            ..dry
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room() -> Compartment {
        Compartment {
            name: "room".into(),
            x_from_m: -10.0,
            x_to_m: 10.0,
            y_from_m: -10.0,
            y_to_m: 0.0,
            z_from_m: 1.0,
            z_to_m: 12.0,
            permeability: 0.95,
        }
    }

    #[test]
    fn upright_level_is_volume_over_area() {
        let c = room();
        let w = c.water(&Attitude::upright(5.0), 950.0);
        // h = z_floor + V / (μ S)
        assert!((w.level_m - (1.0 + 950.0 / (0.95 * 200.0))).abs() < 1e-12);
        assert!((w.centroid_m - Vector3::new(0.0, -5.0, 1.0 + 2.5)).norm() < 1e-12);
    }

    #[test]
    fn level_roundtrip_inclined() {
        let c = room();
        let att = Attitude {
            draught_m: 6.0,
            heel_rad: 0.35,
            trim_rad: -0.05,
        };
        for v in [1.0, 50.0, 700.0, 1500.0, c.capacity_m3() - 1.0] {
            let w = c.water(&att, v);
            assert!((c.volume_below_m3(&att, w.level_m) - v).abs() < 1e-9, "{v}");
            // the centroid sits below the free surface
            assert!(att.height_m(&w.centroid_m) < w.level_m);
        }
        assert!(c.water(&att, c.capacity_m3()).full);
        assert!(!c.water(&att, 0.0).full);
    }

    #[test]
    fn bad_permeability_names_field() {
        let hull = BoxHull::new(100.0, 20.0, 12.0);
        let c = Compartment {
            permeability: 1.2,
            ..room()
        };
        let e = c.validate(&hull, "compartments[0]").unwrap_err();
        assert_eq!(e.field(), Some("compartments[0].permeability"));
        room().validate(&hull, "compartments[0]").unwrap();
    }
}
