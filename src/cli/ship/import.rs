//! `shipevac ship import PLAN.dxf … --out SHIP.json`: the ship from its DXF drawings
//! (`shipevac::ship::dxf`). Reads the files here; the import itself is pure.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use shipevac::files;
use shipevac::ship::dxf::{self, Drawing, LayerMap, Options, Unit};

use crate::cli::{BAD_INPUT, bad_input, write_out};

// The drawings, the map and the flags as `ship import` takes them.
#[derive(clap::Args)]
pub struct Args {
    /// DXF drawings: one deck each, or several decks side by side given regions in the map.
    #[arg(required = true)]
    plans: Vec<PathBuf>,
    /// Layer map (JSON): layer names per role, decks (id, z, file, region, origin), bow
    /// and port directions, the ship frame's origin (docs/ship-format.md).
    #[arg(long)]
    layers: Option<PathBuf>,
    /// Unit of drawings whose $INSUNITS is 0 (unitless): mm, cm or m.
    #[arg(long)]
    units: Option<String>,
    /// Height of each deck [m], in order (repeat); overrides the map's.
    #[arg(long = "deck-z", allow_negative_numbers = true)]
    deck_z: Vec<f64>,
    /// Print the problems and notes as JSON.
    #[arg(long)]
    json: bool,
    /// The ship file to write (nothing is written when there are problems).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> ExitCode {
    let map: LayerMap = match &a.layers {
        None => LayerMap::default(),
        Some(p) => match read_map(p) {
            Ok(m) => m,
            Err(e) => return bad_input(e),
        },
    };
    let units = match a.units.as_deref().map(Unit::parse).transpose() {
        Ok(u) => u,
        Err(e) => return bad_input(format!("--{e}")),
    };
    let mut bytes = Vec::new();
    for p in &a.plans {
        match files::load_bytes(p) {
            Ok(b) => bytes.push((p.display().to_string(), b)),
            Err(e) => return bad_input(e),
        }
    }
    let drawings: Vec<Drawing> = bytes
        .iter()
        .map(|(name, b)| Drawing { name, bytes: b })
        .collect();
    let opts = Options {
        map,
        units,
        deck_z: a.deck_z,
    };
    match dxf::import(&drawings, &opts) {
        Ok(done) => {
            report(&[], &done.notes, a.json);
            let s = &done.summary;
            eprintln!(
                "{}: {} decks, {:.1} m² walkable, {} exits, {} stairs",
                a.out.display(),
                s.decks.len(),
                s.walkable_m2,
                s.exits,
                s.stairs
            );
            write_out(
                &a.out,
                &serde_json::to_string_pretty(&done.ship).expect("ship serialises"),
            )
        }
        Err(f) => {
            report(&f.problems, &f.notes, a.json);
            ExitCode::from(BAD_INPUT)
        }
    }
}

fn read_map(p: &Path) -> Result<LayerMap, String> {
    let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
    files::parse_json(&text).map_err(|e| format!("{}: {e}", p.display()))
}

fn report(problems: &[dxf::Finding], notes: &[dxf::Finding], json: bool) {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(
                &serde_json::json!({ "problems": problems, "notes": notes })
            )
            .expect("findings serialise")
        );
        return;
    }
    if !problems.is_empty() {
        eprintln!("{} problem(s)", problems.len());
    }
    for p in problems {
        eprintln!("{p}");
    }
    for n in notes {
        eprintln!("note: {n}");
    }
}
