//! `sea` as a scenario writes it: a sea state, Hs / Tp, or a measured motion record.

use serde::{Deserialize, Serialize};

use crate::error::FieldError;
use crate::sea::{Extend, HullModel, MotionRecord, SeaSpec, SpectrumKind};

/// The sea: a sea state in points (table in docs/sea-and-motion.md), Hs / Tp directly, or
/// the ship's measured motion (docs/sea-and-motion.md, "Measured motion").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "SeaFields")]
pub enum SeaInput {
    Points {
        points: u8,
    },
    Parameters {
        hs_m: f64,
        tp_s: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gamma: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        spreading_s: Option<f64>,
    },
    Record {
        record: RecordSource,
        /// How a record shorter than the evacuation goes on (default: mirrored).
        #[serde(default)]
        extend: Extend,
    },
}

/// `sea` as written: every field it may have, so that an unknown one is refused by name
/// and a wrong combination is told apart from a wrong value (an untagged enum only says
/// that no variant matched).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SeaFields {
    points: Option<u8>,
    hs_m: Option<f64>,
    tp_s: Option<f64>,
    gamma: Option<f64>,
    spreading_s: Option<f64>,
    record: Option<RecordSource>,
    extend: Option<Extend>,
}

/// A wrong combination of `sea`'s fields (a wrong value in one is serde's to tell).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
enum SeaFieldsError {
    /// Fields of more than one kind of sea, quoted.
    #[error("give one of `points`, `hs_m` with `tp_s`, or `record`, not {}", .0.join(" and "))]
    MoreThanOneKind(Vec<String>),
    /// Fields, quoted, that do not belong to the kind of sea given.
    #[error("{} does not go with `{kind}`", .extra.join(", "))]
    DoesNotGoWith {
        extra: Vec<String>,
        kind: &'static str,
    },
    #[error("`extend` goes with `record` only")]
    ExtendWithoutRecord,
    /// Half of Hs / Tp. The message starts as serde's does, so that the API names
    /// `sea.hs_m` or `sea.tp_s`.
    #[error("missing field `{missing}` (it goes with `{given}`)")]
    Missing {
        missing: &'static str,
        given: &'static str,
    },
    #[error("give `points` (sea state 0–9), `hs_m` with `tp_s`, or `record`")]
    NoSea,
}

impl TryFrom<SeaFields> for SeaInput {
    type Error = SeaFieldsError;

    fn try_from(f: SeaFields) -> Result<Self, SeaFieldsError> {
        let named = |present: &[(&str, bool)]| -> Vec<String> {
            present
                .iter()
                .filter(|(_, p)| *p)
                .map(|(n, _)| format!("`{n}`"))
                .collect()
        };
        let spectrum = f.hs_m.is_some() || f.tp_s.is_some();
        let spectrum_extras = [
            ("gamma", f.gamma.is_some()),
            ("spreading_s", f.spreading_s.is_some()),
        ];
        let kinds = named(&[
            ("points", f.points.is_some()),
            ("hs_m", spectrum),
            ("record", f.record.is_some()),
        ]);
        if kinds.len() > 1 {
            return Err(SeaFieldsError::MoreThanOneKind(kinds));
        }
        if let Some(points) = f.points {
            let extra = named(&[
                spectrum_extras[0],
                spectrum_extras[1],
                ("extend", f.extend.is_some()),
            ]);
            if !extra.is_empty() {
                return Err(SeaFieldsError::DoesNotGoWith {
                    extra,
                    kind: "points",
                });
            }
            return Ok(SeaInput::Points { points });
        }
        if let Some(record) = f.record {
            let extra = named(&spectrum_extras);
            if !extra.is_empty() {
                return Err(SeaFieldsError::DoesNotGoWith {
                    extra,
                    kind: "record",
                });
            }
            return Ok(SeaInput::Record {
                record,
                extend: f.extend.unwrap_or_default(),
            });
        }
        if f.extend.is_some() {
            return Err(SeaFieldsError::ExtendWithoutRecord);
        }
        match (f.hs_m, f.tp_s) {
            (Some(hs_m), Some(tp_s)) => Ok(SeaInput::Parameters {
                hs_m,
                tp_s,
                gamma: f.gamma,
                spreading_s: f.spreading_s,
            }),
            (Some(_), None) => Err(SeaFieldsError::Missing {
                missing: "tp_s",
                given: "hs_m",
            }),
            (None, Some(_)) => Err(SeaFieldsError::Missing {
                missing: "hs_m",
                given: "tp_s",
            }),
            (None, None) => Err(SeaFieldsError::NoSea),
        }
    }
}

