//! The generated ship's parameters: defaults (the seed's Costa Allegra), hull form, checks.

use serde::{Deserialize, Serialize};

use crate::error::FieldError;
use crate::geometry::Vec2;

/// What a deck holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeckUse {
    /// Cabins outboard of both side corridors and inside cabins between them.
    Cabins,
    /// Outside cabins only; the space between the corridors is not for passengers.
    OutsideCabins,
    /// Public deck: centre rooms (restaurant, lounges, show lounge) between the corridors
    /// and shops, bars and the information desk outboard.
    Public,
    /// Top deck: buffet, pool deck (the pool a hole in the walkable area), sun lounge.
    Lido,
}

/// Where people reach safety.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExitPlan {
    /// Doors to the open deck at both ends of every stair lobby on every deck, with a
    /// muster station inside each (the seed's assumption: an exit on each deck).
    EachDeck,
    /// Exits and muster stations on the embarkation deck only: everyone else climbs or
    /// descends the stair towers (SOLAS III/11: muster stations close to the embarkation
    /// stations).
    EmbarkationDeck,
}

/// Parameters of the generated ship. Lengths in metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShipParams {
    pub name: String,
    /// Length over all [m] (Costa Allegra: 187.69, seed Table 1).
    pub length_m: f64,
    /// Moulded beam [m] (25.75, seed Table 1).
    pub beam_m: f64,
    /// Forward end of the parallel middle body [m, x]; the bow tapers elliptically from
    /// here to the stem at x = length/2 (assumed typical fine cruise-ship bow).
    pub parallel_fwd_m: f64,
    /// Aft and forward ends of the passenger accommodation [m, x] (assumed: 14 m aft for
    /// the mooring deck, 20 m forward for the forecastle and bridge front).
    pub accommodation_m: [f64; 2],
    /// Inset of the outer walls from the hull side [m] (shell plating, frames, lining).
    pub shell_m: f64,
    /// Height of the lowest passenger deck above the centre of rotation (the waterline)
    /// [m] (assumed; draught 8.2 m, the lowest passenger deck just above the waterline).
    pub first_deck_z_m: f64,
    /// Deck-to-deck height [m] (typical of cruise ships: 2.8–3.0).
    pub deck_height_m: f64,
    /// The decks from the lowest up; their number is the number of passenger decks.
    pub decks: Vec<DeckUse>,
    /// Index in `decks` of the embarkation deck (lifeboats, muster stations).
    pub embarkation_deck: usize,
    /// Cabin pitch along the corridor, walls included [m] (a 15 m² standard cabin is
    /// about 3.5 m × 4.3 m).
    pub cabin_width_m: f64,
    /// Depth of outside cabins from the corridor wall to the shell, at most [m].
    pub outside_cabin_depth_m: f64,
    /// Depth of inside cabins [m].
    pub inside_cabin_depth_m: f64,
    /// Cabins per row on each side of each corridor on each cabin deck, at most; `None`
    /// fills the rows.
    pub cabins_per_side: Option<u32>,
    /// Berths per cabin (the seed: two persons per cabin).
    pub berths_per_cabin: u32,
    /// Clear width of the side corridors [m] (≥ 1.2: narrower jams two-way traffic).
    pub corridor_width_m: f64,
    /// Clear width of cabin doors [m] (≥ 0.9; narrower doors jam the social-force model).
    pub cabin_door_m: f64,
    /// Clear width of the doors of public rooms [m] (double doors).
    pub public_door_m: f64,
    /// Aft edge of each stair tower's lobby [m, x]; one tower per main vertical zone.
    pub stair_towers_x_m: Vec<f64>,
    /// Length of a stair lobby along x [m].
    pub lobby_m: f64,
    /// Clear width of each stair flight [m] (SOLAS plans: 1.2–1.8 m for this size).
    pub stair_width_m: f64,
    pub exits: ExitPlan,
    /// Clear width of each exit door to the open deck [m].
    pub exit_width_m: f64,
}

