//! `shipevac sweep`: sea state × speed × heading around one scenario; writes runs.csv,
//! summary.json (with the advice), the two density figures and, with three headings or
//! more, a polar diagram per sea state (`polar-<points>.svg`); prints the table. With
//! `--initial-heels-deg` and `--heel-rates-deg-min` a hazard sweep: at each point the
//! list grows from the initial heel at the rate, and `hazard.svg` / `hazard.csv` map the
//! evacuated share and the people isolated (Kim, Kim & Han 2020).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use shipevac::analysis::advice::AdviceSettings;
use shipevac::analysis::figures::{Curve, density_panels};
use shipevac::analysis::kde::Kde;
use shipevac::analysis::polar::{PolarPoint, polar_svg};
use shipevac::files;
use shipevac::scenario::{PopulationSpec, Scenario, ShipRef};
use shipevac::sweep::{Grid, PointSummary, SweepResult, hazard};

use super::bad_input;

#[derive(clap::Args)]
pub struct Args {
    /// Ship file or builtin:NAME.
    #[arg(long, default_value = "builtin:costa-allegra")]
    ship: String,
    /// A base scenario file (population, settings); its ship is replaced by --ship.
    #[arg(long)]
    scenario: Option<PathBuf>,
    #[arg(long, value_delimiter = ',', default_value = "0,5,7,9", allow_negative_numbers = true,
          value_parser = clap::value_parser!(u8).range(0..=9))]
    sea_states: Vec<u8>,
    #[arg(long, value_delimiter = ',', default_value = "0,5,10,15,25")]
    speeds_kn: Vec<f64>,
    #[arg(long, value_delimiter = ',', default_value = "30")]
    headings_deg: Vec<f64>,
    /// A hazard sweep's initial heels [deg, + starboard]: the list at the alarm.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    initial_heels_deg: Vec<f64>,
    /// A hazard sweep's heel rates [deg/min]: how fast the list grows.
    #[arg(long, value_delimiter = ',')]
    heel_rates_deg_min: Vec<f64>,
    /// Where a hazard sweep's list stops growing [deg] (default 45, a capsize).
    #[arg(long)]
    final_heel_deg: Option<f64>,
    /// A damage sweep: the breach (of the ship's subdivision) whose flooding gives the
    /// list and the water on the decks (overrides the scenario's damage).
    #[arg(long)]
    breach: Option<String>,
    /// With --breach: the heel the report times [deg] (default 20).
    #[arg(long)]
    critical_heel_deg: Option<f64>,
    /// A damage sweep's alarms after the breach [s]: "muster now, or in ten minutes?"
    /// (0,600); one question each.
    #[arg(long, value_delimiter = ',')]
    alarms_after_s: Vec<f64>,
    /// Time limit of each run [s] (overrides the scenario's): people isolated by a list
    /// stay aboard to it, so a hazard sweep's runs take that long.
    #[arg(long)]
    time_limit_s: Option<f64>,
    /// Replications per option (default 100), or auto (see --ci-s).
    #[command(flatten)]
    replications: super::ReplicationArgs,
    /// Margins whose 95 % interval lies within ±this are "no clear difference" [s].
    #[arg(long, default_value_t = shipevac::analysis::advice::DEFAULT_TOLERANCE_S)]
    tolerance_s: f64,
    /// People in cabins (IMO passenger mix, all starting at once) unless --scenario.
    #[arg(long, default_value_t = 500)]
    agents: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: &Args) -> ExitCode {
    let ship = match files::load_ship(&a.ship) {
        Ok(s) => s,
        Err(e) => return bad_input(format!("ship: {e}")),
    };
    let mut base: Scenario = match &a.scenario {
        Some(p) => match files::load_scenario(p) {
            Ok((sc, _)) => sc,
            Err(e) => return bad_input(e),
        },
        None => match files::parse_json(r#"{"population": {"count": 1}}"#) {
            Ok(sc) => sc,
            Err(e) => return bad_input(e),
        },
    };
    if a.scenario.is_none() {
        base.population = PopulationSpec {
            count: Some(a.agents),
            ..Default::default()
        };
    }
    base.ship = ShipRef::Named(a.ship.clone());
    if a.scenario.is_none() {
        base.replications = 100.into();
    }
    base.replications = match a.replications.apply(base.replications) {
        Ok(r) => r,
        Err(e) => return bad_input(e),
    };
    base.seed = a.seed;
    base.name = format!("sweep on {}", ship.name);
    if a.time_limit_s.is_some() {
        base.time_limit_s = a.time_limit_s;
    }
    if let Some(breach) = &a.breach {
        base.damage = Some(shipevac::scenario::DamageInput {
            breach: breach.clone(),
            critical_heel_deg: a
                .critical_heel_deg
                .unwrap_or(shipevac::analysis::list_runs::HEADLINE_HEEL_DEG),
            alarm_after_s: 0.0,
        });
    } else if a.critical_heel_deg.is_some() {
        return bad_input("--critical-heel-deg: goes with --breach");
    }
    let grid = Grid {
        alarms_after_s: a.alarms_after_s.clone(),
        initial_heels_deg: a.initial_heels_deg.clone(),
        heel_rates_deg_per_min: a.heel_rates_deg_min.clone(),
        final_heel_deg: a.final_heel_deg,
        ..Grid::new(
            a.sea_states.clone(),
            a.speeds_kn.clone(),
            a.headings_deg.clone(),
        )
    };
    let settings = AdviceSettings {
        tolerance_s: a.tolerance_s,
    };
    let total = grid.points().len() as u64 * u64::from(base.replications.max_runs());
    let bar = ProgressBar::new(total);
    if std::io::stderr().is_terminal() {
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos} runs of at most {len}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    let start = std::time::Instant::now();
    let result = match shipevac::sweep::run(&base, &ship, &grid, &settings, &|done, _| {
        bar.set_position(done)
    }) {
        Ok(r) => r,
        Err(e) => return bad_input(e),
    };
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        eprintln!("error: {}: {e}", a.out.display());
        return ExitCode::FAILURE;
    }
    for (name, text) in files_out(&result, &a.speeds_kn, &ship.name, wall) {
        let path = a.out.join(&name);
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    print_table(&result);
    println!(
        "{} runs in {wall:.1} s ({:.3e} agent-steps/s on {} threads); files in {}",
        result.rows.len(),
        result.agent_steps as f64 / wall,
        rayon::current_num_threads(),
        a.out.display()
    );
    ExitCode::SUCCESS
}

