//! The damaged ship's equilibrium by the added-weight method: the intact ship plus each
//! compartment's floodwater as a weight at its centroid, the free surface of every
//! compartment horizontal at the attitude being tried.
//!
//! Unknowns: draught at midships on the centreline, heel, trim. Conditions: buoyancy =
//! weight, and the centre of buoyancy on the vertical through the centre of gravity (its
//! moment about the two earth-horizontal axes vanishes). Newton's method with a
//! finite-difference Jacobian and a backtracking line search. Each residual evaluation
//! finds every compartment's level for its volume at that attitude, so the attitude and
//! the levels are solved together, to one fixed point.

use super::attitude::Attitude;
use super::compartment::{Compartment, Floodwater};
use super::error::{FloodError, check_closed, check_open_low};
use super::hull::BoxHull;
use super::opening::Side;
use crate::sea::hull::RHO_SEA;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Heel beyond which the ship counts as capsized [rad] (60°).
pub const CAPSIZE_HEEL_RAD: f64 = std::f64::consts::FRAC_PI_3;

/// Relative tolerance of the force and moment balance [-].
pub const BALANCE_TOLERANCE: f64 = 1e-9;

/// The intact ship: its hull, lightship-plus-load mass and centre of gravity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntactShip {
    /// The hull.
    pub hull: BoxHull,
    /// Intact mass m0 [kg].
    pub mass_kg: f64,
    /// Longitudinal centre of gravity from midships [m], forward positive.
    #[serde(default)]
    pub lcg_m: f64,
    /// Transverse centre of gravity from the centreline [m], to port positive.
    #[serde(default)]
    pub tcg_m: f64,
    /// Centre of gravity above the keel, KG [m].
    pub kg_m: f64,
}

impl IntactShip {
    /// Check the fields; the error names the field.
    pub fn validate(&self) -> Result<(), FloodError> {
        self.hull.validate()?;
        let h = &self.hull;
        check_open_low("ship.mass_kg", self.mass_kg, 0.0, RHO_SEA * h.volume_m3())?;
        check_closed(
            "ship.lcg_m",
            self.lcg_m,
            -0.5 * h.length_m,
            0.5 * h.length_m,
        )?;
        check_closed("ship.tcg_m", self.tcg_m, -0.5 * h.beam_m, 0.5 * h.beam_m)?;
        check_closed("ship.kg_m", self.kg_m, 0.0, 3.0 * h.depth_m)
    }

    /// Centre of gravity in ship axes [m].
    pub fn cog_m(&self) -> Vector3<f64> {
        Vector3::new(self.lcg_m, self.tcg_m, self.kg_m)
    }

    /// Upright even-keel draught of the intact hull, m0 / (ρ A_wp) [m] (a first guess).
    pub fn intact_draught_m(&self) -> f64 {
        self.mass_kg / (RHO_SEA * self.hull.waterplane_m2())
    }
}

/// A floating equilibrium and the floodwater at it.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    /// The attitude.
    pub attitude: Attitude,
    /// Each compartment's water at that attitude.
    pub water: Vec<Floodwater>,
}

impl Equilibrium {
    /// The free-surface level on `side` of an opening: the sea's, or the compartment's
    /// water's (earth height above the keel origin) [m].
    pub fn level_m(&self, side: Side) -> f64 {
        match side {
            Side::Sea => self.attitude.sea_level_m(),
            Side::Compartment(k) => self.water[k].level_m,
        }
    }
}

/// What the hydrostatics allow for given floodwater volumes.
#[derive(Clone, Debug, PartialEq)]
pub enum Floatation {
    /// A stable equilibrium with |heel| ≤ 60°.
    Floating(Equilibrium),
    /// No equilibrium stable in heel within 60° of heel (`heel_rad`: the last heel tried).
    Capsized {
        /// Heel of the equilibrium found beyond the limit, or of the last iterate [rad].
        heel_rad: f64,
    },
    /// Reserve buoyancy gone: the weight exceeds the whole hull's buoyancy, the deck is
    /// under water everywhere, or no trim is stable (she plunges by the head or stern).
    Sinking,
}

