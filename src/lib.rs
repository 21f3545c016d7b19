//! skyguide: a UAV formation guiding ground vehicles through obstacle-laden terrain.
//!
//! The pipeline of one mission: [`world`] (RON scenario) → [`map`] (grid and distance
//! fields) → [`plan`] (safe-corridor planner and baselines) → trajectory → formation
//! plan → control → physics → metrics → recording.

pub mod experiments;
pub mod log;
pub mod map;
pub mod metrics;
pub mod montecarlo;
pub mod pipeline;
pub mod plan;
pub mod replan;
pub mod report;
pub mod sensing;
pub mod sim;
pub mod traj;
pub mod world;

pub use world::{World, WorldError};
