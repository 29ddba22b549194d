//! The `shipevac` command line: parse it and hand each command to its module in `cli/`.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "shipevac",
    version,
    about = "Evacuation of a passenger ship moving in a storm"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file and print the evacuation-time summary.
    Run(cli::run::Args),
    /// Run the IMO MSC.1/Circ.1533 verification tests 1–11 and print the table.
    Verify(cli::verify::Args),
    /// Measure the speed of the crowd step and of the ship motion.
    Bench(cli::bench::Args),
    /// Simulate the ship's roll, pitch and heave in an irregular sea.
    Motion(cli::motion::Args),
    /// Run the decision-support HTTP service (API v1, job queue, dashboard).
    Serve(cli::serve::Args),
    /// Run queued jobs from a shared database without serving HTTP.
    Worker(cli::worker::Args),
    /// Sweep sea state × speed × heading: runs.csv, summary.json (with advice), figures.
    Sweep(cli::sweep::Args),
    /// The IMO assessment of a ship on its muster list: the four cases, R, T, E, L, the
    /// total, n and the verdict.
    Assess(cli::assess::Args),
    /// Flood a ship through a named breach: list, trim, sinkage over time, stability left.
    Flood(cli::flood::Args),
    /// Ship files: validate, draw deck plans, generate a parametric cruise ship.
    #[command(subcommand)]
    Ship(cli::ship::Command),
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Run(a) => cli::run::run(&a),
        Command::Verify(a) => cli::verify::run(&a),
        Command::Bench(a) => cli::bench::run(&a),
        Command::Motion(a) => cli::motion::run(&a),
        Command::Serve(a) => cli::serve::run(a),
        Command::Worker(a) => cli::worker::run(a),
        Command::Sweep(a) => cli::sweep::run(&a),
        Command::Flood(a) => cli::flood::run(&a),
        Command::Assess(a) => cli::assess::run(&a),
        Command::Ship(c) => cli::ship::run(c),
    }
}
