//! The rapier world of a mission: ground, obstacles (the same geometry the planner
//! rasterized), quadrotor bodies and the wheeled UGVs, inserted in a fixed order; and the
//! physics component that steps it on the scheduler.

use super::disturbance::Wind;
use super::groups::{GROUP_GROUND, GROUP_OBSTACLE, GROUP_UAV, GROUP_UGV};
use super::quad::{quad_state, QuadActuator};
use super::range::{cast_scan, ObstacleTree, RangeSensors};
use crate::sim::core::{Collision, Component, Event, Pose, Rate, State, Stop, UavId, UgvId};
use crate::world::{Obstacle, UgvSpec, World};
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use rapier3d::control::{DynamicRayCastVehicleController, WheelTuning};
use rapier3d::pipeline::QueryPipelineMut;
use rapier3d::prelude::*;
use skyguide_controllers::flight::{QuadState, GRAVITY};
use std::sync::mpsc::{channel, Receiver};

/// Below this height (m) a failed UAV's body is damped to rest (1/s).
const WRECK_DAMPING_HEIGHT: f32 = 1.0;
const WRECK_DAMPING: f32 = 20.0;

/// Handles of everything the simulator steers or watches.
pub struct Bodies {
    pub uavs: Vec<RigidBodyHandle>,
    pub uav_colliders: Vec<ColliderHandle>,
    /// The UGVs by id.
    pub ugvs: Vec<UgvBody>,
    /// The ground slab: the only surface the UGVs' wheels rest on.
    pub ground: ColliderHandle,
}

/// One UGV: its chassis and the ray-cast vehicle controller of its wheels.
pub struct UgvBody {
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    pub vehicle: DynamicRayCastVehicleController,
}

/// UGV chassis height above the ground at rest (m).
pub const UGV_RIDE: f32 = 0.45;

/// Build the physics world. `uav_start` are the initial UAV positions (x, y, z);
/// `mass_factor[i]` scales UAV i's mass and inertia (1 = nominal; missing = 1);
/// `ugv_start[j]` is UGV j's position and heading (the world's `vehicles.ugv_specs()`
/// in order).
pub fn build(
    world: &World,
    uav_start: &[[f64; 3]],
    mass_factor: &[f64],
    ugv_start: &[([f64; 2], f64)],
    dt: f64,
) -> (PhysicsWorld, Bodies) {
    let mut pw = PhysicsWorld::new();
    pw.gravity = Vector::new(0.0, 0.0, -GRAVITY as f32);
    pw.integration_parameters.dt = dt as f32;
    // CCD off: rapier applies it only to a body moving half its thinnest extent in one
    // step (62 m/s for a UAV at 500 Hz); a falling UAV reaches about 11 m/s (decision 076).
    pw.integration_parameters.max_ccd_substeps = 0;
    let ground = insert_scene(&mut pw, world);
    let (uavs, uav_colliders) = insert_uavs(&mut pw, world, uav_start, mass_factor);
    let ugvs = world
        .spec
        .vehicles
        .ugv_specs()
        .iter()
        .zip(ugv_start)
        .map(|(g, &(p, heading))| insert_ugv(&mut pw, g, p, heading))
        .collect();
    (
        pw,
        Bodies {
            uavs,
            uav_colliders,
            ugvs,
            ground,
        },
    )
}

/// The ground (a slab under the map with 100 m of margin, top face at z = 0) and the
/// obstacles, in file order; returns the ground's handle.
fn insert_scene(pw: &mut PhysicsWorld, world: &World) -> ColliderHandle {
    let (w, h) = world.spec.map.size;
    let ground = ColliderBuilder::cuboid(w as f32 / 2.0 + 100.0, h as f32 / 2.0 + 100.0, 0.5)
        .translation(Vector::new(w as f32 / 2.0, h as f32 / 2.0, -0.5))
        .friction(1.0)
        .collision_groups(InteractionGroups::new(
            GROUP_GROUND,
            Group::ALL,
            InteractionTestMode::And,
        ));
    let ground = pw.insert_collider(ground, None);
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
    ground
}

/// The quadrotor bodies at their start positions; `mass_factor[i]` scales UAV i's mass and
/// inertia (missing = 1).
fn insert_uavs(
    pw: &mut PhysicsWorld,
    world: &World,
    uav_start: &[[f64; 3]],
    mass_factor: &[f64],
) -> (Vec<RigidBodyHandle>, Vec<ColliderHandle>) {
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
            // The UGV too: a UAV falling on it (or lying where it drives) is a collision.
            .collision_groups(InteractionGroups::new(
                GROUP_UAV,
                GROUP_OBSTACLE | GROUP_UAV | GROUP_GROUND | GROUP_UGV,
                InteractionTestMode::And,
            ))
            .active_events(ActiveEvents::COLLISION_EVENTS);
        let (bh, ch) = pw.insert(rb, col);
        uavs.push(bh);
        uav_colliders.push(ch);
    }
    (uavs, uav_colliders)
}

