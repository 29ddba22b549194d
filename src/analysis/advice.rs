//! Advice for the bridge, from paired differences: for each sea state, the speed and
//! heading on the grid with the lowest 95th-percentile evacuation time, and for every
//! other option the margin and its 95 % interval.
//!
//! The options of one question (one sea state) share random numbers: replication i of
//! every option has the same people in the same cabins with the same response times and
//! the same sea phases (`sweep`, common random numbers). So the runs pair up by
//! replication index, and the interval of a margin comes from a *paired* percentile
//! bootstrap (Efron & Tibshirani 1993, ch. 13): resample replication indices, the same
//! ones for both options, and take p95(option) − p95(best) each time (2,000 resamples,
//! ChaCha seeded from the scenario seed). Pairing cancels the noise both options share,
//! so the interval is much narrower than the two p95 intervals side by side.
//!
//! A run that left someone aboard has no evacuation time; the comparison does not drop
//! it (that would hide exactly the runs that matter) but counts it as slower than any
//! run that finished (+∞). An option's p95 is then "not reached" (`null`) when more of
//! its runs left people aboard than p95 allows, and a margin against such an option is
//! unbounded (`null`); two such runs in a pair tie. The best option is the one with the
//! lowest p95 over all its runs, then the most runs with everyone out.
//!
//! Each margin gets one of three verdicts, with `tolerance_s` (τ, default 10 s):
//! - `no_clear_difference`: the whole interval lies within ±τ — the options are as good
//!   as each other for the crew's purposes;
//! - `better`: otherwise, the interval lies above 0 — the best is faster, by about the
//!   margin;
//! - `not_resolved`: otherwise — the interval straddles 0 and is wider than ±τ, so the
//!   runs cannot tell yet (auto replications add runs to such options).
//!
//! The one advice model: the CLI's `sweep` and the API's sweeps both call `advise`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::analysis::ci::Ci;
use crate::analysis::stats::{all_runs_sorted, lerp, percentile_sorted, quantile_of_all_runs};
use crate::error::FieldError;

/// Where on a sweep's grid: sea state [points, 0–9], speed [kn], wave heading off the
/// bow [deg] (the crew's units, as the grid is given); on a hazard sweep also the list's
/// initial heel [deg] and heel rate [deg/min].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    pub sea_points: u8,
    pub speed_kn: f64,
    pub heading_deg: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_heel_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heel_rate_deg_per_min: Option<f64>,
    /// A damage sweep's alarm after the breach [s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alarm_after_s: Option<f64>,
}

impl GridPoint {
    /// The question this point belongs to: everything but the ship handling (speed and
    /// heading), which are a question's options.
    pub fn condition(&self) -> Condition {
        Condition {
            sea_points: self.sea_points,
            initial_heel_deg: self.initial_heel_deg,
            heel_rate_deg_per_min: self.heel_rate_deg_per_min,
            alarm_after_s: self.alarm_after_s,
        }
    }
}

/// "10 min", "90 s", "1 min 30 s".
fn alarm_words(s: f64) -> String {
    let (m, r) = ((s / 60.0).floor(), s % 60.0);
    if m == 0.0 {
        format!("{r} s")
    } else if r == 0.0 {
        format!("{m} min")
    } else {
        format!("{m} min {r} s")
    }
}

/// What a question of a sweep holds fixed: the sea and, on a hazard sweep, the list's
/// growth (not the master's to choose, so never compared as options).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    pub sea_points: u8,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_heel_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heel_rate_deg_per_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alarm_after_s: Option<f64>,
}

impl std::fmt::Display for Condition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "sea state {}", self.sea_points)?;
        if let (Some(h), Some(r)) = (self.initial_heel_deg, self.heel_rate_deg_per_min) {
            write!(f, ", list from {h}° at {r}°/min")?;
        }
        match self.alarm_after_s {
            Some(0.0) => write!(f, ", alarm at the breach")?,
            Some(a) => write!(f, ", alarm {} after the breach", alarm_words(a))?,
            None => {}
        }
        Ok(())
    }
}