impl Default for ShipParams {
    fn default() -> Self {
        use DeckUse::*;
        ShipParams {
            name: "Costa Allegra (generated)".into(),
            length_m: 187.69,
            beam_m: 25.75,
            parallel_fwd_m: 40.0,
            accommodation_m: [-80.0, 74.0],
            shell_m: 0.4,
            first_deck_z_m: 2.8,
            deck_height_m: 2.9,
            decks: vec![
                Cabins,
                Cabins,
                OutsideCabins,
                Public,
                Public,
                Cabins,
                OutsideCabins,
                Lido,
            ],
            embarkation_deck: 3,
            cabin_width_m: 3.6,
            outside_cabin_depth_m: 4.4,
            inside_cabin_depth_m: 3.9,
            cabins_per_side: None,
            berths_per_cabin: 2,
            corridor_width_m: 1.4,
            cabin_door_m: 0.9,
            public_door_m: 1.8,
            stair_towers_x_m: vec![-68.0, -30.0, 8.0, 46.0],
            lobby_m: 5.0,
            stair_width_m: 1.6,
            exits: ExitPlan::EachDeck,
            exit_width_m: 1.8,
        }
    }
}

/// Half-width of the centre casing [m] (uptakes, trunks, stair wells; not walkable).
const CASING: f64 = 2.2;
/// Wall thickness between rooms [m].
pub(super) const WALL: f64 = 0.1;
/// Cabins shallower than this (where the bow narrows) are not built [m].
pub(super) const MIN_CABIN_DEPTH: f64 = 2.6;
/// Length of the stair well forward of the lobby [m]: two flights of 1.45 m rise at
/// 0.18 m / 0.26 m steps (34.7°, SOLAS-class accommodation stair) plus the half landing.
pub(super) const WELL: f64 = 3.8;
/// Muster station space per person [m²] (SOLAS III/11.5: at least 0.35).
pub const MUSTER_M2_PER_PERSON: f64 = 0.35;

impl ShipParams {
    /// Hull half-breadth at `x` [m]: the parallel body aft of `parallel_fwd_m`, an
    /// elliptical waterline forward of it to the stem.
    pub fn half_breadth(&self, x: f64) -> f64 {
        let hb = self.beam_m * 0.5;
        let stem = self.length_m * 0.5;
        if x <= self.parallel_fwd_m {
            hb
        } else if x >= stem {
            0.0
        } else {
            let u = (x - self.parallel_fwd_m) / (stem - self.parallel_fwd_m);
            hb * (1.0 - u * u).sqrt()
        }
    }

    /// Hull outline of a deck for plans: (x, y) points, counter-clockwise.
    pub fn hull_outline(&self) -> Vec<Vec2> {
        let stem = self.length_m * 0.5;
        let mut up: Vec<Vec2> = vec![Vec2::new(-stem, self.beam_m * 0.5)];
        for k in 0..=24 {
            let x = self.parallel_fwd_m + (stem - self.parallel_fwd_m) * f64::from(k) / 24.0;
            up.push(Vec2::new(x, self.half_breadth(x)));
        }
        let mut ring: Vec<Vec2> = up.iter().map(|p| Vec2::new(p.x, -p.y)).collect();
        ring.extend(up.iter().rev().skip(1));
        ring
    }

    /// Clear half-width inside the shell over [x0, x1] [m] (the narrowest point).
    pub(super) fn inner(&self, x0: f64, x1: f64) -> f64 {
        self.half_breadth(x0.max(x1))
            .min(self.half_breadth(x0.min(x1)))
            - self.shell_m
    }

    /// Positions across the ship (port half; starboard mirrors).
    pub(super) fn across(&self) -> Across {
        let in0 = CASING + WALL;
        let in1 = in0 + self.inside_cabin_depth_m;
        let c0 = in1 + WALL;
        let c1 = c0 + self.corridor_width_m;
        Across {
            in0,
            in1,
            c0,
            c1,
            out0: c1 + WALL,
        }
    }

