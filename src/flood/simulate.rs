//! Time stepping of progressive flooding: the water volumes integrated from the opening
//! flows (Heun's method), the ship in equilibrium at every instant.

use super::attitude::Attitude;
use super::compartment::Compartment;
use super::equilibrium::{Equilibrium, Floatation, IntactShip, equilibrium};
use super::error::{FloodError, check_closed, check_open_low};
use super::opening::{Opening, Side};
use serde::{Deserialize, Serialize};

/// A damage case: the intact ship, its compartments, the openings and the water already in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloodCase {
    /// The intact ship.
    pub ship: IntactShip,
    /// The compartments.
    pub compartments: Vec<Compartment>,
    /// The openings (breaches to the sea, doors, ducts).
    pub openings: Vec<Opening>,
    /// Water in each compartment at t = 0 [m³].
    pub initial_volumes_m3: Vec<f64>,
}

/// Whether the ship finds its equilibrium or is held.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Motion {
    /// Hydrostatic equilibrium at every instant.
    Free,
    /// Held at this attitude, the sea surface its waterplane (checks of the flow alone).
    Held(Attitude),
}

/// Step control and limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloodSettings {
    /// End of the simulation [s].
    pub t_end_s: f64,
    /// Largest time step [s].
    pub max_dt_s: f64,
    /// Smallest time step before giving up [s].
    pub min_dt_s: f64,
    /// Largest change of a compartment's water per step, as a share of its capacity [-].
    pub max_volume_step: f64,
    /// Largest change of heel per step [rad].
    pub max_heel_step_rad: f64,
    /// A head below this counts as equalised: no flow [m].
    pub equalised_head_m: f64,
    /// Free or held.
    pub motion: Motion,
}

impl Default for FloodSettings {
    fn default() -> Self {
        Self {
            t_end_s: 3600.0,
            max_dt_s: 10.0,
            min_dt_s: 1e-6,
            max_volume_step: 0.005,
            max_heel_step_rad: 0.1_f64.to_radians(),
            equalised_head_m: 1e-6,
            motion: Motion::Free,
        }
    }
}

/// The state at one instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloodSample {
    /// Time [s].
    pub t_s: f64,
    /// Heel [rad], > 0 starboard down.
    pub heel_rad: f64,
    /// Trim [rad], > 0 bow down.
    pub trim_rad: f64,
    /// Draught at midships on the centreline [m].
    pub draught_m: f64,
    /// Water in each compartment [m³].
    pub volumes_m3: Vec<f64>,
    /// Net water in from the sea since t = 0 [m³].
    pub sea_inflow_m3: f64,
}

/// How the flooding ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum FloodOutcome {
    /// Every head equalised (or every opening dry): the final equilibrium.
    Settled,
    /// Still flooding at `t_end_s`.
    TimeLimit,
    /// No stable equilibrium within 60° of heel from this time on.
    Capsize {
        /// Time [s].
        t_s: f64,
        /// Heel at the last equilibrium [rad] (NaN if there was none at t = 0).
        heel_rad: f64,
    },
    /// Reserve buoyancy gone from this time on.
    Sinking {
        /// Time [s].
        t_s: f64,
    },
}

/// A closed door that gave way under the head of water across it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Collapse {
    /// Time [s].
    pub t_s: f64,
    /// The opening, by its index in the case's list.
    pub opening: usize,
}

/// A time history and its outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloodHistory {
    /// One sample per accepted step, from t = 0.
    pub samples: Vec<FloodSample>,
    /// How it ended.
    pub outcome: FloodOutcome,
    /// The doors that gave way, in time order.
    pub collapses: Vec<Collapse>,
}

impl FloodHistory {
    /// The history as seen from time `t0` on (an alarm raised `t0` after the breach): the
    /// last sample at or before `t0` becomes t = 0 (so the state at the alarm is at most
    /// one step old), later ones and the outcome's and collapses' times move by −`t0`
    /// (negative when they came before it).
    pub fn since(&self, t0: f64) -> FloodHistory {
        let first = self
            .samples
            .partition_point(|s| s.t_s <= t0)
            .saturating_sub(1);
        let samples = self.samples[first..]
            .iter()
            .enumerate()
            .map(|(k, s)| FloodSample {
                t_s: if k == 0 { 0.0 } else { s.t_s - t0 },
                ..s.clone()
            })
            .collect();
        let outcome = match self.outcome {
            FloodOutcome::Capsize { t_s, heel_rad } => FloodOutcome::Capsize {
                t_s: t_s - t0,
                heel_rad,
            },
            FloodOutcome::Sinking { t_s } => FloodOutcome::Sinking { t_s: t_s - t0 },
            o => o,
        };
        FloodHistory {
            samples,
            outcome,
            collapses: self
                .collapses
                .iter()
                .map(|c| Collapse {
                    t_s: c.t_s - t0,
                    ..*c
                })
                .collect(),
        }
    }
}

