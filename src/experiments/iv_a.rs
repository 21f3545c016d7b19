//! Section IV-A: the three planners and their fitted trajectories on one world, with the
//! paper's three claims checked (the proposed trajectory is smoother than A*'s, safer than
//! Theta*'s, and has the largest corridor).

use super::compare::{compare, Comparison, MethodReport};
use super::ExperimentError;
use crate::world::World;

/// The comparison on one world.
pub type IvA = Comparison;

/// The paper's claims, checked on one world.
#[derive(Debug, Clone, Copy)]
pub struct IvAClaims {
    /// ∫|j|² dt of the proposed and A* trajectories.
    pub jerk: [f64; 2],
    /// Smallest clearance of the proposed and Theta* paths (m).
    pub clearance: [f64; 2],
    /// Mean corridor half-width of proposed, A*, Theta* (m).
    pub corridor: [f64; 3],
}

impl IvAClaims {
    pub fn smoother_than_astar(&self) -> bool {
        self.jerk[0] < self.jerk[1]
    }
    pub fn safer_than_theta(&self) -> bool {
        self.clearance[0] > self.clearance[1]
    }
    pub fn widest_corridor(&self) -> bool {
        self.corridor[0] > self.corridor[1] && self.corridor[0] > self.corridor[2]
    }
}

/// Plan and fit the three methods on the world `name`.
pub fn iv_a(name: &str) -> Result<IvA, ExperimentError> {
    let mut c = compare(&World::load(name)?);
    match c.failure.take() {
        Some(e) => Err(e.into()),
        None => Ok(c),
    }
}

/// The paper's claims on a comparison.
pub trait Claims {
    /// The claims, when all three methods are in the report.
    fn claims(&self) -> Option<IvAClaims>;
}

impl Claims for Comparison {
    fn claims(&self) -> Option<IvAClaims> {
        let get = |n: &str| self.report.methods.iter().find(|m| m.name == n);
        let (p, a, t) = (get("proposed")?, get("astar")?, get("theta_star")?);
        let jerk = |m: &MethodReport| m.traj.map_or(f64::NAN, |t| t.jerk_integral);
        Some(IvAClaims {
            jerk: [jerk(p), jerk(a)],
            clearance: [p.min_clearance_m, t.min_clearance_m],
            corridor: [
                p.corridor_half_width_mean_m,
                a.corridor_half_width_mean_m,
                t.corridor_half_width_mean_m,
            ],
        })
    }
}
