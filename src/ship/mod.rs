//! The ship: its file format, validation, compiled deck maps, quadtree and routes.

pub mod budget;
pub mod builtin;
pub mod check;
pub mod deck_map;
pub mod dxf;
pub mod generator;
mod keyed;
pub mod layout;
pub mod muster;
pub mod quadtree;
pub mod render;
pub mod routes;
pub mod spatial;
pub mod subdivision;
pub mod targets;
pub mod validate;

pub use layout::{Deck, Ship};