impl FloodCase {
    /// Check every field; the error names it (`openings[0].width_m`).
    pub fn validate(&self) -> Result<(), FloodError> {
        self.ship.validate()?;
        let n = self.compartments.len();
        for (i, c) in self.compartments.iter().enumerate() {
            c.validate(&self.ship.hull, &format!("compartments[{i}]"))?;
        }
        for (i, o) in self.openings.iter().enumerate() {
            o.validate(&self.ship.hull, n, &format!("openings[{i}]"))?;
        }
        if self.initial_volumes_m3.len() != n {
            return Err(FloodError::invalid(
                "initial_volumes_m3",
                format!("must have one volume per compartment ({n})"),
                self.initial_volumes_m3.len() as f64,
            ));
        }
        for (i, (v, c)) in self
            .initial_volumes_m3
            .iter()
            .zip(&self.compartments)
            .enumerate()
        {
            check_closed(
                &format!("initial_volumes_m3[{i}]"),
                *v,
                0.0,
                c.capacity_m3(),
            )?;
        }
        Ok(())
    }
}

impl FloodSettings {
    /// Check the fields; the error names the field.
    pub fn validate(&self) -> Result<(), FloodError> {
        check_open_low("t_end_s", self.t_end_s, 0.0, 1e7)?;
        check_open_low("max_dt_s", self.max_dt_s, 0.0, 1e4)?;
        check_open_low("min_dt_s", self.min_dt_s, 0.0, self.max_dt_s)?;
        check_open_low("max_volume_step", self.max_volume_step, 0.0, 0.5)?;
        check_open_low("max_heel_step_rad", self.max_heel_step_rad, 0.0, 0.5)?;
        check_open_low("equalised_head_m", self.equalised_head_m, 0.0, 1.0)
    }
}

/// The flow rates at one state.
struct Rates {
    /// d V / d t of each compartment [m³/s].
    dv: Vec<f64>,
    /// Net inflow from the sea [m³/s].
    sea_in: f64,
    /// Signed head (level on `from` − level on `to`) of each opening that flows [m]; 0 if none.
    heads: Vec<f64>,
}

fn settle(case: &FloodCase, s: &FloodSettings, v: &[f64], guess: &Attitude) -> Floatation {
    match s.motion {
        Motion::Free => equilibrium(&case.ship, &case.compartments, v, guess),
        Motion::Held(att) => Floatation::Floating(Equilibrium {
            attitude: att,
            water: case
                .compartments
                .iter()
                .zip(v)
                .map(|(c, v)| c.water(&att, *v))
                .collect(),
        }),
    }
}

fn rates(case: &FloodCase, s: &FloodSettings, eq: &Equilibrium) -> Rates {
    let att = &eq.attitude;
    let level = |side: Side| eq.level_m(side);
    let mut r = Rates {
        dv: vec![0.0; case.compartments.len()],
        sea_in: 0.0,
        heads: vec![0.0; case.openings.len()],
    };
    for (i, o) in case.openings.iter().enumerate() {
        let (la, lb) = (eq.water[o.from].level_m, level(o.to));
        if !o.open || o.driving_head_m(att, la, lb) <= s.equalised_head_m {
            continue;
        }
        let q = o.flow_m3_s(att, la, lb);
        // a full compartment takes no more water (the air is gone; no pressurisation)
        let into_full = match o.to {
            Side::Compartment(k) => {
                (q > 0.0 && eq.water[k].full) || (q < 0.0 && eq.water[o.from].full)
            }
            Side::Sea => q < 0.0 && eq.water[o.from].full,
        };
        if into_full {
            continue;
        }
        r.heads[i] = la - lb;
        r.dv[o.from] -= q;
        match o.to {
            Side::Compartment(k) => r.dv[k] += q,
            Side::Sea => r.sea_in -= q,
        }
    }
    r
}

impl FloodSample {
    /// The attitude she floats at.
    pub fn attitude(&self) -> Attitude {
        Attitude {
            draught_m: self.draught_m,
            heel_rad: self.heel_rad,
            trim_rad: self.trim_rad,
        }
    }
}

fn sample(t_s: f64, att: &Attitude, v: &[f64], sea_inflow_m3: f64) -> FloodSample {
    FloodSample {
        t_s,
        heel_rad: att.heel_rad,
        trim_rad: att.trim_rad,
        draught_m: att.draught_m,
        volumes_m3: v.to_vec(),
        sea_inflow_m3,
    }
}

