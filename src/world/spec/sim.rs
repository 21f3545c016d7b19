//! The world file's `sim` section: rates, limits and the start.

use serde::{Deserialize, Serialize};

/// Simulation rates, seed and limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSpec {
    pub physics_hz: u32,
    pub control_hz: u32,
    pub sensor_hz: u32,
    pub log_hz: u32,
    pub seed: u64,
    pub time_limit: f64,
    /// Where the UAVs start (drawn from the mission's seed).
    pub start: StartSpec,
    /// End the mission at the first collision (the default). `false`: fly on through
    /// collisions, counting each (`collisions` in the result); a mission with any still
    /// fails, on its first.
    pub stop_on_collision: bool,
}

impl Default for SimSpec {
    fn default() -> Self {
        Self {
            physics_hz: 500,
            control_hz: 50,
            sensor_hz: 50,
            log_hz: 25,
            seed: 1,
            time_limit: 600.0,
            start: StartSpec::default(),
            stop_on_collision: true,
        }
    }
}

/// The UAVs' initial state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum StartSpec {
    /// Each UAV at its slot of the reference's start, pushed by up to `jitter`·r_max per
    /// axis, at the flight altitude. The push never brings a UAV within the safety
    /// distance of another or nearer an obstacle than d_min, and is at most half of
    /// what the closest pair of slots leaves beyond the safety distance (in a dense
    /// formation this caps it below `jitter`·r_max).
    Slots { jitter: f64 },
    /// The paper's chaotic initial state: each UAV drawn uniformly over a disc of radius
    /// `spread`·r_max around the leader's start, at least r_max from its own slot, at
    /// least twice the safety distance from every other UAV and d_min from every
    /// obstacle, at the flight altitude ± `altitude` m; the formation is acquired in flight.
    Scattered { spread: f64, altitude: f64 },
}

impl Default for StartSpec {
    fn default() -> Self {
        Self::Slots { jitter: 0.15 }
    }
}
