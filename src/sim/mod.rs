//! The simulation, in rooms that read as a tick runs. [`core`] is the leaf they build on:
//! the [`State`] keyed by vehicle ids, the fixed-timestep [`Scheduler`] and its
//! [`Component`] trait, the typed stops, the committed plan. Then the components by role,
//! in the order of a tick ([`Stage`]):
//!
//! 1. [`observe`] — the mission monitor ends the mission on what the last tick left;
//! 2. [`sense`] — the sensed map takes in the last range scans; later, the position
//!    sensors measure;
//! 3. [`reference`] — the reference source: a fixed plan or Algorithm 1's replanner;
//! 4. [`safety`] — the committed plan checked against what is known;
//! 5. [`observe`] — the per-tick derived quantities;
//! 6. [`control`] — the formation law by name (and [`faults`]' monitor);
//! 7. [`flight`] — velocity → attitude → rotor thrusts (and [`faults`]' injector);
//! 8. [`drive`] — the UGV drivers;
//! 9. [`observe`] — metrics; a recorder (`log/`) if one is added;
//! 10. [`physics`] — the rapier step and the copy back of the true state.
//!
//! [`mission`] assembles them from a world file.

pub mod control;
pub mod core;
pub mod drive;
pub mod faults;
pub mod flight;
pub mod mission;
pub mod observe;
pub mod physics;
pub mod reference;
pub mod safety;
pub mod sense;

pub use self::core::{
    Collision, Component, ComponentError, Event, Failure, FaultKind, FaultRecord, Fleet, NonFinite,
    PlanKind, PlanReference, PlanRequest, Planning, Rate, Scheduler, Stage, State, Stop, Tick,
    UavId, UgvId,
};
pub use control::{BoxedLaw, LawContext, LawError, LawRegistry};
pub use mission::{Mission, MissionBuilder, MissionOptions, SimError};
pub use observe::{MissionResult, UgvResult};
pub use reference::{FixedPlan, ACQUISITION_S};

use crate::world::World;
use physics::quad;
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