/// Where a motion record is: a CSV file (read by the CLI, relative to the scenario file),
/// the CSV inline, or a record uploaded to the service (`POST /api/v1/motion-records`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RecordSource {
    Path(String),
    Inline {
        csv: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
    },
    Stored {
        id: String,
    },
}

/// What a scenario names outside itself, read by the caller at the edge (`files.rs` for
/// the CLI, the store for the service) into [`Scenario::external`] before it is parsed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct External {
    /// The hull with its hydrodynamic database, when `hull.hydrodynamics` names one.
    pub hull: Option<HullModel>,
    /// A record's name and CSV text, when `sea.record` is a path or an id.
    pub record: Option<(String, String)>,
}

impl Default for SeaInput {
    fn default() -> Self {
        SeaInput::Points { points: 0 }
    }
}

impl SeaInput {
    /// The validated sea state (calm for a record); errors name the field (`sea.hs_m: …`).
    pub fn spec(&self) -> Result<SeaSpec, FieldError> {
        let spec = match *self {
            SeaInput::Points { points } => SeaSpec::from_points(points),
            SeaInput::Record { .. } => SeaSpec::from_points(0),
            SeaInput::Parameters {
                hs_m,
                tp_s,
                gamma,
                spreading_s,
            } => {
                let base =
                    SeaSpec::jonswap(hs_m, tp_s).map_err(|e| FieldError::from(e).under("sea"))?;
                SeaSpec::new(
                    hs_m,
                    tp_s,
                    SpectrumKind::Jonswap,
                    gamma.unwrap_or(base.gamma),
                    spreading_s.unwrap_or(base.spreading_s),
                )
            }
        };
        spec.map_err(|e| FieldError::from(e).under("sea"))
    }

    /// The measured motion, read from the inline CSV or the text the caller fetched.
    pub(super) fn record(&self, external: &External) -> Result<Option<MotionRecord>, FieldError> {
        let SeaInput::Record { record, extend } = self else {
            return Ok(None);
        };
        let (name, text) = match (record, &external.record) {
            (RecordSource::Inline { csv, name }, _) => {
                (name.clone().unwrap_or_else(|| "inline".into()), csv.clone())
            }
            (_, Some((name, text))) => (name.clone(), text.clone()),
            (RecordSource::Path(_), None) => {
                return Err(FieldError::new(
                    "sea.record",
                    "a file is read by the CLI; over the API give the CSV inline \
                     ({\"csv\": …}) or upload it (POST /api/v1/motion-records) and give its id",
                ));
            }
            (RecordSource::Stored { id }, None) => {
                return Err(FieldError::new(
                    "sea.record.id",
                    format!("no motion record {id:?}"),
                ));
            }
        };
        let mut parsed = crate::sea::record::parse_csv(&name, &text, *extend)
            .map_err(|e| FieldError::new("sea.record", format!("{name}: {e}")))?;
        // The report names the uploaded record it ran, not only its name.
        if let RecordSource::Stored { id } = record {
            parsed.info.id = Some(id.clone());
        }
        Ok(Some(parsed))
    }
}

#[cfg(test)]
mod tests {
    use super::SeaInput;

    /// What serde says of `sea` written as `json`, before its " at line … column …".
    fn refusal(json: &str) -> String {
        let e = serde_json::from_str::<SeaInput>(json)
            .unwrap_err()
            .to_string();
        e.split(" at line ").next().unwrap_or_default().to_string()
    }

    #[test]
    fn wrong_combinations_are_named() {
        assert_eq!(
            refusal(r#"{"points": 3, "hs_m": 2, "tp_s": 8}"#),
            "give one of `points`, `hs_m` with `tp_s`, or `record`, not `points` and `hs_m`"
        );
        assert_eq!(
            refusal(r#"{"points": 3, "gamma": 2, "extend": "repeat"}"#),
            "`gamma`, `extend` does not go with `points`"
        );
        assert_eq!(
            refusal(r#"{"record": "a.csv", "spreading_s": 4}"#),
            "`spreading_s` does not go with `record`"
        );
        assert_eq!(
            refusal(r#"{"hs_m": 2, "tp_s": 8, "extend": "mirror"}"#),
            "`extend` goes with `record` only"
        );
        assert_eq!(
            refusal(r#"{"hs_m": 2}"#),
            "missing field `tp_s` (it goes with `hs_m`)"
        );
        assert_eq!(
            refusal(r#"{"tp_s": 8}"#),
            "missing field `hs_m` (it goes with `tp_s`)"
        );
        assert_eq!(
            refusal("{}"),
            "give `points` (sea state 0–9), `hs_m` with `tp_s`, or `record`"
        );
    }
}
