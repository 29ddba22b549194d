//! The ship: the built-in generator, the ship checks' errors, and the deck drawings.

mod builtin;
mod check_errors;
mod dxf_import;
mod muster;
mod render;
