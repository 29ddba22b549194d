//! Openings between compartments or to the sea, and the flow through them by Bernoulli.

use super::attitude::Attitude;
use super::error::{FloodError, check_closed, check_open_low};
use super::hull::BoxHull;
use crate::sea::G;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Sharp-edged opening's discharge coefficient (Ruponen 2007 uses 0.6 unless measured).
pub const DEFAULT_CD: f64 = 0.6;

/// What an opening leads to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Side {
    /// The sea outside the hull (its surface is the hull's waterplane).
    Sea,
    /// A compartment, by its index in the case's list.
    Compartment(usize),
}

/// A rectangular opening: width `width_m` (taken as horizontal), from the sill to the
/// top along the ship's z axis at (x, y); area = width × (top − sill).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Opening {
    /// Name, for reports.
    pub name: String,
    /// The compartment on one side (index); positive flow goes from it to `to`.
    pub from: usize,
    /// The other side.
    pub to: Side,
    /// Centre, x [m].
    pub x_m: f64,
    /// Centre, y [m].
    pub y_m: f64,
    /// Width [m].
    pub width_m: f64,
    /// Sill height above the keel [m].
    pub z_sill_m: f64,
    /// Top height above the keel [m].
    pub z_top_m: f64,
    /// Discharge coefficient Cd [-].
    #[serde(default = "default_cd")]
    pub discharge_coefficient: f64,
    /// Open (true) or closed.
    #[serde(default = "default_open")]
    pub open: bool,
    /// A closed door gives way, and stays open, once the water's head across it reaches
    /// this [m] (None: it holds).
    #[serde(default)]
    pub collapse_head_m: Option<f64>,
    /// A duct's far end, in `to`, at (x, y) [m], the same heights (None: an opening in
    /// one place, a door or a hole). A duct runs full: Q = Cd A √(2 g Δh), Δh from the
    /// level behind the higher end to the other side's level or, if that is below its
    /// end, to that end's sill.
    #[serde(default)]
    pub far_end_m: Option<[f64; 2]>,
}

fn default_cd() -> f64 {
    DEFAULT_CD
}

fn default_open() -> bool {
    true
}

