//! The range sensors' adapter to rapier: each ray of a [`Lidar`] scan is cast against the
//! obstacles' colliders (the ground, the UAVs and the UGVs are not in their tree), from
//! the UAV's body position, through a parry3d bounding-volume tree of the obstacles
//! alone; a cylinder (a trunk) is met by the closed-form ray–cylinder intersection, any
//! other shape by parry's own cast.

use super::groups::GROUP_OBSTACLE;
use crate::sensing::{Lidar, Scan};
use crate::sim::core::Rate;
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use rapier3d::prelude::*;

/// The obstacles' colliders in a bounding-volume tree of their own, built once (they
/// never move): a ray descends it alone, not the broad phase's tree of every body too,
/// and stops descending where a nearer return is already found.
pub struct ObstacleTree {
    bvh: Bvh,
    /// The collider of each leaf, by leaf index, in insertion order.
    leaves: Vec<ColliderHandle>,
    /// Each leaf's (loosened) box, by leaf index.
    boxes: Vec<Aabb>,
    /// The leaves the scan being cast can meet, binned by azimuth ([`ObstacleTree::fan`]).
    fan: Fan,
}

/// Azimuth bins of a scan's fan (about 1.4° each).
const FAN_BINS: usize = 256;

/// A full turn of [`pseudo_azimuth`].
const PSEUDO_TURN: f32 = 4.0;

/// An azimuth of (x, y) ≠ 0 without a trigonometric call: the "diamond angle" in
/// [0, 4), 0 along +x, 1 along +y, 2 along −x, 3 along −y, increasing with the true
/// azimuth (so a box's span and a ray's bin agree in it as they do in radians).
fn pseudo_azimuth(x: f32, y: f32) -> f32 {
    if y >= 0.0 {
        if x >= 0.0 {
            y / (x + y)
        } else {
            1.0 - x / (y - x)
        }
    } else if x < 0.0 {
        2.0 - y / (-x - y)
    } else {
        3.0 + x / (x - y)
    }
}

/// The obstacles within a scan's range of its origin, by the azimuths they span: a ray
/// tests only those of its own bin (each leaf entered with a bin to spare on both sides,
/// against rounding) and those whose box stands over the origin, which every ray tests.
#[derive(Default)]
struct Fan {
    over: Vec<u32>,
    bins: Vec<Vec<u32>>,
}

impl ObstacleTree {
    /// Every collider of `pw` in the obstacle group, each bounded by its box loosened by
    /// 1 cm (so that no rounding of a grazing ray's box test loses a return the exact
    /// shape test would give).
    pub fn new(pw: &PhysicsWorld) -> Self {
        let (leaves, boxes): (Vec<_>, Vec<_>) = pw
            .colliders
            .iter()
            .filter(|(_, c)| c.collision_groups().memberships == GROUP_OBSTACLE)
            .map(|(h, c)| (h, c.compute_aabb().loosened(0.01)))
            .unzip();
        Self {
            bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes),
            leaves,
            boxes,
            fan: Fan::default(),
        }
    }

    /// The time of impact of `ray` with leaf `i` (`best`: the nearest found so far).
    fn leaf_toi(&self, colliders: &ColliderSet, i: u32, ray: &Ray, best: f32) -> Option<f32> {
        let co = colliders.get(*self.leaves.get(i as usize)?)?;
        match co.shape().as_cylinder() {
            Some(c) => {
                let local = ray.inverse_transform_by(co.position());
                cylinder_toi(local.origin, local.dir, c.radius, c.half_height)
            }
            None => co.shape().cast_ray(co.position(), ray, best, true),
        }
    }

    /// Bin the leaves a scan from `origin` can meet within `range` by the azimuths
    /// their boxes span as seen from it (a box not over the origin spans less than π).
    fn gather_fan(&mut self, origin: Vector, range: f32) {
        let fan = &mut self.fan;
        fan.over.clear();
        fan.bins.resize_with(FAN_BINS, Vec::new);
        fan.bins.iter_mut().for_each(Vec::clear);
        let reach = Aabb::new(origin - Vector::splat(range), origin + Vector::splat(range));
        let per_bin = PSEUDO_TURN / FAN_BINS as f32;
        for i in self.bvh.intersect_aabb(&reach) {
            let Some(b) = self.boxes.get(i as usize) else {
                continue;
            };
            let (x0, x1) = (b.mins.x - origin.x, b.maxs.x - origin.x);
            let (y0, y1) = (b.mins.y - origin.y, b.maxs.y - origin.y);
            const NEAR: f32 = 0.05;
            if x0 <= NEAR && x1 >= -NEAR && y0 <= NEAR && y1 >= -NEAR {
                fan.over.push(i);
                continue;
            }
            // The corners' azimuths about the centre's (a span under half a turn).
            let mid = pseudo_azimuth(0.5 * (x0 + x1), 0.5 * (y0 + y1));
            let (mut lo, mut hi) = (0.0f32, 0.0f32);
            for (x, y) in [(x0, y0), (x1, y0), (x0, y1), (x1, y1)] {
                let mut d = pseudo_azimuth(x, y) - mid;
                if d > 0.5 * PSEUDO_TURN {
                    d -= PSEUDO_TURN;
                } else if d < -0.5 * PSEUDO_TURN {
                    d += PSEUDO_TURN;
                }
                (lo, hi) = (lo.min(d), hi.max(d));
            }
            let first = ((mid + lo) / per_bin).floor() as i64 - 1;
            let last = ((mid + hi) / per_bin).floor() as i64 + 1;
            for k in first..=last.min(first + FAN_BINS as i64 - 1) {
                if let Some(bin) = fan.bins.get_mut(k.rem_euclid(FAN_BINS as i64) as usize) {
                    bin.push(i);
                }
            }
        }
    }

    /// [`ObstacleTree::cast`] for a ray from the origin of the last
    /// [`ObstacleTree::gather_fan`] within its range: the same nearest time of impact,
    /// from the leaves of the ray's azimuth bin alone.
    fn cast_in_fan(&self, colliders: &ColliderSet, ray: &Ray, max: f32) -> Option<f32> {
        let (dx, dy) = (ray.dir.x, ray.dir.y);
        let bin: &[u32] = if dx != 0.0 || dy != 0.0 {
            let per_bin = PSEUDO_TURN / FAN_BINS as f32;
            let k = (pseudo_azimuth(dx, dy) / per_bin).floor() as i64;
            self.fan
                .bins
                .get(k.rem_euclid(FAN_BINS as i64) as usize)
                .map_or(&[], Vec::as_slice)
        } else {
            // Straight up or down: only a box over the origin is in its way.
            &[]
        };
        let mut best: Option<f32> = None;
        for &i in self.fan.over.iter().chain(bin) {
            let limit = best.unwrap_or(max);
            if let Some(t) = self.leaf_toi(colliders, i, ray, limit) {
                if t < limit {
                    best = Some(t);
                }
            }
        }
        best
    }

    /// The nearest time of impact within `max` of `ray` with an obstacle: a cylinder (a
    /// trunk) by the closed-form ray–cylinder intersection (parry casts against a
    /// cylinder by GJK, which took most of a sensing mission's time), any other shape by
    /// parry's own cast.
    pub fn cast(&self, colliders: &ColliderSet, ray: &Ray, max: f32) -> Option<f32> {
        let leaf = |i: u32, best: f32| self.leaf_toi(colliders, i, ray, best);
        self.bvh.cast_ray(ray, max, leaf).map(|(_, t)| t)
    }
}

