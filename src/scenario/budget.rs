//! Budgets: what a scenario may cost, counted before anything is built or run. Every
//! door (CLI `run`, the API's scenarios, sweeps and ship uploads) costs the request
//! first and refuses it with the field and the limit when it is over; only then is the
//! world built (`Scenario::parse_within`). The counts are upper bounds computed from the
//! request's numbers alone (O(vertices), no allocation that grows with them):
//!
//! - the ship: vertices, obstacles, openings, wall-grid and quadtree cells
//!   (`ship::budget`);
//! - the work: agents × time steps × replications;
//! - the memory the replications' outcomes hold, the report's and the trajectories'
//!   size (one database row each in the service).
//!
//! Defaults are documented in `docs/service.md`; `shipevac serve` takes a JSON file of
//! overrides (`--budgets FILE`).

use serde::{Deserialize, Serialize};

use crate::crowd::density::DENSITY_CELL;
use crate::crowd::population::{GroupSpec, Placement};
use crate::error::FieldError;
use crate::geometry::ring_area;
use crate::ship::budget::{ShipBudget, ShipCost, fits};
use crate::ship::layout::Ship;
use crate::ship::routes::GridParams;

/// Limits on one scenario (one job).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Budgets {
    pub ship: ShipBudget,
    /// Agents × time steps (time limit / dt) × replications. 20 replications of 2,000
    /// people for an hour at the default dt 0.02 s are 7.2·10⁹.
    pub agent_steps: f64,
    /// Memory the replications' outcomes hold until the report is made [bytes]:
    /// per replication ≈ 256 B per person + 10 B per 1 m² density cell + the curve, plus
    /// the replay frames.
    pub outcome_bytes: f64,
    /// The report as stored (without trajectories) [bytes]: density maps, runs, curve.
    pub report_bytes: f64,
    /// The replay frames as stored [bytes]: ≈ 32 B per person per frame.
    pub trajectory_bytes: f64,
    /// Most people per m² where they start: over the ship's walkable area, and over the
    /// area of a group's region or points of interest [1/m²]. 4 p/m² is crush density
    /// (Fruin level of service F), as the ship check's capacities.
    pub start_density: f64,
}

impl Default for Budgets {
    fn default() -> Self {
        Budgets {
            ship: ShipBudget::default(),
            agent_steps: 2e11,
            outcome_bytes: 2.0 * 1024.0 * 1024.0 * 1024.0,
            report_bytes: 64.0 * 1024.0 * 1024.0,
            trajectory_bytes: 128.0 * 1024.0 * 1024.0,
            start_density: 4.0,
        }
    }
}

/// What a scenario will cost, counted from its numbers.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ScenarioCost {
    pub ship: ShipCost,
    pub agents: usize,
    pub steps: f64,
    pub replications: u32,
    pub agent_steps: f64,
    pub outcome_bytes: f64,
    pub report_bytes: f64,
    pub trajectory_bytes: f64,
}

/// Bytes an agent's outcome takes in memory (`AgentOutcome` and its strings), rounded up.
const AGENT_OUTCOME_BYTES: f64 = 256.0;
/// Bytes of one density cell over a replication (peak u16, congested f32, occupancy u32).
const DENSITY_CELL_BYTES: f64 = 10.0;
/// JSON bytes of one density cell in the report (three maps of numbers).
const DENSITY_CELL_JSON: f64 = 40.0;
/// JSON bytes of one run's summary in the report.
const RUN_JSON: f64 = 256.0;
/// JSON bytes of one person in one replay frame (`[id, deck, x, y]`), at most: 5-digit
/// id and deck, two f32 in their longest shortest form (14 characters), brackets, commas.
const FRAME_AGENT_JSON: f64 = 48.0;
/// JSON bytes of one replay frame besides its people (`{"t": …, "agents": […]}` and
/// separators; the fuzz soak found 58 B a frame of one person).
const FRAME_JSON: f64 = 64.0;
/// In-memory bytes of one person in one frame.
const FRAME_AGENT_BYTES: f64 = 16.0;
/// The report's fixed part (KDEs, IMO assessment, failures, motion) [bytes], generous.
const REPORT_FIXED: f64 = 256.0 * 1024.0;

/// A simulation time step and horizon as the world will see them.
pub struct Horizon {
    pub dt: f64,
    pub max_time_s: f64,
    pub curve_dt: f64,
    pub grid: GridParams,
    pub trajectory_dt: Option<f64>,
}

/// Replications whose replay frames are kept in memory, and stored in the report.
#[derive(Clone, Copy, Debug, Default)]
pub struct Frames {
    pub kept: u32,
    pub stored: u32,
}

fn area(poly: &[crate::geometry::Vec2]) -> f64 {
    ring_area(poly).abs()
}