impl Opening {
    /// An open opening with Cd 0.6.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: &str,
        from: usize,
        to: Side,
        (x_m, y_m): (f64, f64),
        width_m: f64,
        z_sill_m: f64,
        z_top_m: f64,
    ) -> Self {
        Self {
            name: name.into(),
            from,
            to,
            x_m,
            y_m,
            width_m,
            z_sill_m,
            z_top_m,
            discharge_coefficient: DEFAULT_CD,
            open: true,
            collapse_head_m: None,
            far_end_m: None,
        }
    }

    /// Area [m²].
    pub fn area_m2(&self) -> f64 {
        self.width_m * (self.z_top_m - self.z_sill_m)
    }

    /// Check the fields; `at` is the field prefix (`openings[1]`), `n` the number of
    /// compartments.
    pub fn validate(&self, hull: &BoxHull, n: usize, at: &str) -> Result<(), FloodError> {
        let f = |name: &str| format!("{at}.{name}");
        if self.from >= n {
            return Err(FloodError::invalid(
                f("from"),
                format!("must be a compartment index < {n}"),
                self.from as f64,
            ));
        }
        if let Side::Compartment(k) = self.to
            && (k >= n || k == self.from)
        {
            return Err(FloodError::invalid(
                f("to"),
                format!("must be another compartment index < {n}"),
                k as f64,
            ));
        }
        let (l, b) = (0.5 * hull.length_m, 0.5 * hull.beam_m);
        check_closed(&f("x_m"), self.x_m, -l, l)?;
        check_closed(&f("y_m"), self.y_m, -b, b)?;
        if let Some([x, y]) = self.far_end_m {
            check_closed(&f("far_end_m[0]"), x, -l, l)?;
            check_closed(&f("far_end_m[1]"), y, -b, b)?;
        }
        check_open_low(&f("width_m"), self.width_m, 0.0, 100.0)?;
        check_closed(&f("z_sill_m"), self.z_sill_m, 0.0, hull.depth_m)?;
        if !(self.z_top_m.is_finite()
            && self.z_top_m > self.z_sill_m
            && self.z_top_m <= hull.depth_m)
        {
            return Err(FloodError::invalid(
                f("z_top_m"),
                "must be > z_sill_m and <= the hull depth",
                self.z_top_m,
            ));
        }
        check_open_low(
            &f("discharge_coefficient"),
            self.discharge_coefficient,
            0.0,
            1.0,
        )?;
        match self.collapse_head_m {
            Some(h) => check_open_low(&f("collapse_head_m"), h, 0.0, 100.0),
            None => Ok(()),
        }
    }

    /// A duct's signed head (+ drives from `from` to `to`) [m]; None for an opening in
    /// one place. Water flows out of the side whose level is above its own end's sill,
    /// against the other side's level or that end's sill, whichever is higher.
    fn duct_head_m(&self, att: &Attitude, level_from_m: f64, level_to_m: f64) -> Option<f64> {
        let [x, y] = self.far_end_m?;
        let near = att.height_m(&Vector3::new(self.x_m, self.y_m, self.z_sill_m));
        let far = att.height_m(&Vector3::new(x, y, self.z_sill_m));
        let out = (level_from_m - level_to_m.max(far)).max(0.0) * f64::from(level_from_m > near);
        let back = (level_to_m - level_from_m.max(near)).max(0.0) * f64::from(level_to_m > far);
        Some(out - back)
    }

    /// The head of water across the opening [m]: the difference of the two levels, each
    /// taken no lower than the sill (a dry side presses with nothing above its sill).
    pub fn head_across_m(&self, att: &Attitude, level_from_m: f64, level_to_m: f64) -> f64 {
        let (sill, _) = self.heights_m(att);
        (level_from_m.max(sill) - level_to_m.max(sill)).abs()
    }

    /// Earth-frame heights of the sill and the top at `att` [m].
    pub fn heights_m(&self, att: &Attitude) -> (f64, f64) {
        let h = |z| att.height_m(&Vector3::new(self.x_m, self.y_m, z));
        (h(self.z_sill_m), h(self.z_top_m))
    }

    /// The head that drives the flow [m]: the higher level above the higher of the sill
    /// and the lower level (0 when the higher level is below the sill).
    pub fn driving_head_m(&self, att: &Attitude, level_from_m: f64, level_to_m: f64) -> f64 {
        if let Some(q) = self.duct_head_m(att, level_from_m, level_to_m) {
            return q.abs();
        }
        let (sill, _) = self.heights_m(att);
        let (ha, hb) = (level_from_m.max(level_to_m), level_from_m.min(level_to_m));
        (ha - sill.max(hb)).max(0.0)
    }

    /// Flow from `from` to `to` [m³/s] (negative the other way) with free surfaces at
    /// earth heights `level_from_m`, `level_to_m`; 0 when closed.
    pub fn flow_m3_s(&self, att: &Attitude, level_from_m: f64, level_to_m: f64) -> f64 {
        if !self.open {
            return 0.0;
        }
        if let Some(h) = self.duct_head_m(att, level_from_m, level_to_m) {
            let q = self.discharge_coefficient * self.area_m2() * (2.0 * G * h.abs()).sqrt();
            return if h >= 0.0 { q } else { -q };
        }
        let (sill, top) = self.heights_m(att);
        // the opening's real height (top − sill along z) spans u_z × that in the earth frame
        let width_per_earth_height = self.width_m / att.up().z;
        let q = orifice_flow_m3_s(
            self.discharge_coefficient,
            width_per_earth_height,
            sill,
            top,
            level_from_m.max(level_to_m),
            level_from_m.min(level_to_m),
        );
        if level_from_m >= level_to_m { q } else { -q }
    }
}

