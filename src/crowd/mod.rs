//! The crowd: population, social forces and the evacuation simulation.

pub mod corridor;
pub mod deck_motion;
pub mod density;
pub mod footing;
pub mod forces;
pub mod gait;
pub mod inertial;
pub mod list;
mod neighbours;
mod openings;
pub mod outcome;
mod pairs;
pub mod params;
pub mod population;
pub mod sim;
pub mod water;
pub mod water_routes;
pub mod world;

pub use outcome::Outcome;
pub use params::SocialForceParams;
pub use world::{DeckMotion, SimSettings, World};
