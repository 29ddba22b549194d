//! Hull particulars and the natural periods derived from them.
//!
//! Default: Costa Allegra (ex container ship *Annie Johnson*, 1969; cruise ship from 1992).
//! Public: LOA 187.69 m, Lpp 170.64 m, B 25.75 m, draught 8.2 m, service speed 19 kn.
//! Not public, assumed (see `docs/sea-and-motion.md`): Cb, Cwp, GM, gyradii, damping, added
//! mass. Units SI; ship frame x forward, y to port, z up, origin midships on the waterline.

use super::error::{SeaError, check_range, check_range_open_low};
use super::sea_state::G;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Knots → m/s (1 kn = 1852 m / 3600 s).
pub const KNOT_M_S: f64 = 1852.0 / 3600.0;

/// Sea-water density [kg/m³] (ITTC 7.5-02-01-03, 15 °C).
pub const RHO_SEA: f64 = 1025.0;

/// Hull particulars. Every field in SI; `Hull::default()` is the Costa Allegra.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hull {
    /// Length over all [m] (public: 187.69).
    pub loa_m: f64,
    /// Length between perpendiculars [m] (public: 170.64); also used as L_wl.
    pub lpp_m: f64,
    /// Moulded beam [m] (public: 25.75).
    pub beam_m: f64,
    /// Draught [m] (public: 8.2).
    pub draught_m: f64,
    /// Block coefficient Cb [-] (assumed 0.65, see docs).
    pub block_coefficient: f64,
    /// Waterplane coefficient Cwp [-] (assumed (1 + 2 Cb)/3 = 0.767, Schneekluth & Bertram 1998).
    pub waterplane_coefficient: f64,
    /// Metacentric height GM [m] (not public; assumed 2.0 m → roll period 13.5 s).
    pub gm_m: f64,
    /// Linear roll damping ratio at zero speed [-]: ζ₁ of θ̈ + 2ζ₁n θ̇ + β₂ θ̇|θ̇| + …
    /// (0.0105 with β₂ 0.39: fitted to the simplified Ikeda estimate for this hull with
    /// bilge keels, Kawahara, Maekawa & Ikeda 2011; see `docs/sea-and-motion.md`).
    pub roll_damping_ratio: f64,
    /// Quadratic roll damping β₂ [1/rad] (eddy and bilge-keel damping ∝ θ̇|θ̇|, Ikeda
    /// 1978); its equivalent linear ratio at amplitude θa is (4/3π) β₂ θa (ITTC
    /// 7.5-02-07-04.5 §3.2).
    pub roll_damping_quadratic: f64,
    /// Growth of the roll damping ratio per unit Froude number [-] (lift damping ∝ V,
    /// Ikeda; assumed 0.10 → 0.074 at 19 kn).
    pub roll_damping_speed_coeff: f64,
    /// Heave damping ratio [-] (assumed 0.25: radiation damping of a ship hull).
    pub heave_damping_ratio: f64,
    /// Pitch damping ratio at zero speed [-] (assumed 0.25).
    pub pitch_damping_ratio: f64,
    /// Growth of the pitch damping ratio per unit Froude number [-] (assumed 0.3).
    pub pitch_damping_speed_coeff: f64,
    /// Heave added mass A33 / displacement mass [-] (assumed 1.0, strip-theory order).
    pub heave_added_mass_ratio: f64,
    /// Pitch added inertia A55 / I55 [-] (assumed 1.0).
    pub pitch_added_inertia_ratio: f64,
    /// Pitch radius of gyration k_yy [m] (assumed 0.25 Lpp).
    pub pitch_gyradius_m: f64,
    /// The seed's heave–pitch speed-coupling coefficient a35 [-] (0: fore-aft symmetric waterplane).
    pub a35: f64,
    /// Service speed [m/s] (public: 19 kn).
    pub service_speed_m_s: f64,
}

impl Default for Hull {
    fn default() -> Self {
        Self::costa_allegra()
    }
}