/// One option's evacuation time per replication [s], replication k at index k (`None`:
/// somebody was left aboard in that run, counted as the slowest outcome).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OptionRuns {
    #[serde(flatten)]
    pub at: GridPoint,
    pub times_s: Vec<Option<f64>>,
}

impl OptionRuns {
    /// Every run's time, a run that left someone aboard as +∞.
    fn all_runs(&self) -> Vec<f64> {
        self.times_s
            .iter()
            .map(|t| t.unwrap_or(f64::INFINITY))
            .collect()
    }

    fn incomplete(&self) -> usize {
        self.times_s.iter().filter(|t| t.is_none()).count()
    }
}

/// How advice judges margins.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdviceSettings {
    /// Margins whose whole 95 % interval lies within ±this are "no clear difference"
    /// [s]; 10 s by default, below what a muster list can plan with.
    #[serde(default = "default_tolerance")]
    pub tolerance_s: f64,
}

/// Default tolerance of advice [s].
pub const DEFAULT_TOLERANCE_S: f64 = 10.0;

fn default_tolerance() -> f64 {
    DEFAULT_TOLERANCE_S
}

impl Default for AdviceSettings {
    fn default() -> Self {
        AdviceSettings {
            tolerance_s: DEFAULT_TOLERANCE_S,
        }
    }
}

impl AdviceSettings {
    /// Errors name the field under `advice`.
    pub fn check(&self) -> Result<(), FieldError> {
        let t = self.tolerance_s;
        if t.is_finite() && t > 0.0 && t <= 3600.0 {
            Ok(())
        } else {
            Err(FieldError::new(
                "advice.tolerance_s",
                format!("must be above 0 and at most 3600 s, got {t}"),
            ))
        }
    }
}

/// What a margin's interval says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Better,
    NoClearDifference,
    NotResolved,
}

/// The verdict on a margin interval [lo, hi] of option − best with tolerance τ.
pub fn verdict(ci: [f64; 2], tolerance_s: f64) -> Verdict {
    let [lo, hi] = ci;
    if lo >= -tolerance_s && hi <= tolerance_s {
        Verdict::NoClearDifference
    } else if lo > 0.0 {
        Verdict::Better
    } else {
        Verdict::NotResolved
    }
}

/// Another option against the best.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    pub speed_kn: f64,
    pub heading_deg: f64,
    /// Its own p95 over all its runs, with the order-statistic interval [s]; `null`
    /// when not reached (too many of its runs left people aboard).
    pub p95_s: Option<f64>,
    pub p95_ci95: Ci,
    pub replications: u32,
    /// Of them, runs that left someone aboard (0 in advice stored before it was counted).
    #[serde(default)]
    pub incomplete_runs: u32,
    /// Replications both it and the best ran (those that left someone aboard included,
    /// as the slowest).
    pub paired_runs: u32,
    /// p95 of this option minus the best's over the paired runs [s]; `null` where either
    /// p95 is not reached.
    pub margin_s: Option<f64>,
    /// Paired-bootstrap 95 % interval of the margin [s] (a side `null` when unbounded:
    /// the resamples' p95 not reached); `null` below 2 paired runs.
    pub margin_ci95: Option<Ci>,
    pub verdict: Verdict,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Advice {
    pub sea_points: u8,
    /// The margin within which options count as equally good [s].
    pub tolerance_s: f64,
    /// The speed and heading with the lowest p95 (the lower speed, then the lower
    /// heading on a tie).
    pub best: GridPoint,
    /// Its p95 over all its runs [s]; `null` when not reached even by the best.
    pub best_p95_s: Option<f64>,
    pub best_p95_ci95: Ci,
    pub best_replications: u32,
    /// Of them, runs that left someone aboard (0 in advice stored before it was counted).
    #[serde(default)]
    pub best_incomplete_runs: u32,
    /// Every other option of this sea state, the closest first.
    pub comparisons: Vec<Comparison>,
    /// The runner-up's margin and its interval (`comparisons[0]`); `null` with one
    /// option.
    pub margin_s: Option<f64>,
    pub margin_ci_s: Option<Ci>,
    /// The best is faster than every other option beyond the Monte Carlo noise.
    pub significant: bool,
    /// No margin is `not_resolved`.
    pub resolved: bool,
    /// The crew's answer in at most 25 words, the number first ("74 s p95 at 10 kn in
    /// head seas, the fastest: 12 s ahead of 15 kn in head seas; 20 runs each"); the
    /// detail is in `text`. Empty in advice stored before it was written.
    #[serde(default)]
    pub headline: String,
    /// One paragraph for the crew: every comparison.
    pub text: String,
}