/// Flow [m³/s] through a vertical opening of width `w` between earth heights z1 < z2,
/// from the side with level `ha` to the side with level `hb` ≤ `ha`:
/// Q = Cd w ∫ √(2g (ha − max(z, hb))) dz over z1..min(z2, ha) (Ruponen 2007, Bernoulli
/// over the submerged height): the drowned part below hb at the constant head ha − hb,
/// the free overflow between hb and ha by ∫√(ha − z) dz = ⅔ (ha − z)^{3/2}.
pub fn orifice_flow_m3_s(cd: f64, w: f64, z1: f64, z2: f64, ha: f64, hb: f64) -> f64 {
    if ha <= z1 || ha <= hb {
        return 0.0;
    }
    let top = z2.min(ha);
    let split = hb.clamp(z1, top);
    // drowned: head ha − hb over z1..split
    let drowned = (split - z1) * (2.0 * G * (ha - hb)).sqrt();
    // free overflow: √(2g) ⅔ [(ha − split)^{3/2} − (ha − top)^{3/2}]
    let free = (2.0 * G).sqrt() * 2.0 / 3.0 * ((ha - split).powf(1.5) - (ha - top).powf(1.5));
    cd * w * (drowned + free)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drowned_is_cd_a_sqrt_2gh() {
        // both levels above the top: Q = Cd A √(2 g Δh)
        let q = orifice_flow_m3_s(0.6, 2.0, 1.0, 1.5, 4.0, 3.0);
        assert!((q - 0.6 * 1.0 * (2.0 * G * 1.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn free_overflow_weir() {
        // lower side below the sill, higher above the top
        let q = orifice_flow_m3_s(0.6, 2.0, 1.0, 1.5, 4.0, 0.0);
        let want =
            0.6 * 2.0 * (2.0 * G).sqrt() * 2.0 / 3.0 * (3.0_f64.powf(1.5) - 2.5_f64.powf(1.5));
        assert!((q - want).abs() < 1e-12);
        // higher level inside the opening, lower below the sill: a weir over the sill
        let q = orifice_flow_m3_s(0.6, 2.0, 1.0, 1.5, 1.2, 0.0);
        assert!((q - 0.6 * 2.0 * (2.0 * G).sqrt() * 2.0 / 3.0 * 0.2_f64.powf(1.5)).abs() < 1e-12);
        assert_eq!(orifice_flow_m3_s(0.6, 2.0, 1.0, 1.5, 0.9, 0.0), 0.0);
    }

    #[test]
    fn duct_flows_from_the_side_above_its_end() {
        // a duct between y = −5 and y = +5 at the floor, heeled to starboard by 0.1 rad:
        // the port end is 10 sin(0.1) higher in the earth frame
        let att = Attitude {
            heel_rad: 0.1,
            ..Attitude::upright(5.0)
        };
        let duct = Opening {
            far_end_m: Some([0.0, 5.0]),
            ..Opening::new("duct", 0, Side::Compartment(1), (0.0, -5.0), 1.0, 0.0, 0.5)
        };
        let near = att.height_m(&Vector3::new(0.0, -5.0, 0.0));
        let far = att.height_m(&Vector3::new(0.0, 5.0, 0.0));
        // starboard water 1 m above its end, port dry: it runs out against the port end
        let la = near + 1.0;
        let q = duct.flow_m3_s(&att, la, far - 0.1);
        assert!((q - 0.6 * 0.5 * (2.0 * G * (la - far)).sqrt()).abs() < 1e-12);
        // port water above its end, starboard's level higher still: no flow back up
        assert!(duct.flow_m3_s(&att, far + 0.5, far + 0.2) > 0.0);
        // both below their own ends: nothing moves
        assert_eq!(duct.flow_m3_s(&att, near - 0.1, far - 0.1), 0.0);
        assert_eq!(duct.driving_head_m(&att, near - 0.1, far - 0.1), 0.0);
    }

    #[test]
    fn direction_and_closed() {
        let att = Attitude::upright(5.0);
        let mut o = Opening::new("hole", 0, Side::Sea, (0.0, 0.0), 1.0, 0.0, 0.5);
        let (a, b) = (o.flow_m3_s(&att, 1.0, 5.0), o.flow_m3_s(&att, 5.0, 1.0));
        assert!(a < 0.0 && (a + b).abs() < 1e-15);
        o.open = false;
        assert_eq!(o.flow_m3_s(&att, 1.0, 5.0), 0.0);
    }
}
