//! The command line as a user runs it (the built binary): its commands and exit codes,
//! `motion --hull`, and trajectory files. One binary for all three.

mod commands;
mod flood;
mod motion_hull;
mod trajectories;

use std::process::Command;

/// Run the built binary: (exit status, stdout, stderr).
pub(crate) fn shipevac(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_shipevac"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