/// The equilibrium with floodwater `volumes_m3` (one per compartment), from `guess`.
pub fn equilibrium(
    ship: &IntactShip,
    compartments: &[Compartment],
    volumes_m3: &[f64],
    guess: &Attitude,
) -> Floatation {
    let water_mass: f64 = volumes_m3.iter().map(|v| RHO_SEA * v.max(0.0)).sum();
    if ship.mass_kg + water_mass >= RHO_SEA * ship.hull.volume_m3() {
        return Floatation::Sinking;
    }
    let problem = Problem {
        ship,
        compartments,
        volumes_m3,
        to_sea: None,
    };
    // the guess first, then restarts on either side (an unstable upright state, a loll)
    let mut last_heel = guess.heel_rad;
    let mut plunges = false;
    let restarts = [0.0, 0.1, -0.1, 0.3, -0.3, 0.6, -0.6];
    for dh in restarts {
        let start = Attitude {
            heel_rad: guess.heel_rad + dh,
            ..*guess
        };
        match problem.newton(start) {
            Newton::Converged {
                att,
                heel_stable,
                trim_stable,
            } => {
                if ship.hull.deck_submerged(&att) {
                    return Floatation::Sinking;
                }
                last_heel = att.heel_rad;
                // no longitudinal stability left: she founders by the head or the stern
                plunges |= !trim_stable;
                if heel_stable && trim_stable && att.heel_rad.abs() <= CAPSIZE_HEEL_RAD {
                    let water = problem.water(&att);
                    return Floatation::Floating(Equilibrium {
                        attitude: att,
                        water,
                    });
                }
            }
            Newton::Diverged { att } => {
                last_heel = att.heel_rad;
                plunges |= att.trim_rad.abs() > PLUNGE_TRIM_RAD;
            }
        }
    }
    if plunges {
        Floatation::Sinking
    } else {
        Floatation::Capsized {
            heel_rad: last_heel,
        }
    }
}

/// Trim beyond which a diverging search counts as a plunge (sinking) [rad] (30°).
const PLUNGE_TRIM_RAD: f64 = std::f64::consts::FRAC_PI_6;

/// The end of one Newton search.
enum Newton {
    /// Balanced to the tolerance; stability in heel and in trim at that attitude.
    Converged {
        att: Attitude,
        heel_stable: bool,
        trim_stable: bool,
    },
    /// No balance found; the last iterate.
    Diverged { att: Attitude },
}

struct Problem<'a> {
    ship: &'a IntactShip,
    compartments: &'a [Compartment],
    volumes_m3: &'a [f64],
    /// Compartments open to the sea, flooded to its level at every attitude (lost
    /// buoyancy) instead of holding their volume; None: every volume held.
    to_sea: Option<&'a [bool]>,
}

impl Problem<'_> {
    fn water(&self, att: &Attitude) -> Vec<Floodwater> {
        self.compartments
            .iter()
            .zip(self.volumes_m3)
            .enumerate()
            .map(|(k, (c, v))| match self.to_sea {
                Some(open) if open[k] => c.water(att, c.volume_below_m3(att, att.sea_level_m())),
                _ => c.water(att, *v),
            })
            .collect()
    }

    /// Scaled residual: (buoyancy − weight)/weight and the moments of buoyancy minus
    /// weight about the earth-horizontal forward and transverse axes / (weight × L or B).
    fn residual(&self, u: &Vector3<f64>) -> Vector3<f64> {
        let att = attitude(u);
        let (fwd, side) = att.horizontal_axes();
        let mut mass = self.ship.mass_kg;
        let mut moment = self.ship.mass_kg * self.ship.cog_m();
        for w in self.water(&att) {
            let m = RHO_SEA * w.volume_m3.max(0.0);
            mass += m;
            moment += m * w.centroid_m;
        }
        let b = self.ship.hull.immersed(&att);
        let (mb, momb) = (RHO_SEA * b.volume_m3, RHO_SEA * b.moment_m4);
        let d = momb - moment;
        // the centre of buoyancy on the vertical through G: no lever about either axis
        Vector3::new(
            (mb - mass) / mass,
            d.dot(&fwd) / (mass * self.ship.hull.length_m),
            d.dot(&side) / (mass * self.ship.hull.beam_m),
        )
    }

    fn converged(r: &Vector3<f64>) -> bool {
        r.iter().all(|x| x.abs() <= BALANCE_TOLERANCE)
    }

    fn jacobian(&self, u: &Vector3<f64>, r: &Vector3<f64>) -> Matrix3<f64> {
        let steps = [1e-7 * self.ship.hull.depth_m, 1e-7, 1e-7];
        let mut j = Matrix3::zeros();
        for (k, h) in steps.iter().enumerate() {
            let mut up = *u;
            up[k] += h;
            j.set_column(k, &((self.residual(&up) - r) / *h));
        }
        j
    }

    /// Newton from `start`.
    fn newton(&self, start: Attitude) -> Newton {
        let mut u = Vector3::new(start.draught_m, start.heel_rad, start.trim_rad);
        let mut r = self.residual(&u);
        let depth = self.ship.hull.depth_m;
        for _ in 0..100 {
            let j = self.jacobian(&u, &r);
            if Self::converged(&r) {
                let (heel_stable, trim_stable) = stable(&j);
                return Newton::Converged {
                    att: attitude(&u),
                    heel_stable,
                    trim_stable,
                };
            }
            let Some(mut du) = j.lu().solve(&(-r)) else {
                return Newton::Diverged { att: attitude(&u) };
            };
            // damp: at most 0.2 D of draught and 0.1 rad of heel or trim per step
            let scale = (du[0].abs() / (0.2 * depth))
                .max(du[1].abs() / 0.1)
                .max(du[2].abs() / 0.1);
            if scale > 1.0 {
                du /= scale;
            }
            let mut lambda = 1.0;
            loop {
                let un = u + lambda * du;
                let rn = self.residual(&un);
                if rn.norm() < r.norm() * (1.0 - 1e-4 * lambda) || lambda < 1e-4 {
                    (u, r) = (un, rn);
                    break;
                }
                lambda *= 0.5;
            }
            if u[1].abs() > 1.5 || u[2].abs() > 1.0 || !u.iter().all(|x| x.is_finite()) {
                return Newton::Diverged { att: attitude(&u) };
            }
        }
        Newton::Diverged { att: attitude(&u) }
    }
}

