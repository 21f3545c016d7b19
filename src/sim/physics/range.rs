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
        }
    }

    /// The nearest time of impact within `max` of `ray` with an obstacle: a cylinder (a
    /// trunk) by the closed-form ray–cylinder intersection (parry casts against a
    /// cylinder by GJK, which took most of a sensing mission's time), any other shape by
    /// parry's own cast.
    pub fn cast(&self, colliders: &ColliderSet, ray: &Ray, max: f32) -> Option<f32> {
        let leaf = |i: u32, best: f32| {
            let co = colliders.get(*self.leaves.get(i as usize)?)?;
            match co.shape().as_cylinder() {
                Some(c) => {
                    let local = ray.inverse_transform_by(co.position());
                    cylinder_toi(local.origin, local.dir, c.radius, c.half_height)
                }
                None => co.shape().cast_ray(co.position(), ray, best, true),
            }
        };
        self.bvh.cast_ray(ray, max, leaf).map(|(_, t)| t)
    }
}

/// One scan of `lidar` from `origin` (m) against the obstacles of `pw` (in `tree`).
pub fn cast_scan(
    pw: &PhysicsWorld,
    tree: &ObstacleTree,
    lidar: &mut Lidar,
    uav: u32,
    origin: [f64; 3],
) -> Scan {
    lidar.scan(uav, origin, |o, d, max| {
        let ray = Ray::new(
            Vector::new(o[0] as f32, o[1] as f32, o[2] as f32),
            Vector::new(d[0] as f32, d[1] as f32, d[2] as f32),
        );
        let max = max as f32;
        tree.cast(&pw.colliders, &ray, max)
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
