//! Ships compiled into the binary, named `builtin:NAME` in scenarios.

use crate::error::FieldError;
use crate::ship::generator::{
    ExitPlan, ShipParams, costa_allegra_muster, costa_allegra_subdivision, generate,
};
use crate::ship::layout::Ship;

/// Names of the built-in ships.
pub const NAMES: &[&str] = &["costa-allegra", "costa-allegra-embarkation"];

/// The parameters of a built-in generated ship.
pub fn params(name: &str) -> Option<ShipParams> {
    match name {
        // The seed's ship and assumption: an exit on each deck.
        "costa-allegra" => Some(ShipParams::default()),
        // The same ship with muster stations and exits on the embarkation deck only.
        "costa-allegra-embarkation" => Some(ShipParams {
            name: "Costa Allegra (generated, muster on the embarkation deck)".into(),
            exits: ExitPlan::EmbarkationDeck,
            ..ShipParams::default()
        }),
        _ => None,
    }
}

/// The built-in ship `name` (without the `builtin:` prefix).
pub fn get(name: &str) -> Result<Ship, FieldError> {
    match params(name) {
        Some(p) => {
            let mut ship = generate(&p)
                .map_err(|e| FieldError::new("ship", format!("builtin:{name}: {e}")))?;
            // her documented stand-in subdivision, for flooding (docs/flooding.md)
            ship.subdivision = Some(costa_allegra_subdivision(&p, &ship));
            // her documented stand-in muster list (docs/abandonment.md)
            ship.muster = Some(costa_allegra_muster(&p, &ship));
            Ok(ship)
        }
        None => Err(FieldError::new(
            "ship",
            format!(
                "no built-in ship {name:?} (available: {})",
                NAMES.join(", ")
            ),
        )),
    }
}
