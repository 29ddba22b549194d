//! The hull as the motion stage sees it: the particulars and formulas of [`Hull`], or
//! those plus mass properties and a hydrodynamic database ([`HydroHull`]).
//!
//! At the edge, a hull file ([`HullFile`], JSON) names the database's folder; `files.rs`
//! reads the three WAMIT files and calls [`HullFile::resolve`].

use super::db::{HydroDb, NamedText, WamitScales};
use super::error::HydroError;
use crate::sea::hull::{Hull, RHO_SEA};
use crate::sea::sea_state::G;
use nalgebra::Matrix6;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Where the database is and how it was made dimensionless: a folder name
/// (`"hydrodynamics": "dir"`) or the full form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum HydroSource {
    /// Folder holding `STEM.1`, `STEM.3`, `STEM.hst` (one stem), ULEN 1, ρ 1025, g 9.81,
    /// coefficients about the ship-frame origin.
    Dir(String),
    /// Everything explicit.
    Spec(HydroSourceSpec),
}

/// The full form of [`HydroSource`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydroSourceSpec {
    /// Folder, relative to the hull file.
    pub dir: String,
    /// File stem (`box` → `box.1`, `box.3`, `box.hst`); default: the one `*.1` in `dir`.
    #[serde(default)]
    pub stem: Option<String>,
    /// WAMIT's ULEN [m] (default 1, Capytaine's).
    #[serde(default = "one")]
    pub ulen_m: f64,
    /// ρ of the run [kg/m³] (default 1025).
    #[serde(default = "rho")]
    pub rho_kg_m3: f64,
    /// g of the run [m/s²] (default 9.81).
    #[serde(default = "g")]
    pub g_m_s2: f64,
    /// Point the coefficients refer to, ship frame [m] (default: origin, midships on the
    /// waterline, WAMIT's usual body origin).
    #[serde(default)]
    pub reference_point_m: [f64; 3],
}

fn one() -> f64 {
    1.0
}
fn rho() -> f64 {
    RHO_SEA
}
fn g() -> f64 {
    G
}

impl HydroSource {
    /// The folder, the stem if given, the scales and the reference point.
    pub fn parts(&self) -> (&str, Option<&str>, WamitScales, [f64; 3]) {
        match self {
            HydroSource::Dir(d) => (d, None, WamitScales::default(), [0.0; 3]),
            HydroSource::Spec(s) => (
                &s.dir,
                s.stem.as_deref(),
                WamitScales {
                    ulen_m: s.ulen_m,
                    rho_kg_m3: s.rho_kg_m3,
                    g_m_s2: s.g_m_s2,
                },
                s.reference_point_m,
            ),
        }
    }
}

/// A hull file (`hull.json`, `shipevac motion --hull FILE`, a scenario's `"hull"` block).
/// Absent particulars take the Costa Allegra defaults of [`Hull::costa_allegra`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HullFile {
    /// Free text.
    #[serde(default)]
    pub name: Option<String>,
    /// L_pp [m].
    pub lpp_m: f64,
    /// Beam [m].
    pub beam_m: f64,
    /// Draught [m].
    pub draught_m: f64,
    /// GM [m]; with a database it sets the shape of GZ (the restoring slope is C44).
    pub gm_m: f64,
    /// LOA [m] (default L_pp).
    #[serde(default)]
    pub loa_m: Option<f64>,
    /// Cb [-] (default 0.65).
    #[serde(default)]
    pub block_coefficient: Option<f64>,
    /// Cwp [-] (default (1 + 2 Cb)/3).
    #[serde(default)]
    pub waterplane_coefficient: Option<f64>,
    /// Roll damping ratio [-]: the whole of it without a database, the viscous part
    /// (eddies, friction, bilge keels) added to the database's wave damping with one.
    #[serde(default)]
    pub roll_damping_ratio: Option<f64>,
    /// Quadratic roll damping β₂ [1/rad] (θ̈ ∋ −β₂ θ̇|θ̇|). Default: the built-in 0.39
    /// when `roll_damping_ratio` is absent too, else 0, so that a file giving only the
    /// ratio keeps it as the whole (linear) damping.
    #[serde(default)]
    pub roll_damping_quadratic: Option<f64>,
    /// Service speed [m/s].
    #[serde(default)]
    pub service_speed_m_s: Option<f64>,
    /// Mass [kg] (required with a database).
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// Centre of gravity, ship frame [m] (required with a database).
    #[serde(default)]
    pub centre_of_gravity_m: Option<[f64; 3]>,
    /// Dry radii of gyration about G: k_xx, k_yy, k_zz [m] (required with a database;
    /// k_yy also sets the formulas' pitch gyradius).
    #[serde(default)]
    pub gyradii_m: Option<[f64; 3]>,
    /// Hydrodynamic database, if any.
    #[serde(default)]
    pub hydrodynamics: Option<HydroSource>,
}

/// The WAMIT texts of a database, read by the caller.
#[derive(Clone, Copy, Debug)]
pub struct WamitTexts<'a> {
    /// `.1`: added mass and damping.
    pub one: NamedText<'a>,
    /// `.3`: excitation.
    pub three: NamedText<'a>,
    /// `.hst`: restoring.
    pub hst: NamedText<'a>,
}

