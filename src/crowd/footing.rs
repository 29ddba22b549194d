//! Footing on a listing floor: what a person can still do where the floor's steady pull
//! per unit of normal load is `s` (tan of the inclination) and its static friction is μ.
//! Sources and the table beside them: docs/model.md, "Footing to the limit".
//!
//! Standing holds while s ≤ μ. Walking asks more of the floor than standing: the friction
//! a walker's heel strike needs is about the level demand plus the slope's, s + 0.2
//! (Yamaguchi & Hokkirigawa 2008, walking-mode maps: static μ above 0.47 prevented slips
//! in level walking; the demand rises with the slope on their inclined map). So:
//!
//! - `Walk`: s ≤ μ − 0.2: people walk unaided (the measured slope factors of `gait`).
//! - `Braced`: μ − 0.2 < s ≤ μ: people walk with a hand on a rail or a wall, slower the
//!   nearer the standing limit (down to `BRACED_AT_LIMIT` of their gait there).
//! - `Crawl`: μ < s ≤ μ + `CRAWL_MARGIN`: nobody stands; people move on all fours, knees
//!   and hands spreading the load and gripping door frames, furniture and cabin fronts.
//! - `Isolated`: beyond that, only a handrail leading on moves a person (hand over hand);
//!   where none does, they are isolated (Kim, Kim & Han 2020's "walking limit angle").
//!
//! Speeds are continuous at the walking limit and fall by at most `BRACED_AT_LIMIT /
//! CRAWL_FACTOR` (1.43) at the standing limit, so no angle turns a walking crowd into a
//! frozen one.

use serde::{Deserialize, Serialize};

use crate::error::FieldError;
use crate::geometry::{Aabb, Vec2, ring_contains};
use crate::ship::layout::{Area, Deck};

pub use crate::ship::layout::Surface;

/// Friction a walker needs beyond the slope's own [-] (Yamaguchi & Hokkirigawa 2008: the
/// required coefficient of friction of level walking, 0.17–0.25 over step lengths 0.55–
/// 0.95 m and 1.0–1.9 m/s).
pub const WALK_MARGIN: f64 = 0.2;
/// What crawling on all fours holds beyond the standing limit [-] (assumption: knees,
/// forearms and hands on the floor and on anything to grip; no measured figure found).
pub const CRAWL_MARGIN: f64 = 0.3;
/// Gait factor of braced walking at the standing limit [-] (assumption: TNO and SHEBA's
/// volunteers used handholds at 15–20° and were up to 35 % slower; half speed with a hand
/// on the rail at the limit itself).
pub const BRACED_AT_LIMIT: f64 = 0.5;
/// Speed on all fours as a share of level walking speed [-] (assumption: about 0.45 m/s
/// for a 1.3 m/s walker, below the 0.5–0.7 m/s of hands-and-knees crawling on the level
/// reported in smoke-escape trials, since the floor slopes).
pub const CRAWL_FACTOR: f64 = 0.35;

/// One surface's friction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Static friction coefficient of shoe on floor [-].
    pub mu: f64,
}

/// The static friction of each kind of floor; a scenario may override any of them
/// (`"surfaces": {"open_deck": {"mu": 0.3}}` for rain and spray).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Surfaces {
    /// 0.6: dry shoe soles on carpet or vinyl hold 0.5–0.8 (Yamaguchi & Hokkirigawa 2008).
    pub interior: Friction,
    /// 0.4: wet painted steel holds 0.3–0.45 (`reference/deck-motion.md`).
    pub open_deck: Friction,
    /// 0.6: dry treads with anti-slip nosings, as interior floors (assumption).
    pub stair: Friction,
}

impl Default for Surfaces {
    fn default() -> Self {
        Surfaces {
            interior: Friction { mu: 0.6 },
            open_deck: Friction { mu: 0.4 },
            stair: Friction { mu: 0.6 },
        }
    }
}

impl Surfaces {
    /// One μ on every floor (the older `motion.friction`).
    pub fn uniform(mu: f64) -> Self {
        let f = Friction { mu };
        Surfaces {
            interior: f,
            open_deck: f,
            stair: f,
        }
    }

    pub fn mu(&self, s: Surface) -> f64 {
        match s {
            Surface::Interior => self.interior.mu,
            Surface::OpenDeck => self.open_deck.mu,
            Surface::Stair => self.stair.mu,
        }
    }

