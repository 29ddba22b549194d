//! Parameters of the social-force model, in one place, with their symbols and units.

use serde::{Deserialize, Serialize};

use crate::error::FieldError;

/// Social-force parameters (Helbing & Molnár 1995; Helbing, Farkas & Vicsek 2000, "HFV").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SocialForceParams {
    /// τ [s]: relaxation time of the driving term (HFV 2000).
    pub tau: f64,
    /// A [N]: strength of the agent–agent avoidance at contact, for a walker of desired
    /// speed 1.34 m/s (scaled by v0 / 1.34 m/s). HFV 2000 use 2000 N with B = 0.08 m, set
    /// for panic: against a walker's drive m v0/τ ≈ 100–250 N it holds a queue ≈ 0.15 m
    /// apart, and the crowd never exceeded 1.9 p/m² before a door. 165 N with the ranges
    /// below puts the periodic-corridor speed within ±15 % of Weidmann 1993 from 0.5 to
    /// 4.5 p/m² (`tests/physics/fundamental_diagram.rs`); Johansson, Helbing & Shukla 2007 fitted
    /// a weak, long-ranged avoidance to video data in the same way.
    pub agent_strength: f64,
    /// B [m]: range of the agent–agent avoidance of someone walking at their desired
    /// speed (calibrated with A on the fundamental diagram; Johansson et al. 2007 fit
    /// ranges of 0.8–3 m with weaker A).
    pub agent_range: f64,
    /// B_0 [m]: the range at a standstill; in between it grows linearly with the walker's
    /// speed (Seyfried et al. 2005: the space a pedestrian needs grows linearly with speed).
    pub agent_range_standing: f64,
    /// A_W [N]: strength of the wall repulsion. HFV 2000 use A = 2000 N for walls too, a
    /// value set for panicking crowds: against walkers' driving forces (m v0/τ ≈ 60–250 N)
    /// the posts of a 0.8 m door then repel slow IMO groups for ever. 250 N with B_W
    /// 0.04 m lets two files pass a 1 m door: 1.71 p/s uncapped (Kretz et al. 2006:
    /// 1.71–2.02; Seyfried et al. 2009: 1.90), where 500 N / 0.08 m held it to 1.54.
    pub wall_strength: f64,
    /// B_W [m]: range of the wall repulsion (HFV 2000: 0.08 m; 0.04 m with A_W above).
    pub wall_range: f64,
    /// k [kg/s²]: body force between two people in contact. HFV 2000's 1.2×10⁵ is the
    /// crush of a panicking crowd: the discs of 0.5–0.7 m it pushes apart could never
    /// stand closer than ≈ 3 p/m², where Weidmann's and Zhang's crowds reach 5. 2000 lets
    /// bodies yield ≈ 0.1 m under a walker's drive (clothes, turned shoulders).
    pub body_force: f64,
    /// δ_y [m]: how far a body yields at the soft stiffness k; beyond it two bodies are
    /// as stiff as walls. 0.5 m (no stiff stage in practice): a stiff stage from 0.1 m
    /// froze the periodic corridor above 3.5 p/m² and did not bring the uncapped door
    /// flow down (2.84 instead of 2.96 p/s).
    pub body_yield: f64,
    /// κ [kg/(m·s)]: sliding friction between two people in contact (HFV 2000: 2.4×10⁵;
    /// 0 here: walking crowds slide past each other; the friction froze the dense branch).
    pub sliding_friction: f64,
    /// k_W [kg/s²] and κ_W [kg/(m·s)]: body force and sliding friction against walls
    /// (HFV 2000: walls do not yield).
    pub wall_body_force: f64,
    pub wall_sliding_friction: f64,
    /// 2φ [deg]: field of view (Helbing & Molnár 1995: 200°).
    pub field_of_view_deg: f64,
    /// c [-]: weight of the social repulsion from what is outside the field of view (0.5).
    pub behind_weight: f64,
    /// v_max / v0 [-]: speed cap as a multiple of the desired speed (Helbing & Molnár: 1.3).
    pub max_speed_factor: f64,
    /// η [m/s^1.5]: intensity of the random fluctuation ε (the seed's eq. 1), a white-noise
    /// acceleration of standard deviation η/√dt per component. Relaxed by τ it gives a
    /// velocity jitter of η·√(τ/2) ≈ 0.02 m/s at the default: the sway of a walker, small
    /// enough not to change IMO test 1 beyond 0.1 s.
    pub noise: f64,
    /// β [-]: strength of the sidestep to the right of oncoming people, as a share of the
    /// social repulsion; 0 gives the plain symmetric model.
    pub evasion: f64,
    /// F_att [N]: pull of an attractor (handrail, companion; the seed's F_ki) on an agent
    /// that has one; saturates at this value beyond `attraction_range`.
    pub attraction_strength: f64,
    /// R_att [m]: below this distance the attraction falls linearly to zero at contact.
    pub attraction_range: f64,
    /// Agent–agent interaction cut-off, centre to centre [m]. At 1.3 m the avoidance of
    /// the closest pair beyond it is ≈ 40 N for a brisk walker (A e^{-0.7/B}); the
    /// fundamental diagram was calibrated with this cut-off, which keeps the neighbour
    /// grid's cells at 1.3 m.
    pub agent_cutoff: f64,
    /// T_out [s]: how long someone who has gone out by an exit still walks on beyond its
    /// line before leaving the model, in the way of the next (a door leads somewhere;
    /// the experiments' doors had room behind them). 0 (off) removes people at the line.
    /// With the bottleneck calibration's candidate (docs/model.md, not yet the defaults)
    /// 0.25 s makes a 1 m exit pass what a door with a room behind it passes; with
    /// `side_avoidance_limit` 0.3 it takes 0.5 s.
    pub exit_walk_on_s: f64,
    /// κ [-]: for a walker with free space ahead (nobody within `QUEUE_GAP` in front), the
    /// summed avoidance across the heading is held to κ × the drive m v0/τ, as its backward
    /// part always is to the drive: people beside one steer one, they do not hold one
    /// still. Without it, strong avoidance (the bottleneck candidate's A 412.5 N, 1.9 × the
    /// drive at touching) holds the last of an emptying room off a door with nobody behind
    /// to cancel it. A jam (someone close ahead) keeps the full avoidance, which is what
    /// holds its density. `None` (default) leaves it unbounded; 0.3 with the candidate in
    /// docs/model.md, not yet the defaults.
    pub side_avoidance_limit: Option<f64>,
    /// IMO hydraulic limit on the flow through a door, per metre of its width [p/(m·s)]
    /// (MSC.1/Circ.1533: 1.3; test 4 requires ≤ 1.33 p/s through 1 m). `None` removes the
    /// limit: the social forces alone then give ≈ 1.9 p/s through 1 m (Seyfried 2009).
    pub door_specific_flow: Option<f64>,
    /// Flow limit on stairs going up, per metre of width [p/(m·s)] (IMO: 0.88).
    pub stair_up_specific_flow: f64,
    /// Flow limit on stairs going down, per metre of width [p/(m·s)] (IMO: 1.1).
    pub stair_down_specific_flow: f64,
}