const RESAMPLES: usize = 2000;

/// Fewest paired runs for a verdict other than `not_resolved`: below this the p95 of a
/// sample is about its maximum and a bootstrap of it says nothing (with 2 runs every
/// resample agrees and the interval collapses to a point).
pub const MIN_PAIRED_RUNS: usize = 20;

/// Quantile `q` (type 7) of unsorted data, reordering it.
fn quantile_mut(v: &mut [f64], q: f64) -> f64 {
    let n = v.len();
    let h = (n - 1) as f64 * q;
    let lo = h.floor() as usize;
    let (_, &mut a, rest) = v.select_nth_unstable_by(lo, f64::total_cmp);
    if lo + 1 >= n {
        return a;
    }
    let b = rest.iter().copied().fold(f64::INFINITY, f64::min);
    lerp(a, b, h - lo as f64)
}

/// The paired runs of two options: replications both ran, a run that left someone
/// aboard as +∞.
fn pairs(a: &OptionRuns, b: &OptionRuns) -> (Vec<f64>, Vec<f64>) {
    a.all_runs().into_iter().zip(b.all_runs()).unzip()
}

/// y − x where either may be +∞ ("not reached"): two of them tie.
fn difference(x: f64, y: f64) -> f64 {
    if x == y { 0.0 } else { y - x }
}

/// p95(b) − p95(a) over paired samples (+∞ for a run that left someone aboard) and its
/// paired-bootstrap 95 % interval; the margin is ±∞ when one p95 is not reached.
pub fn paired_margin(a: &[f64], b: &[f64], seed: u64) -> (f64, Option<[f64; 2]>) {
    let p95 = |v: &[f64]| quantile_mut(&mut v.to_vec(), 0.95);
    let n = a.len().min(b.len());
    if n == 0 {
        return (f64::NAN, None);
    }
    let d = difference(p95(&a[..n]), p95(&b[..n]));
    if n < 2 {
        return (d, None);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut ra, mut rb) = (vec![0.0; n], vec![0.0; n]);
    let mut diffs: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            for k in 0..n {
                let i = rng.random_range(0..n);
                ra[k] = a[i];
                rb[k] = b[i];
            }
            difference(quantile_mut(&mut ra, 0.95), quantile_mut(&mut rb, 0.95))
        })
        .collect();
    diffs.sort_by(f64::total_cmp);
    (
        d,
        Some([
            percentile_sorted(&diffs, 0.025),
            percentile_sorted(&diffs, 0.975),
        ]),
    )
}

