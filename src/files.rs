//! Files at the edge: reading scenario and ship files, resolving ship references. The
//! pure core never touches the file system; the CLI and the service call this.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use crate::scenario::{External, RecordSource, Scenario, SeaInput, ShipRef};
use crate::ship::{Ship, builtin};

/// Most bytes a scenario or ship file may have.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Parse JSON, naming the path of the offending field in the error (`error::parse_json`).
pub fn parse_json<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    crate::error::parse_json(text).map_err(|e| e.to_string())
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
        // The caller names the field (`ship: …`), as it does for a file's errors.
        Some(name) => builtin::get(name).map_err(|e| e.message),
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
        ShipRef::Named(n) if n.starts_with("builtin:") => {
            load_ship(n).map_err(|e| format!("ship: {e}"))
        }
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

/// Read what a scenario names outside itself: the hull's hydrodynamic database and a
/// motion record file, relative to `base` (the scenario's folder).
pub fn load_external(sc: &Scenario, base: &Path) -> Result<External, String> {
    let hull = match &sc.hull {
        Some(h) if h.hydrodynamics.is_some() => {
            Some(resolve_hull(h, base).map_err(|e| format!("hull: {e}"))?)
        }
        _ => None,
    };
    let record = match &sc.sea {
        SeaInput::Record {
            record: RecordSource::Path(p),
            ..
        } => {
            let path = base.join(p);
            Some((
                p.clone(),
                read(&path).map_err(|e| format!("sea.record: {e}"))?,
            ))
        }
        _ => None,
    };
    Ok(External { hull, record })
}

/// Read a hull file (`hull.json`) and, when it names one, its hydrodynamic database
/// (see [`resolve_hull`]). Errors name the file (and the line, from the parser).
pub fn load_hull(path: &Path) -> Result<crate::sea::HullModel, String> {
    let text = read(path)?;
    let file: crate::sea::hydro::HullFile =
        parse_json(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    resolve_hull(&file, base).map_err(|e| format!("{}: {e}", path.display()))
}

/// Resolve a hull block (a hull file, or a scenario's inline `"hull"`): without
/// `hydrodynamics` the formula path; with it, read `STEM.1`, `STEM.3`, `STEM.hst` from the
/// folder, relative to `base` (the hull or scenario file's folder), the stem as given or
/// the one `*.1` there.
pub fn resolve_hull(
    file: &crate::sea::hydro::HullFile,
    base: &Path,
) -> Result<crate::sea::HullModel, String> {
    use crate::sea::hydro::{NamedText, WamitTexts};
    let Some(src) = &file.hydrodynamics else {
        return file.resolve(None).map_err(|e| e.to_string());
    };
    let (dir, stem, _, _) = src.parts();
    let dir = base.join(dir);
    let stem = match stem {
        Some(s) => s.to_string(),
        None => single_stem(&dir)?,
    };
    let names = ["1", "3", "hst"].map(|ext| dir.join(format!("{stem}.{ext}")));
    let texts = [read(&names[0])?, read(&names[1])?, read(&names[2])?];
    let shown = names.map(|p| p.display().to_string());
    let nt = |k: usize| NamedText {
        name: &shown[k],
        text: &texts[k],
    };
    file.resolve(Some(WamitTexts {
        one: nt(0),
        three: nt(1),
        hst: nt(2),
    }))
    .map_err(|e| e.to_string())
}

/// The stem of the one `*.1` file in `dir`.
fn single_stem(dir: &Path) -> Result<String, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut stems: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let p = e.path();
            if p.extension()? != "1" {
                return None;
            }
            Some(p.file_stem()?.to_string_lossy().into_owned())
        })
        .collect();
    stems.sort();
    match stems.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(format!("{}: no WAMIT .1 file", dir.display())),
        _ => Err(format!(
            "{}: several .1 files ({}); name one with \"stem\"",
            dir.display(),
            stems.join(", ")
        )),
    }
}