/// One accepted step: the new volumes, inflow, equilibrium and step length.
struct Step {
    dt: f64,
    v: Vec<f64>,
    inflow: f64,
    eq: Equilibrium,
}

/// Run the flooding from the case's initial water until the heads equalise, the ship
/// capsizes or sinks, or `t_end_s`.
pub fn simulate(case: &FloodCase, s: &FloodSettings) -> Result<FloodHistory, FloodError> {
    case.validate()?;
    s.validate()?;
    // doors that give way open in this copy
    let mut case = case.clone();
    let case = &mut case;
    let mut collapses = Vec::new();
    let caps: Vec<f64> = case
        .compartments
        .iter()
        .map(Compartment::capacity_m3)
        .collect();
    let mut v = case.initial_volumes_m3.clone();
    let mut inflow = 0.0;
    let mut t = 0.0;
    let guess = Attitude::upright(case.ship.intact_draught_m());
    let mut eq = match settle(case, s, &v, &guess) {
        Floatation::Floating(e) => e,
        other => {
            return Ok(FloodHistory {
                samples: vec![],
                outcome: fate(other, 0.0, f64::NAN),
                collapses,
            });
        }
    };
    let mut samples = vec![sample(0.0, &eq.attitude, &v, 0.0)];
    let mut heel_rate = 0.0_f64;
    loop {
        give_way(case, &eq, t, &mut collapses);
        let r0 = rates(case, s, &eq);
        if r0.dv.iter().all(|q| *q == 0.0) {
            return Ok(FloodHistory {
                samples,
                outcome: FloodOutcome::Settled,
                collapses,
            });
        }
        if t >= s.t_end_s {
            return Ok(FloodHistory {
                samples,
                outcome: FloodOutcome::TimeLimit,
                collapses,
            });
        }
        let mut dt = first_dt(s, &caps, &v, &r0, heel_rate, s.t_end_s - t);
        let step = loop {
            let failure = match try_step(case, s, &caps, &v, inflow, &eq, &r0, dt) {
                Trial::Accept(step) => break step,
                Trial::Shorten => None,
                Trial::Fails(f) => Some(f),
            };
            dt *= 0.5;
            if dt < s.min_dt_s {
                // a ship that floats now but not a moment later has capsized or sunk
                return match failure {
                    Some(f) => Ok(FloodHistory {
                        samples,
                        outcome: fate(f, t, eq.attitude.heel_rad),
                        collapses,
                    }),
                    None => Err(FloodError::StepControl {
                        t_s: t,
                        min_dt_s: s.min_dt_s,
                    }),
                };
            }
        };
        heel_rate = (step.eq.attitude.heel_rad - eq.attitude.heel_rad) / step.dt;
        t += step.dt;
        (v, inflow, eq) = (step.v, step.inflow, step.eq);
        samples.push(sample(t, &eq.attitude, &v, inflow));
    }
}

/// How far past its collapse head a door's head may get within one step [m].
const COLLAPSE_OVERSHOOT_M: f64 = 0.005;

/// The head across each closed door that can give way, at `eq` (None for the others).
fn door_heads(case: &FloodCase, eq: &Equilibrium) -> impl Iterator<Item = Option<(f64, f64)>> {
    let att = eq.attitude;
    case.openings.iter().map(move |o| {
        let limit = o.collapse_head_m.filter(|_| !o.open)?;
        let (la, lb) = (eq.water[o.from].level_m, eq.level_m(o.to));
        Some((o.head_across_m(&att, la, lb), limit))
    })
}

/// Whether a closed door's head goes from below its collapse head to beyond it by more
/// than the overshoot within the step.
fn passes_collapse(case: &FloodCase, start: &Equilibrium, end: &Equilibrium) -> bool {
    door_heads(case, start)
        .zip(door_heads(case, end))
        .any(|(a, b)| match (a, b) {
            (Some((h0, limit)), Some((h1, _))) => h0 < limit && h1 > limit + COLLAPSE_OVERSHOOT_M,
            _ => false,
        })
}

/// Open every closed door whose head of water has reached its collapse head (between
/// steps; the step control ends a step within 5 mm of head past it).
fn give_way(case: &mut FloodCase, eq: &Equilibrium, t_s: f64, collapses: &mut Vec<Collapse>) {
    let due: Vec<usize> = door_heads(case, eq)
        .enumerate()
        .filter_map(|(i, d)| d.filter(|(h, limit)| h >= limit).map(|_| i))
        .collect();
    for i in due {
        case.openings[i].open = true;
        collapses.push(Collapse { t_s, opening: i });
    }
}

