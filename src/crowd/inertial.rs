//! What the moving deck does to a person: gravity along the inclined deck, centrifugal,
//! Coriolis, Euler and heave forces in the ship frame (the seed's eq. 5–6), the normal
//! load that sets the friction limit, and the slip trigger.
//!
//! Ship frame (DESIGN.md): x forward, y to port, z up, origin at the centre of rotation.
//! Roll θ about +x (> 0 starboard down), pitch ψ about +y (> 0 bow down), heave ζ up.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::FieldError;
use crate::sea::MotionSample;
use crate::sea::sea_state::G;

/// Deck-motion parameters of the crowd.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotionParams {
    /// μ [-]: one friction coefficient of shoe on every floor, the seed's k, in place of
    /// the surfaces' own (`crowd::footing::Surfaces`: interior 0.6, open deck 0.4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// k_gait [-]: slowing of walkers per unit of deck acceleration beyond the static
    /// pull, in g: v0' = v0 (1 − k_gait |a_dyn| / g). 1.5 gives 15 % slower walking at
    /// 0.1 g — the top of the TNO dynamic range ("up to 15 %"); the Dalian training ship's
    /// 3.8–10.3 % under roll lie inside it. A static list slows people through the
    /// measured slope factors of `crowd::gait` instead.
    pub gait_slowdown: f64,
    /// l/h across [-]: half-stance width over the height of the centre of gravity; a
    /// standing person tips when the lateral force estimator exceeds it (Graham 1990).
    pub tip_lateral: f64,
    /// l/h fore-and-aft [-] (Graham 1990: ≈ 0.17).
    pub tip_longitudinal: f64,
    /// h [m]: height of a person's centre of gravity above the deck; roll and pitch
    /// accelerations act on the body at h/3 (the (h/3) φ̈ term of Graham's LFE).
    pub cg_height_m: f64,
    /// How long a person who tips stops to brace or grab a support [s] (assumption: one
    /// recovery step and a pause; the MII literature counts events, not their length).
    pub brace_s: f64,
    /// Speed hand over hand along a handrail where one cannot stand, as a share of the
    /// person's level walking speed [-] (assumption; see docs/model.md).
    pub rail_speed_factor: f64,
    /// Optional comfort threshold [m/s²]: people reach for support when the in-plane
    /// acceleration exceeds it (TNO: ≈ 0.5 m/s²). `None`: only the friction trigger.
    pub comfort_threshold: Option<f64>,
    /// A slipping person lets go once the demand has stayed below this share of the limit
    /// for `release_after_s` [-].
    pub release_ratio: f64,
    /// [s]
    pub release_after_s: f64,
}

impl Default for MotionParams {
    fn default() -> Self {
        MotionParams {
            friction: None,
            gait_slowdown: 1.5,
            tip_lateral: 0.25,
            tip_longitudinal: 0.17,
            cg_height_m: 1.0,
            brace_s: 2.0,
            rail_speed_factor: 0.25,
            comfort_threshold: None,
            release_ratio: 0.9,
            release_after_s: 1.0,
        }
    }
}

impl MotionParams {
    pub fn validate(&self) -> Result<(), FieldError> {
        let checks = [
            ("gait_slowdown", self.gait_slowdown, 0.0, 5.0),
            ("tip_lateral", self.tip_lateral, 0.05, 2.0),
            ("tip_longitudinal", self.tip_longitudinal, 0.05, 2.0),
            ("cg_height_m", self.cg_height_m, 0.3, 2.0),
            ("brace_s", self.brace_s, 0.0, 30.0),
            ("rail_speed_factor", self.rail_speed_factor, 0.01, 1.0),
            ("release_ratio", self.release_ratio, 0.1, 1.0),
            ("release_after_s", self.release_after_s, 0.0, 60.0),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(FieldError::new(
                    format!("motion.{name}"),
                    format!("must be between {lo} and {hi}, got {v}"),
                ));
            }
        }
        if let Some(mu) = self.friction {
            crate::error::check_between("motion.friction", mu, 0.05, 2.0)?;
        }
        if let Some(a) = self.comfort_threshold
            && !(a.is_finite() && a > 0.0 && a <= 10.0)
        {
            return Err(FieldError::new(
                "motion.comfort_threshold",
                format!("must be above 0 and at most 10 m/s², got {a}"),
            ));
        }
        Ok(())
    }
}

