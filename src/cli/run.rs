//! `shipevac run`: a scenario file's replications and their evacuation-time summary,
//! through the same parse and run path as the API's scenarios (`scenario::run`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use shipevac::analysis::stats::EvacuationTimes;
use shipevac::analysis::summary::RunSummary;
use shipevac::analysis::trajectories::pedpy_text;
use shipevac::files;
use shipevac::scenario::budget::Budgets;
use shipevac::scenario::{
    self, Evaluation, ListInput, RecordSource, Scenario, SeaInput, TrajectoryRequest,
};

use super::bad_input;

#[derive(clap::Args)]
pub struct Args {
    scenario: PathBuf,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    #[command(flatten)]
    replications: super::ReplicationArgs,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// Write every replication's full outcome (per agent, flows) as JSON; it holds frames
    /// only for the replication whose trajectories are kept (the scenario's
    /// `trajectories`, or --trajectories).
    #[arg(long)]
    outcomes: Option<PathBuf>,
    /// Write the whole report as JSON, as the service stores it: the summary, the
    /// densities of the evacuation time and share, failures, the IMO assessment, motion,
    /// the density map of every deck with the ranked bottlenecks, and the kept
    /// replication's trajectories.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Write the first replication's trajectories (or the one the scenario's
    /// `trajectories` names) in PedPy / JuPedSim text format: `id frame x y z`, z the
    /// height of the person's deck [m].
    #[arg(long)]
    trajectories: Option<PathBuf>,
    /// Frame interval of --trajectories [s] (unless the scenario sets `trajectories.dt_s`).
    #[arg(long, default_value_t = 0.1)]
    frame_dt: f64,
    #[command(flatten)]
    overrides: Overrides,
}

// Sea and ship-handling overrides of a scenario file.
#[derive(clap::Args, Default)]
struct Overrides {
    /// Sea state in points (0–9).
    #[arg(long, conflicts_with_all = ["hs", "tp"], allow_negative_numbers = true,
          value_parser = clap::value_parser!(u8).range(0..=9))]
    sea_state: Option<u8>,
    /// Significant wave height [m] (with --tp).
    #[arg(long, requires = "tp", allow_negative_numbers = true)]
    hs: Option<f64>,
    /// Peak period [s] (with --hs).
    #[arg(long, requires = "hs", allow_negative_numbers = true)]
    tp: Option<f64>,
    /// Ship speed [kn].
    #[arg(long, allow_negative_numbers = true)]
    speed_kn: Option<f64>,
    /// Where the waves come from, off the bow [deg]: 0 head, 90 beam (starboard), 180 following.
    #[arg(long, allow_negative_numbers = true)]
    heading_deg: Option<f64>,
    /// Static heel, positive to starboard [deg].
    #[arg(long, allow_negative_numbers = true)]
    heel_deg: Option<f64>,
    /// Static trim, positive bow down [deg].
    #[arg(long, allow_negative_numbers = true)]
    trim_deg: Option<f64>,
    /// A list that changes over time: a CSV with the columns t_s, heel_deg, trim_deg
    /// (trim_deg may be left out), piecewise linear and held after the last row.
    #[arg(long, conflicts_with_all = ["heel_deg", "trim_deg"])]
    list_csv: Option<PathBuf>,
    /// The ship's measured motion instead of a sea: a CSV of t, roll, pitch, heave
    /// (docs/sea-and-motion.md, "Measured motion").
    #[arg(long, conflicts_with_all = ["sea_state", "hs", "tp"])]
    record: Option<PathBuf>,
}

