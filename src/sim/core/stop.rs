//! How a mission stops: the typed stop ([`Stop`]) a component returns to end it, and the
//! failure reasons ([`Failure`]). A leaf: the scheduler and every component use it.

use super::state::{Collision, UavId};
use skyguide_controllers::ControlError;

/// Why a mission failed.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    Collision(Collision),
    TimeLimit {
        limit_s: f64,
    },
    NonFinite(NonFinite),
    Controller(ControlError),
    /// The replanner found no plan from rest on the sensed map.
    NoPlan {
        reason: String,
    },
    /// The formation could not be rebuilt after a loss.
    Reconfiguration(String),
}

/// What became non-finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonFinite {
    UavState(UavId),
}

impl std::fmt::Display for NonFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NonFinite::UavState(id) => write!(f, "{id} state"),
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Collision(c) => write!(f, "collision: {c}"),
            Failure::TimeLimit { limit_s } => {
                write!(f, "time limit of {limit_s} s reached before the goal")
            }
            Failure::NonFinite(w) => write!(f, "non-finite {w}"),
            Failure::Controller(e) => write!(f, "controller: {e}"),
            Failure::NoPlan { reason } => write!(f, "no plan on the sensed map: {reason}"),
            Failure::Reconfiguration(e) => write!(f, "reconfiguration: {e}"),
        }
    }
}

/// How a mission ended: what a component returns to stop it.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    GoalReached,
    Failed(Failure),
}

impl From<Failure> for Stop {
    fn from(f: Failure) -> Self {
        Stop::Failed(f)
    }
}
