//! The integration test binary (one binary with modules links faster than many).

mod cli;
mod components;
mod controllers;
mod guidance;
mod log;
mod map;
mod montecarlo;
mod planning;
mod sensing;
mod sim;
mod traj;
mod world;

use std::path::PathBuf;

/// Path of a shipped world file.
pub fn world_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("worlds")
        .join(name)
}