fn fate(f: Floatation, t_s: f64, heel_rad: f64) -> FloodOutcome {
    match f {
        Floatation::Capsized { .. } => FloodOutcome::Capsize { t_s, heel_rad },
        Floatation::Sinking => FloodOutcome::Sinking { t_s },
        // not reached: a floating state is a step, not a fate
        Floatation::Floating(_) => FloodOutcome::Settled,
    }
}

/// The step the limits allow, predicted from the present rates: 80 % of the volume and
/// heel limits, and no further than filling or emptying a compartment.
fn first_dt(
    s: &FloodSettings,
    caps: &[f64],
    v: &[f64],
    r: &Rates,
    heel_rate: f64,
    left: f64,
) -> f64 {
    let mut dt = s.max_dt_s.min(left);
    for ((q, cap), v) in r.dv.iter().zip(caps).zip(v) {
        if *q != 0.0 {
            dt = dt.min(0.8 * s.max_volume_step * cap / q.abs());
            let room = if *q > 0.0 { cap - v } else { *v };
            if room > 1e-9 * cap {
                dt = dt.min(room / q.abs());
            }
        }
    }
    if heel_rate != 0.0 {
        dt = dt.min(0.8 * s.max_heel_step_rad / heel_rate.abs());
    }
    dt.max(s.min_dt_s)
}

enum Trial {
    Accept(Step),
    Shorten,
    Fails(Floatation),
}

/// Heun's step of `dt` (trapezoid of the rates at both ends; the sea inflow with the same
/// weights, so the water is conserved to rounding), checked against the limits: volume
/// and heel change, no compartment over full or below empty, no head changing sign.
#[allow(clippy::too_many_arguments)]
fn try_step(
    case: &FloodCase,
    s: &FloodSettings,
    caps: &[f64],
    v: &[f64],
    inflow: f64,
    eq: &Equilibrium,
    r0: &Rates,
    dt: f64,
) -> Trial {
    let predicted: Vec<f64> = v.iter().zip(&r0.dv).map(|(v, q)| v + dt * q).collect();
    let eq_p = match settle(case, s, &predicted, &eq.attitude) {
        Floatation::Floating(e) => e,
        other => return Trial::Fails(other),
    };
    // the predictor too must not carry a head past equalisation (Heun would then step back)
    if overshoots(case, s, r0, &eq_p) {
        return Trial::Shorten;
    }
    let r1 = rates(case, s, &eq_p);
    let v1: Vec<f64> = (0..v.len())
        .map(|k| v[k] + 0.5 * dt * (r0.dv[k] + r1.dv[k]))
        .collect();
    let inflow1 = inflow + 0.5 * dt * (r0.sea_in + r1.sea_in);
    for k in 0..v.len() {
        let slack = 1e-9 * caps[k];
        if (v1[k] - v[k]).abs() > s.max_volume_step * caps[k]
            || v1[k] < -slack
            || v1[k] > caps[k] + slack
        {
            return Trial::Shorten;
        }
    }
    let eq1 = match settle(case, s, &v1, &eq_p.attitude) {
        Floatation::Floating(e) => e,
        other => return Trial::Fails(other),
    };
    if (eq1.attitude.heel_rad - eq.attitude.heel_rad).abs() > s.max_heel_step_rad {
        return Trial::Shorten;
    }
    // never overshoot equalisation: a head that flowed must not change sign
    if overshoots(case, s, r0, &eq1) {
        return Trial::Shorten;
    }
    // a door gives way at its head, not a step later
    if passes_collapse(case, eq, &eq1) {
        return Trial::Shorten;
    }
    Trial::Accept(Step {
        dt,
        v: v1,
        inflow: inflow1,
        eq: eq1,
    })
}

/// Signed head (level on `from` − level on `to`) at every opening [m].
fn heads(case: &FloodCase, eq: &Equilibrium) -> Vec<f64> {
    case.openings
        .iter()
        .map(|o| eq.water[o.from].level_m - eq.level_m(o.to))
        .collect()
}

/// Whether a head that drove a flow at the start of the step has changed sign at `eq`
/// by more than the equalisation tolerance.
fn overshoots(case: &FloodCase, s: &FloodSettings, r0: &Rates, eq: &Equilibrium) -> bool {
    r0.heads
        .iter()
        .zip(heads(case, eq))
        .any(|(h0, h)| *h0 != 0.0 && h0.signum() != h.signum() && h.abs() > s.equalised_head_m)
}