/// The files of the output folder: name and text.
fn files_out(
    result: &SweepResult,
    speeds_kn: &[f64],
    ship: &str,
    wall_s: f64,
) -> Vec<(String, String)> {
    let summary = serde_json::json!({
        "sweep": result,
        "timing": {
            "wall_s": wall_s,
            "agent_steps": result.agent_steps,
            "agent_steps_per_s": result.agent_steps as f64 / wall_s,
            "threads": rayon::current_num_threads(),
        }
    });
    let mut panels_time = Vec::new();
    let mut panels_share = Vec::new();
    for &speed in speeds_kn {
        let title = format!("{speed} kn");
        let curves = |pick: fn(&PointSummary) -> Option<&Kde>| {
            result
                .grid
                .iter()
                .filter(|p| p.at.speed_kn == speed)
                .filter_map(|p| {
                    pick(p).map(|k| Curve {
                        label: label(p),
                        kde: k,
                    })
                })
                .collect::<Vec<_>>()
        };
        panels_time.push((title.clone(), curves(|p| p.evacuation_time_kde.as_ref())));
        panels_share.push((title, curves(|p| p.evacuated_share_kde.as_ref())));
    }
    let mut files = vec![
        ("runs.csv".to_string(), runs_csv(result)),
        (
            "summary.json".to_string(),
            serde_json::to_string_pretty(&summary).expect("summary serialises"),
        ),
        (
            "fig3-evacuation-time.svg".to_string(),
            density_panels(
                "Kernel density of the evacuation time",
                "evacuation time [s]",
                &panels_time,
            ),
        ),
        (
            "fig4-evacuated-share.svg".to_string(),
            density_panels(
                "Kernel density of the share evacuated",
                "evacuated [%]",
                &panels_share,
            ),
        ),
    ];
    match hazard::map_svg(&result.grid, ship) {
        Some(svg) => {
            files.push(("hazard.svg".to_string(), svg));
            files.push(("hazard.csv".to_string(), hazard::table_csv(&result.grid)));
        }
        None => files.extend(polars(result)),
    }
    files
}

/// A point's name in a figure's legend.
fn label(p: &PointSummary) -> String {
    match (p.at.initial_heel_deg, p.at.heel_rate_deg_per_min) {
        (Some(h), Some(r)) => format!(
            "{} pts, {}°, list {h}° + {r}°/min",
            p.at.sea_points, p.at.heading_deg
        ),
        _ => format!("{} pts, {}°", p.at.sea_points, p.at.heading_deg),
    }
}

