//! The mission's assembly: [`MissionBuilder`] builds the standard components from their
//! sections of the world file, in stage order, then applies a program's additions and
//! replacements.

use super::start::start_positions;
use super::{Mission, MissionOptions, SimError};
use crate::metrics::Metrics;
use crate::pipeline::MissionSetup;
use crate::replan::Replanner;
use crate::sensing::{Lidar, SensedMap};
use crate::sim::control::{
    BoxedLaw, FormationControl, KnownObstacles, LawRegistry, ObstacleSource, Rebuild,
};
use crate::sim::core::{
    Component, DriveCommand, Fleet, FormationState, Pose, Rate, Scheduler, Stage, State, Uav, Ugv,
    UgvId,
};
use crate::sim::drive::{ConvoySlots, UgvDriver};
use crate::sim::faults::{FaultInjector, FaultMonitor};
use crate::sim::flight::FlightControl;
use crate::sim::observe::{Accumulate, Derive, MissionMonitor};
use crate::sim::physics::disturbance::{mass_factors, Wind};
use crate::sim::physics::quad::{quad_params, QuadActuator};
use crate::sim::physics::range::RangeSensors;
use crate::sim::physics::{self, Physics};
use crate::sim::reference::{FixedPlan, Replanning};
use crate::sim::safety::{SafetyMonitor, SafetyParams};
use crate::sim::sense::mapping::Mapping;
use crate::sim::sense::sensors::Sensing;
use crate::traj::Limits;
use crate::world::{ShapeSpec, UgvSpec};
use skyguide_controllers::drive::{DriveGains, UgvDrive};
use skyguide_controllers::flight::{FlightCommand, FlightController, FlightGains};
use skyguide_controllers::ugv::{UgvGains, UgvGuidance};
use skyguide_controllers::{FormationRef, V2};
use std::sync::Arc;

pub(super) enum Edit {
    Add(Stage, Box<dyn Component>),
    Replace(Stage, Box<dyn Component>),
}

/// Builds a mission: the standard components, then the program's additions and
/// replacements in the order given.
pub struct MissionBuilder<'a> {
    pub(super) setup: &'a MissionSetup,
    pub(super) opts: &'a MissionOptions,
    pub(super) laws: Option<&'a LawRegistry>,
    pub(super) edits: Vec<Edit>,
}

impl<'a> MissionBuilder<'a> {
    /// Build the formation law from this registry instead of the standard one.
    pub fn laws(mut self, laws: &'a LawRegistry) -> Self {
        self.laws = Some(laws);
        self
    }

    /// Add a component at `stage`, after the components already there.
    pub fn add(mut self, stage: Stage, component: impl Component + 'static) -> Self {
        self.edits.push(Edit::Add(stage, Box::new(component)));
        self
    }

    /// Put a component in place of the components at `stage`.
    pub fn replace(mut self, stage: Stage, component: impl Component + 'static) -> Self {
        self.edits.push(Edit::Replace(stage, Box::new(component)));
        self
    }

