//! `shipevac assess SHIP [--runs 50] [--json]`: the IMO assessment of a ship on its
//! muster list, the circular's four cases (`shipevac::assessment`).

use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use shipevac::assessment::{self, AssessmentReport, AssessmentRequest};
use shipevac::files;
use shipevac::ship::validate;

use super::bad_input;

#[derive(clap::Args)]
pub struct Args {
    /// A ship file or builtin:NAME.
    ship: String,
    /// Runs of each case (a verdict needs at least 50).
    #[arg(long, default_value_t = 50)]
    runs: u32,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The list E + L is planned at [deg], starboard down positive.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    heel_deg: f64,
    /// The trim E + L is planned at [deg], bow down positive.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    trim_deg: f64,
    /// E + L measured in trials [min], instead of the muster list's model.
    #[arg(long, allow_hyphen_values = true)]
    embarkation_launching_min: Option<f64>,
    /// Print the whole assessment as JSON.
    #[arg(long)]
    json: bool,
    /// Write each primary case's scenario file (night.json, day.json) to this directory
    /// and stop: to run one with `shipevac run` and look at it closely.
    #[arg(long)]
    scenarios: Option<std::path::PathBuf>,
}

pub fn run(a: &Args) -> ExitCode {
    let ship = match files::load_ship(&a.ship) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    if let Err(p) = validate::validate(&ship) {
        return bad_input(format!("{}:\n{p}", a.ship));
    }
    let req = AssessmentRequest {
        runs: a.runs,
        seed: a.seed,
        heel_deg: a.heel_deg,
        trim_deg: a.trim_deg,
        embarkation_launching_s: a.embarkation_launching_min.map(|m| m * 60.0),
        ..Default::default()
    };
    if let Some(dir) = &a.scenarios {
        for case in [assessment::Case::Night, assessment::Case::Day] {
            let sc = assessment::case_scenario(&ship, case, &req);
            let path = dir.join(format!("{}.json", case.name()));
            let text = serde_json::to_string_pretty(&sc).expect("scenario serialises");
            if super::write_out(&path, &text) != ExitCode::SUCCESS {
                return ExitCode::FAILURE;
            }
        }
        return ExitCode::SUCCESS;
    }
    let never = AtomicBool::new(false);
    let report = match assessment::assess(&ship, &a.ship, &req, &|_| {}, &never) {
        Ok(r) => r.expect("nothing cancels a CLI run"),
        Err(mut e) => {
            // The request's fields are the flags' (E + L is given in minutes there).
            e.path = match e.path.as_str() {
                "embarkation_launching_s" => "--embarkation-launching-min".into(),
                "" | "ship" => a.ship.clone(),
                p => format!("--{}", p.replace('_', "-")),
            };
            return bad_input(e);
        }
    };
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("report serialises")
        );
    } else {
        print(&report);
    }
    ExitCode::SUCCESS
}

/// "12:34" from seconds, "—" for none.
fn mmss(s: Option<f64>) -> String {
    s.map_or("—".into(), |s| {
        let s = s.round() as i64;
        format!("{}:{:02}", s / 60, s % 60)
    })
}

fn print(r: &AssessmentReport) {
    println!(
        "IMO assessment of {} ({} runs a case, seed {}; E + L from the {}):",
        r.ship, r.request.runs, r.request.seed, r.embarkation_launching_from
    );
    println!(
        "{:<18} {:>5} {:>7} {:>7} {:>7} {:>7} {:>8} {:>6}  verdict",
        "case", "runs", "R", "T", "E", "L", "total", "n"
    );
    for c in &r.cases {
        println!(
            "{:<18} {:>5} {:>7} {:>7} {:>7} {:>7} {:>8} {:>6}  {}",
            c.name,
            c.runs,
            mmss(c.r_s),
            mmss(c.t_s),
            mmss(c.e_s),
            mmss(c.l_s),
            mmss(c.total_s),
            mmss(Some(c.limit_s)),
            c.text
        );
    }
    if let (None, Some(c)) = (&r.abandonment, r.cases.first()) {
        println!(
            "E + L from trials: {}",
            mmss(Some(c.embarkation_launching_s))
        );
    }
    for c in r.cases.iter().filter(|c| !c.unavailable.is_empty()) {
        println!("{}: without {}", c.name, c.unavailable.join(", "));
    }
    println!("verdict: {}", r.text);
}
