//! Files at the edge: reading scenario and ship files, resolving ship references. The
//! pure core never touches the file system; the CLI and the service call this.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use crate::scenario::{External, RecordSource, Scenario, SeaInput, ShipRef};
use crate::ship::{Ship, builtin};

/// Most bytes a scenario or ship file may have.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Why a file, or what it names, could not be read. Each message says where: the file,
/// and the field or line as the parser names it.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: larger than {MAX_FILE_BYTES} bytes", path.display())]
    TooLarge { path: PathBuf },
    /// JSON that does not read, the offending field named (`error::parse_json`).
    #[error(transparent)]
    Json(#[from] crate::error::FieldError),
    /// A built-in ship's name (the caller names the field, as for a file's errors).
    #[error("{}", .0.message)]
    Builtin(crate::error::FieldError),
    #[error(transparent)]
    Hydro(#[from] crate::sea::hydro::HydroError),
    #[error("{}: no WAMIT .1 file", dir.display())]
    NoWamit { dir: PathBuf },
    #[error("{}: several .1 files ({}); name one with \"stem\"", dir.display(), stems.join(", "))]
    SeveralWamit { dir: PathBuf, stems: Vec<String> },
    /// An error of what `at` names: a file, or a scenario's field (`ship`, `hull`).
    #[error("{at}: {source}")]
    In { at: String, source: Box<FileError> },
}

impl FileError {
    /// This error, said of `at` (a file, or a scenario's field).
    fn at(self, at: impl std::fmt::Display) -> FileError {
        FileError::In {
            at: at.to_string(),
            source: Box::new(self),
        }
    }
}

/// JSON that does not read as the type asked for, with the path of the offending field
/// (`crate::error::parse_json`).
pub use crate::error::parse_json as read_json;

/// [`read_json`] with its error as text, for the callers that keep `Result<_, String>`.
pub fn parse_json<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    crate::error::parse_json(text).map_err(|e| e.to_string())
}

fn read(path: &Path) -> Result<String, FileError> {
    String::from_utf8(load_bytes(path)?).map_err(|_| FileError::Io {
        path: path.to_path_buf(),
        // the words std::fs::read_to_string uses
        source: std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        ),
    })
}

/// Read a binary file (a DXF drawing) of at most [`MAX_FILE_BYTES`].
pub fn load_bytes(path: &Path) -> Result<Vec<u8>, FileError> {
    let io = |source| FileError::Io {
        path: path.to_path_buf(),
        source,
    };
    if std::fs::metadata(path).map_err(io)?.len() > MAX_FILE_BYTES {
        return Err(FileError::TooLarge {
            path: path.to_path_buf(),
        });
    }
    std::fs::read(path).map_err(io)
}

/// Read a ship file or a built-in ship (`builtin:NAME`).
pub fn load_ship(reference: &str) -> Result<Ship, FileError> {
    match reference.strip_prefix("builtin:") {
        // The caller names the field (`ship: …`), as it does for a file's errors.
        Some(name) => builtin::get(name).map_err(FileError::Builtin),
        None => {
            let text = read(Path::new(reference))?;
            read_json(&text).map_err(|e| FileError::from(e).at(reference))
        }
    }
}

/// Resolve a scenario's ship; relative paths are relative to `base` (the scenario's folder).
pub fn resolve_ship(r: &ShipRef, base: &Path) -> Result<Ship, FileError> {
    match r {
        ShipRef::Inline(s) => Ok((**s).clone()),
        ShipRef::Named(n) if n.starts_with("builtin:") => load_ship(n).map_err(|e| e.at("ship")),
        ShipRef::Named(n) => {
            let p: PathBuf = if Path::new(n).is_absolute() {
                n.into()
            } else {
                base.join(n)
            };
            load_ship(&p.to_string_lossy()).map_err(|e| e.at("ship"))
        }
    }
}

/// Read a scenario file and its ship.
pub fn load_scenario(path: &Path) -> Result<(Scenario, Ship), FileError> {
    let text = read(path)?;
    let scenario: Scenario = read_json(&text)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let ship = resolve_ship(&scenario.ship, base)?;
    Ok((scenario, ship))
}

/// Read what a scenario names outside itself: the hull's hydrodynamic database and a
/// motion record file, relative to `base` (the scenario's folder).
pub fn load_external(sc: &Scenario, base: &Path) -> Result<External, FileError> {
    let hull = match &sc.hull {
        Some(h) if h.hydrodynamics.is_some() => {
            Some(resolve_hull(h, base).map_err(|e| e.at("hull"))?)
        }
        _ => None,
    };
    let record = match &sc.sea {
        SeaInput::Record {
            record: RecordSource::Path(p),
            ..
        } => {
            let path = base.join(p);
            Some((p.clone(), read(&path).map_err(|e| e.at("sea.record"))?))
        }
        _ => None,
    };
    Ok(External { hull, record })
}

/// Read a hull file (`hull.json`) and, when it names one, its hydrodynamic database
/// (see [`resolve_hull`]). Errors name the file (and the line, from the parser).
pub fn load_hull(path: &Path) -> Result<crate::sea::HullModel, FileError> {
    let text = read(path)?;
    let file: crate::sea::hydro::HullFile =
        read_json(&text).map_err(|e| FileError::from(e).at(path.display()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    resolve_hull(&file, base).map_err(|e| e.at(path.display()))
}

/// Resolve a hull block (a hull file, or a scenario's inline `"hull"`): without
/// `hydrodynamics` the formula path; with it, read `STEM.1`, `STEM.3`, `STEM.hst` from the
/// folder, relative to `base` (the hull or scenario file's folder), the stem as given or
/// the one `*.1` there.
pub fn resolve_hull(
    file: &crate::sea::hydro::HullFile,
    base: &Path,
) -> Result<crate::sea::HullModel, FileError> {
    use crate::sea::hydro::{NamedText, WamitTexts};
    let Some(src) = &file.hydrodynamics else {
        return Ok(file.resolve(None)?);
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
    Ok(file.resolve(Some(WamitTexts {
        one: nt(0),
        three: nt(1),
        hst: nt(2),
    }))?)
}

/// The stem of the one `*.1` file in `dir`.
fn single_stem(dir: &Path) -> Result<String, FileError> {
    let entries = std::fs::read_dir(dir).map_err(|source| FileError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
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
        [] => Err(FileError::NoWamit {
            dir: dir.to_path_buf(),
        }),
        _ => Err(FileError::SeveralWamit {
            dir: dir.to_path_buf(),
            stems,
        }),
    }
}