    /// Set up the mission: UAVs hovering at altitude around the start, each displaced
    /// from its slot by up to 15 % of the formation radius (seeded), the UGVs at their convoy slots.
    pub fn build(self) -> Result<Mission, SimError> {
        let (setup, opts) = (self.setup, self.opts);
        let s = &setup.world.spec;
        let dt = 1.0 / s.sim.physics_hz as f64;
        let control = Rate::hz(s.sim.control_hz, s.sim.physics_hz);
        let standard;
        let laws = match self.laws {
            Some(l) => l,
            None => {
                standard = LawRegistry::default();
                &standard
            }
        };
        let law = laws.build(&opts.law, &setup.world)?;
        let feedforward = s.control.acceleration_feedforward.then_some(control);
        let plan = FixedPlan::new(
            setup.traj().clone(),
            setup.formation_plan().clone(),
            feedforward,
            s.mission.acquisition_s,
        );
        let r0 = plan.reference(0.0);
        let start = start_positions(setup, &r0, opts.seed)?;
        let flight = FlightController::new(quad_params(&setup.world), FlightGains::default());
        let mut physics = physics_of(setup, opts, &start, &r0, &flight);
        let mut state = initial_state(setup, opts, dt, start.len());
        physics.copy_back(&mut state);
        let mut scheduler = Scheduler::new();
        scheduler.add(Stage::Monitor, Box::new(monitor(setup)));
        physics = add_reference(
            &mut scheduler,
            physics,
            &mut state,
            setup,
            opts,
            plan,
            feedforward,
        );
        let sense = Rate::hz(s.sim.sensor_hz, s.sim.physics_hz);
        let sensing = Sensing::new(&s.sensors, start.len(), opts.seed, sense, dt);
        scheduler.add(Stage::Sense, Box::new(sensing));
        let log = Rate::hz(s.sim.log_hz, s.sim.physics_hz);
        let derive = Derive::new(
            Rate::every(gcd(control.ticks(), log.ticks())),
            setup.world.obstacles.clone(),
        );
        scheduler.add(Stage::Derive, Box::new(derive));
        let faults =
            crate::sim::faults::inject::faults_of(&setup.world.spec, opts.disturbed, opts.seed);
        add_control(
            &mut scheduler,
            setup,
            opts,
            (law, laws),
            control,
            !faults.is_empty(),
        );
        scheduler.add(Stage::Flight, Box::new(FlightControl::new(flight, dt)));
        if !faults.is_empty() {
            let injector = FaultInjector::new(&faults, &state.formation.members);
            scheduler.add(Stage::Flight, Box::new(injector));
        }
        if state.convoy.len() > 1 {
            scheduler.add(Stage::Drive, Box::new(ConvoySlots::new(control)));
        }
        for (j, g) in s.vehicles.ugv_specs().iter().enumerate() {
            let start = state.convoy.slot(j, r0.leader, &r0);
            scheduler.add(Stage::Drive, Box::new(driver(setup, j, g, start, control)));
        }
        scheduler.add(Stage::Metrics, Box::new(Accumulate::new(control)));
        scheduler.add(Stage::Physics, Box::new(physics));
        for e in self.edits {
            match e {
                Edit::Add(stage, c) => scheduler.add(stage, c),
                Edit::Replace(stage, c) => scheduler.replace(stage, c),
            }
        }
        Ok(Mission::assembled(scheduler, state, opts))
    }
}

/// The reference stage: the fixed plan, or with `sensing` the lidars on the physics, the
/// mapping, the replanner and the safety monitor. Returns the physics (with its range
/// sensors when there are any).
fn add_reference(
    scheduler: &mut Scheduler,
    mut physics: Physics,
    state: &mut State,
    setup: &MissionSetup,
    opts: &MissionOptions,
    plan: FixedPlan,
    feedforward: Option<Rate>,
) -> Physics {
    let s = &setup.world.spec;
    let dt = 1.0 / s.sim.physics_hz as f64;
    let n = state.uavs.len();
    match &s.sensing {
        None => scheduler.add(Stage::Reference, Box::new(plan)),
        Some(spec) => {
            let w = &setup.world;
            let lidars = (0..n)
                .map(|i| Lidar::new(spec, opts.seed ^ LIDAR_SEED ^ ((i as u64) << 32)))
                .collect();
            physics = physics.with_range_sensors(RangeSensors {
                lidars,
                rate: Rate::hz(spec.rate_hz, s.sim.physics_hz),
            });
            let map = &setup.problem.map;
            state.sensed = Some(SensedMap::with_model(
                map.nx,
                map.ny,
                map.cell,
                s.planner.r_f,
                spec.occupancy,
            ));
            scheduler.add(Stage::Map, Box::new(Mapping));
            let replanning = Replanning::new(
                Replanner::new(w, spec.horizon_m),
                setup.traj().clone(),
                setup.formation_plan().clone(),
                s.planner.replan_hz,
                s.sim.physics_hz,
                feedforward,
                s.planner.d_min,
            )
            .acquiring_for(s.mission.acquisition_s)
            .braking_after(s.planner.replan_brake_s);
            scheduler.add(Stage::Reference, Box::new(replanning));
            let params = SafetyParams {
                horizon_s: spec.safety_horizon_s,
                reach_stops: spec.safety_reach_stops,
                margin_m: spec.safety_margin_m,
                centre_clearance: s.planner.d_min,
                slot_clearance: (0.5 * s.planner.d_min).max(2.0 * s.vehicles.uav.radius),
                limits: Limits::of(&s.planner),
            };
            let rate = Rate::hz(spec.safety_hz, s.sim.physics_hz);
            scheduler.add(
                Stage::Safety,
                Box::new(SafetyMonitor::new(rate, dt, params)),
            );
        }
    }
    physics
}