/// The righting lever GZ [m] of the damaged ship held at heel `heel_rad` (free to sink
/// and trim): the horizontal distance from G (ship and floodwater) to the line of
/// buoyancy, positive when it turns her back towards upright, referred to the
/// displacement that stays (lost buoyancy's convention). Floodwater is held at
/// `volumes_m3`, except in the compartments marked in `to_sea`, which are open to the sea
/// and flood to its level at every heel (lost buoyancy, the usual damage-stability
/// convention). None when no draught and trim balance at that heel (she would sink).
pub fn righting_lever_m(
    ship: &IntactShip,
    compartments: &[Compartment],
    volumes_m3: &[f64],
    to_sea: &[bool],
    heel_rad: f64,
    guess: &Attitude,
) -> Option<(f64, Attitude)> {
    let problem = Problem {
        ship,
        compartments,
        volumes_m3,
        to_sea: Some(to_sea),
    };
    let at = |d: f64, t: f64| Vector3::new(d, heel_rad, t);
    let (mut d, mut t) = (guess.draught_m, guess.trim_rad);
    let mut r = problem.residual(&at(d, t));
    let depth = ship.hull.depth_m;
    for _ in 0..100 {
        if r[0].abs() <= BALANCE_TOLERANCE && r[1].abs() <= BALANCE_TOLERANCE {
            // the moment of buoyancy − weight about the transverse axis (r₂ is it over
            // the whole weight × B) over the displacement that stays: the water open to
            // the sea is lost buoyancy, not weight, so it is not in the denominator
            let att = attitude(&at(d, t));
            let water = problem.water(&att);
            let mut total = ship.mass_kg;
            let mut kept = ship.mass_kg;
            for (k, w) in water.iter().enumerate() {
                let m = RHO_SEA * w.volume_m3.max(0.0);
                total += m;
                if !to_sea[k] {
                    kept += m;
                }
            }
            // signed so that a lever against the heel is positive
            let gz = -heel_rad.signum() * r[2] * ship.hull.beam_m * total / kept;
            return Some((gz, att));
        }
        let (hd, ht) = (1e-7 * depth, 1e-7);
        let rd = (problem.residual(&at(d + hd, t)) - r) / hd;
        let rt = (problem.residual(&at(d, t + ht)) - r) / ht;
        let j = nalgebra::Matrix2::new(rd[0], rt[0], rd[1], rt[1]);
        let mut du = j.lu().solve(&nalgebra::Vector2::new(-r[0], -r[1]))?;
        let scale = (du[0].abs() / (0.2 * depth)).max(du[1].abs() / 0.1);
        if scale > 1.0 {
            du /= scale;
        }
        let norm = |r: &Vector3<f64>| r[0].hypot(r[1]);
        let mut lambda = 1.0;
        loop {
            let rn = problem.residual(&at(d + lambda * du[0], t + lambda * du[1]));
            if norm(&rn) < norm(&r) * (1.0 - 1e-4 * lambda) || lambda < 1e-4 {
                (d, t, r) = (d + lambda * du[0], t + lambda * du[1], rn);
                break;
            }
            lambda *= 0.5;
        }
        if t.abs() > 1.0 || !(d.is_finite() && t.is_finite()) {
            return None;
        }
    }
    None
}

