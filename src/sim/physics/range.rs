//! The range sensors' adapter to rapier: each ray of a [`Lidar`] scan is cast against the
//! obstacles' colliders (the ground, the UAVs and the UGV are filtered out by their
//! collision groups), from the UAV's body position, through rapier's query pipeline.
//! Its BVH finds the colliders a ray may meet; a cylinder (a trunk) is then met by the
//! closed-form ray–cylinder intersection in the query filter's predicate (parry casts
//! against a cylinder by GJK, which took most of a sensing mission's time), any other
//! shape by parry's own cast.

use super::groups::{GROUP_OBSTACLE, GROUP_UAV};
use crate::sensing::{Lidar, Scan};
use crate::sim::core::Rate;
use rapier3d::prelude::*;
use std::cell::Cell;

/// The filter of the rays: obstacles only.
fn obstacles_only<'a>() -> QueryFilter<'a> {
    QueryFilter::default().groups(InteractionGroups::new(
        GROUP_UAV,
        GROUP_OBSTACLE,
        InteractionTestMode::And,
    ))
}

/// One scan of `lidar` from `origin` (m) against the obstacles of `pw`.
pub fn cast_scan(pw: &PhysicsWorld, lidar: &mut Lidar, uav: u32, origin: [f64; 3]) -> Scan {
    let dispatcher = pw.narrow_phase.query_dispatcher();
    lidar.scan(uav, origin, |o, d, max| {
        let ray = Ray::new(
            Vector::new(o[0] as f32, o[1] as f32, o[2] as f32),
            Vector::new(d[0] as f32, d[1] as f32, d[2] as f32),
        );
        let max = max as f32;
        let nearest = Cell::new(f32::INFINITY);
        let cylinders = |_: ColliderHandle, co: &Collider| match co.shape().as_cylinder() {
            Some(c) => {
                let local = ray.inverse_transform_by(co.position());
                if let Some(t) = cylinder_toi(local.origin, local.dir, c.radius, c.half_height) {
                    nearest.set(nearest.get().min(t));
                }
                false
            }
            None => true,
        };
        let q = pw.broad_phase.as_query_pipeline(
            dispatcher,
            &pw.bodies,
            &pw.colliders,
            obstacles_only().predicate(&cylinders),
        );
        let other = q
            .cast_ray(&ray, max, true)
            .map_or(f32::INFINITY, |(_, t)| t);
        let t = other.min(nearest.get());
        (t <= max).then_some(f64::from(t))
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
