//! The core's one input error: which field of the request is wrong and why. The edges
//! map it once: the API to a 422 `{"error", "message", "field"}`, the CLI to exit
//! status 2. `Display` is `path: message`, the form the messages always had.

/// A bad value in a request, named by its JSON path (`sea.hs_m`, `population.groups[0]`).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.display())]
pub struct FieldError {
    /// JSON path of the field; empty when the fault is the whole request.
    pub path: String,
    /// What the field must satisfy, and what it got.
    pub message: String,
}

impl FieldError {
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        FieldError {
            path: path.into(),
            message: message.into(),
        }
    }

    /// The same error one level down, under `parent` (`hs_m` under `sea` → `sea.hs_m`).
    pub fn under(mut self, parent: &str) -> Self {
        self.path = if self.path.is_empty() {
            parent.to_string()
        } else if parent.is_empty() || self.path.starts_with('[') {
            format!("{parent}{}", self.path)
        } else {
            format!("{parent}.{}", self.path)
        };
        self
    }

    fn display(&self) -> String {
        if self.path.is_empty() {
            self.message.clone()
        } else {
            format!("{}: {}", self.path, self.message)
        }
    }
}

/// Parse JSON, naming the path of the offending field in the error
/// (`population.groups[0].count: invalid type: string "x", expected usize at line 3 column
/// 20`). Pure: the core's documents and tests parse with it; `files` reads files with it.
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, FieldError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        // serde_path_to_error marks a position it could not name (bad syntax) with `?`.
        let path = e.path().to_string();
        let path = path.trim_end_matches(".?").trim_end_matches('?');
        let path = if path == "." { "" } else { path };
        FieldError::new(path, e.into_inner().to_string())
    })
}

/// A number as a message quotes it: as written, or in exponent form when it is huge
/// (1e308 printed whole is 309 digits).
pub fn short(v: f64) -> String {
    if v.abs() < 1e9 || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `lo ≤ v ≤ hi` and finite, or the error `path: must be between lo and hi, got v`.
pub fn check_between(path: &str, v: f64, lo: f64, hi: f64) -> Result<(), FieldError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!("must be between {lo} and {hi}, got {}", short(v)),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_nest_and_display_as_path_colon_message() {
        let e = FieldError::new("hs_m", "must be >= 0").under("sea");
        assert_eq!(e.path, "sea.hs_m");
        assert_eq!(e.to_string(), "sea.hs_m: must be >= 0");
        assert_eq!(
            FieldError::new("[2]", "x").under("speeds_kn").path,
            "speeds_kn[2]"
        );
        assert_eq!(
            FieldError::new("", "x").under("ship").to_string(),
            "ship: x"
        );
    }
}