/// A seed per (scenario seed, sea state, option) for the bootstrap (SplitMix64).
fn bootstrap_seed(seed: u64, sea: u8, option: usize) -> u64 {
    let mut z = seed
        ^ (u64::from(sea) << 48)
        ^ (option as u64)
            .wrapping_add(1)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// "10 kn in head seas", "15 kn with the waves 30° off the bow".
pub fn option_name(speed_kn: f64, heading_deg: f64) -> String {
    let waves = match seas(heading_deg) {
        Some(named) => format!("in {named}"),
        None => format!(
            "with the waves {}° off the bow",
            heading_deg.rem_euclid(360.0)
        ),
    };
    format!("{speed_kn} kn {waves}")
}

/// "10 kn, head seas", "15 kn, waves 30° off the bow" (the headline's short form).
fn short_name(speed_kn: f64, heading_deg: f64) -> String {
    let waves = match seas(heading_deg) {
        Some(named) => named.to_string(),
        None => format!("waves {}° off the bow", heading_deg.rem_euclid(360.0)),
    };
    format!("{speed_kn} kn, {waves}")
}

/// The sea's name for a heading that has one: head, beam (either side), following.
fn seas(heading_deg: f64) -> Option<&'static str> {
    match heading_deg.rem_euclid(360.0) {
        0.0 => Some("head seas"),
        90.0 | 270.0 => Some("beam seas"),
        180.0 => Some("following seas"),
        _ => None,
    }
}

/// Whole seconds, never "-0".
fn whole(s: f64) -> f64 {
    s.round() + 0.0
}

fn secs(s: f64) -> String {
    format!("{} s", whole(s))
}

/// An option's p95 over all its runs and its interval (`None` where not reached), and
/// its runs with everyone out.
struct OptionP95 {
    p95: Option<f64>,
    ci: Ci,
    all_out: usize,
}

impl OptionP95 {
    fn of(o: &OptionRuns) -> Self {
        let (p95, ci) = quantile_of_all_runs(&all_runs_sorted(&o.times_s), 0.95);
        OptionP95 {
            p95,
            ci,
            all_out: o.times_s.len() - o.incomplete(),
        }
    }

    /// The p95 as a rank: not reached after every time.
    fn rank(&self) -> f64 {
        self.p95.unwrap_or(f64::INFINITY)
    }
}

/// Advice for one sea state over its options (all of that sea state), the bootstrap
/// seeded from `seed`; `None` if no option has a run with everybody out.
pub fn advise_sea(
    sea: u8,
    options: &[OptionRuns],
    settings: &AdviceSettings,
    seed: u64,
) -> Option<Advice> {
    let tol = settings.tolerance_s;
    let stats: Vec<OptionP95> = options.iter().map(OptionP95::of).collect();
    let mut order: Vec<usize> = (0..options.len())
        .filter(|&i| stats[i].all_out > 0)
        .collect();
    order.sort_by(|&a, &b| {
        stats[a]
            .rank()
            .total_cmp(&stats[b].rank())
            .then(stats[b].all_out.cmp(&stats[a].all_out))
            .then(options[a].at.speed_kn.total_cmp(&options[b].at.speed_kn))
            .then(
                options[a]
                    .at
                    .heading_deg
                    .total_cmp(&options[b].at.heading_deg),
            )
    });
    let &b = order.first()?;
    let best = &options[b];
    let mut comparisons: Vec<Comparison> = options
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != b)
        .map(|(i, o)| {
            let (pa, pb) = pairs(best, o);
            let (margin, ci) = paired_margin(&pa, &pb, bootstrap_seed(seed, sea, i));
            let enough = pa.len() >= MIN_PAIRED_RUNS;
            let side = |x: f64| x.is_finite().then_some(x);
            Comparison {
                speed_kn: o.at.speed_kn,
                heading_deg: o.at.heading_deg,
                p95_s: stats[i].p95,
                p95_ci95: stats[i].ci,
                replications: o.times_s.len() as u32,
                incomplete_runs: o.incomplete() as u32,
                paired_runs: pa.len() as u32,
                margin_s: side(margin),
                margin_ci95: ci.map(|[lo, hi]| [side(lo), side(hi)]),
                verdict: match ci {
                    Some(ci) if enough => verdict(ci, tol),
                    _ => Verdict::NotResolved,
                },
            }
        })
        .collect();
    // The closest first; margins not reached after every number, the most runs out first.
    comparisons.sort_by(|x, y| {
        let m = |c: &Comparison| c.margin_s.unwrap_or(f64::INFINITY);
        m(x).total_cmp(&m(y))
            .then(x.incomplete_runs.cmp(&y.incomplete_runs))
    });
    let runner = comparisons.first();
    let resolved = comparisons
        .iter()
        .all(|c| c.verdict != Verdict::NotResolved);
    let significant =
        !comparisons.is_empty() && comparisons.iter().all(|c| c.verdict == Verdict::Better);
    let text = advice_text(sea, best, &stats[b], &comparisons, tol, options);
    let headline = advice_headline(best, &stats[b], &comparisons, tol);
    Some(Advice {
        sea_points: sea,
        tolerance_s: tol,
        best: best.at,
        best_p95_s: stats[b].p95,
        best_p95_ci95: stats[b].ci,
        best_replications: best.times_s.len() as u32,
        best_incomplete_runs: best.incomplete() as u32,
        margin_s: runner.and_then(|c| c.margin_s),
        margin_ci_s: runner.and_then(|c| c.margin_ci95),
        comparisons,
        significant,
        resolved,
        headline,
        text,
    })
}