/// One scan of `lidar` from `origin` (m) against the obstacles of `pw` (in `tree`):
/// each ray meets what [`ObstacleTree::cast`] would, found among the obstacles within the
/// scan's range binned once by azimuth (the lidar's share of a sensed swarm mission's
/// profile fell from 16 % to 8 % against the rays' descent of the tree; decision 079).
pub fn cast_scan(
    pw: &PhysicsWorld,
    tree: &mut ObstacleTree,
    lidar: &mut Lidar,
    uav: u32,
    origin: [f64; 3],
) -> Scan {
    let o = Vector::new(origin[0] as f32, origin[1] as f32, origin[2] as f32);
    // A hair beyond the range: the box query and the rays round in f32.
    tree.gather_fan(o, lidar.range() as f32 + 0.1);
    let tree = &*tree;
    lidar.scan(uav, origin, |o, d, max| {
        let ray = Ray::new(
            Vector::new(o[0] as f32, o[1] as f32, o[2] as f32),
            Vector::new(d[0] as f32, d[1] as f32, d[2] as f32),
        );
        let max = max as f32;
        tree.cast_in_fan(&pw.colliders, &ray, max)
            .filter(|&t| t <= max)
            .map(f64::from)
    })
}

/// Time of impact of the ray `o + t·d` (t ≥ 0) with the solid cylinder |y| ≤ h,
/// x² + z² ≤ r² (parry's cylinder frame): 0 from inside, else the first entry through
/// the side or a cap.
pub fn cylinder_toi(o: Vector, d: Vector, r: f32, h: f32) -> Option<f32> {
    let radial = |p: Vector| p.x * p.x + p.z * p.z;
    if o.y.abs() <= h && radial(o) <= r * r {
        return Some(0.0);
    }
    let mut best: Option<f32> = None;
    let mut take = |t: f32| {
        if t >= 0.0 && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    };
    let a = d.x * d.x + d.z * d.z;
    if a > 0.0 {
        let b = o.x * d.x + o.z * d.z;
        let c = radial(o) - r * r;
        let disc = b * b - a * c;
        // Entering through the side (from outside the infinite cylinder).
        if c > 0.0 && disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            if (o.y + t * d.y).abs() <= h {
                take(t);
            }
        }
    }
    if d.y != 0.0 {
        for cap in [h, -h] {
            let t = (cap - o.y) / d.y;
            if radial(o + d * t) <= r * r {
                take(t);
            }
        }
    }
    best
}

/// The range sensor of every UAV (by id) and how often they scan.
pub struct RangeSensors {
    pub lidars: Vec<Lidar>,
    pub rate: Rate,
}