    /// Check the parameters; messages name the parameter and its allowed range.
    pub fn validate(&self) -> Result<(), FieldError> {
        let range = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(FieldError::new(
                    name,
                    format!("must be between {lo} and {hi}, got {v}"),
                ))
            }
        };
        range("length_m", self.length_m, 40.0, 400.0)?;
        range("beam_m", self.beam_m, 12.0, 70.0)?;
        range("deck_height_m", self.deck_height_m, 2.4, 6.0)?;
        range("first_deck_z_m", self.first_deck_z_m, -20.0, 60.0)?;
        range("shell_m", self.shell_m, 0.0, 2.0)?;
        range("cabin_width_m", self.cabin_width_m, 2.4, 10.0)?;
        range(
            "outside_cabin_depth_m",
            self.outside_cabin_depth_m,
            MIN_CABIN_DEPTH,
            10.0,
        )?;
        range("inside_cabin_depth_m", self.inside_cabin_depth_m, 2.4, 10.0)?;
        range("corridor_width_m", self.corridor_width_m, 1.2, 5.0)?;
        range(
            "cabin_door_m",
            self.cabin_door_m,
            0.9,
            self.cabin_width_m - 0.5,
        )?;
        range("public_door_m", self.public_door_m, 0.9, 4.0)?;
        range("lobby_m", self.lobby_m, 4.0, 20.0)?;
        range("stair_width_m", self.stair_width_m, 0.9, CASING - 0.3)?;
        range("exit_width_m", self.exit_width_m, 0.9, self.lobby_m - 0.4)?;
        if self.decks.is_empty() || self.decks.len() > 20 {
            return Err(FieldError::new(
                "decks",
                format!("between 1 and 20 decks, got {}", self.decks.len()),
            ));
        }
        if self.embarkation_deck >= self.decks.len() {
            return Err(FieldError::new(
                "embarkation_deck",
                format!(
                    "must be an index into `decks` (0–{}), got {} (the default, 3, is the \
                     built-in ship's; give it with fewer decks)",
                    self.decks.len() - 1,
                    self.embarkation_deck
                ),
            ));
        }
        if !(1..=16).contains(&self.berths_per_cabin) {
            return Err(FieldError::new(
                "berths_per_cabin",
                format!("must be between 1 and 16, got {}", self.berths_per_cabin),
            ));
        }
        let [xa, xf] = self.accommodation_m;
        let stem = self.length_m * 0.5;
        if !(xa.is_finite() && xf.is_finite() && -stem < xa && xa + 20.0 < xf && xf < stem) {
            return Err(FieldError::new(
                "accommodation_m",
                format!("need -{stem} < aft < aft + 20 < fwd < {stem}, got [{xa}, {xf}]"),
            ));
        }
        range("parallel_fwd_m", self.parallel_fwd_m, xa, stem - 1.0)?;
        if self.stair_towers_x_m.is_empty() {
            return Err(FieldError::new(
                "stair_towers_x_m",
                "at least one stair tower",
            ));
        }
        let mut last = xa;
        for (i, &t) in self.stair_towers_x_m.iter().enumerate() {
            if !(t.is_finite() && t >= last && t + self.lobby_m + WELL <= xf) {
                return Err(FieldError::new(
                    format!("stair_towers_x_m[{i}]"),
                    format!(
                        "towers must be in order, apart, inside the accommodation with room \
                         for the lobby and well, got {t}"
                    ),
                ));
            }
            last = t + self.lobby_m + WELL;
        }
        let a = self.across();
        let tightest = self.stair_towers_x_m.iter().fold(f64::INFINITY, |m, &t| {
            m.min(self.inner(t, t + self.lobby_m))
        });
        if a.c1 + WALL + MIN_CABIN_DEPTH > tightest {
            return Err(FieldError::new(
                "beam_m",
                format!(
                    "corridors and cabins need a clear half-width of {:.2} m at every stair \
                     tower, the hull gives {tightest:.2} m",
                    a.c1 + WALL + MIN_CABIN_DEPTH
                ),
            ));
        }
        Ok(())
    }
}

#[derive(Clone, Copy)]
pub(super) struct Across {
    /// Inside cabins from `in0` to `in1`, door strips to `c0`.
    pub(super) in0: f64,
    pub(super) in1: f64,
    /// The corridor from `c0` to `c1`.
    pub(super) c0: f64,
    pub(super) c1: f64,
    /// Outside cabins from `out0` (door strips below it) to the shell.
    pub(super) out0: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_taper() {
        let p = ShipParams::default();
        p.validate().unwrap();
        assert_eq!(p.half_breadth(0.0), 25.75 / 2.0);
        assert!(p.half_breadth(80.0) < 10.0);
        assert_eq!(p.half_breadth(p.length_m * 0.5), 0.0);
    }

    #[test]
    fn narrow_corridor_is_refused() {
        let p = ShipParams {
            corridor_width_m: 1.0,
            ..ShipParams::default()
        };
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .starts_with("corridor_width_m")
        );
    }
}
