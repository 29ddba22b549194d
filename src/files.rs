//! Files at the edge: reading scenario and ship files, resolving ship references. The
//! pure core never touches the file system; the CLI and the service call this.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use crate::scenario::{Scenario, ShipRef};
use crate::ship::{Ship, builtin};

/// Most bytes a scenario or ship file may have.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Parse JSON, naming the path of the offending field in the error
/// (`population.groups[0].count: invalid type: string "x", expected usize at line 3 column 20`).
pub fn parse_json<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path == "." {
            inner.to_string()
        } else {
            format!("{path}: {inner}")
        }
    })
}

fn read(path: &Path) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(format!(
            "{}: larger than {MAX_FILE_BYTES} bytes",
            path.display()
        ));
    }
    std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Read a ship file or a built-in ship (`builtin:NAME`).
pub fn load_ship(reference: &str) -> Result<Ship, String> {
    match reference.strip_prefix("builtin:") {
        Some(name) => builtin::get(name),
        None => {
            let text = read(Path::new(reference))?;
            parse_json(&text).map_err(|e| format!("{reference}: {e}"))
        }
    }
}

/// Resolve a scenario's ship; relative paths are relative to `base` (the scenario's folder).
pub fn resolve_ship(r: &ShipRef, base: &Path) -> Result<Ship, String> {
    match r {
        ShipRef::Inline(s) => Ok((**s).clone()),
        ShipRef::Named(n) if n.starts_with("builtin:") => load_ship(n),
        ShipRef::Named(n) => {
            let p: PathBuf = if Path::new(n).is_absolute() {
                n.into()
            } else {
                base.join(n)
            };
            load_ship(&p.to_string_lossy()).map_err(|e| format!("ship: {e}"))
        }
    }
}

/// Read a scenario file and its ship.
pub fn load_scenario(path: &Path) -> Result<(Scenario, Ship), String> {
    let text = read(path)?;
    let scenario: Scenario = parse_json(&text)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let ship = resolve_ship(&scenario.ship, base)?;
    Ok((scenario, ship))
}