/// The control stage: with faults, the fault monitor before the law and the law rebuilt
/// whenever the monitor rebuilds the formation.
fn add_control(
    scheduler: &mut Scheduler,
    setup: &MissionSetup,
    opts: &MissionOptions,
    (law, laws): (BoxedLaw, &LawRegistry),
    control: Rate,
    faults: bool,
) {
    let w = &setup.world;
    let source = match w.spec.sensing {
        Some(_) => ObstacleSource::Sensed,
        None => ObstacleSource::Known(KnownObstacles::new(w.obstacles.clone())),
    };
    let mut control_law = FormationControl::new(law, control).sensing_obstacles(source);
    if faults {
        let spec = &setup.world.spec;
        let monitor = FaultMonitor::new(control, spec.mission.altitude, spec.fault_monitor.clone())
            .keeping_slots(spec.formation.shape != ShapeSpec::Polygon);
        scheduler.add(Stage::Control, Box::new(monitor));
        control_law = control_law.rebuilding(Rebuild {
            registry: laws.clone(),
            name: opts.law.clone(),
            world: Arc::new(setup.world.clone()),
        });
    }
    scheduler.add(Stage::Control, Box::new(control_law));
}

/// Mixed into the mission seed for the range sensors' noise streams.
const LIDAR_SEED: u64 = 0x11da_5eed;

/// The rapier world with the UAVs at `start` and the UGVs at their convoy slots, their
/// motors, and (with `opts.disturbed`) the world's mass perturbation and wind.
fn physics_of(
    setup: &MissionSetup,
    opts: &MissionOptions,
    start: &[[f64; 3]],
    r0: &FormationRef,
    flight: &FlightController,
) -> Physics {
    let w = &setup.world;
    let s = &w.spec;
    let dt = 1.0 / s.sim.physics_hz as f64;
    let n = start.len();
    let mc = s.montecarlo.as_ref().filter(|_| opts.disturbed);
    let factors = mc.map_or_else(
        || vec![1.0; n],
        |m| mass_factors(m.mass_perturbation, n, opts.seed),
    );
    let wind = mc
        .and_then(|m| m.wind.as_ref())
        .map(|spec| Wind::new(spec, opts.seed));
    let convoy = w.convoy();
    let ugvs: Vec<_> = (0..convoy.len())
        .map(|j| (convoy.slot(j, r0.leader, r0), r0.heading))
        .collect();
    let (pw, bodies) = physics::build(w, start, &factors, &ugvs, dt);
    let u = &s.vehicles.uav;
    let actuators = (0..n)
        .map(|_| {
            QuadActuator::new(
                flight.mixer,
                u.motor_tau,
                u.rotor_thrust_max,
                u.rotor_inertia,
                flight.hover_rotor_thrust(),
            )
        })
        .collect();
    Physics::new(pw, bodies, actuators, wind, dt)
}

/// The mission monitor of the world's `mission` and `sim.time_limit`.
fn monitor(setup: &MissionSetup) -> MissionMonitor {
    let s = &setup.world.spec;
    let m = MissionMonitor::new(
        [s.mission.goal.0, s.mission.goal.1],
        s.mission.goal_tolerance,
        s.sim.time_limit,
    );
    if s.sim.stop_on_collision {
        m
    } else {
        m.flying_through_collisions()
    }
}