impl HullFile {
    /// The particulars as a [`Hull`] (formula path), validated.
    pub fn particulars(&self) -> Result<Hull, HydroError> {
        let d = Hull::costa_allegra();
        let cb = self.block_coefficient.unwrap_or(d.block_coefficient);
        let h = Hull {
            loa_m: self.loa_m.unwrap_or(self.lpp_m),
            lpp_m: self.lpp_m,
            beam_m: self.beam_m,
            draught_m: self.draught_m,
            block_coefficient: cb,
            // Schneekluth & Bertram (1998): Cwp ≈ (1 + 2 Cb)/3
            waterplane_coefficient: self
                .waterplane_coefficient
                .unwrap_or((1.0 + 2.0 * cb) / 3.0),
            gm_m: self.gm_m,
            roll_damping_ratio: self.roll_damping_ratio.unwrap_or(d.roll_damping_ratio),
            roll_damping_quadratic: self.roll_damping_quadratic.unwrap_or(
                if self.roll_damping_ratio.is_some() {
                    0.0
                } else {
                    d.roll_damping_quadratic
                },
            ),
            pitch_gyradius_m: self.gyradii_m.map_or(0.25 * self.lpp_m, |k| k[1]),
            service_speed_m_s: self.service_speed_m_s.unwrap_or(d.service_speed_m_s),
            ..d
        };
        h.validate()
            .map_err(|e| HydroError::hull(e.field().unwrap_or("hull"), e.to_string()))?;
        Ok(h)
    }

    /// Resolve into a [`HullModel`]: `texts` must be given iff the file names a database.
    pub fn resolve(&self, texts: Option<WamitTexts>) -> Result<HullModel, HydroError> {
        let hull = self.particulars()?;
        let (Some(src), Some(t)) = (&self.hydrodynamics, texts) else {
            if self.hydrodynamics.is_some() {
                return Err(HydroError::hull(
                    "hydrodynamics",
                    "the database files were not read",
                ));
            }
            return Ok(HullModel::Formulas(hull));
        };
        let (_, _, scales, reference) = src.parts();
        let mass = self
            .mass_kg
            .filter(|m| m.is_finite() && *m > 0.0)
            .ok_or_else(|| HydroError::hull("mass_kg", "required (> 0) with hydrodynamics"))?;
        let cog = self
            .centre_of_gravity_m
            .filter(|c| c.iter().all(|v| v.is_finite()))
            .ok_or_else(|| {
                HydroError::hull("centre_of_gravity_m", "required with hydrodynamics")
            })?;
        let k = self
            .gyradii_m
            .filter(|k| k.iter().all(|v| v.is_finite() && *v > 0.0))
            .ok_or_else(|| HydroError::hull("gyradii_m", "required (> 0) with hydrodynamics"))?;
        let db = HydroDb::from_wamit(t.one, t.three, t.hst, scales)?.moved(reference, cog);
        Ok(HullModel::Database(Arc::new(HydroHull {
            hull,
            mass_kg: mass,
            centre_of_gravity_m: cog,
            gyradii_m: k,
            db,
        })))
    }
}

/// A hull with mass properties and a database whose coefficients are about G.
#[derive(Clone, Debug, PartialEq)]
pub struct HydroHull {
    /// Particulars: GZ shape (GM, BM), ϑ, Froude number, viscous roll damping ratio.
    pub hull: Hull,
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of gravity, ship frame [m].
    pub centre_of_gravity_m: [f64; 3],
    /// Dry radii of gyration about G [m].
    pub gyradii_m: [f64; 3],
    /// Database about G.
    pub db: HydroDb,
}

impl HydroHull {
    /// Rigid-body mass matrix about G: diag(m, m, m, m k_xx², m k_yy², m k_zz²)
    /// (principal axes along the ship axes, as for a ship symmetric about her centre plane).
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        let (m, k) = (self.mass_kg, self.gyradii_m);
        Matrix6::from_diagonal(&nalgebra::Vector6::new(
            m,
            m,
            m,
            m * k[0] * k[0],
            m * k[1] * k[1],
            m * k[2] * k[2],
        ))
    }
}

/// The hull for the motion stage. Cheap to clone (the database is shared).
#[derive(Clone, Debug, PartialEq)]
pub enum HullModel {
    /// The formulas of [`Hull`] (assumed coefficients; the default path, unchanged).
    Formulas(Hull),
    /// A hydrodynamic database.
    Database(Arc<HydroHull>),
}

impl Default for HullModel {
    fn default() -> Self {
        HullModel::Formulas(Hull::default())
    }
}

impl From<Hull> for HullModel {
    fn from(h: Hull) -> Self {
        HullModel::Formulas(h)
    }
}

impl HullModel {
    /// The particulars.
    pub fn hull(&self) -> &Hull {
        match self {
            HullModel::Formulas(h) => h,
            HullModel::Database(d) => &d.hull,
        }
    }
}
