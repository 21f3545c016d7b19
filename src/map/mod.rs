//! The rasterized map M_0 and the distance fields F_o (to obstacles) and F_u (to the
//! corridor boundary) on it.

mod edt;
mod grid;

pub use edt::{distance_transform, transform_1d, DistanceField, Envelope, FAR};
pub use grid::{Cell, GridMap};