/// UGV `j`'s driver from the world's `vehicles.ugv_specs()[j]` (its `drive` tuning), its
/// estimate starting at `start`.
fn driver(setup: &MissionSetup, j: usize, g: &UgvSpec, start: V2, rate: Rate) -> UgvDriver {
    let s = &setup.world.spec;
    let d = &g.drive;
    let guidance = UgvGuidance::new(UgvGains {
        kp: d.kp,
        ki: d.ki,
        kd: d.kd,
        k_steer: d.k_steer,
        max_speed: g.max_speed,
        max_steer: g.max_steer,
        i_max: d.i_max,
        max_reverse: d.max_reverse,
        error_tau: d.error_tau,
        lookahead_s: d.lookahead_s,
        lookahead_m: d.lookahead_m,
        park_enter_m: d.park_enter_m,
        park_exit_m: d.park_exit_m,
    });
    let gains = DriveGains {
        speed_gain: d.speed_gain,
        accel_max: d.accel_max,
        hold_brake: d.hold_brake,
        wreck_clear_m: d.wreck_clear_m,
        wreck_ahead_m: d.wreck_ahead_m,
        wreck_push: d.wreck_push,
        wreck_avoid_m: d.wreck_avoid_m,
        spacing_push: d.spacing_push,
        in_line_deg: d.in_line_deg,
        in_line_closing: d.in_line_closing,
        guard_horizon_s: d.guard_horizon_s,
        guard_back_s: d.guard_back_s,
        guard_margin_m: d.guard_margin_m,
        obstacle_sense_m: d.obstacle_sense_m,
        obstacle_avoid_m: d.obstacle_avoid_m,
    };
    // Two chassis may touch when their centres are two half-diagonals apart.
    let contact = 2.0
        * s.vehicles
            .ugv_specs()
            .iter()
            .map(|g| g.body_radius())
            .fold(0.0, f64::max);
    let period = rate.ticks() as f64 * (1.0 / s.sim.physics_hz as f64);
    let law = UgvDrive::new(guidance, gains, start, period, contact, g.wheelbase());
    let driver = UgvDriver::new(UgvId(j as u32), law, rate);
    if d.obstacle_avoid_m > 0.0 && d.obstacle_sense_m > 0.0 {
        driver.with_obstacle_sensor(KnownObstacles::new(setup.world.obstacles.clone()))
    } else {
        driver
    }
}

/// The state before the first tick: every UAV a formation member, in slot order, one
/// UGV; the physics fills in the bodies.
fn initial_state(setup: &MissionSetup, opts: &MissionOptions, dt: f64, n: usize) -> State {
    let s = &setup.world.spec;
    let mut uavs = Fleet::default();
    let members = (0..n)
        .map(|_| {
            uavs.insert(Uav {
                body: Default::default(),
                pose: Pose::default(),
                measured: [0.0; 2],
                command: FlightCommand {
                    altitude: s.mission.altitude,
                    ..FlightCommand::default()
                },
                rotors: [0.0; 4],
                broadcasting: true,
                sensor_dropout: false,
                measured_altitude: s.mission.altitude,
                failed: false,
            })
        })
        .collect();
    let convoy = setup.world.convoy();
    let mut ugvs = Fleet::default();
    for _ in 0..convoy.len() {
        ugvs.insert(Ugv {
            position: [0.0; 2],
            heading: 0.0,
            speed: 0.0,
            mass: 0.0,
            pose: Pose::default(),
            drive: DriveCommand::default(),
            estimate: [0.0; 2],
        });
    }
    let formation = FormationState {
        template: setup.world.formation.clone(),
        members,
        r_max: s.formation.r_max,
        version: 0,
    };
    let mut state = State::new(dt, formation, convoy, Metrics::new(opts.keep_samples));
    state.uavs = uavs;
    state.ugvs = ugvs;
    state
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}
