//! The hull — a box, or a stepped hull of box sections along x — and its immersed volume
//! and centre of buoyancy at any draught, heel and trim.

use super::attitude::Attitude;
use super::clip::{Cuboid, Solid};
use super::error::{FloodError, check_open_low};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A length of the hull with one beam: a box from `x_from_m` to `x_to_m`, the full depth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Station {
    /// Aft end [m].
    pub x_from_m: f64,
    /// Forward end [m].
    pub x_to_m: f64,
    /// Beam of this length [m], at most the hull's.
    pub beam_m: f64,
}

/// A box hull (a barge): x from −L/2 to L/2, y from −B/2 to B/2, z from the keel (0) to
/// the deck (D), in this module's ship frame (origin midships, centreline, keel); or,
/// with `stations`, a stepped hull inside that envelope: boxes of their own beam that
/// follow one another from −L/2 to L/2 (a ship's fine ends as narrower lengths; sections
/// stay rectangular, wall-sided). The deck is watertight: at most the whole hull is
/// immersed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxHull {
    /// Length L [m].
    pub length_m: f64,
    /// Beam B [m] (the widest station's, with stations).
    pub beam_m: f64,
    /// Depth D, keel to deck [m].
    pub depth_m: f64,
    /// The stepped hull's lengths, aft to forward; empty: the whole box.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stations: Vec<Station>,
}

/// How far consecutive stations may leave a gap or overlap [m].
const STATION_TOLERANCE_M: f64 = 1e-6;

impl BoxHull {
    /// A plain box.
    pub const fn new(length_m: f64, beam_m: f64, depth_m: f64) -> Self {
        Self {
            length_m,
            beam_m,
            depth_m,
            stations: Vec::new(),
        }
    }

    /// Check the dimensions; the error names the field.
    pub fn validate(&self) -> Result<(), FloodError> {
        check_open_low("hull.length_m", self.length_m, 0.0, 500.0)?;
        check_open_low("hull.beam_m", self.beam_m, 0.0, 100.0)?;
        check_open_low("hull.depth_m", self.depth_m, 0.0, 100.0)?;
        let mut x = -0.5 * self.length_m;
        for (i, st) in self.stations.iter().enumerate() {
            if !((st.x_from_m - x).abs() <= STATION_TOLERANCE_M && st.x_to_m > st.x_from_m) {
                return Err(FloodError::invalid(
                    format!("hull.stations[{i}].x_from_m"),
                    format!(
                        "stations must follow one another from −L/2 without gaps (expected {x})"
                    ),
                    st.x_from_m,
                ));
            }
            check_open_low(
                &format!("hull.stations[{i}].beam_m"),
                st.beam_m,
                0.0,
                self.beam_m,
            )?;
            x = st.x_to_m;
        }
        if !self.stations.is_empty() && (x - 0.5 * self.length_m).abs() > STATION_TOLERANCE_M {
            return Err(FloodError::invalid(
                "hull.stations",
                format!("must end at L/2 = {}", 0.5 * self.length_m),
                x,
            ));
        }
        Ok(())
    }

    /// The hull's boxes in ship axes: the envelope, or one per station.
    pub fn boxes(&self) -> Vec<Cuboid> {
        let d = self.depth_m;
        if self.stations.is_empty() {
            let (l, b) = (0.5 * self.length_m, 0.5 * self.beam_m);
            return vec![Cuboid {
                lo: Vector3::new(-l, -b, 0.0),
                hi: Vector3::new(l, b, d),
            }];
        }
        self.stations
            .iter()
            .map(|st| Cuboid {
                lo: Vector3::new(st.x_from_m, -0.5 * st.beam_m, 0.0),
                hi: Vector3::new(st.x_to_m, 0.5 * st.beam_m, d),
            })
            .collect()
    }

    /// Volume of the whole hull, keel to deck [m³].
    pub fn volume_m3(&self) -> f64 {
        self.boxes().iter().map(Cuboid::volume_m3).sum()
    }

    /// Waterplane area of the upright hull [m²] (the same at every draught: wall-sided).
    pub fn waterplane_m2(&self) -> f64 {
        self.volume_m3() / self.depth_m
    }

    /// The beam at `x` [m] (0 outside the hull).
    pub fn beam_at_m(&self, x: f64) -> f64 {
        self.boxes()
            .iter()
            .find(|b| x >= b.lo.x && x <= b.hi.x)
            .map_or(0.0, |b| b.hi.y - b.lo.y)
    }