/// Attitude and rates of the ship at one instant: static heel / trim plus the motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeckState {
    /// Total roll θ and pitch ψ [rad].
    pub roll: f64,
    pub pitch: f64,
    /// ω = (θ', ψ', 0) [rad/s] (small-angle body rates).
    pub omega: Vector3<f64>,
    /// dω/dt [rad/s²].
    pub alpha: Vector3<f64>,
    /// ζ'' [m/s²].
    pub heave_acc: f64,
    /// Surge and sway accelerations of the origin, ship axes (x, y, 0) [m/s²].
    pub surge_sway_acc: Vector3<f64>,
    /// Earth's vertical (up) in the ship frame, from `roll` and `pitch` (the constructors
    /// set both; every person on deck reads it each step).
    up: Vector3<f64>,
}

/// Earth's vertical (up) expressed in the ship frame, for the attitude R = R_y(ψ) R_x(θ).
fn up(roll: f64, pitch: f64) -> Vector3<f64> {
    let (st, ct) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    // Rᵀ ẑ: roll > 0 tips +y (port) up, so "up" leans to port; pitch > 0 (bow down)
    // leans it aft.
    Vector3::new(-sp, st * cp, ct * cp)
}

impl DeckState {
    /// A ship at rest with a static heel and trim [rad].
    pub fn still(heel: f64, trim: f64) -> Self {
        DeckState {
            roll: heel,
            pitch: trim,
            up: up(heel, trim),
            omega: Vector3::zeros(),
            alpha: Vector3::zeros(),
            heave_acc: 0.0,
            surge_sway_acc: Vector3::zeros(),
        }
    }

    /// Static heel and trim plus a motion sample.
    pub fn from_sample(heel: f64, trim: f64, s: &MotionSample) -> Self {
        let (roll, pitch) = (heel + s.roll, trim + s.pitch);
        DeckState {
            roll,
            pitch,
            up: up(roll, pitch),
            omega: Vector3::new(s.roll_rate, s.pitch_rate, 0.0),
            alpha: Vector3::new(s.roll_acc, s.pitch_acc, 0.0),
            heave_acc: s.heave_acc,
            surge_sway_acc: Vector3::new(s.surge_acc, s.sway_acc, 0.0),
        }
    }

    /// Apparent acceleration felt by a person at `r` moving at `v` (ship frame) [m/s²]:
    /// a = g − ζ'' ẑ − a_xy − ω × (ω × r) − 2 ω × v − ω̇ × r (Newton in the rotating ship
    /// frame; seed eq. 5–6, with the fictitious forces' physical signs; a_xy the surge and
    /// sway of the origin: measured, or in a simulated sea the sway of `sea::motion`).
    pub fn apparent(&self, r: Vector3<f64>, v: Vector3<f64>) -> Vector3<f64> {
        let up = self.up;
        let gravity = -up * G;
        let heave = -up * self.heave_acc;
        let w = self.omega;
        gravity + heave
            - self.surge_sway_acc
            - w.cross(&w.cross(&r))
            - 2.0 * w.cross(&v)
            - self.alpha.cross(&r)
    }

    /// What a point `dr` further from the centre of rotation feels more [m/s²]: the
    /// position terms of `apparent` are linear in r, so a(r + dr, v) = a(r, v) + this.
    pub fn shift(&self, dr: Vector3<f64>) -> Vector3<f64> {
        let w = self.omega;
        -w.cross(&w.cross(&dr)) - self.alpha.cross(&dr)
    }
}

/// The deck-plane pull and the footing of a person at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footing {
    /// In-plane apparent acceleration (x, y) [m/s²]: what pulls the person along the deck.
    pub in_plane: [f64; 2],
    /// Normal load per unit mass N/m [m/s²] (g cos θ cos ψ at rest).
    pub normal: f64,
}

