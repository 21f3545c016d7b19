//! The reference room (Stage::Reference): the source of the reference the formation
//! follows, either one plan made before the flight ([`fixed`]) or Algorithm 1's
//! replanning on the sensed map ([`replanning`]).

pub mod fixed;
pub mod replanning;

pub use fixed::{write_feedforward, FixedPlan, ACQUISITION_S};
pub use replanning::Replanning;
