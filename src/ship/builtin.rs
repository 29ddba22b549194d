//! Ships compiled into the binary, named `builtin:NAME` in scenarios.

use crate::ship::layout::Ship;

/// Names of the built-in ships.
pub const NAMES: &[&str] = &[];

/// The built-in ship `name` (without the `builtin:` prefix).
pub fn get(name: &str) -> Result<Ship, String> {
    Err(format!(
        "ship: no built-in ship {name:?} (available: {})",
        if NAMES.is_empty() {
            "none".to_string()
        } else {
            NAMES.join(", ")
        }
    ))
}
