//! The observation room: the mission monitor that ends a mission and its result
//! ([`outcome`], Stage::Monitor, first in a tick), and the per-tick derived quantities
//! and metrics accumulation ([`derive`], Stage::Derive and Stage::Metrics).

pub mod derive;
pub mod outcome;

pub use derive::{Accumulate, Derive};
pub use outcome::{MissionMonitor, MissionResult, UgvResult};