/// At most 25 words, the number first (issue: the crew wants the number before the
/// detail).
fn advice_headline(
    best: &OptionRuns,
    s: &OptionP95,
    comparisons: &[Comparison],
    tol: f64,
) -> String {
    let name = short_name(best.at.speed_kn, best.at.heading_deg);
    let n = best.times_s.len();
    let each = if comparisons.is_empty() {
        format!("{n} runs")
    } else {
        format!("{n} runs each")
    };
    let Some(p95) = s.p95 else {
        return format!(
            "Everyone out in only {} of {n} runs at best, at {name}: no option reaches a p95.",
            s.all_out
        );
    };
    let lead = format!("{} p95 at {name}", secs(p95));
    let Some(runner) = comparisons.first() else {
        return format!("{lead}, the only option; {each}.");
    };
    let unresolved = comparisons
        .iter()
        .filter(|c| c.verdict == Verdict::NotResolved)
        .count();
    if comparisons
        .iter()
        .all(|c| c.verdict == Verdict::NoClearDifference)
    {
        format!("{lead}; every option within ±{tol:.0} s, no clear difference; {each}.")
    } else if unresolved > 0 {
        format!(
            "{lead} leads; {} not yet told apart, more runs needed; {each}.",
            options_word(unresolved)
        )
    } else {
        let ahead = runner
            .margin_s
            .map_or("ahead".to_string(), |m| format!("{} ahead", secs(m)));
        // The runner-up by what differs from the best.
        let other = if runner.heading_deg == best.at.heading_deg {
            format!("{} kn", runner.speed_kn)
        } else {
            short_name(runner.speed_kn, runner.heading_deg)
        };
        format!("{lead}, the fastest: {ahead} of {other}; {each}.")
    }
}

/// "7 options", "1 option".
fn options_word(n: usize) -> String {
    format!("{n} option{}", if n == 1 { "" } else { "s" })
}

/// "[12, 30] s", a side "…" when unbounded.
fn range(ci: Ci) -> String {
    let side = |x: Option<f64>| x.map_or("…".to_string(), |v| whole(v).to_string());
    format!("95 % CI {} to {} s", side(ci[0]), side(ci[1]))
}

