//! The commands of the `shipevac` binary, one module each. `main.rs` parses the command
//! line and calls the module's `run`; what the modules share (exit statuses, writing a
//! file) is here.
//!
//! Each command's `Args` has no doc comment of its own (`//` instead): clap would show
//! it as the command's description, which `main.rs` gives on the variant.

pub mod assess;
pub mod bench;
pub mod flood;
pub mod motion;
pub mod run;
pub mod serve;
pub mod ship;
pub mod sweep;
pub mod verify;
pub mod worker;

use std::path::Path;
use std::process::ExitCode;

/// `--replications N|auto` with the auto settings, shared by `run` and `sweep`.
#[derive(clap::Args, Default)]
pub struct ReplicationArgs {
    /// Replications: a number, or `auto` to run in batches until the 95 % interval of
    /// --statistic is within ±--ci-s (or --max-replications runs).
    #[arg(long)]
    replications: Option<String>,
    /// With auto: target half-width of the 95 % interval [s] (default 5).
    #[arg(long)]
    ci_s: Option<f64>,
    /// With auto: most runs (default 1000).
    #[arg(long)]
    max_replications: Option<u32>,
    /// With auto: p95 (default), p90, p50 or mean.
    #[arg(long)]
    statistic: Option<String>,
}

impl ReplicationArgs {
    /// The replications these flags make of `current` (`default` when neither the flags
    /// nor the file say); ranges are checked by the scenario's parse, naming the field.
    pub fn apply(
        &self,
        current: shipevac::scenario::Replications,
    ) -> Result<shipevac::scenario::Replications, String> {
        use shipevac::scenario::Replications;
        let mut r = match self.replications.as_deref() {
            None => current,
            Some("auto") => Replications::Auto {
                auto: current.auto().unwrap_or_default(),
            },
            Some(n) => Replications::Fixed(
                n.parse()
                    .map_err(|_| format!("--replications: give a number or auto, got {n:?}"))?,
            ),
        };
        let asked =
            self.ci_s.is_some() || self.max_replications.is_some() || self.statistic.is_some();
        match &mut r {
            Replications::Auto { auto } => {
                if let Some(h) = self.ci_s {
                    auto.half_width_s = h;
                }
                if let Some(m) = self.max_replications {
                    auto.max = m;
                }
                if let Some(s) = &self.statistic {
                    auto.statistic = shipevac::files::parse_json(&format!("{s:?}"))
                        .map_err(|_| format!("--statistic: p95, p90, p50 or mean, got {s:?}"))?;
                }
            }
            Replications::Fixed(_) if asked => {
                return Err(
                    "--ci-s, --max-replications and --statistic need --replications auto".into(),
                );
            }
            Replications::Fixed(_) => {}
        }
        Ok(r)
    }
}

/// Exit status for bad input (a usage or data error), as clap uses.
pub const BAD_INPUT: u8 = 2;

/// The multi-threaded tokio runtime `serve` and `worker` run on; `None` (after saying
/// why on stderr) if it cannot be built.
pub fn runtime() -> Option<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| eprintln!("error: tokio runtime: {e}"))
        .ok()
}

/// Print the error and exit with the bad-input status; a core `FieldError` prints as
/// `path: message`, naming the field.
pub fn bad_input(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(BAD_INPUT)
}

/// Write a file; an I/O failure is the machine's fault, not the input's: status 1.
pub fn write_out(path: &Path, text: &str) -> ExitCode {
    match std::fs::write(path, text) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::FAILURE
        }
    }
}
