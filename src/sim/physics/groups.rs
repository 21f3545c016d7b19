//! The collision groups of the rapier world: what may touch what, and what the range
//! sensors' rays may meet. A leaf: the world builder and the ray casts both read it.

use rapier3d::prelude::Group;

/// The ground plane.
pub const GROUP_GROUND: Group = Group::GROUP_1;
/// Obstacles (trunks, boxes, walls).
pub const GROUP_OBSTACLE: Group = Group::GROUP_2;
/// Quadrotor bodies.
pub const GROUP_UAV: Group = Group::GROUP_3;
/// UGV chassis.
pub const GROUP_UGV: Group = Group::GROUP_4;