fn advice_text(
    sea: u8,
    best: &OptionRuns,
    s: &OptionP95,
    comparisons: &[Comparison],
    tol: f64,
    options: &[OptionRuns],
) -> String {
    let name = option_name(best.at.speed_kn, best.at.heading_deg);
    let n_best = best.times_s.len();
    let p95 = match (s.p95, s.ci) {
        (None, _) => format!(
            "p95 not reached: everyone out in {} of {n_best} runs",
            s.all_out
        ),
        (Some(p), [Some(lo), Some(hi)]) => {
            format!("p95 {} (95 % CI {} to {} s)", secs(p), whole(lo), whole(hi))
        }
        (Some(p), _) => format!("p95 {} (too few runs to bound it)", secs(p)),
    };
    let mut runs: Vec<usize> = options.iter().map(|o| o.times_s.len()).collect();
    runs.sort_unstable();
    let runs = match (runs.first(), runs.last()) {
        (Some(a), Some(b)) if a == b => format!("{a} runs per option"),
        (Some(a), Some(b)) => format!("{a} to {b} runs per option"),
        _ => String::new(),
    };
    if comparisons.is_empty() {
        return format!("{sea} points: only {name} was simulated: {p95}; {runs}.");
    }
    let n_unresolved = comparisons
        .iter()
        .filter(|c| c.verdict == Verdict::NotResolved)
        .count();
    let all_same = comparisons
        .iter()
        .all(|c| c.verdict == Verdict::NoClearDifference);
    let head = if s.p95.is_none() {
        format!(
            "{sea} points: no option gets everyone out in 95 % of runs; {name} does best, {p95}"
        )
    } else if all_same {
        format!(
            "{sea} points: speed and heading make no clear difference: every option is within \
             ±{tol:.0} s of the best, {name}, {p95}"
        )
    } else if n_unresolved > 0 {
        format!(
            "{sea} points: not resolved yet: {name} leads with {p95}, but {} cannot yet be \
             told apart from it (more runs needed)",
            options_word(n_unresolved)
        )
    } else {
        format!("{sea} points: {name} is fastest, {p95}")
    };
    let clauses: Vec<String> = comparisons
        .iter()
        .map(|c| {
            let other = option_name(c.speed_kn, c.heading_deg);
            let aboard = match c.incomplete_runs {
                0 => String::new(),
                k => format!(", people left aboard in {k} of {} runs", c.replications),
            };
            match (c.verdict, c.margin_ci95, c.margin_s) {
                (_, _, None) if c.p95_s.is_none() && s.p95.is_some() => {
                    format!("{other}: p95 not reached{aboard}")
                }
                (Verdict::Better, Some(ci), Some(m)) => {
                    format!("{} faster than {other} ({}{aboard})", secs(m), range(ci))
                }
                (Verdict::NoClearDifference, Some(ci), Some(m)) => format!(
                    "no clear difference from {other} ({:+} s, {}{aboard})",
                    whole(m),
                    range(ci)
                ),
                (Verdict::NoClearDifference, _, _) => {
                    format!("no clear difference from {other}{aboard}")
                }
                _ if (c.paired_runs as usize) < MIN_PAIRED_RUNS => format!(
                    "{other}: too few paired runs to compare ({}; at least {MIN_PAIRED_RUNS})",
                    c.paired_runs
                ),
                (Verdict::Better, _, _) => format!("faster than {other}{aboard}"),
                (_, Some(ci), Some(m)) => format!(
                    "{} ahead of {other}, not resolved ({}{aboard})",
                    secs(m),
                    range(ci)
                ),
                (_, _, _) => format!("{other}: not resolved{aboard}"),
            }
        })
        .collect();
    format!("{head}; {}; {runs}.", clauses.join("; "))
}

