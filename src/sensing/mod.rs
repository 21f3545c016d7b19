//! Range sensing and the map built from it: the lidar's ray pattern, range noise and
//! dropout ([`lidar`], with no physics in it: the ray casts are handed in), and the
//! occupancy map with its incrementally maintained F_o ([`map`]).

pub mod lidar;
pub mod map;

pub use lidar::{Lidar, Ray, Scan};
pub use map::{Knowledge, SensedMap};