    pub fn validate(&self) -> Result<(), FieldError> {
        for (name, f) in [
            ("interior", self.interior),
            ("open_deck", self.open_deck),
            ("stair", self.stair),
        ] {
            if !(f.mu.is_finite() && (0.05..=2.0).contains(&f.mu)) {
                return Err(FieldError::new(
                    format!("surfaces.{name}.mu"),
                    format!("must be between 0.05 and 2, got {}", f.mu),
                ));
            }
        }
        Ok(())
    }
}

/// Where a deck's floor is not interior: its walkable areas of another surface, each with
/// its bounding box (most decks have none, and a lookup is then free).
#[derive(Clone, Debug, Default)]
pub struct DeckFloors {
    regions: Vec<(Aabb, Area)>,
}

impl DeckFloors {
    pub fn of(deck: &Deck) -> Self {
        DeckFloors {
            regions: deck
                .walkable
                .iter()
                .filter(|a| !a.surface.is_interior())
                .map(|a| (Aabb::of_points(&a.outer), a.clone()))
                .collect(),
        }
    }

    /// The floor at `p`: the first area of another surface holding it, else interior.
    pub fn at(&self, p: Vec2) -> Surface {
        self.regions
            .iter()
            .find(|(b, a)| {
                b.contains(p)
                    && ring_contains(&a.outer, p)
                    && !a.holes.iter().any(|h| ring_contains(h, p))
            })
            .map_or(Surface::Interior, |(_, a)| a.surface)
    }
}

/// How a person moves on a floor (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stance {
    Walk,
    Braced,
    Crawl,
    Isolated,
}

/// The stance at a steady pull `s` (tan of the inclination) on a floor of friction `mu`,
/// and the factor it puts on the gait of the slope tables (0 when isolated).
pub fn stance(s: f64, mu: f64) -> (Stance, f64) {
    let walk_limit = (mu - WALK_MARGIN).max(0.0);
    if s <= walk_limit {
        (Stance::Walk, 1.0)
    } else if s <= mu {
        let u = (s - walk_limit) / (mu - walk_limit);
        (Stance::Braced, 1.0 - (1.0 - BRACED_AT_LIMIT) * u)
    } else if s <= mu + CRAWL_MARGIN {
        (Stance::Crawl, CRAWL_FACTOR)
    } else {
        (Stance::Isolated, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tan(deg: f64) -> f64 {
        deg.to_radians().tan()
    }

    #[test]
    fn on_a_dry_interior_floor_people_walk_unaided_to_21_degrees_and_stand_to_30() {
        let mu = Surfaces::default().interior.mu;
        assert_eq!(stance(tan(21.0), mu).0, Stance::Walk);
        assert_eq!(stance(tan(22.0), mu).0, Stance::Braced);
        assert_eq!(stance(tan(30.0), mu).0, Stance::Braced);
        assert_eq!(stance(tan(31.5), mu).0, Stance::Crawl);
        // Beyond 42° (tan 0.9) only a rail moves anyone.
        assert_eq!(stance(tan(43.0), mu).0, Stance::Isolated);
    }

    #[test]
    fn a_wet_open_deck_needs_a_hand_from_11_degrees_and_all_fours_from_22() {
        let mu = Surfaces::default().open_deck.mu;
        assert_eq!(stance(tan(11.0), mu).0, Stance::Walk);
        assert_eq!(stance(tan(12.0), mu).0, Stance::Braced);
        assert_eq!(stance(tan(23.0), mu).0, Stance::Crawl);
        assert_eq!(stance(tan(30.0), mu).0, Stance::Crawl);
    }

    #[test]
    fn the_factor_only_falls_and_by_at_most_1_43_times_in_a_twentieth_of_a_degree() {
        for mu in [0.3, 0.4, 0.6, 0.8] {
            let mut last = 1.0;
            for k in 1..=600 {
                let f = stance(tan(k as f64 * 0.05), mu).1;
                assert!(f <= last, "μ {mu} at {}°", k as f64 * 0.05);
                if f > 0.0 {
                    let step = last / f;
                    assert!(
                        step <= 1.01 * BRACED_AT_LIMIT / CRAWL_FACTOR,
                        "μ {mu}: {step}"
                    );
                }
                last = f;
            }
        }
    }

    #[test]
    fn the_braced_factor_starts_at_one_and_ends_at_its_limit() {
        let mu = 0.6;
        assert!((stance(mu - WALK_MARGIN + 1e-9, mu).1 - 1.0).abs() < 1e-6);
        assert!((stance(mu, mu).1 - BRACED_AT_LIMIT).abs() < 1e-12);
    }

    #[test]
    fn surfaces_out_of_range_are_named() {
        let mut s = Surfaces::default();
        s.open_deck.mu = 0.0;
        assert_eq!(s.validate().unwrap_err().path, "surfaces.open_deck.mu");
    }
}