/// Advice per sea state, in ascending sea state, over all the options given.
pub fn advise(options: &[OptionRuns], settings: &AdviceSettings, seed: u64) -> Vec<Advice> {
    let mut seas: Vec<u8> = options.iter().map(|p| p.at.sea_points).collect();
    seas.sort_unstable();
    seas.dedup();
    seas.into_iter()
        .filter_map(|sea| {
            let here: Vec<OptionRuns> = options
                .iter()
                .filter(|o| o.at.sea_points == sea)
                .cloned()
                .collect();
            advise_sea(sea, &here, settings, seed)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use rand_distr::{Distribution, Normal};

    use super::*;

    fn option(speed: f64, times: Vec<f64>) -> OptionRuns {
        OptionRuns {
            at: GridPoint {
                sea_points: 7,
                speed_kn: speed,
                heading_deg: 30.0,
                initial_heel_deg: None,
                heel_rate_deg_per_min: None,
                alarm_after_s: None,
            },
            times_s: times.into_iter().map(Some).collect(),
        }
    }

    /// Paired samples: a shared draw per replication (the people, the sea) plus a
    /// little of each option's own noise.
    fn paired(n: usize, offsets: &[f64], seed: u64) -> Vec<Vec<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let shared = Normal::new(300.0, 30.0).unwrap();
        let own = Normal::new(0.0, 3.0).unwrap();
        let common: Vec<f64> = (0..n).map(|_| shared.sample(&mut rng)).collect();
        offsets
            .iter()
            .map(|&o| {
                common
                    .iter()
                    .map(|c| c + o + own.sample(&mut rng))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn two_identical_options_make_no_clear_difference() {
        let t = paired(200, &[0.0], 1).remove(0);
        let a = advise(
            &[option(15.0, t.clone()), option(10.0, t)],
            &AdviceSettings::default(),
            1,
        );
        assert_eq!(a.len(), 1);
        let c = &a[0].comparisons[0];
        assert_eq!(c.verdict, Verdict::NoClearDifference, "{:?}", c.margin_ci95);
        assert_eq!(c.margin_s, Some(0.0));
        assert!(a[0].text.contains("no clear difference"), "{}", a[0].text);
        assert!(a[0].resolved && !a[0].significant);
    }

    #[test]
    fn a_known_large_gap_is_named_with_the_gap_inside_its_interval() {
        let v = paired(200, &[40.0, 0.0, 100.0], 2);
        let a = advise(
            &[
                option(15.0, v[0].clone()),
                option(10.0, v[1].clone()),
                option(5.0, v[2].clone()),
            ],
            &AdviceSettings::default(),
            2,
        );
        let a = &a[0];
        assert_eq!(a.best.speed_kn, 10.0);
        assert!(a.significant && a.resolved, "{}", a.text);
        let c = &a.comparisons[0];
        assert_eq!((c.speed_kn, c.verdict), (15.0, Verdict::Better));
        let [Some(lo), Some(hi)] = c.margin_ci95.unwrap() else {
            panic!("bounded: {:?}", c.margin_ci95)
        };
        assert!(lo < 40.0 && 40.0 < hi, "{lo}..{hi}");
        // Pairing: the margin's interval is far narrower than either p95 interval.
        let own = c.p95_ci95;
        assert!(hi - lo < own[1].unwrap() - own[0].unwrap());
        assert!(
            a.text
                .contains("10 kn with the waves 30° off the bow is fastest"),
            "{}",
            a.text
        );
        assert!(a.text.contains("faster than 15 kn"), "{}", a.text);
    }

    #[test]
    fn runs_that_left_people_aboard_count_as_the_slowest_not_as_missing() {
        // Two options with the same 40 paired runs; the "fast" one is 20 s quicker
        // when it finishes but leaves people aboard in 8 of its runs — exactly the
        // runs the old comparison (both finished or dropped) threw away.
        let v = paired(40, &[0.0, -20.0], 6);
        let steady = option(10.0, v[0].clone());
        let mut risky = option(15.0, v[1].clone());
        for k in (0..40).step_by(5) {
            risky.times_s[k] = None;
        }
        let a = &advise(&[risky, steady], &AdviceSettings::default(), 6)[0];
        assert_eq!(a.best.speed_kn, 10.0, "{}", a.text);
        let c = &a.comparisons[0];
        assert_eq!((c.incomplete_runs, c.paired_runs), (8, 40));
        assert_eq!((c.p95_s, c.margin_s), (None, None));
        // Its p95 is never reached in a resample either: better, beyond doubt.
        assert_eq!(c.verdict, Verdict::Better, "{:?}", c.margin_ci95);
        assert!(
            a.text
                .contains("15 kn with the waves 30° off the bow: p95 not reached"),
            "{}",
            a.text
        );
        // When every option leaves people aboard too often, the most runs out wins.
        let mut x = option(10.0, v[0].clone());
        let mut y = option(15.0, v[1].clone());
        for k in 0..40 {
            if k % 4 == 0 {
                x.times_s[k] = None;
            }
            if k % 2 == 0 {
                y.times_s[k] = None;
            }
        }
        let a = &advise(&[y, x], &AdviceSettings::default(), 6)[0];
        assert_eq!((a.best.speed_kn, a.best_p95_s), (10.0, None));
        assert!(
            a.text
                .contains("no option gets everyone out in 95 % of runs"),
            "{}",
            a.text
        );
        assert!(
            a.text.contains("everyone out in 30 of 40 runs"),
            "{}",
            a.text
        );
    }

    #[test]
    fn the_headline_puts_the_number_first_in_at_most_25_words() {
        let v = paired(200, &[40.0, 0.0, 100.0], 2);
        let opts = [
            option(15.0, v[0].clone()),
            option(10.0, v[1].clone()),
            option(5.0, v[2].clone()),
        ];
        let a = &advise(&opts, &AdviceSettings::default(), 2)[0];
        let h = &a.headline;
        assert!(h.split_whitespace().count() <= 25, "{h}");
        let p95 = a.best_p95_s.unwrap();
        assert!(
            h.starts_with(&format!("{} s p95 at 10 kn", p95.round())),
            "{h}"
        );
        assert!(
            h.contains("the fastest") && h.contains("200 runs each"),
            "{h}"
        );
        let same = paired(200, &[0.0], 1).remove(0);
        let b = &advise(
            &[option(15.0, same.clone()), option(10.0, same)],
            &AdviceSettings::default(),
            1,
        )[0];
        assert!(b.headline.contains("no clear difference"), "{}", b.headline);
        assert!(b.headline.split_whitespace().count() <= 25);
    }

    #[test]
    fn a_small_gap_in_few_runs_is_not_resolved() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let noise = Normal::new(300.0, 30.0).unwrap();
        // Unpaired (independent) noise, few runs: the interval is wide.
        let x: Vec<f64> = (0..30).map(|_| noise.sample(&mut rng)).collect();
        let y: Vec<f64> = (0..30).map(|_| noise.sample(&mut rng) + 5.0).collect();
        let a = advise(
            &[option(10.0, x), option(15.0, y)],
            &AdviceSettings::default(),
            3,
        );
        assert_eq!(a[0].comparisons[0].verdict, Verdict::NotResolved);
        assert!(!a[0].resolved);
        assert!(a[0].text.contains("not resolved yet"), "{}", a[0].text);
    }

    #[test]
    fn the_bootstrap_is_deterministic_and_the_quantile_matches_the_sorted_one() {
        let v = paired(100, &[0.0, 10.0], 9);
        assert_eq!(
            paired_margin(&v[0], &v[1], 4),
            paired_margin(&v[0], &v[1], 4)
        );
        let mut s = v[0].clone();
        s.sort_by(f64::total_cmp);
        assert_eq!(
            quantile_mut(&mut v[0].clone(), 0.95),
            percentile_sorted(&s, 0.95)
        );
        assert_eq!(verdict([-3.0, 4.0], 10.0), Verdict::NoClearDifference);
        assert_eq!(verdict([12.0, 30.0], 10.0), Verdict::Better);
        assert_eq!(verdict([-12.0, 30.0], 10.0), Verdict::NotResolved);
    }
}
