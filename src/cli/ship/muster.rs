//! `shipevac ship muster SHIP [--heel-deg H] [--trim-deg T] [--json]`: the muster list
//! and its embarkation and launching times (`analysis::abandonment`).

use std::process::ExitCode;

use shipevac::analysis::abandonment::{self, AbandonPlan};
use shipevac::files;
use shipevac::ship::validate;

use super::super::bad_input;

pub fn run(ship: &str, heel_deg: f64, trim_deg: f64, json: bool) -> ExitCode {
    for (name, v) in [("--heel-deg", heel_deg), ("--trim-deg", trim_deg)] {
        if !(v.is_finite() && v.abs() < 90.0) {
            return bad_input(format!("{name}: must be within ±90°, got {v}"));
        }
    }
    let s = match files::load_ship(ship) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    if let Err(p) = validate::validate(&s) {
        return bad_input(format!("{ship}:\n{p}"));
    }
    let Some(m) = &s.muster else {
        return bad_input(format!(
            "{ship}: no muster list (docs/ship-format.md, \"Muster list\")"
        ));
    };
    match abandonment::plan(&s, m, heel_deg.to_radians(), trim_deg.to_radians()) {
        Ok(plan) if json => {
            println!(
                "{}",
                serde_json::to_string_pretty(&plan).expect("plan serialises")
            );
            ExitCode::SUCCESS
        }
        Ok(plan) => {
            print_plan(&s.name, &plan);
            ExitCode::SUCCESS
        }
        Err(e) => bad_input(e),
    }
}

fn min_s(s: f64) -> String {
    let t = s.max(0.0).round() as u64;
    format!("{}:{:02}", t / 60, t % 60)
}

fn print_plan(name: &str, p: &AbandonPlan) {
    println!(
        "{name}: heel {:.1}° (starboard down +), trim {:.1}° (bow down +)",
        p.heel_rad.to_degrees(),
        p.trim_rad.to_degrees()
    );
    println!(
        "{:<12} {:>6} {:>5} {:>8} {:>7} {:>7} {:>9} {:>6} {:>6} {:>7}  critical craft",
        "station", "pass.", "crew", "capacity", "places", "left", "embarking", "E", "L", "E + L"
    );
    for s in &p.per_station {
        println!(
            "{:<12} {:>6} {:>5} {:>8} {:>7} {:>7} {:>9.0} {:>6} {:>6} {:>7}  {}",
            s.id,
            s.passengers,
            s.crew,
            s.capacity,
            s.places,
            s.places_left,
            s.embarking,
            min_s(s.e_s),
            min_s(s.l_s),
            min_s(s.total_s),
            s.critical_craft.as_deref().unwrap_or("-")
        );
    }
    if !p.lost_craft.is_empty() {
        println!(
            "lost (past the appliances' list or trim limit): {}",
            p.lost_craft.join(", ")
        );
    }
    println!(
        "ship: {} persons, {} places, {} left, {:.0} without a place; E {} + L {} = {} \
         (station {}) against SOLAS III/21.1.4's {}: {}",
        p.persons,
        p.places,
        p.places_left,
        p.places_short,
        min_s(p.e_s),
        min_s(p.l_s),
        min_s(p.total_s),
        p.critical_station.as_deref().unwrap_or("-"),
        min_s(p.limit_s),
        if p.within_limit {
            "within"
        } else if p.places_short > 0.0 {
            "NOT met (persons without a place)"
        } else {
            "NOT met"
        }
    );
}
