//! A periodic corridor for the fundamental diagram: the crowd model's own social-force
//! terms (`crowd::forces`, with the parameters, speed cap, fluctuation and frustration of
//! `crowd::sim`) on a straight corridor with walls along both sides, x periodic, everyone
//! heading +x. Density is set by the number of people and stays put, so the measuring area
//! is stationary, as in the periodic-corridor studies of pedestrian research (Seyfried et
//! al. 2005; the model comparisons of Chraibi et al. 2010).
//!
//! Only the operational stage runs: there are no routes, doors or moving decks, and the
//! pair terms that act between people heading opposite ways (sidestep, squeeze, giving way)
//! are inert in one-way flow.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::crowd::params::SocialForceParams;
use crate::crowd::population::{MASS, RADIUS_RANGE};
use crate::crowd::sim::{FRUSTRATED_BELOW, PROGRESS_TAU, fluctuation_gain};
use crate::crowd::{forces, pairs};
use crate::geometry::Vec2;

/// The corridor and who walks in it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CorridorSpec {
    /// Periodic length [m] and width between the walls [m].
    pub length: f64,
    pub width: f64,
    /// Number of people.
    pub people: usize,
    /// Desired speeds drawn uniformly in this range [m/s].
    pub v0: [f64; 2],
    /// Time step [s].
    pub dt: f64,
    pub seed: u64,
}

impl CorridorSpec {
    /// Global density N / (L W) [p/m²].
    pub fn density(&self) -> f64 {
        self.people as f64 / (self.length * self.width)
    }
}

/// Positions at one instant, x unwrapped (it grows with the distance walked) [m].
#[derive(Clone, Debug, PartialEq)]
pub struct CorridorFrame {
    pub t: f64,
    pub pos: Vec<Vec2>,
}

/// One periodic-corridor run: frames every `frame_dt` after `warmup_s`, for `measure_s`.
pub fn run_corridor(
    p: &SocialForceParams,
    spec: &CorridorSpec,
    warmup_s: f64,
    measure_s: f64,
    frame_dt: f64,
) -> Vec<CorridorFrame> {
    let mut c = Corridor::new(p, spec);
    let dt = spec.dt;
    let warm = (warmup_s / dt).round() as u64;
    let total = warm + (measure_s / dt).round() as u64;
    let every = ((frame_dt / dt).round() as u64).max(1);
    let mut frames = Vec::new();
    for step in 1..=total {
        c.step();
        if step >= warm && (step - warm).is_multiple_of(every) {
            frames.push(CorridorFrame {
                t: step as f64 * dt,
                pos: c.unwrapped(),
            });
        }
    }
    frames
}

struct Corridor<'p> {
    p: &'p SocialForceParams,
    spec: CorridorSpec,
    /// x in [0, L), y in (0, W), and the number of laps walked.
    pos: Vec<Vec2>,
    laps: Vec<i64>,
    vel: Vec<Vec2>,
    radius: Vec<f64>,
    v0: Vec<f64>,
    progress: Vec<f64>,
    rng: ChaCha8Rng,
    /// Agents sorted into slices of the corridor at least one cut-off long.
    bins: Vec<Vec<u32>>,
    bin_len: f64,
}

impl<'p> Corridor<'p> {
    fn new(p: &'p SocialForceParams, spec: &CorridorSpec) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        let n = spec.people;
        // Start on a jittered lattice of rows across the corridor.
        let rows = ((n as f64 * spec.width / spec.length).sqrt().round() as usize).max(1);
        let per_row = n.div_ceil(rows);
        let (dx, dy) = (
            spec.length / per_row as f64,
            spec.width / (rows as f64 + 1.0),
        );
        let mut pos = Vec::with_capacity(n);
        for k in 0..n {
            let (r, c) = (k / per_row, k % per_row);
            let stagger = if r % 2 == 1 { 0.5 * dx } else { 0.0 };
            let jitter = Vec2::new(
                rng.random_range(-0.1..0.1) * dx,
                rng.random_range(-0.1..0.1) * dy,
            );
            let q = Vec2::new(
                (c as f64 * dx + stagger).rem_euclid(spec.length),
                (r as f64 + 1.0) * dy,
            ) + jitter;
            pos.push(Vec2::new(q.x.rem_euclid(spec.length), q.y));
        }
        let radius = (0..n)
            .map(|_| rng.random_range(RADIUS_RANGE[0]..=RADIUS_RANGE[1]))
            .collect();
        let v0: Vec<f64> = (0..n)
            .map(|_| rng.random_range(spec.v0[0]..=spec.v0[1]))
            .collect();
        let slices = ((spec.length / p.agent_cutoff).floor() as usize).max(1);
        let mut noise = ChaCha8Rng::seed_from_u64(spec.seed);
        noise.set_stream(1);
        Corridor {
            p,
            spec: *spec,
            pos,
            laps: vec![0; n],
            vel: vec![Vec2::ZERO; n],
            radius,
            progress: v0.clone(),
            v0,
            rng: noise,
            bins: vec![Vec::new(); slices],
            bin_len: spec.length / slices as f64,
        }
    }