/// A UGV chassis and its ray-cast vehicle controller with four wheels.
fn insert_ugv(
    pw: &mut PhysicsWorld,
    g: &UgvSpec,
    ugv_start: [f64; 2],
    ugv_heading: f64,
) -> UgvBody {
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
            GROUP_OBSTACLE | GROUP_GROUND | GROUP_UAV | GROUP_UGV,
            InteractionTestMode::And,
        ))
        .active_events(ActiveEvents::COLLISION_EVENTS);
    let (ugv, collider) = pw.insert(chassis, col);
    let wh = &g.wheels;
    let tuning = WheelTuning {
        suspension_stiffness: wh.suspension_stiffness as f32,
        suspension_damping: wh.suspension_damping as f32,
        friction_slip: wh.friction_slip as f32,
        side_friction_stiffness: wh.side_friction_stiffness as f32,
        ..WheelTuning::default()
    };
    let mut vehicle = DynamicRayCastVehicleController::new(ugv);
    vehicle.index_up_axis = 2;
    vehicle.index_forward_axis = 0;
    let rest = wh.rest_length as f32;
    let radius = wh.radius as f32;
    let ax = hx * UgvSpec::AXLE_FRACTION as f32;
    for (x, y) in [(ax, hy), (ax, -hy), (-ax, hy), (-ax, -hy)] {
        vehicle.add_wheel(
            Vector::new(x, y, -hz),
            -Vector::Z,
            -Vector::Y,
            rest,
            radius,
            &tuning,
        );
    }
    UgvBody {
        body: ugv,
        collider,
        vehicle,
    }
}

/// The physics component: the motors of every UAV (lag, saturation, rotor forces), the
/// wind, the UGVs' wheels, the rapier step, the copy of every body's true state back into
/// the state, and the contact events that are collisions.
pub struct Physics {
    pw: PhysicsWorld,
    bodies: Bodies,
    /// The motors of UAV i (by id).
    actuators: Vec<QuadActuator>,
    wind: Option<Wind>,
    events: Receiver<CollisionEvent>,
    collector: ChannelEventCollector,
    dt: f64,
    /// Range sensors, scanned after the step at their rate, with the obstacles' tree
    /// their rays are cast in (`None`: none carried).
    range: Option<(RangeSensors, ObstacleTree)>,
    /// A bounding-volume tree of the ground alone, for the wheels' ray casts. A wheel
    /// rests on the ground or on nothing (a wheel over a trunk or a box means the chassis
    /// has met it, a collision), so its rays need not descend the broad phase's tree of
    /// every trunk and body. Empty until rapier's first step, as the broad phase is
    /// then: on the first tick the wheels find no ground, as they always have.
    wheel_ground: Bvh,
}

impl Physics {
    /// Take over a built world; `actuators[i]` drives `bodies.uavs[i]`.
    pub fn new(
        pw: PhysicsWorld,
        bodies: Bodies,
        actuators: Vec<QuadActuator>,
        wind: Option<Wind>,
        dt: f64,
    ) -> Self {
        let (tx, events) = channel();
        let (force_tx, _) = channel();
        let (contact_tx, _) = channel();
        Self {
            pw,
            bodies,
            actuators,
            wind,
            events,
            collector: ChannelEventCollector::new(tx, force_tx, contact_tx),
            dt,
            range: None,
            wheel_ground: Bvh::new(),
        }
    }

    /// Carry these range sensors: after each step at their rate, every UAV's sensor scans
    /// from the body's new position and the scans go to `State::scans`.
    pub fn with_range_sensors(mut self, sensors: RangeSensors) -> Self {
        let tree = ObstacleTree::new(&self.pw);
        self.range = Some((sensors, tree));
        self
    }

    /// The rapier world (read-only: for queries such as the range sensors' ray casts).
    pub fn world(&self) -> &PhysicsWorld {
        &self.pw
    }

    /// Every UAV's scan from where its body is now, in id order.
    fn scan(&mut self, state: &mut State) {
        let Some((r, tree)) = self.range.as_mut() else {
            return;
        };
        for ((id, _), (&h, lidar)) in state
            .uavs
            .iter()
            .zip(self.bodies.uavs.iter().zip(r.lidars.iter_mut()))
        {
            let Some(b) = self.pw.bodies.get(h) else {
                continue;
            };
            let p = b.translation();
            let origin = [p.x as f64, p.y as f64, p.z as f64];
            state
                .scans
                .push(cast_scan(&self.pw, &mut *tree, lidar, id.0, origin));
        }
    }

    /// The true state of a UAV body as the state holds it.
    pub fn uav_of(body: &RigidBody) -> (QuadState, Pose) {
        (quad_state(body), pose_of(body))
    }