    /// Whether the box from `lo` to `hi` lies inside the hull (within `tol` [m]).
    pub fn contains(&self, lo: &Vector3<f64>, hi: &Vector3<f64>, tol: f64) -> bool {
        let d = self.depth_m;
        if lo.z < -tol || hi.z > d + tol {
            return false;
        }
        let l = 0.5 * self.length_m;
        if lo.x < -l - tol || hi.x > l + tol {
            return false;
        }
        // every length it reaches into must be wide enough
        self.boxes().iter().all(|b| {
            let overlaps = hi.x.min(b.hi.x) - lo.x.max(b.lo.x) > tol;
            !overlaps || (lo.y >= b.lo.y - tol && hi.y <= b.hi.y + tol)
        })
    }

    /// Immersed volume and its first moment (centre of buoyancy = centroid) at `att`:
    /// the hull below the sea surface u · p = u · (0, 0, T).
    pub fn immersed(&self, att: &Attitude) -> Solid {
        let (up, sea) = (att.up(), att.sea_level_m());
        self.boxes().iter().map(|b| b.below(&up, sea)).fold(
            Solid {
                volume_m3: 0.0,
                moment_m4: Vector3::zeros(),
            },
            |a, s| Solid {
                volume_m3: a.volume_m3 + s.volume_m3,
                moment_m4: a.moment_m4 + s.moment_m4,
            },
        )
    }

    /// Whether the reserve buoyancy is gone at `att`: the deck under water across the
    /// whole beam at midships (what is left is at the ends, and a real ship floods down
    /// through them), or everywhere.
    pub fn deck_submerged(&self, att: &Attitude) -> bool {
        let sea = att.sea_level_m();
        let under = |p: &Vector3<f64>| att.height_m(p) < sea;
        let (b, d) = (0.5 * self.beam_at_m(0.0), self.depth_m);
        let midships = [Vector3::new(0.0, -b, d), Vector3::new(0.0, b, d)];
        midships.iter().all(under)
            || self
                .boxes()
                .iter()
                .all(|c| c.corners().iter().filter(|p| p.z == d).all(under))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The box barge of issue 32's reference case (L 100, B 20, depth 12 m).
    pub(crate) const HULL: BoxHull = BoxHull::new(100.0, 20.0, 12.0);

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

    #[test]
    fn stepped_hull_is_the_sum_of_its_lengths() {
        // a 60 m parallel body of beam 20 m between two 20 m ends of beam 10 m
        let hull = BoxHull {
            stations: vec![
                Station {
                    x_from_m: -50.0,
                    x_to_m: -30.0,
                    beam_m: 10.0,
                },
                Station {
                    x_from_m: -30.0,
                    x_to_m: 30.0,
                    beam_m: 20.0,
                },
                Station {
                    x_from_m: 30.0,
                    x_to_m: 50.0,
                    beam_m: 10.0,
                },
            ],
            ..HULL
        };
        hull.validate().unwrap();
        let t = 4.0;
        let s = hull.immersed(&Attitude::upright(t));
        assert!((s.volume_m3 - (60.0 * 20.0 + 2.0 * 20.0 * 10.0) * t).abs() < 1e-9);
        assert!(s.centroid_m().x.abs() < 1e-12 && (s.centroid_m().z - 2.0).abs() < 1e-12);
        // heeled 5°: the same volume; B moves to starboard by I_T tan φ / ∇ (wall-sided)
        let phi = 5.0_f64.to_radians();
        let h = hull.immersed(&Attitude {
            heel_rad: phi,
            ..Attitude::upright(t)
        });
        let i_t = (60.0 * 20.0_f64.powi(3) + 2.0 * 20.0 * 10.0_f64.powi(3)) / 12.0;
        assert!((h.volume_m3 / s.volume_m3 - 1.0).abs() < 1e-13);
        assert!((h.centroid_m().y + i_t * phi.tan() / s.volume_m3).abs() < 1e-10);
        assert!(hull.contains(
            &Vector3::new(-40.0, -5.0, 0.0),
            &Vector3::new(0.0, 0.0, 12.0),
            1e-6
        ));
        assert!(!hull.contains(
            &Vector3::new(-40.0, -10.0, 0.0),
            &Vector3::new(0.0, 0.0, 12.0),
            1e-6
        ));
        let gap = BoxHull {
            stations: vec![hull.stations[0], hull.stations[2]],
            ..HULL
        };
        assert_eq!(
            gap.validate().unwrap_err().field(),
            Some("hull.stations[1].x_from_m")
        );
    }
}
