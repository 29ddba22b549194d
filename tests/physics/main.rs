//! The physics and behaviour tests, one binary (one link of the crate, not fifteen):
//! the sea and the ship's motion, the crowd on a level, moving and listing deck, routes,
//! the IMO verification and assessment, and the paired advice on a small simulation.
//! Each module says what it checks and against which reference.

mod assembly;
mod bottleneck;
mod damage;
mod deck_motion;
mod deck_water;
mod door_queue;
mod dt_convergence;
mod flood;
mod fundamental_diagram;
mod growing_list;
mod hydro_import;
mod imo_assessment;
mod imo_verification;
mod listing_deck;
mod motion_record;
mod paired_advice;
mod routes;
mod sea_motion;
mod ship_full_evacuation;
mod wall_constraint;