impl Budgets {
    /// Cost `groups` on `ship` over `h` and `replications`, refusing what is over budget.
    /// Numbers that are out of range are left to the validation that follows (they
    /// cost nothing here: a non-finite step is counted as the smallest allowed).
    pub fn check(
        &self,
        ship: &Ship,
        groups: &[GroupSpec],
        h: &Horizon,
        replications: u32,
        kept: Frames,
    ) -> Result<ScenarioCost, FieldError> {
        let ship_cost = self.ship.check(ship, h.grid).map_err(|e| {
            if e.path.starts_with("sim.") {
                e
            } else {
                e.under("ship")
            }
        })?;
        let agents = groups.iter().fold(0usize, |s, g| s.saturating_add(g.count));
        let dt = if h.dt.is_finite() && h.dt >= 0.001 {
            h.dt
        } else {
            0.001
        };
        let t = if h.max_time_s.is_finite() && h.max_time_s > 0.0 {
            h.max_time_s
        } else {
            crate::crowd::world::MAX_SIM_TIME_S
        };
        let steps = (t / dt).ceil();
        let reps = f64::from(replications);
        let agent_steps = agents as f64 * steps * reps;
        let density_cells: f64 = ship
            .decks
            .iter()
            .map(|d| {
                let b = crate::geometry::Aabb::of_points(
                    &d.walkable
                        .iter()
                        .flat_map(|a| a.outer.iter().copied())
                        .filter(|p| p.is_finite())
                        .collect::<Vec<_>>(),
                );
                if b.width() >= 0.0 {
                    (b.width() / DENSITY_CELL + 2.0) * (b.height() / DENSITY_CELL + 2.0)
                } else {
                    0.0
                }
            })
            .sum();
        let curve_dt = if h.curve_dt.is_finite() && h.curve_dt >= 0.1 {
            h.curve_dt
        } else {
            0.1
        };
        let curve = t / curve_dt + 2.0;
        let frames = match h.trajectory_dt {
            Some(f) if f.is_finite() && f > 0.0 => t / f.max(dt) + 2.0,
            Some(_) => steps + 1.0,
            None => 0.0,
        };
        let frame_reps = f64::from(kept.kept);
        let outcome_bytes = reps
            * (agents as f64 * AGENT_OUTCOME_BYTES
                + density_cells * DENSITY_CELL_BYTES
                + curve * 4.0)
            + frame_reps * frames * agents as f64 * FRAME_AGENT_BYTES;
        let report_bytes =
            REPORT_FIXED + density_cells * DENSITY_CELL_JSON + reps * RUN_JSON + curve * 24.0;
        let trajectory_bytes =
            f64::from(kept.stored) * frames * (FRAME_JSON + agents as f64 * FRAME_AGENT_JSON);
        let cost = ScenarioCost {
            ship: ship_cost,
            agents,
            steps,
            replications,
            agent_steps,
            outcome_bytes,
            report_bytes,
            trajectory_bytes,
        };
        let over = |path: &str, what: &str, got: f64, limit: f64, unit: &str| {
            Err(FieldError::new(
                path,
                format!("{what}: {got:.3e}{unit} is over the budget of {limit:.3e}{unit}"),
            ))
        };
        if !fits(agent_steps, self.agent_steps) {
            return over(
                "replications",
                &format!(
                    "work ({agents} people × {steps:.0} steps of {dt} s × {replications} replications)"
                ),
                agent_steps,
                self.agent_steps,
                " agent-steps",
            );
        }
        if !fits(outcome_bytes, self.outcome_bytes) {
            return over(
                "replications",
                "memory of the replications' outcomes",
                outcome_bytes,
                self.outcome_bytes,
                " B",
            );
        }
        if !fits(report_bytes, self.report_bytes) {
            return over(
                "ship",
                "report size (density maps over the decks)",
                report_bytes,
                self.report_bytes,
                " B",
            );
        }
        if !fits(trajectory_bytes, self.trajectory_bytes) {
            return over(
                "trajectories.dt_s",
                &format!("replay frames ({agents} people × {frames:.0} frames)"),
                trajectory_bytes,
                self.trajectory_bytes,
                " B",
            );
        }
        Ok(cost)
    }

    /// Refuse start densities above `start_density`: over the ship's walkable area, and
    /// over each group's region or points of interest. For a ship whose geometry is valid.
    pub fn check_density(&self, ship: &Ship, groups: &[GroupSpec]) -> Result<(), FieldError> {
        let agents = groups.iter().fold(0usize, |s, g| s.saturating_add(g.count));
        let walkable: f64 = ship
            .decks
            .iter()
            .flat_map(|d| &d.walkable)
            .map(|a| area(&a.outer) - a.holes.iter().map(|h| area(h)).sum::<f64>())
            .sum();
        // Start densities, where the number of people and an area are both known.
        if agents as f64 > self.start_density * walkable {
            return Err(FieldError::new(
                "population",
                format!(
                    "{agents} people on {walkable:.1} m² of walkable deck is more than {} per m²",
                    self.start_density
                ),
            ));
        }
        for (i, g) in groups.iter().enumerate() {
            let a = match &g.placement {
                Placement::Region { polygon, .. } => Some(area(polygon)),
                Placement::Pois(ids) => Some(
                    ship.decks
                        .iter()
                        .flat_map(|d| &d.pois)
                        .filter(|p| ids.contains(&p.id))
                        .map(|p| area(&p.polygon))
                        .sum(),
                ),
                Placement::Cabins | Placement::Points(_) => None,
            };
            if let Some(a) = a
                && g.count as f64 > self.start_density * a
            {
                return Err(FieldError::new(
                    format!("population.groups[{i}].count"),
                    format!(
                        "{} people in {a:.1} m² is more than {} per m²",
                        g.count, self.start_density
                    ),
                ));
            }
        }
        Ok(())
    }
}