impl Hull {
    /// Costa Allegra with the documented assumptions.
    pub fn costa_allegra() -> Self {
        let cb = 0.65;
        Self {
            loa_m: 187.69,
            lpp_m: 170.64,
            beam_m: 25.75,
            draught_m: 8.2,
            block_coefficient: cb,
            // Schneekluth & Bertram (1998): Cwp ≈ (1 + 2 Cb)/3
            waterplane_coefficient: (1.0 + 2.0 * cb) / 3.0,
            gm_m: 2.0,
            roll_damping_ratio: 0.0105,
            roll_damping_quadratic: 0.39,
            roll_damping_speed_coeff: 0.10,
            heave_damping_ratio: 0.25,
            pitch_damping_ratio: 0.25,
            pitch_damping_speed_coeff: 0.3,
            heave_added_mass_ratio: 1.0,
            pitch_added_inertia_ratio: 1.0,
            pitch_gyradius_m: 0.25 * 170.64,
            a35: 0.0,
            service_speed_m_s: 19.0 * KNOT_M_S,
        }
    }

    /// Check the particulars; the error names the field.
    pub fn validate(&self) -> Result<(), SeaError> {
        check_range_open_low("lpp_m", self.lpp_m, 0.0, 500.0)?;
        check_range("loa_m", self.loa_m, self.lpp_m, 600.0)?;
        check_range_open_low("beam_m", self.beam_m, 0.0, 100.0)?;
        check_range_open_low("draught_m", self.draught_m, 0.0, 30.0)?;
        // up to 1: a box barge (the reference case of `tests/physics/hydro_import.rs`) is a hull too
        check_range("block_coefficient", self.block_coefficient, 0.3, 1.0)?;
        check_range(
            "waterplane_coefficient",
            self.waterplane_coefficient,
            0.55,
            1.0,
        )?;
        check_range_open_low("gm_m", self.gm_m, 0.0, 20.0)?;
        check_range("roll_damping_ratio", self.roll_damping_ratio, 0.0, 0.5)?;
        check_range(
            "roll_damping_quadratic",
            self.roll_damping_quadratic,
            0.0,
            5.0,
        )?;
        check_range(
            "roll_damping_speed_coeff",
            self.roll_damping_speed_coeff,
            0.0,
            2.0,
        )?;
        check_range_open_low("heave_damping_ratio", self.heave_damping_ratio, 0.0, 1.0)?;
        check_range_open_low("pitch_damping_ratio", self.pitch_damping_ratio, 0.0, 1.0)?;
        check_range(
            "pitch_damping_speed_coeff",
            self.pitch_damping_speed_coeff,
            0.0,
            5.0,
        )?;
        check_range(
            "heave_added_mass_ratio",
            self.heave_added_mass_ratio,
            0.0,
            5.0,
        )?;
        check_range(
            "pitch_added_inertia_ratio",
            self.pitch_added_inertia_ratio,
            0.0,
            5.0,
        )?;
        check_range_open_low("pitch_gyradius_m", self.pitch_gyradius_m, 0.0, self.lpp_m)?;
        check_range("a35", self.a35, -5.0, 5.0)?;
        check_range("service_speed_m_s", self.service_speed_m_s, 0.0, 30.0)?;
        Ok(())
    }

    /// Displaced volume ∇ = Cb L B d [m³].
    pub fn displacement_m3(&self) -> f64 {
        // definition of the block coefficient
        self.block_coefficient * self.lpp_m * self.beam_m * self.draught_m
    }

    /// Displacement mass Δ = ρ∇ [kg].
    pub fn displacement_kg(&self) -> f64 {
        RHO_SEA * self.displacement_m3()
    }

    /// Waterplane area A_wp = Cwp L B [m²].
    pub fn waterplane_area_m2(&self) -> f64 {
        // definition of the waterplane coefficient
        self.waterplane_coefficient * self.lpp_m * self.beam_m
    }

    /// Exponent p of the waterplane half-breadth b(x) = B (1 − |2x/L|^p), chosen so ∫b dx = Cwp L B
    /// (∞ for a rectangle, Cwp = 1).
    pub fn waterplane_exponent(&self) -> f64 {
        // ∫₀¹ (1 − u^p) du = p/(p+1) = Cwp
        self.waterplane_coefficient / (1.0 - self.waterplane_coefficient)
    }

    /// Local waterline breadth b(x) [m] at x [m] from midships.
    pub fn breadth_at(&self, x_m: f64) -> f64 {
        let u = (2.0 * x_m / self.lpp_m).abs();
        if u >= 1.0 {
            0.0
        } else {
            self.beam_m * (1.0 - u.powf(self.waterplane_exponent()))
        }
    }