/// A list CSV's rows as scenario points [[t_s, heel_deg, trim_deg], …]; errors name the
/// line.
fn read_list_csv(path: &std::path::Path) -> Result<Vec<[f64; 3]>, String> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let header = r
        .headers()
        .map_err(|e| format!("{}: {e}", path.display()))?
        .clone();
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(t), Some(h)) = (col("t_s"), col("heel_deg")) else {
        return Err(format!(
            "{}: the header must name t_s and heel_deg (and trim_deg if any), got {:?}",
            path.display(),
            header.iter().collect::<Vec<_>>()
        ));
    };
    let trim = col("trim_deg");
    r.records()
        .enumerate()
        .map(|(k, row)| {
            let line = k + 2;
            let row = row.map_err(|e| format!("{}: {e}", path.display()))?;
            let num = |c: usize| -> Result<f64, String> {
                row.get(c).unwrap_or("").parse::<f64>().map_err(|e| {
                    format!("{} line {line} column {}: {e}", path.display(), &header[c])
                })
            };
            Ok([num(t)?, num(h)?, trim.map_or(Ok(0.0), num)?])
        })
        .collect()
}

impl Overrides {
    fn apply(&self, sc: &mut Scenario) -> Result<(), String> {
        if let Some(p) = &self.list_csv {
            sc.list = Some(ListInput {
                points: Some(read_list_csv(p)?),
                ..Default::default()
            });
        }
        if let Some(points) = self.sea_state {
            sc.sea = SeaInput::Points { points };
        }
        if let (Some(hs_m), Some(tp_s)) = (self.hs, self.tp) {
            sc.sea = SeaInput::Parameters {
                hs_m,
                tp_s,
                gamma: None,
                spreading_s: None,
            };
        }
        if let Some(p) = &self.record {
            // Relative to where the command runs (a scenario's own paths are relative to it).
            let p = std::env::current_dir().map_or(p.clone(), |d| d.join(p));
            sc.sea = SeaInput::Record {
                record: RecordSource::Path(p.display().to_string()),
                extend: Default::default(),
            };
        }
        if let Some(v) = self.speed_kn {
            sc.speed_kn = v;
        }
        if let Some(v) = self.heading_deg {
            sc.heading_deg = v;
        }
        if let Some(v) = self.heel_deg {
            sc.heel_deg = v;
        }
        if let Some(v) = self.trim_deg {
            sc.trim_deg = v;
        }
        Ok(())
    }
}

pub fn run(a: &Args) -> ExitCode {
    let path = a.scenario.as_path();
    let (mut sc, ship) = match files::load_scenario(path) {
        Ok(x) => x,
        Err(e) => return bad_input(e),
    };
    if let Some(s) = a.seed {
        sc.seed = s;
    }
    sc.replications = match a.replications.apply(sc.replications) {
        Ok(r) => r,
        Err(e) => return bad_input(e),
    };
    if let Err(e) = a.overrides.apply(&mut sc) {
        return bad_input(e);
    }
    sc.name = name(&sc, path);
    let base = path.parent().unwrap_or(Path::new("."));
    sc.external = match files::load_external(&sc, base) {
        Ok(x) => x,
        Err(e) => return bad_input(e),
    };
    let frames_from_flag = a.trajectories.is_some() && sc.trajectories.is_none();
    if frames_from_flag {
        sc.trajectories = Some(TrajectoryRequest {
            replication: 0,
            dt_s: a.frame_dt,
        });
    }
    // `trajectory_bytes` bounds the frames' JSON, which the service stores in one row;
    // the CLI writes JSON only for --report. Otherwise the frames go to the user's text
    // file and only their memory bounds them (`outcome_bytes` counts it).
    let budgets = Budgets {
        trajectory_bytes: if a.report.is_some() {
            Budgets::default().trajectory_bytes
        } else {
            f64::INFINITY
        },
        ..Budgets::default()
    };
    let valid = match sc.parse_within(ship, &budgets) {
        Ok(v) => v,
        Err(mut e) => {
            if frames_from_flag && e.path == "trajectories.dt_s" {
                e.path = "--frame-dt".into();
            }
            return bad_input(e);
        }
    };
    let never = AtomicBool::new(false);
    let keep = a.outcomes.is_some();
    let Some(Evaluation { outcomes, report }) = scenario::run(&valid, keep, &|_| {}, &never) else {
        unreachable!("nothing cancels a CLI run")
    };
    if let Some(p) = &a.outcomes {
        let text = serde_json::to_string(&outcomes).expect("outcomes serialise");
        if let Err(e) = std::fs::write(p, text) {
            eprintln!("error: {}: {e}", p.display());
            return ExitCode::FAILURE;
        }
    }
    if let Some(p) = &a.report {
        let text = serde_json::to_string(&report).expect("report serialises");
        if let Err(e) = std::fs::write(p, text) {
            eprintln!("error: {}: {e}", p.display());
            return ExitCode::FAILURE;
        }
    }
    if let (Some(p), Some(t)) = (&a.trajectories, valid.scenario().trajectories) {
        let frames = report
            .trajectories
            .as_ref()
            .map_or(&[][..], |r| &r.frames[..]);
        let z: Vec<f64> = valid.world().ship.decks.iter().map(|d| d.z).collect();
        let text = pedpy_text(frames, t.dt_s, &z, &valid.scenario().name);
        if let Err(e) = std::fs::write(p, text) {
            eprintln!("error: {}: {e}", p.display());
            return ExitCode::FAILURE;
        }
    }
    let summary = &report.summary;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(summary).expect("summary serialises")
        );
    } else {
        print_summary(summary);
        if let Some(d) = &report.damage {
            print_damage(d);
        }
    }
    ExitCode::SUCCESS
}

