//! Threat-aware path planning for fixed-wing UAVs.
pub mod airspace;
pub mod bench;
mod error;
pub mod geo;
pub mod geometry;
pub mod mission;
pub mod objective;
pub mod planner;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod solver;
pub mod terrain;
pub mod threat;
pub mod trajectory;
pub mod units;
pub mod vehicle;
pub mod verify;

pub use error::{Error, Result};

#[cfg(test)]
mod test_support;