impl Default for SocialForceParams {
    fn default() -> Self {
        SocialForceParams {
            tau: 0.5,
            agent_strength: 165.0,
            agent_range: 0.5,
            agent_range_standing: 0.2,
            wall_strength: 250.0,
            wall_range: 0.04,
            body_force: 2000.0,
            body_yield: 0.5,
            sliding_friction: 0.0,
            wall_body_force: 1.2e5,
            wall_sliding_friction: 0.0,
            field_of_view_deg: 200.0,
            behind_weight: 0.5,
            max_speed_factor: 1.3,
            noise: 0.04,
            evasion: 0.5,
            attraction_strength: 100.0,
            attraction_range: 0.5,
            agent_cutoff: 1.3,
            exit_walk_on_s: 0.0,
            side_avoidance_limit: None,
            door_specific_flow: Some(1.33),
            stair_up_specific_flow: 0.88,
            stair_down_specific_flow: 1.1,
        }
    }
}

impl SocialForceParams {
    /// Check every parameter; the message names it and its allowed range.
    pub fn validate(&self) -> Result<(), FieldError> {
        let checks: [(&str, f64, f64, f64); 22] = [
            ("tau", self.tau, 0.05, 5.0),
            ("agent_strength", self.agent_strength, 0.0, 1e5),
            ("agent_range", self.agent_range, 0.01, 1.0),
            ("agent_range_standing", self.agent_range_standing, 0.01, 1.0),
            ("wall_strength", self.wall_strength, 0.0, 1e5),
            ("wall_range", self.wall_range, 0.01, 1.0),
            ("body_force", self.body_force, 0.0, 1e6),
            ("sliding_friction", self.sliding_friction, 0.0, 1e6),
            ("wall_body_force", self.wall_body_force, 0.0, 1e6),
            ("body_yield", self.body_yield, 0.0, 0.5),
            (
                "wall_sliding_friction",
                self.wall_sliding_friction,
                0.0,
                1e6,
            ),
            ("field_of_view_deg", self.field_of_view_deg, 0.0, 360.0),
            ("behind_weight", self.behind_weight, 0.0, 1.0),
            ("max_speed_factor", self.max_speed_factor, 1.0, 3.0),
            ("noise", self.noise, 0.0, 1.0),
            ("evasion", self.evasion, 0.0, 2.0),
            ("attraction_strength", self.attraction_strength, 0.0, 5000.0),
            ("attraction_range", self.attraction_range, 0.01, 10.0),
            ("agent_cutoff", self.agent_cutoff, 0.5, 3.0),
            ("exit_walk_on_s", self.exit_walk_on_s, 0.0, 5.0),
            (
                "stair_up_specific_flow",
                self.stair_up_specific_flow,
                0.1,
                5.0,
            ),
            (
                "stair_down_specific_flow",
                self.stair_down_specific_flow,
                0.1,
                5.0,
            ),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(FieldError::new(
                    format!("params.{name}"),
                    format!("must be between {lo} and {hi}, got {v}"),
                ));
            }
        }
        // The optional ones: null turns them off.
        let optional = [
            ("side_avoidance_limit", self.side_avoidance_limit, 0.0, 10.0),
            ("door_specific_flow", self.door_specific_flow, 0.1, 5.0),
        ];
        for (name, v, lo, hi) in optional {
            if let Some(v) = v
                && !(v.is_finite() && v >= lo && v <= hi)
            {
                return Err(FieldError::new(
                    format!("params.{name}"),
                    format!("must be between {lo} and {hi}, or null for none, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sideways_bound_is_optional_and_checked_by_name() {
        let mut p = SocialForceParams {
            side_avoidance_limit: None,
            ..SocialForceParams::default()
        };
        assert!(p.validate().is_ok(), "null: unbounded");
        p.side_avoidance_limit = Some(0.3);
        assert!(p.validate().is_ok());
        p.side_avoidance_limit = Some(-0.1);
        assert_eq!(
            p.validate().unwrap_err().path,
            "params.side_avoidance_limit"
        );
        p.side_avoidance_limit = Some(f64::NAN);
        assert_eq!(
            p.validate().unwrap_err().path,
            "params.side_avoidance_limit"
        );
    }
}