    /// Copy every body's true state into `state` (UAVs by id, then the UGV).
    pub fn copy_back(&self, state: &mut State) {
        for ((_, u), &h) in state.uavs.iter_mut().zip(&self.bodies.uavs) {
            if let Some(b) = self.pw.bodies.get(h) {
                (u.body, u.pose) = Self::uav_of(b);
            }
        }
        for ((_, g), u) in state.ugvs.iter_mut().zip(&self.bodies.ugvs) {
            let Some(b) = self.pw.bodies.get(u.body) else {
                continue;
            };
            let p = b.translation();
            let fwd = b.position().rotation * Vector::X;
            g.position = [p.x as f64, p.y as f64];
            g.heading = (fwd.y as f64).atan2(fwd.x as f64);
            g.speed = b.linvel().dot(fwd) as f64;
            g.mass = b.mass() as f64;
            g.pose = pose_of(b);
        }
    }

    /// The collision a contact between these colliders is, if any.
    fn classify(&self, a: ColliderHandle, b: ColliderHandle) -> Option<Collision> {
        let uav = |h: ColliderHandle| {
            self.bodies
                .uav_colliders
                .iter()
                .position(|&c| c == h)
                .map(|i| UavId(i as u32))
        };
        let ground = |h: ColliderHandle| {
            self.pw
                .colliders
                .get(h)
                .is_some_and(|c| c.collision_groups().memberships == GROUP_GROUND)
        };
        let ugv = |h: ColliderHandle| {
            self.bodies
                .ugvs
                .iter()
                .position(|u| u.collider == h)
                .map(|j| UgvId(j as u32))
        };
        match (uav(a), uav(b)) {
            (Some(i), Some(j)) => Some(Collision::UavUav(i, j)),
            (Some(i), None) | (None, Some(i)) => Some(if ground(a) || ground(b) {
                Collision::UavGround(i)
            } else if let Some(g) = ugv(a).or(ugv(b)) {
                Collision::UavUgv(i, g)
            } else {
                Collision::UavObstacle(i)
            }),
            (None, None) => match (ugv(a), ugv(b)) {
                (Some(g), Some(h)) => Some(Collision::UgvUgv(g, h)),
                (Some(g), None) | (None, Some(g)) if !(ground(a) || ground(b)) => {
                    Some(Collision::UgvObstacle(g))
                }
                _ => None,
            },
        }
    }
}

impl Component for Physics {
    fn name(&self) -> &str {
        "physics"
    }

    fn rate(&self) -> Rate {
        Rate::EVERY_TICK
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        if let Some(w) = &mut self.wind {
            w.step(self.dt);
        }
        for (((_, u), &h), act) in state
            .uavs
            .iter()
            .zip(&self.bodies.uavs)
            .zip(self.actuators.iter_mut())
        {
            let Some(body) = self.pw.bodies.get_mut(h) else {
                continue;
            };
            act.apply(body, u.rotors, self.dt);
            // A crashed UAV lies where it fell: its ball collider would otherwise roll on
            // across the ground (rapier has no rolling resistance) into the UGV's way.
            if u.failed && body.translation().z < WRECK_DAMPING_HEIGHT {
                body.set_linear_damping(WRECK_DAMPING);
                body.set_angular_damping(WRECK_DAMPING);
            }
            if let Some(w) = &self.wind {
                let v = body.linvel();
                let f = w.force([v.x as f64, v.y as f64]);
                body.add_force(Vector::new(f[0] as f32, f[1] as f32, 0.0), false);
            }
        }
        for ((_, g), u) in state.ugvs.iter().zip(self.bodies.ugvs.iter_mut()) {
            let d = g.drive;
            for (i, w) in u.vehicle.wheels_mut().iter_mut().enumerate() {
                w.engine_force = d.engine_force as f32;
                w.steering = if i < 2 { d.steering as f32 } else { 0.0 };
                w.brake = d.brake as f32;
            }
            let q = QueryPipelineMut {
                dispatcher: self.pw.narrow_phase.query_dispatcher(),
                bvh: &self.wheel_ground,
                bodies: &mut self.pw.bodies,
                colliders: &mut self.pw.colliders,
                filter: QueryFilter::default(),
            };
            u.vehicle.update_vehicle(self.dt as f32, q);
        }
        self.pw.step_with_events(&(), &self.collector);
        if self.wheel_ground.is_empty() {
            let ground = self.bodies.ground;
            let leaf = self.pw.colliders.get(ground).map(|c| {
                let (index, _) = ground.into_raw_parts();
                (index as usize, c.compute_aabb())
            });
            self.wheel_ground = Bvh::from_iter(BvhBuildStrategy::Binned, leaf);
        }
        self.copy_back(state);
        if self
            .range
            .as_ref()
            .is_some_and(|(r, _)| r.rate.due(state.tick))
        {
            self.scan(state);
        }
        while let Ok(ev) = self.events.try_recv() {
            if let CollisionEvent::Started(a, b, _) = ev {
                if let Some(c) = self.classify(a, b) {
                    state.events.push(Event::Collision(c));
                }
            }
        }
        Ok(())
    }
}

fn pose_of(b: &RigidBody) -> Pose {
    let p = b.translation();
    let q = b.position().rotation;
    Pose {
        position: [p.x, p.y, p.z],
        rotation: [q.x, q.y, q.z, q.w],
    }
}