    fn unwrapped(&self) -> Vec<Vec2> {
        self.pos
            .iter()
            .zip(&self.laps)
            .map(|(q, &l)| Vec2::new(q.x + l as f64 * self.spec.length, q.y))
            .collect()
    }

    fn step(&mut self) {
        let (p, dt, len, width) = (self.p, self.spec.dt, self.spec.length, self.spec.width);
        let nb = self.bins.len();
        for b in &mut self.bins {
            b.clear();
        }
        for (i, q) in self.pos.iter().enumerate() {
            let b = ((q.x / self.bin_len) as usize).min(nb - 1);
            self.bins[b].push(i as u32);
        }
        let e = Vec2::new(1.0, 0.0);
        let cos_half_fov = (p.field_of_view_deg.to_radians() * 0.5).cos();
        let cutoff2 = p.agent_cutoff * p.agent_cutoff;
        let n = self.pos.len();
        let mut acc = vec![Vec2::ZERO; n];
        for (i, a) in acc.iter_mut().enumerate() {
            let (pi, vi, ri, v0) = (self.pos[i], self.vel[i], self.radius[i], self.v0[i]);
            let mut f = forces::driving(p, MASS, v0, e, vi);
            let range = forces::agent_range(p, vi.norm(), v0);
            let b = ((pi.x / self.bin_len) as usize).min(nb - 1);
            let mut seen = [usize::MAX; 3];
            let mut social = Vec2::ZERO;
            // Someone close ahead (`crowd::pairs`' queue): the full avoidance holds.
            let mut blocked = false;
            for (k, off) in [nb - 1, 0, 1].into_iter().enumerate() {
                let bj = (b + off) % nb;
                if seen[..k].contains(&bj) {
                    continue;
                }
                seen[k] = bj;
                for &j in &self.bins[bj] {
                    let j = j as usize;
                    if j == i {
                        continue;
                    }
                    // Minimum image across the periodic ends.
                    let mut dp = pi - self.pos[j];
                    dp.x -= len * (dp.x / len).round();
                    let dist2 = dp.norm2();
                    if dist2 > cutoff2 {
                        continue;
                    }
                    let dist = dist2.sqrt().max(1e-6);
                    let nrm = dp * (1.0 / dist);
                    let r_sum = ri + self.radius[j];
                    blocked |= pairs::close_ahead(dist, r_sum, nrm.dot(e));
                    let w = forces::anisotropy(p, cos_half_fov, e, -nrm) * forces::social_scale(v0);
                    f += forces::evasion(p, r_sum, dist, nrm, e, e);
                    let (soc, contact) = forces::agent_pair(
                        p,
                        MASS,
                        dt,
                        r_sum,
                        dist,
                        nrm,
                        self.vel[j] - vi,
                        w,
                        range,
                    );
                    social += soc;
                    f += contact;
                }
            }
            f += forces::limit_avoidance(p, MASS, v0, e, social, !blocked);
            // The two walls, nearest points straight across.
            let scale = v0 / forces::WALL_REFERENCE_SPEED;
            let up = Vec2::new(0.0, 1.0);
            f += forces::wall(p, MASS, dt, ri, pi.y, up, vi, scale);
            f += forces::wall(p, MASS, dt, ri, width - pi.y, -up, vi, scale);
            let frustration = (1.0 - self.progress[i] / (FRUSTRATED_BELOW * v0)).clamp(0.0, 1.0);
            if p.noise > 0.0 {
                let s = p.noise * fluctuation_gain(frustration) / dt.sqrt() * MASS;
                let nx: f64 = StandardNormal.sample(&mut self.rng);
                let ny: f64 = StandardNormal.sample(&mut self.rng);
                f += Vec2::new(nx, ny) * s;
            }
            *a = f * (1.0 / MASS);
        }
        for (i, &a) in acc.iter().enumerate() {
            let vmax = self.v0[i] * p.max_speed_factor;
            let mut v = self.vel[i] + a * dt;
            let speed = v.norm();
            if speed > vmax {
                v = v * (vmax / speed);
            }
            let mut q = self.pos[i] + v * dt;
            // Hard constraint: the centre stays between the walls.
            let margin = 1e-3;
            if q.y < margin || q.y > width - margin {
                q.y = q.y.clamp(margin, width - margin);
                v.y = 0.0;
            }
            if q.x >= len {
                q.x -= len;
                self.laps[i] += 1;
            } else if q.x < 0.0 {
                q.x += len;
                self.laps[i] -= 1;
            }
            let k = dt / PROGRESS_TAU;
            self.progress[i] += k * (v.x - self.progress[i]);
            self.pos[i] = q;
            self.vel[i] = v;
        }
    }
}
