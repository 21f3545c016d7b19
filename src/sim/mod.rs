//! The simulation: the mission state ([`state`]), the fixed-timestep scheduler and its
//! component trait ([`scheduler`]), the standard components — the fixed plan as the
//! reference source ([`reference`]), the mission monitor ([`outcome`]), the position
//! sensors ([`sensors`]), the formation laws by name ([`laws`]), flight control
//! ([`flight`]), the UGV driver ([`ugv`]), the derived quantities and metrics
//! ([`observe`]), the rapier world and its step ([`physics`], with the rotor-force
//! adapter [`quad`] and the Monte-Carlo [`disturbance`]s) — and the mission that
//! assembles them ([`mission`]).

pub mod disturbance;
pub mod fault_monitor;
pub mod faults;
pub mod flight;
pub mod laws;
pub mod mapping;
pub mod mission;
pub mod observe;
pub mod outcome;
pub mod physics;
pub mod quad;
pub mod range;
pub mod reference;
pub mod replanning;
pub mod safety;
pub mod scheduler;
pub mod sensors;
pub mod start;
pub mod state;
pub mod ugv;

pub use laws::{BoxedLaw, LawContext, LawError, LawRegistry};
pub use mission::{Mission, MissionBuilder, MissionOptions, SimError};
pub use outcome::{Failure, MissionResult, NonFinite, Stop, UgvResult};
pub use reference::{FixedPlan, PlanReference, ACQUISITION_S};
pub use scheduler::{Component, ComponentError, Rate, Scheduler, Stage};
pub use state::{
    Collision, Event, Fleet, PlanKind, PlanRequest, Planning, State, Tick, UavId, UgvId,
};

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
    let (mut pw, bodies) = physics::build(
        world,
        &[start],
        &[1.0],
        &[([start[0] + 5.0, start[1]], 0.0)],
        dt,
    );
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
