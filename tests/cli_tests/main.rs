//! The command line as a user runs it (the built binary): its commands and exit codes,
//! `motion --hull`, and trajectory files. One binary for all three.

mod commands;
mod flood;
mod motion_hull;
mod trajectories;