/// The damage block: the master's line, then the decks that take water.
fn print_damage(d: &shipevac::analysis::damage_runs::DamageRuns) {
    println!("damage ({}, {}): {}", d.breach, d.outcome, d.headline);
    if d.alarm_after_s > 0.0 {
        println!(
            "  the alarm {:.0} s after the breach: times are since the alarm",
            d.alarm_after_s
        );
    }
    if let Some(gm) = d.damaged_gm_m {
        println!("  damaged GM {gm:.2} m (the roll in a sea follows it)");
    }
    for deck in &d.decks {
        let water = match (deck.wet_s, deck.closed_s) {
            (None, _) => "stays dry".to_string(),
            (Some(w), None) => format!("water from {w:.0} s, never 0.9 m deep"),
            (Some(w), Some(c)) => format!("water from {w:.0} s, closed (0.9 m) from {c:.0} s"),
        };
        println!(
            "  deck {}: {water}, deepest {:.2} m",
            deck.deck, deck.max_depth_m
        );
    }
}

/// "[104.2, 120.3]", a side "…" when the runs cannot bound it.
pub fn ci(c: shipevac::analysis::ci::Ci) -> String {
    let side = |x: Option<f64>| x.map_or("…".to_string(), |v| format!("{v:.1}"));
    format!("[{}, {}]", side(c[0]), side(c[1]))
}

/// The scenario's name, or its file's when it has none.
fn name(sc: &Scenario, path: &Path) -> String {
    if sc.name.is_empty() {
        path.display().to_string()
    } else {
        sc.name.clone()
    }
}

/// A quantile over all runs, or "not reached".
pub fn reached(v: Option<f64>) -> String {
    v.map_or("not reached".to_string(), |v| format!("{v:.1}"))
}

