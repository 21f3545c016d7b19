//! The simulation: the rapier world (`physics`), thin adapters from the control laws to
//! the bodies (`quad`, `control`), the sensor model (`sensors`) and the fixed-timestep
//! mission scheduler (`mission`).

pub mod control;
pub mod disturbance;
pub mod mission;
pub mod physics;
pub mod quad;
pub mod sensors;

pub use control::ControllerKind;
pub use mission::{Mission, MissionLog, MissionOptions, SimError, Stop, ACQUISITION_S};

use crate::world::World;
use skyguide_controllers::flight::{FlightCommand, FlightController, FlightGains, QuadState};

/// Fly one quadrotor of the world's type (no formation, no noise) with a command
/// schedule, at the world's physics rate, and return its true state at every step.
/// Used to check the flight controller and the rotor model on their own.
pub fn fly_single(
    world: &World,
    start: [f64; 3],
    command: impl Fn(f64) -> FlightCommand,
    seconds: f64,
) -> Vec<(f64, QuadState)> {
    let dt = 1.0 / world.spec.sim.physics_hz as f64;
    let (mut pw, bodies) =
        physics::build(world, &[start], &[1.0], [start[0] + 5.0, start[1]], 0.0, dt);
    let u = &world.spec.vehicles.uav;
    let fc = FlightController::new(quad::quad_params(world), FlightGains::default());
    let mut act = quad::QuadActuator::new(
        fc.mixer,
        u.motor_tau,
        u.rotor_thrust_max,
        u.rotor_inertia,
        fc.hover_rotor_thrust(),
    );
    let steps = (seconds / dt).round() as usize;
    let mut out = Vec::with_capacity(steps);
    let Some(&h) = bodies.uavs.first() else {
        return out;
    };
    for k in 0..steps {
        let t = k as f64 * dt;
        let body = &mut pw.bodies[h];
        let st = quad::quad_state(body);
        out.push((t, st));
        let f = fc.rotor_thrusts(&st, &command(t));
        act.apply(body, f, dt);
        pw.step();
    }
    out
}
