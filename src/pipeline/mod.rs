//! The mission pipeline in one place: world → grid map and F_o → the proposed plan
//! (genAStar → optRecon → genCorridor → W_fin) → gradient sampling and the min-snap fit
//! T_r(t) → genFormation F_r(t). Every mission (CLI, Monte-Carlo, reproduce, tests,
//! benches) starts from a [`MissionSetup`].

use crate::plan::{PlanError, PlanOutput, Problem, Proposed, ProposedDetail, ProposedPlan};
use crate::traj::{fit_proposed, FormationPlan, ProposedTrajectory, TrajError, Trajectory};
use crate::world::{World, WorldError};

/// Why a mission could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error(transparent)]
    World(#[from] WorldError),
    #[error(transparent)]
    Plan(#[from] PlanError),
    #[error("trajectory: {0}")]
    Traj(#[from] TrajError),
    #[error("fitting the {method} trajectory: {reason}")]
    Fit {
        method: &'static str,
        reason: TrajError,
    },
}

/// How to set a mission up.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SetupOptions {
    /// Redraw `obstacles.random` from this seed first (Monte-Carlo's `regenerate_forest`).
    pub forest_seed: Option<u64>,
}

/// Everything a mission flies: the world, its grid problem, the proposed plan with its
/// corridor, the fitted T_r(t) and the formation plan F_r(t).
#[derive(Debug, Clone)]
pub struct MissionSetup {
    pub world: World,
    pub problem: Problem,
    pub plan: ProposedPlan,
    pub trajectory: ProposedTrajectory,
}

impl MissionSetup {
    /// Plan and fit the world's mission (for a world with `sensing`, on the map as known
    /// before the flight: nothing in it).
    pub fn from_world(world: &World, opts: &SetupOptions) -> Result<Self, SetupError> {
        let world = match opts.forest_seed {
            Some(seed) => world.with_forest_seed(seed)?,
            None => world.clone(),
        };
        // A world whose obstacles are sensed in flight is planned first on a map with
        // none known (the replanner takes over once the formation has looked around).
        let problem = match world.spec.sensing {
            Some(_) => Problem::unknown(&world),
            None => Problem::from_world(&world),
        };
        let plan = Proposed.plan_proposed(&problem)?;
        let trajectory = fit_proposed(
            &problem,
            &world,
            &plan.output.waypoints,
            &plan.detail.corridor,
        )?;
        Ok(Self {
            world,
            problem,
            plan,
            trajectory,
        })
    }

    /// W_fin and the common diagnostics.
    pub fn output(&self) -> &PlanOutput {
        &self.plan.output
    }

    /// W_ini, W_opt and the corridor.
    pub fn detail(&self) -> &ProposedDetail {
        &self.plan.detail
    }

    /// T_r(t).
    pub fn traj(&self) -> &Trajectory {
        &self.trajectory.fit.traj
    }

    /// F_r(t).
    pub fn formation_plan(&self) -> &FormationPlan {
        &self.trajectory.formation
    }
}
