//! `shipevac ship …`: validate a ship file, draw its deck plans, generate a cruise ship.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Subcommand;

use shipevac::files;
use shipevac::ship::check::{self, ShipSummary};
use shipevac::ship::{generator, render, validate};

use super::{BAD_INPUT, bad_input, write_out};

mod import;
mod muster;

#[derive(Subcommand)]
pub enum Command {
    /// Check a ship file (or builtin:NAME) and print its summary; exit 2 with every
    /// problem and its path.
    Validate {
        ship: String,
        /// Print the summary (or the problems) as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Draw deck plans as SVG (all decks stacked, the highest on top, unless --deck).
    Render {
        ship: String,
        /// Deck id, or 0-based index in the file; repeat for several.
        #[arg(long = "deck")]
        decks: Vec<String>,
        /// Draw the quadtree cells coloured by distance to safety and the route graph.
        #[arg(long)]
        routes: bool,
        /// Scale [px per m].
        #[arg(long, default_value_t = 7.0)]
        scale: f64,
        #[arg(long)]
        out: PathBuf,
    },
    /// Write the ship file of the parametric cruise ship (defaults: the Costa Allegra),
    /// with parameters from a JSON file of `ShipParams` fields.
    Generate {
        /// JSON file with the parameters to change (see docs/ship-format.md).
        #[arg(long)]
        params: Option<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Print the muster list (stations, people assigned, capacity, craft) and E + L per
    /// station and for the ship at a list and trim (docs/abandonment.md); exit 2 if the
    /// ship is invalid or has no muster list.
    Muster {
        ship: String,
        /// List [deg], starboard down positive (to port negative).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        heel_deg: f64,
        /// Trim [deg], bow down positive.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        trim_deg: f64,
        /// Print the plan as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Make a ship file from general-arrangement drawings (DXF), one deck per drawing
    /// or per region; exit 2 with every problem, its layer, handle and coordinates.
    Import(import::Args),
}

pub fn run(c: Command) -> ExitCode {
    match c {
        Command::Validate { ship, json } => validate_ship(&ship, json),
        Command::Render {
            ship,
            decks,
            routes,
            scale,
            out,
        } => render_ship(&ship, &decks, routes, scale, &out),
        Command::Generate { params, out } => generate(params.as_deref(), &out),
        Command::Muster {
            ship,
            heel_deg,
            trim_deg,
            json,
        } => muster::run(&ship, heel_deg, trim_deg, json),
        Command::Import(a) => import::run(a),
    }
}

fn validate_ship(ship: &str, json: bool) -> ExitCode {
    let s = match files::load_ship(ship) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    match check::check(&s) {
        Ok(sum) if json => {
            println!(
                "{}",
                serde_json::to_string_pretty(&sum).expect("summary serialises")
            );
            ExitCode::SUCCESS
        }
        Ok(sum) => {
            print_summary(&sum);
            ExitCode::SUCCESS
        }
        Err(problems) => {
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&serde_json::json!({ "problems": problems.0 }))
                        .expect("problems serialise")
                );
            } else {
                eprintln!("{}: {} problem(s)", ship, problems.0.len());
                eprintln!("{problems}");
            }
            ExitCode::from(BAD_INPUT)
        }
    }
}

fn render_ship(
    ship: &str,
    decks: &[String],
    routes: bool,
    scale: f64,
    out: &std::path::Path,
) -> ExitCode {
    let s = match files::load_ship(ship) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    if let Err(p) = validate::validate(&s) {
        return bad_input(format!("{ship}:\n{p}"));
    }
    if !(scale.is_finite() && (0.5..=100.0).contains(&scale)) {
        return bad_input(format!("--scale: must be between 0.5 and 100, got {scale}"));
    }
    let mut which = Vec::new();
    for d in decks {
        match s
            .deck_index(d)
            .or_else(|| d.parse::<usize>().ok().filter(|&i| i < s.decks.len()))
        {
            Some(i) => which.push(i),
            None => return bad_input(format!("--deck: no deck {d:?} in {ship}")),
        }
    }
    let opts = render::RenderOptions {
        decks: (!which.is_empty()).then_some(which),
        routes,
        px_per_m: scale,
    };
    write_out(out, &render::render(&s, &opts))
}

fn generate(params: Option<&std::path::Path>, out: &std::path::Path) -> ExitCode {
    let p: generator::ShipParams = match params {
        None => generator::ShipParams::default(),
        Some(path) => match std::fs::read_to_string(path)
            .map_err(|e| format!("{}: {e}", path.display()))
            .and_then(|t| files::parse_json(&t).map_err(|e| format!("{}: {e}", path.display())))
        {
            Ok(p) => p,
            Err(e) => return bad_input(e),
        },
    };
    match generator::generate(&p) {
        Ok(ship) => write_out(
            out,
            &serde_json::to_string_pretty(&ship).expect("ship serialises"),
        ),
        Err(e) => bad_input(e),
    }
}

fn print_summary(s: &ShipSummary) {
    println!("{}: valid", s.name);
    println!(
        "{} decks, {:.0} m² walkable, {} cabins, {} berths, {} public spaces (capacity {}), \
         {} muster stations (capacity {}), {} lifts, {} stairs, {} exits, {} main vertical zones",
        s.decks.len(),
        s.walkable_m2,
        s.cabins,
        s.berths,
        s.public_spaces,
        s.public_capacity,
        s.muster_stations,
        s.muster_capacity,
        s.lifts,
        s.stairs,
        s.exits,
        s.vertical_zones
    );
    println!(
        "{:<6} {:>7} {:>9} {:>9} {:>6} {:>6} {:>6} {:>5} {:>5} {:>6} {:>9}  name",
        "deck",
        "z [m]",
        "walk m²",
        "free m²",
        "cabins",
        "berths",
        "public",
        "exits",
        "up",
        "down",
        "route m"
    );
    for d in &s.decks {
        println!(
            "{:<6} {:>7.2} {:>9.1} {:>9.1} {:>6} {:>6} {:>6} {:>5} {:>5} {:>6} {:>9}  {}",
            d.id,
            d.z_m,
            d.walkable_m2,
            d.free_m2,
            d.cabins,
            d.berths,
            d.public_spaces,
            d.exits,
            d.stairs_up,
            d.stairs_down,
            d.longest_route_m.map_or("-".into(), |l| format!("{l:.1}")),
            d.name
        );
    }
    match &s.longest_route {
        Some(l) => println!(
            "longest route to safety: {:.1} m walked ({} stair flights, cost {:.1} m) from {} ({}, deck {})",
            l.length_m, l.stairs, l.cost_m, l.poi, l.path, l.deck
        ),
        None => println!("longest route to safety: no cabins or public spaces"),
    }
    if let Some(d) = &s.subdivision {
        println!(
            "subdivision: {} compartments ({:.0} m³ of floodable space), {} openings, breaches: {}",
            d.compartments,
            d.capacity_m3,
            d.openings,
            if d.breaches.is_empty() {
                "none".to_string()
            } else {
                d.breaches.join(", ")
            }
        );
    }
}