impl Footing {
    pub fn at(state: &DeckState, r: Vector3<f64>, v: Vector3<f64>) -> Self {
        let a = state.apparent(r, v);
        Footing {
            in_plane: [a.x, a.y],
            normal: -a.z,
        }
    }

    /// The footing where the apparent acceleration is `da` more (`DeckState::shift`).
    pub fn shifted(&self, da: Vector3<f64>) -> Self {
        Footing {
            in_plane: [self.in_plane[0] + da.x, self.in_plane[1] + da.y],
            normal: self.normal - da.z,
        }
    }

    /// |in-plane demand| / (μ N): above 1 friction cannot hold the person (the seed's
    /// trigger k m g cos θ cos ψ < m g √(1 − cos²θ cos²ψ), generalised to any motion).
    pub fn demand_ratio(&self, friction: f64) -> f64 {
        let pull =
            (self.in_plane[0] * self.in_plane[0] + self.in_plane[1] * self.in_plane[1]).sqrt();
        if self.normal <= 0.0 {
            f64::INFINITY
        } else {
            pull / (friction * self.normal)
        }
    }
}

/// The tipping criterion of a standing person (Graham 1990; Baitis, Applebee & McNamara
/// 1984): the force estimators across and fore-and-aft over the normal load, each against
/// its l/h. Returns the larger of |LFE_y| / (N · l/h)_y and |LFE_x| / (N · l/h)_x: above 1
/// the person tips (a motion-induced interruption).
///
/// `lfe` is the in-plane apparent acceleration at h/3 above the feet, less the steady pull
/// of a static list, which a person compensates by leaning (people walk at 20° of list:
/// TNO, SHEBA); the estimator measures what the motion adds.
pub fn tipping_ratio(lfe: [f64; 2], normal: f64, params: &MotionParams) -> f64 {
    if normal <= 0.0 {
        return f64::INFINITY;
    }
    let across = lfe[1].abs() / (normal * params.tip_lateral);
    let along = lfe[0].abs() / (normal * params.tip_longitudinal);
    across.max(along)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(state: &DeckState, x: f64, y: f64, z: f64) -> Footing {
        Footing::at(state, Vector3::new(x, y, z), Vector3::zeros())
    }

    #[test]
    fn level_ship_at_rest_pulls_nowhere_and_loads_with_g() {
        let f = at(&DeckState::still(0.0, 0.0), 10.0, -3.0, 12.0);
        assert_eq!(f.in_plane, [0.0, 0.0]);
        assert!((f.normal - G).abs() < 1e-12);
    }

    #[test]
    fn heel_to_starboard_pushes_people_to_starboard() {
        let f = at(&DeckState::still(10f64.to_radians(), 0.0), 0.0, 0.0, 5.0);
        assert!(f.in_plane[1] < 0.0, "−y is starboard: {:?}", f.in_plane);
        assert!((f.in_plane[1] + G * 10f64.to_radians().sin()).abs() < 1e-12);
        assert!(f.in_plane[0].abs() < 1e-12);
    }

    #[test]
    fn bow_down_trim_pulls_people_forward() {
        let f = at(&DeckState::still(0.0, 5f64.to_radians()), 0.0, 0.0, 0.0);
        assert!(f.in_plane[0] > 0.0);
    }

    #[test]
    fn static_trigger_matches_the_seed_formula() {
        // Seed: slip when tan(inclination) > k; for roll alone inclination = θ.
        let k: f64 = 0.4;
        let below = at(&DeckState::still(k.atan() - 0.01, 0.0), 0.0, 0.0, 0.0);
        let above = at(&DeckState::still(k.atan() + 0.01, 0.0), 0.0, 0.0, 0.0);
        assert!(below.demand_ratio(k) < 1.0 && above.demand_ratio(k) > 1.0);
        // Combined roll and pitch: √(1 − cos²θ cos²ψ) / (cos θ cos ψ).
        let (th, ps) = (0.2f64, 0.15f64);
        let f = at(&DeckState::still(th, ps), 0.0, 0.0, 0.0);
        let c = th.cos() * ps.cos();
        let seed = (1.0 - c * c).sqrt() / c / k;
        assert!((f.demand_ratio(k) - seed).abs() < 1e-12);
    }

    #[test]
    fn upper_deck_feels_more_lateral_acceleration_in_the_same_roll() {
        let s = DeckState {
            roll: 0.0,
            pitch: 0.0,
            omega: Vector3::new(0.05, 0.0, 0.0),
            alpha: Vector3::new(0.03, 0.0, 0.0),
            ..DeckState::still(0.0, 0.0)
        };
        let low = at(&s, 0.0, 0.0, 3.0).in_plane[1].abs();
        let high = at(&s, 0.0, 0.0, 20.0).in_plane[1].abs();
        assert!(high > 5.0 * low, "{high} vs {low}");
        // Euler term: −ω̇ × r has y-component +θ'' z.
        assert!((at(&s, 0.0, 0.0, 20.0).in_plane[1] - 0.03 * 20.0).abs() < 1e-12);
    }

    #[test]
    fn a_standing_person_tips_at_graham_s_quarter_g_across() {
        // Pure roll acceleration about a centre 10 m below the person: the Euler term
        // gives a_y = θ'' (z + h/3); tipping at |a_y| / g = l/h = 0.25.
        let p = MotionParams::default();
        let z = 10.0 + p.cg_height_m / 3.0;
        let tip_at = p.tip_lateral * G / z;
        for (alpha, tips) in [(0.97 * tip_at, false), (1.03 * tip_at, true)] {
            let s = DeckState {
                alpha: Vector3::new(alpha, 0.0, 0.0),
                ..DeckState::still(0.0, 0.0)
            };
            let f = at(&s, 0.0, 0.0, z);
            assert_eq!(
                tipping_ratio(f.in_plane, f.normal, &p) > 1.0,
                tips,
                "{alpha}"
            );
        }
        // Fore-and-aft the stance is narrower: 0.17.
        let s = DeckState {
            alpha: Vector3::new(0.0, 0.18 * G / z, 0.0),
            ..DeckState::still(0.0, 0.0)
        };
        let f = at(&s, 0.0, 0.0, z);
        assert!(tipping_ratio(f.in_plane, f.normal, &p) > 1.0);
    }

    #[test]
    fn heave_up_presses_people_onto_the_deck() {
        let s = DeckState {
            heave_acc: 1.5,
            ..DeckState::still(0.0, 0.0)
        };
        assert!((at(&s, 0.0, 0.0, 0.0).normal - (G + 1.5)).abs() < 1e-12);
    }

    #[test]
    fn coriolis_deflects_a_walker_in_a_rolling_ship() {
        let s = DeckState {
            omega: Vector3::new(0.1, 0.0, 0.0),
            ..DeckState::still(0.0, 0.0)
        };
        // Walking to port (+y) while rolling: −2 ω × v = −2 (0.1 x̂ × 1 ŷ) = −0.2 ẑ.
        let a = s.apparent(Vector3::zeros(), Vector3::new(0.0, 1.0, 0.0));
        assert!((a.z - (-G - 0.2)).abs() < 1e-12);
    }

    #[test]
    fn a_shifted_footing_is_the_footing_at_the_shifted_point() {
        let s = DeckState {
            omega: Vector3::new(0.08, -0.03, 0.0),
            alpha: Vector3::new(0.2, 0.05, 0.0),
            heave_acc: 0.7,
            ..DeckState::still(0.1, -0.02)
        };
        let (r, v) = (Vector3::new(12.0, -4.0, 9.0), Vector3::new(0.8, 0.6, 0.0));
        let dr = Vector3::new(0.0, 0.0, 1.0 / 3.0);
        let direct = Footing::at(&s, r + dr, v);
        let shifted = Footing::at(&s, r, v).shifted(s.shift(dr));
        assert!((direct.in_plane[0] - shifted.in_plane[0]).abs() < 1e-12);
        assert!((direct.in_plane[1] - shifted.in_plane[1]).abs() < 1e-12);
        assert!((direct.normal - shifted.normal).abs() < 1e-12);
        // The shift is not nothing: h/3 up in this roll is 0.07 m/s² across.
        assert!((direct.in_plane[1] - Footing::at(&s, r, v).in_plane[1]).abs() > 0.05);
    }
}