    /// Centre of buoyancy above keel KB [m] (Morrish: KB = d/3 (5/2 − ∇/A_wp d)).
    pub fn kb_m(&self) -> f64 {
        // Morrish's formula
        self.draught_m / 3.0
            * (2.5 - self.displacement_m3() / (self.waterplane_area_m2() * self.draught_m))
    }

    /// Transverse waterplane inertia I_T ≈ Cwp² L B³/12 [m⁴] (exact for rectangle,
    /// diamond; 5 % high for an ellipse).
    pub fn waterplane_it_m4(&self) -> f64 {
        // I_T ≈ Cwp² L B³ / 12 (approximation; see docs)
        self.waterplane_coefficient.powi(2) * self.lpp_m * self.beam_m.powi(3) / 12.0
    }

    /// Longitudinal waterplane inertia I_L = ∫x² b(x) dx = B L³/4 · p/(3(p+3)) [m⁴].
    pub fn waterplane_il_m4(&self) -> f64 {
        let p = self.waterplane_exponent();
        if p.is_infinite() {
            // rectangle: the p → ∞ limit, B L³/12
            return self.beam_m * self.lpp_m.powi(3) / 12.0;
        }
        // ∫ x² B(1 − |2x/L|^p) dx over ±L/2, closed form
        self.beam_m * self.lpp_m.powi(3) / 4.0 * p / (3.0 * (p + 3.0))
    }

    /// Metacentric radius BM = I_T/∇ [m].
    pub fn bm_m(&self) -> f64 {
        self.waterplane_it_m4() / self.displacement_m3()
    }

    /// KM = KB + BM [m].
    pub fn km_m(&self) -> f64 {
        self.kb_m() + self.bm_m()
    }

    /// Centre of gravity above keel KG = KM − GM [m] (derived: GM is the input).
    pub fn kg_m(&self) -> f64 {
        self.km_m() - self.gm_m
    }

    /// OG: centre of gravity above the waterline [m] (IMO weather criterion; negative below).
    pub fn og_m(&self) -> f64 {
        self.kg_m() - self.draught_m
    }

    /// IMO weather-criterion effective wave slope factor r = 0.73 + 0.6 OG/d
    /// (IMO 2008 IS Code, Part A 2.3.4), kept within [0.5, 1.2].
    pub fn r_factor(&self) -> f64 {
        // IMO 2008 IS Code 2.3.4: r = 0.73 + 0.6 OG/d
        (0.73 + 0.6 * self.og_m() / self.draught_m).clamp(0.5, 1.2)
    }

    /// Roll period coefficient C = 0.373 + 0.023 B/d − 0.043 L_wl/100 (IMO IS Code 2.3.4, 46 CFR 28.575).
    pub fn roll_coefficient_c(&self) -> f64 {
        // IMO weather criterion roll period coefficient
        0.373 + 0.023 * self.beam_m / self.draught_m - 0.043 * self.lpp_m / 100.0
    }

    /// Natural roll period T_θ = 2 C B / √GM [s] (IMO IS Code 2.3.4).
    pub fn roll_period_s(&self) -> f64 {
        // IMO weather criterion: T = 2 C B / √GM
        2.0 * self.roll_coefficient_c() * self.beam_m / self.gm_m.sqrt()
    }

    /// Effective roll radius of gyration incl. added inertia, k = T √(g GM)/2π [m].
    pub fn roll_gyradius_m(&self) -> f64 {
        // T = 2π k / √(g GM) for a linear roll oscillator
        self.roll_period_s() * (G * self.gm_m).sqrt() / (2.0 * PI)
    }

    /// Natural heave period T_ζ = 2π √((m + A33)/(ρ g A_wp)) [s].
    pub fn heave_period_s(&self) -> f64 {
        // heave oscillator with waterplane stiffness ρ g A_wp
        2.0 * PI
            * ((1.0 + self.heave_added_mass_ratio) * self.displacement_m3()
                / (G * self.waterplane_area_m2()))
            .sqrt()
    }

