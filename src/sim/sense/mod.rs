//! The sensing room: the position sensors and their filter ([`sensors`], Stage::Sense)
//! and the sensed map taking in the range scans the last physics step left
//! ([`mapping`], Stage::Map).

pub mod mapping;
pub mod sensors;