/// A polar diagram per sea state (and alarm, on a damage sweep) with at least three
/// headings.
fn polars(result: &SweepResult) -> Vec<(String, String)> {
    let mut seas: Vec<(u8, Option<f64>)> = result
        .grid
        .iter()
        .map(|p| (p.at.sea_points, p.at.alarm_after_s))
        .collect();
    seas.dedup();
    seas.into_iter()
        .filter_map(|(sea, alarm)| {
            let here: Vec<&PointSummary> = result
                .grid
                .iter()
                .filter(|p| p.at.sea_points == sea && p.at.alarm_after_s == alarm)
                .collect();
            let mut heads: Vec<f64> = here.iter().map(|p| p.at.heading_deg).collect();
            heads.sort_by(f64::total_cmp);
            heads.dedup();
            if heads.len() < 3 {
                return None;
            }
            let pts: Vec<PolarPoint> = here
                .iter()
                .filter_map(|p| {
                    let t = p.evacuation_time_s?;
                    // An option whose p95 is not reached has no point on the polar.
                    Some(PolarPoint {
                        speed_kn: p.at.speed_kn,
                        heading_deg: p.at.heading_deg,
                        p95_s: t.p95?,
                        p95_ci95: t.p95_ci95,
                    })
                })
                .collect();
            let (title, file) = match alarm {
                None => (
                    format!("p95 evacuation time by heading and speed, sea state {sea} points"),
                    format!("polar-{sea}.svg"),
                ),
                Some(a) => (
                    format!(
                        "p95 evacuation time by heading and speed, sea state {sea} points, \
                         alarm {a} s after the breach"
                    ),
                    format!("polar-{sea}-alarm-{a}s.svg"),
                ),
            };
            Some((file, polar_svg(&title, &pts)))
        })
        .collect()
}

fn runs_csv(result: &SweepResult) -> String {
    let mut csv = String::from(
        "sea_points,speed_kn,heading_deg,initial_heel_deg,heel_rate_deg_per_min,replication,seed,evacuation_time_s,evacuated,failed,isolated,evacuated_share,lost_footing_share,alarm_after_s\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for r in &result.rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{:.4},{:.4},{}\n",
            r.at.sea_points,
            r.at.speed_kn,
            r.at.heading_deg,
            opt(r.at.initial_heel_deg),
            opt(r.at.heel_rate_deg_per_min),
            r.replication,
            r.seed,
            r.evacuation_time_s
                .map_or(String::new(), |t| format!("{t:.2}")),
            r.evacuated,
            r.failed,
            r.isolated,
            r.evacuated_share,
            r.lost_footing_share,
            opt(r.at.alarm_after_s)
        ));
    }
    csv
}

fn print_table(result: &SweepResult) {
    let hazard = result.grid.iter().any(|p| p.at.initial_heel_deg.is_some());
    print!("{:<6} {:>6} {:>8} ", "points", "kn", "heading");
    if hazard {
        print!("{:>7} {:>7} ", "heel0", "°/min");
    }
    let damage = result.grid.iter().any(|p| p.at.alarm_after_s.is_some());
    if damage {
        print!("{:>7} ", "alarm s");
    }
    println!(
        "{:>6} {:>8} {:>11} {:>11} {:>18} {:>9} {:>8}",
        "runs", "all out", "p50 [s]", "p95 [s]", "p95 95 % CI [s]", "evacuated", "isolated"
    );
    let reached = super::run::reached;
    for p in &result.grid {
        let (all_out, p50, p95, ci) =
            p.evacuation_time_s
                .map_or(("-".into(), "-".into(), "-".into(), "-".into()), |t| {
                    (
                        format!("{}", t.runs - t.incomplete_runs),
                        reached(t.p50),
                        reached(t.p95),
                        super::run::ci(t.p95_ci95),
                    )
                });
        print!(
            "{:<6} {:>6} {:>8} ",
            p.at.sea_points, p.at.speed_kn, p.at.heading_deg
        );
        if let (Some(h), Some(r)) = (p.at.initial_heel_deg, p.at.heel_rate_deg_per_min) {
            print!("{h:>7} {r:>7} ");
        }
        if let Some(a) = p.at.alarm_after_s {
            print!("{a:>7} ");
        }
        println!(
            "{:>6} {:>8} {:>11} {:>11} {:>18} {:>8.1}% {:>8.1}",
            p.replications,
            all_out,
            p50,
            p95,
            ci,
            p.evacuated_share.mean * 100.0,
            p.isolated_mean
        );
    }
    // A hazard sweep's cells with one speed and heading have nothing to compare.
    for adv in result
        .advice
        .iter()
        .filter(|a| !(hazard && a.comparisons.is_empty()))
    {
        // The number first, the detail below it.
        if damage {
            println!("{}: {}", adv.best.condition(), adv.headline);
        } else {
            println!("{} points: {}", adv.sea_points, adv.headline);
        }
        println!("  {}", adv.text);
    }
}