fn attitude(u: &Vector3<f64>) -> Attitude {
    Attitude {
        draught_m: u[0],
        heel_rad: u[1],
        trim_rad: u[2],
    }
}

/// Stable in heel and trim at constant displacement: eliminate the draught from the
/// Jacobian (Schur complement); heeling further must bring a restoring moment about the
/// transverse axis (d r₂/dφ < 0) and trimming about the forward one (d r₁/dψ > 0).
fn stable(j: &Matrix3<f64>) -> (bool, bool) {
    let k = |a: usize, b: usize| j[(a, b)] - j[(a, 0)] * j[(0, b)] / j[(0, 0)];
    (k(2, 1) < 0.0, k(1, 2) > 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flood::hull::tests::HULL;

    fn ship(kg: f64, tcg: f64) -> IntactShip {
        IntactShip {
            hull: HULL,
            mass_kg: RHO_SEA * 100.0 * 20.0 * 5.0,
            lcg_m: 0.0,
            tcg_m: tcg,
            kg_m: kg,
        }
    }

    fn floating(f: Floatation) -> Attitude {
        match f {
            Floatation::Floating(e) => e.attitude,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn intact_upright() {
        let s = ship(6.0, 0.0);
        let a = floating(equilibrium(&s, &[], &[], &Attitude::upright(4.0)));
        assert!(
            (a.draught_m - 5.0).abs() < 1e-8 && a.heel_rad.abs() < 1e-9 && a.trim_rad.abs() < 1e-9
        );
    }

    #[test]
    fn off_centre_weight_wall_sided_heel() {
        // G off the centreline to starboard by t: tan φ (GM + ½ BM tan² φ) = t (wall-sided)
        let t = 0.5;
        let s = ship(6.0, -t);
        let a = floating(equilibrium(&s, &[], &[], &Attitude::upright(5.0)));
        let bm = 20.0_f64.powi(2) / (12.0 * 5.0);
        let gm = 2.5 + bm - 6.0;
        let tp = a.heel_rad.tan();
        assert!(a.heel_rad > 0.0);
        assert!(
            (tp * (gm + 0.5 * bm * tp * tp) - t).abs() < 1e-8,
            "{}",
            a.heel_rad.to_degrees()
        );
    }

    #[test]
    fn intact_righting_lever_is_wall_sided_while_the_deck_is_dry() {
        // GZ = sin φ (GM + ½ BM tan² φ) for a wall-sided box, while the deck edge is dry
        // and the bilge wet (tan φ < 5/10: 26.6°)
        let s = ship(6.0, 0.0);
        let bm = 20.0_f64.powi(2) / (12.0 * 5.0);
        let gm = 2.5 + bm - 6.0;
        for deg in [5.0_f64, 15.0, 25.0] {
            let phi = deg.to_radians();
            let (gz, att) =
                righting_lever_m(&s, &[], &[], &[], phi, &Attitude::upright(5.0)).unwrap();
            let want = phi.sin() * (gm + 0.5 * bm * phi.tan().powi(2));
            assert!((gz - want).abs() < 1e-7, "{deg}°: {gz} vs {want}");
            assert!((att.draught_m - 5.0).abs() < 1e-7 && att.trim_rad.abs() < 1e-9);
        }
    }

    #[test]
    fn negative_gm_lolls_and_overload_sinks() {
        // KG above KM: upright is unstable, the ship lolls to tan φ = √(−2 GM / BM)
        let s = ship(9.5, 0.0);
        let a = floating(equilibrium(&s, &[], &[], &Attitude::upright(5.0)));
        let bm = 20.0_f64.powi(2) / (12.0 * 5.0);
        let gm = 2.5 + bm - 9.5;
        assert!((a.heel_rad.abs().tan() - (-2.0 * gm / bm).sqrt()).abs() < 1e-7);
        let heavy = IntactShip {
            mass_kg: RHO_SEA * HULL.volume_m3() * 1.01,
            ..ship(6.0, 0.0)
        };
        assert_eq!(
            equilibrium(&heavy, &[], &[], &Attitude::upright(5.0)),
            Floatation::Sinking
        );
    }
}