/// Runs with everyone out first, the quantiles over all runs, then the complete runs'.
fn print_times(t: &EvacuationTimes) {
    let [lo, hi] = t.all_out_ci95;
    println!(
        "everyone out in {} of {} runs ({:.0} %, 95 % CI {:.0}–{:.0} %)",
        t.runs - t.incomplete_runs,
        t.runs,
        100.0 * t.all_out,
        100.0 * lo,
        100.0 * hi
    );
    if t.incomplete_runs > 0 {
        println!(
            "{} run{} left people aboard{}",
            t.incomplete_runs,
            if t.incomplete_runs == 1 { "" } else { "s" },
            match t.time_limited_runs {
                0 => String::new(),
                k => format!(" ({k} cut by the time limit: > {:.0} s)", t.time_limit_s),
            }
        );
        println!(
            "evacuation time over all {} runs [s]: p50 {}  p90 {}  p95 {}",
            t.runs,
            reached(t.p50),
            reached(t.p90),
            reached(t.p95)
        );
    }
    let Some(c) = &t.complete else {
        println!("no run got everyone out");
        return;
    };
    let of = if t.incomplete_runs == 0 {
        format!("over {} runs", c.n)
    } else {
        format!("of the {} runs with everyone out", c.n)
    };
    println!(
        "evacuation time {of} [s]: min {:.1}  mean {:.1}  p50 {:.1}  p95 {:.1}  max {:.1}",
        c.min, c.mean, c.p50, c.p95, c.max
    );
    println!(
        "95 % intervals [s]: mean {}  p50 {}  p95 {}",
        ci(c.mean_ci95),
        ci(c.p50_ci95),
        ci(c.p95_ci95)
    );
}

fn print_summary(s: &RunSummary) {
    println!(
        "{}: {} people, {} replication{}",
        s.scenario,
        s.agents,
        s.replications,
        if s.replications == 1 { "" } else { "s" }
    );
    match &s.evacuation_time_s {
        Some(t) => print_times(t),
        None => println!("no runs"),
    }
    if let Some(c) = &s.convergence {
        println!(
            "auto replications: {} runs ({}); {} half-width {} s, target {} s",
            c.replications,
            if c.converged {
                "converged".to_string()
            } else {
                format!("not converged at the maximum of {}", c.max)
            },
            c.statistic.name(),
            c.half_width_s
                .map_or("unbounded".into(), |h| format!("{h:.1}")),
            c.target_half_width_s
        );
    }
    println!(
        "evacuated {:.1}, failed {:.1} per run",
        s.evacuated, s.failed
    );
    if let Some(k) = s.reassigned.filter(|&k| k > 0.0) {
        println!(
            "sent to another muster station than their own (theirs out of reach): {k:.1} per run"
        );
    }
    if s.holding.share > 0.0 {
        println!(
            "lost footing: {:.1} % of people, {:.1} s on average, {:.1} s at most",
            s.holding.share * 100.0,
            s.holding.mean_s,
            s.holding.max_s
        );
    }
    if let Some(r) = &s.motion_record {
        println!(
            "measured motion {}: {} rows at {:.1} Hz over {:.0} s ({}), list {:.1}° roll {:.1}° pitch, {} spikes replaced, {} gaps bridged",
            r.name,
            r.rows,
            r.rate_hz,
            r.duration_s,
            match r.extend {
                shipevac::sea::Extend::Mirror => "mirrored",
                shipevac::sea::Extend::Repeat => "repeated",
            },
            r.list_deg[0],
            r.list_deg[1],
            r.spikes_replaced,
            r.gaps_bridged
        );
    }
    if let Some(l) = &s.list {
        println!("list: {}", l.headline);
        for m in &l.marks {
            println!(
                "  {:>4.0}° at {:>6.0} s: aboard mean {:.1}, p95 {}, max {}; everyone out in {} of {} runs",
                m.heel_deg,
                m.t_s,
                m.aboard_mean,
                m.aboard_p95,
                m.aboard_max,
                m.runs_all_out,
                m.runs_reached
            );
        }
    }
    if let Some(m) = &s.motion {
        println!(
            "motion: roll rms {:.1}° max {:.1}°, pitch rms {:.1}° max {:.1}°, heave rms {:.2} m max {:.2} m",
            m.roll_deg.rms,
            m.roll_deg.max,
            m.pitch_deg.rms,
            m.pitch_deg.max,
            m.heave_m.rms,
            m.heave_m.max
        );
    }
}
