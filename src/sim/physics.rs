//! The rapier world of a mission: ground, obstacles (the same geometry the planner
//! rasterized), quadrotor bodies and the wheeled UGV, inserted in a fixed order.

use crate::world::{Obstacle, World};
use rapier3d::control::{DynamicRayCastVehicleController, WheelTuning};
use rapier3d::prelude::*;

/// Collision groups: what may touch what.
pub const GROUP_GROUND: Group = Group::GROUP_1;
pub const GROUP_OBSTACLE: Group = Group::GROUP_2;
pub const GROUP_UAV: Group = Group::GROUP_3;
pub const GROUP_UGV: Group = Group::GROUP_4;

/// Handles of everything the simulator steers or watches.
pub struct Bodies {
    pub uavs: Vec<RigidBodyHandle>,
    pub uav_colliders: Vec<ColliderHandle>,
    pub ugv: RigidBodyHandle,
    pub ugv_collider: ColliderHandle,
    pub vehicle: DynamicRayCastVehicleController,
}

/// UGV chassis height above the ground at rest (m).
pub const UGV_RIDE: f32 = 0.45;

/// Build the physics world. `uav_start` are the initial UAV positions (x, y, z);
/// `mass_factor[i]` scales UAV i's mass and inertia (1 = nominal; missing = 1).
pub fn build(
    world: &World,
    uav_start: &[[f64; 3]],
    mass_factor: &[f64],
    ugv_start: [f64; 2],
    ugv_heading: f64,
    dt: f64,
) -> (PhysicsWorld, Bodies) {
    let mut pw = PhysicsWorld::new();
    pw.gravity = Vector::new(0.0, 0.0, -9.81);
    pw.integration_parameters.dt = dt as f32;
    let (w, h) = world.spec.map.size;
    // Ground: a slab under the map with 100 m of margin, top face at z = 0.
    let ground = ColliderBuilder::cuboid(w as f32 / 2.0 + 100.0, h as f32 / 2.0 + 100.0, 0.5)
        .translation(Vector::new(w as f32 / 2.0, h as f32 / 2.0, -0.5))
        .friction(1.0)
        .collision_groups(InteractionGroups::new(
            GROUP_GROUND,
            Group::ALL,
            InteractionTestMode::And,
        ));
    pw.insert_collider(ground, None);
    let obstacle_groups = InteractionGroups::new(
        GROUP_OBSTACLE,
        GROUP_UAV | GROUP_UGV,
        InteractionTestMode::And,
    );
    for o in &world.obstacles {
        let c = match *o {
            Obstacle::Cylinder {
                center,
                radius,
                height,
            } => {
                // Rapier cylinders stand along y: rotate about x to stand along z.
                ColliderBuilder::cylinder(height as f32 / 2.0, radius as f32)
                    .rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0))
                    .translation(Vector::new(
                        center[0] as f32,
                        center[1] as f32,
                        height as f32 / 2.0,
                    ))
            }
            Obstacle::Box {
                center,
                half,
                yaw,
                height,
            } => ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, height as f32 / 2.0)
                .rotation(Vector::new(0.0, 0.0, yaw as f32))
                .translation(Vector::new(
                    center[0] as f32,
                    center[1] as f32,
                    height as f32 / 2.0,
                )),
        };
        pw.insert_collider(c.collision_groups(obstacle_groups), None);
    }
    let u = &world.spec.vehicles.uav;
    let mut uavs = Vec::with_capacity(uav_start.len());
    let mut uav_colliders = Vec::with_capacity(uav_start.len());
    for (i, p) in uav_start.iter().enumerate() {
        let k = mass_factor.get(i).copied().unwrap_or(1.0) as f32;
        let rb = RigidBodyBuilder::dynamic()
            .translation(Vector::new(p[0] as f32, p[1] as f32, p[2] as f32))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                k * u.mass as f32,
                k * Vector::new(u.inertia.0 as f32, u.inertia.1 as f32, u.inertia.2 as f32),
            ))
            .can_sleep(false);
        let col = ColliderBuilder::ball(u.radius as f32)
            .density(0.0)
            .collision_groups(InteractionGroups::new(
                GROUP_UAV,
                GROUP_OBSTACLE | GROUP_UAV | GROUP_GROUND,
                InteractionTestMode::And,
            ))
            .active_events(ActiveEvents::COLLISION_EVENTS);
        let (bh, ch) = pw.insert(rb, col);
        uavs.push(bh);
        uav_colliders.push(ch);
    }
    let g = &world.spec.vehicles.ugv;
    let (hx, hy, hz) = (g.length as f32 / 2.0, g.width as f32 / 2.0, 0.15f32);
    let chassis = RigidBodyBuilder::dynamic()
        .translation(Vector::new(
            ugv_start[0] as f32,
            ugv_start[1] as f32,
            UGV_RIDE,
        ))
        .rotation(Vector::new(0.0, 0.0, ugv_heading as f32))
        .can_sleep(false);
    let col = ColliderBuilder::cuboid(hx, hy, hz)
        .mass(g.mass as f32)
        // The wheels (ray casts) carry the chassis on the ground; the chassis itself still
        // collides with the ground, so a wheel losing contact cannot drop it through.
        .collision_groups(InteractionGroups::new(
            GROUP_UGV,
            GROUP_OBSTACLE | GROUP_GROUND,
            InteractionTestMode::And,
        ))
        .active_events(ActiveEvents::COLLISION_EVENTS);
    let (ugv, ugv_collider) = pw.insert(chassis, col);
    let tuning = WheelTuning {
        suspension_stiffness: 100.0,
        suspension_damping: 10.0,
        friction_slip: 2.5,
        side_friction_stiffness: 1.0,
        ..WheelTuning::default()
    };
    let mut vehicle = DynamicRayCastVehicleController::new(ugv);
    vehicle.index_up_axis = 2;
    vehicle.index_forward_axis = 0;
    let rest = 0.25f32;
    let radius = 0.15f32;
    for (x, y) in [
        (hx * 0.8, hy),
        (hx * 0.8, -hy),
        (-hx * 0.8, hy),
        (-hx * 0.8, -hy),
    ] {
        vehicle.add_wheel(
            Vector::new(x, y, -hz),
            -Vector::Z,
            -Vector::Y,
            rest,
            radius,
            &tuning,
        );
    }
    (
        pw,
        Bodies {
            uavs,
            uav_colliders,
            ugv,
            ugv_collider,
            vehicle,
        },
    )
}
