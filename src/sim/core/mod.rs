//! The simulation core, a leaf the components build on: the mission [`state`] keyed by
//! vehicle ids, the fixed-timestep [`scheduler`] and its [`Component`] trait, the typed
//! [`stop`]s and failures, and the committed [`plan`] the reference follows.

pub mod plan;
pub mod scheduler;
pub mod state;
pub mod stop;

pub use plan::PlanReference;
pub use scheduler::{Component, ComponentError, Rate, Scheduler, Stage};
pub use state::*;
pub use stop::{Failure, NonFinite, Stop};