    /// Natural pitch period T_ψ = 2π √((I55 + A55)/(ρ g I_L)) [s], I55 = m k_yy².
    pub fn pitch_period_s(&self) -> f64 {
        // pitch oscillator with stiffness ρ g I_L (GM_L ≈ BM_L)
        2.0 * PI
            * ((1.0 + self.pitch_added_inertia_ratio)
                * self.displacement_m3()
                * self.pitch_gyradius_m.powi(2)
                / (G * self.waterplane_il_m4()))
            .sqrt()
    }

    /// Froude number Fn = V/√(g L) for speed V [m/s].
    pub fn froude(&self, speed_m_s: f64) -> f64 {
        speed_m_s / (G * self.lpp_m).sqrt()
    }

    /// The seed's a33 in the heave speed coupling: A33/(m + A33) [-]
    /// (its V·A33 term is Salvesen, Tuck & Faltinsen 1970, B35).
    pub fn a33(&self) -> f64 {
        self.heave_added_mass_ratio / (1.0 + self.heave_added_mass_ratio)
    }

    /// Parametric-roll coefficient ϑ [1/m]: relative change of the roll restoring per metre
    /// of emergence, ϑ = A_wp (KG − d)/(∇ GM) for a wall-sided hull
    /// (d(ρg(∇KB + I_T − ∇KG))/dδ = ρ g A_wp (d − KG), δ = immersion).
    pub fn vartheta_per_m(&self) -> f64 {
        // wall-sided immersion derivative of the roll restoring moment (see docs)
        self.waterplane_area_m2() * (self.kg_m() - self.draught_m)
            / (self.displacement_m3() * self.gm_m)
    }

    /// Wall-sided righting arm GZ(θ) = sin θ (GM + ½ BM tan²θ) [m].
    pub fn gz_m(&self, roll_rad: f64) -> f64 {
        // wall-sided formula (valid until deck-edge immersion / bilge emergence)
        let t = roll_rad.tan();
        roll_rad.sin() * (self.gm_m + 0.5 * self.bm_m() * t * t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_roll_numbers() {
        let h = Hull::default();
        // sea.md: C = 0.372, T = 19.15/√GM → 13.5 s at GM 2, 15.6 s at GM 1.5
        assert!(
            (h.roll_coefficient_c() - 0.372).abs() < 5e-4,
            "{}",
            h.roll_coefficient_c()
        );
        let k = 2.0 * h.roll_coefficient_c() * h.beam_m;
        assert!((k - 19.15).abs() < 0.01, "{k}");
        assert!(
            (h.roll_period_s() - 13.5).abs() < 0.05,
            "{}",
            h.roll_period_s()
        );
        let h15 = Hull { gm_m: 1.5, ..h };
        assert!((h15.roll_period_s() - 15.6).abs() < 0.05);
    }

    #[test]
    fn heave_pitch_periods_plausible() {
        let h = Hull::default();
        // textbook T_heave ≈ 2.5–2.8 √d = 7.2–8.0 s; pitch of the same order
        let (th, tp) = (h.heave_period_s(), h.pitch_period_s());
        assert!((6.5..9.0).contains(&th), "heave {th}");
        assert!((6.0..10.0).contains(&tp), "pitch {tp}");
        // waterplane shape integrates to Cwp L B
        let n = 20000;
        let dx = h.lpp_m / n as f64;
        let a: f64 = (0..n)
            .map(|i| h.breadth_at(-h.lpp_m / 2.0 + (i as f64 + 0.5) * dx) * dx)
            .sum();
        assert!((a / h.waterplane_area_m2() - 1.0).abs() < 1e-4);
        let il: f64 = (0..n)
            .map(|i| {
                let x = -h.lpp_m / 2.0 + (i as f64 + 0.5) * dx;
                x * x * h.breadth_at(x) * dx
            })
            .sum();
        assert!((il / h.waterplane_il_m4() - 1.0).abs() < 1e-4);
        h.validate().unwrap();
    }

    #[test]
    fn gz_small_angle_is_gm_theta() {
        let h = Hull::default();
        assert!((h.gz_m(0.01) / (h.gm_m * 0.01) - 1.0).abs() < 1e-3);
        assert_eq!(h.gz_m(0.0), 0.0);
        assert!(h.gz_m(0.3) > h.gm_m * 0.3_f64.sin());
    }
}
