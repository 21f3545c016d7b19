//! The paper's experiments as data: Table I (planning time on five map sizes), Table II
//! (controller time), Section IV-A (plans and trajectories of the three methods) and
//! Section IV-B (RGC against APF at the paper's protocol, paired seeds, each law at the
//! gains `tune` finds on seeds of its own), and beyond the
//! paper the closed loop against the oracle (sensed forests against the same ones
//! known). Each returns its numbers; `report/` writes them as Markdown and figures.

pub mod compare;
pub mod iv_a;
pub mod iv_b;
pub mod oracle;
pub mod table_i;
pub mod table_ii;
pub mod tune;

use crate::pipeline::SetupError;
use crate::plan::PlanError;
use crate::sim::SimError;
use crate::traj::TrajError;
use crate::world::WorldError;
use skyguide_controllers::ControlError;

/// What can stop an experiment.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error(transparent)]
    World(#[from] WorldError),
    #[error("planning: {0}")]
    Plan(#[from] PlanError),
    #[error("trajectory: {0}")]
    Traj(#[from] TrajError),
    #[error("set-up: {0}")]
    Setup(#[from] SetupError),
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
    #[error("controller: {0}")]
    Control(#[from] ControlError),
    #[error("thread pool: {0}")]
    Pool(String),
    #[error("sweep: {0}")]
    Sweep(#[from] crate::montecarlo::SweepError),
    #[error("tuning: {0}")]
    Tune(String),
    #[error("density sweep: {0}")]
    Density(#[from] crate::montecarlo::DensityError),
}

/// The median of `v` (the upper one of an even count; NaN when empty).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}
