//! `shipevac flood`: flood a ship through a named breach and report how she lists, trims
//! and sinks, when she reaches the critical heel and what stability she has left.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use shipevac::analysis::damage::{self, DamageReport};
use shipevac::flood::FloodSettings;

use super::bad_input;

#[derive(clap::Args)]
pub struct Args {
    /// Ship file with a subdivision (or builtin:NAME).
    ship: String,
    /// The breach to open (an id from the subdivision's `breaches`).
    #[arg(long)]
    breach: String,
    /// Simulated time [s].
    #[arg(long, default_value_t = 3600.0)]
    duration_s: f64,
    /// The heel whose first time is reported [deg].
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    critical_heel_deg: f64,
    /// Print the report, with the time history, as JSON.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// Write the time history (t_s, heel_deg, trim_deg, sinkage_m, water per compartment
    /// in m³) as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
}

/// The longest flooding history one command may ask for [s] (a day).
const MAX_DURATION_S: f64 = 86_400.0;

pub fn run(a: &Args) -> ExitCode {
    if !(a.duration_s.is_finite() && a.duration_s > 0.0 && a.duration_s <= MAX_DURATION_S) {
        return bad_input(format!(
            "--duration-s: must be > 0 and <= {MAX_DURATION_S}, got {}",
            a.duration_s
        ));
    }
    if !(a.critical_heel_deg.is_finite() && a.critical_heel_deg > 0.0 && a.critical_heel_deg < 90.0)
    {
        return bad_input(format!(
            "--critical-heel-deg: must be > 0 and < 90, got {}",
            a.critical_heel_deg
        ));
    }
    let ship = match shipevac::files::load_ship(&a.ship) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    if let Err(p) = shipevac::ship::validate::validate(&ship) {
        return bad_input(format!("{}: invalid ship file\n{p}", a.ship));
    }
    let settings = FloodSettings {
        t_end_s: a.duration_s,
        ..FloodSettings::default()
    };
    let report = match damage::assess(&ship, &a.breach, &settings, a.critical_heel_deg) {
        Ok(r) => r,
        Err(e) => return bad_input(format!("--breach: {e}")),
    };
    if let Some(path) = &a.csv {
        let written = std::fs::File::create(path)
            .and_then(|f| write_csv(&report, std::io::BufWriter::new(f)));
        if let Err(e) = written {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("report serialises")
        );
    } else {
        print_summary(&report);
    }
    ExitCode::SUCCESS
}

fn write_csv(r: &DamageReport, out: impl Write) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    let mut header = vec!["t_s", "heel_deg", "trim_deg", "sinkage_m"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    header.extend(r.compartments.iter().map(|c| format!("{c}_m3")));
    w.write_record(&header)?;
    for s in &r.history {
        let mut row = vec![s.t_s, s.heel_deg, s.trim_deg, s.sinkage_m];
        row.extend(&s.water_m3);
        w.write_record(row.iter().map(|v| v.to_string()))?;
    }
    w.flush()
}

fn minutes(t: Option<f64>) -> String {
    t.map_or("never".into(), |t| {
        format!("{:.1} min ({t:.0} s)", t / 60.0)
    })
}

fn print_summary(r: &DamageReport) {
    let f = &r.final_;
    let how = match r.outcome {
        "equilibrium" => format!(
            "settles in equilibrium (99 % of the water in at {})",
            minutes(r.t_equilibrium_s)
        ),
        "still_flooding" => "is still flooding at the end of the run".into(),
        other => format!("{other} at {}", minutes(r.outcome_t_s)),
    };
    println!("breach {}: she {how}", r.breach);
    println!(
        "final heel {:.2}° ({}), trim {:.2}° ({}), sinkage {:.3} m",
        f.heel_deg.abs(),
        if f.heel_deg >= 0.0 {
            "starboard"
        } else {
            "port"
        },
        f.trim_deg.abs(),
        if f.trim_deg >= 0.0 {
            "by the bow"
        } else {
            "by the stern"
        },
        f.sinkage_m
    );
    match &r.critical {
        Some(c) => println!("heel reaches {}° at {}", c.heel_deg, minutes(Some(c.t_s))),
        None => println!("heel never reaches the critical heel"),
    }
    if let Some(s) = &r.stability {
        println!(
            "damaged GM {:.3} m; GZ max {:.3} m at {:.0}°, range {:.1}° beyond the equilibrium",
            s.gm_m,
            s.gz_max_m,
            s.gz_max_heel_deg.abs(),
            s.range_deg
        );
    }
    for (what, i) in [
        ("bulkhead deck", &r.bulkhead_deck),
        ("embarkation deck", &r.embarkation_deck),
    ] {
        if let Some(i) = i {
            println!("{what} ({}) edge under: {}", i.id, minutes(i.t_s));
        }
    }
    for p in &r.downflooding {
        println!("downflooding point {} under: {}", p.id, minutes(p.t_s));
    }
    for d in &r.doors_gave_way {
        println!("door {} gave way at {}", d.id, minutes(d.t_s));
    }
}
