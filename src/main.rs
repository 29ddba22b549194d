//! The `shipevac` command line: run scenarios, verify against IMO, benchmark.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use shipevac::files;
use shipevac::scenario::{RunSummary, run_replications};

#[derive(Parser)]
#[command(name = "shipevac", version, about = "Evacuation of a passenger ship moving in a storm")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file and print the evacuation-time summary.
    Run {
        scenario: PathBuf,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Override the number of replications.
        #[arg(long)]
        replications: Option<u32>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Write every replication's full outcome (per agent, flows, frames) as JSON.
        #[arg(long)]
        outcomes: Option<PathBuf>,
    },
}

/// Exit status for bad input (a usage or data error), as clap uses.
const BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            seed,
            replications,
            json,
            outcomes,
        } => run(&scenario, seed, replications, json, outcomes.as_deref()),
    }
}

fn run(path: &Path, seed: Option<u64>, replications: Option<u32>, json: bool, dump: Option<&Path>) -> ExitCode {
    let (mut sc, ship) = match files::load_scenario(path) {
        Ok(x) => x,
        Err(e) => return bad_input(&e),
    };
    if let Some(s) = seed {
        sc.seed = s;
    }
    if let Some(r) = replications {
        sc.replications = r;
    }
    let world = match sc.world(ship) {
        Ok(w) => w,
        Err(e) => return bad_input(&e),
    };
    let outcomes = run_replications(&world, sc.seed, sc.replications);
    if let Some(p) = dump {
        let text = serde_json::to_string(&outcomes).expect("outcomes serialise");
        if let Err(e) = std::fs::write(p, text) {
            eprintln!("error: {}: {e}", p.display());
            return ExitCode::FAILURE;
        }
    }
    let name = if sc.name.is_empty() { path.display().to_string() } else { sc.name.clone() };
    let summary = RunSummary::new(&name, &outcomes);
    if json {
        println!("{}", serde_json::to_string_pretty(&summary).expect("summary serialises"));
    } else {
        print_summary(&summary);
    }
    ExitCode::SUCCESS
}

fn print_summary(s: &RunSummary) {
    println!("{}: {} people, {} replications", s.scenario, s.agents, s.replications);
    match &s.evacuation_time_s {
        Some(t) => println!(
            "evacuation time [s]: min {:.1}  mean {:.1}  p50 {:.1}  p95 {:.1}  max {:.1}",
            t.min, t.mean, t.p50, t.p95, t.max
        ),
        None => println!("nobody reached safety"),
    }
    println!("evacuated {:.1}, failed {:.1} per run", s.evacuated, s.failed);
}

fn bad_input(msg: &str) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(BAD_INPUT)
}
