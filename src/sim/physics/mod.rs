//! The physics room (Stage::Physics, last in a tick): the rapier [`world`] and its step,
//! the rotor-force adapter ([`quad`]), the collision [`groups`], the range sensors' ray
//! casts ([`range`]) and the Monte-Carlo [`disturbance`]s (wind, mass).

pub mod disturbance;
pub mod groups;
pub mod quad;
pub mod range;
pub mod world;

pub use world::{build, Bodies, Physics, UgvBody, UGV_RIDE};
