//! `shipevac verify`: the IMO MSC.1/Circ.1533 verification tests and their table.

use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Print the table as JSON.
    #[arg(long)]
    json: bool,
    /// Run only these tests, 1–11 (e.g. `--test 1 --test 9`).
    #[arg(long = "test", value_parser = clap::value_parser!(u32).range(1..=11))]
    tests: Vec<u32>,
}

pub fn run(a: &Args) -> ExitCode {
    let ids: Vec<u32> = if a.tests.is_empty() {
        (1..=11).collect()
    } else {
        a.tests.clone()
    };
    let checks: Vec<_> = ids
        .iter()
        .map(|&n| shipevac::verification::run_test(n))
        .collect();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&checks).expect("checks serialise")
        );
    } else {
        println!(
            "{:<5} {:<40} {:<48} {:<52} result",
            "test", "set-up", "expected", "measured"
        );
        for c in &checks {
            println!(
                "{:<5} {:<40} {:<48} {:<52} {}",
                c.test,
                c.name.split(": ").nth(1).unwrap_or(&c.name),
                c.expectation,
                c.result,
                if c.pass { "pass" } else { "FAIL" }
            );
        }
        let passed = checks.iter().filter(|c| c.pass).count();
        println!("{passed} passed, {} failed", checks.len() - passed);
    }
    if checks.iter().all(|c| c.pass) {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
