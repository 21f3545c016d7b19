//! How a mission ends: the mission monitor that raises the stops (collisions, the goal,
//! the time limit) and the [`MissionResult`] that `skyguide world --json` prints.

use crate::metrics::MissionNumbers;
use crate::sim::core::{
    Collision, Component, Event, Failure, FaultRecord, Rate, State, Stop, UavId,
};
use serde::Serialize;
use skyguide_controllers::V2;

/// Ends the mission, first thing in a tick, on what the last tick left: on a collision its
/// physics raised, when its reference had arrived and the formation centre and every UGV
/// (from its convoy slot about the goal) are within the goal tolerance, or at the time
/// limit (in that order).
pub struct MissionMonitor {
    goal: V2,
    tolerance: f64,
    time_limit: f64,
    /// End the mission on the first collision (`sim.stop_on_collision`).
    stop_on_collision: bool,
}

impl MissionMonitor {
    pub fn new(goal: V2, tolerance: f64, time_limit: f64) -> Self {
        Self {
            goal,
            tolerance,
            time_limit,
            stop_on_collision: true,
        }
    }

    /// Fly on through collisions (counting them) instead of ending at the first.
    pub fn flying_through_collisions(mut self) -> Self {
        self.stop_on_collision = false;
        self
    }

    fn near(&self, p: V2) -> bool {
        (p[0] - self.goal[0]).hypot(p[1] - self.goal[1]) <= self.tolerance
    }
}

impl Component for MissionMonitor {
    fn name(&self) -> &str {
        "mission monitor"
    }

    fn rate(&self) -> Rate {
        Rate::EVERY_TICK
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        // A lost UAV falling to the ground (or into a tree) is the fault itself, not a
        // collision of the mission; hitting another UAV or the UGV is.
        let failed = |id: UavId| state.uavs.get(id).is_some_and(|u| u.failed);
        let counted = state.collisions.len();
        for e in &state.events {
            let Event::Collision(c) = *e;
            let counts = match c {
                Collision::UavGround(i) | Collision::UavObstacle(i) => !failed(i),
                _ => true,
            };
            if counts {
                state.collisions.push(c);
            }
        }
        if self.stop_on_collision {
            if let Some(&c) = state.collisions.get(counted) {
                return Err(Failure::Collision(c).into());
            }
        }
        state.events.clear();
        if state.reference.arrived {
            let n = state.formation.members.len() as f64;
            let centre = state.members().fold([0.0, 0.0], |a, (_, u)| {
                let p = u.position();
                [a[0] + p[0] / n, a[1] + p[1] / n]
            });
            // Each UGV at its convoy slot about the goal (the goal itself for one UGV).
            let r = &state.reference.now;
            let at_slots = state.ugvs.iter().all(|(id, g)| {
                let q = state.convoy.slot(id.0 as usize, self.goal, r);
                (g.position[0] - q[0]).hypot(g.position[1] - q[1]) <= self.tolerance
            });
            if at_slots && self.near(centre) {
                return Err(Stop::GoalReached);
            }
        }
        if state.time() >= self.time_limit {
            return Err(Failure::TimeLimit {
                limit_s: self.time_limit,
            }
            .into());
        }
        Ok(())
    }
}

/// The outcome of one mission (the `--json` document of `skyguide world`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionResult {
    pub reached_goal: bool,
    /// How many collisions the mission had: at most the first tick's with
    /// `sim.stop_on_collision` (the default), every one when it flies on through them.
    pub collisions: usize,
    /// GMAE, FSE, clearance, time, ... (`MissionNumbers::NAMES`), flattened into the JSON.
    #[serde(flatten)]
    pub numbers: MissionNumbers,
    /// Simulated time over wall time (the only wall-clock number; not used in results).
    pub real_time_factor: f64,
    pub controller: String,
    pub seed: u64,
    /// Why the mission failed, if it did (its `Display` text in JSON).
    #[serde(serialize_with = "display_or_null")]
    pub failure: Option<Failure>,
    /// The injected faults: when, when detected, how long the formation took to recover.
    pub faults: Vec<FaultRecord>,
    /// Each UGV's numbers, in id order.
    pub ugvs: Vec<UgvResult>,
}

/// One UGV's part of a mission's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UgvResult {
    /// Its id (its index in `vehicles.ugvs`).
    pub ugv: u32,
    /// Smallest distance of its centre to an obstacle surface (m).
    pub min_clearance_m: f64,
    /// Share of the control steps after acquisition inside the formation's ground
    /// projection.
    pub inside_fraction: f64,
    /// ∫ max(0, F·v) dt (J) and ∫|δ̇| dt (rad).
    pub energy_j: f64,
    pub steering_effort: f64,
    /// Distance from its convoy slot about the reference at the end (m).
    pub final_slot_distance_m: f64,
}

fn display_or_null<S: serde::Serializer>(f: &Option<Failure>, s: S) -> Result<S::Ok, S::Error> {
    match f {
        Some(f) => s.collect_str(f),
        None => s.serialize_none(),
    }
}
