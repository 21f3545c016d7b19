//! One mission: the standard components built from their sections of the world file, on
//! the scheduler, around one [`State`]. A program changes what flies by adding or
//! replacing components at a [`Stage`] ([`MissionBuilder`]) and by registering formation
//! laws ([`LawRegistry`]); the loop itself never changes.
//!
//! | stage | component | rate | world section |
//! |---|---|---|---|
//! | Monitor | [`MissionMonitor`] (collisions, goal, time limit) | physics | `mission`, `sim.time_limit` |
//! | Map | [`Mapping`] (scans into the sensed map and its F_o), with `sensing` only | physics | `sensing` |
//! | Reference | [`FixedPlan`] (T_r, F_r, heading; slot feed-forward), or with `sensing` the [`Replanning`] replanner | physics | the plan, `control.acceleration_feedforward`, `planner.replan_hz` |
//! | Safety | [`SafetyMonitor`], with `sensing` only | `sensing.safety_hz` | `sensing` |
//! | Sense | [`Sensing`] (noise, position filter) | `sim.sensor_hz` | `sensors` |
//! | Derive | [`Derive`] (slot errors, sizes, clearance) | gcd of control and log | — |
//! | Control | [`FormationControl`] (the law by name) | `sim.control_hz` | `control` |
//! | Flight | [`FlightControl`] | physics | `vehicles.uav` |
//! | Drive | [`UgvDriver`], one per UGV | `sim.control_hz` | `vehicles.ugv`, `vehicles.ugvs`, `vehicles.convoy` |
//! | Metrics | [`Accumulate`] | `sim.control_hz` | — |
//! | Log | a recorder, when one is added | `sim.log_hz` | — |
//! | Physics | [`Physics`] (motors, wind, rapier, copy back; the range scans at `sensing.rate_hz`) | `sim.physics_hz` | `vehicles`, `montecarlo`, `sensing` |

use super::disturbance::{mass_factors, Wind};
use super::fault_monitor::FaultMonitor;
use super::faults::FaultInjector;
use super::flight::FlightControl;
use super::laws::{FormationControl, LawError, LawRegistry, Rebuild};
use super::mapping::Mapping;
use super::observe::{Accumulate, Derive};
use super::outcome::{Failure, MissionMonitor, MissionResult, Stop, UgvResult};
use super::physics::{self, Physics};
use super::quad::{quad_params, QuadActuator};
use super::range::RangeSensors;
use super::reference::FixedPlan;
use super::replanning::Replanning;
use super::safety::{SafetyMonitor, SafetyParams};
use super::scheduler::{Component, ComponentError, Rate, Scheduler, Stage};
use super::sensors::Sensing;
use super::start::{start_positions, StartError};
use super::state::{DriveCommand, Fleet, FormationState, Pose, Reference, State, Uav, Ugv, UgvId};
use super::ugv::UgvDriver;
use crate::metrics::{Derived, Metrics, MissionNumbers};
use crate::pipeline::MissionSetup;
use crate::replan::Replanner;
use crate::sensing::{Lidar, SensedMap};
use crate::traj::Limits;
use crate::world::UgvSpec;
use skyguide_controllers::flight::{FlightCommand, FlightController, FlightGains};
use skyguide_controllers::ugv::{UgvGains, UgvGuidance};
use skyguide_controllers::{FormationRef, V2};
use std::sync::Arc;

/// What can stop a mission from being set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Law(#[from] LawError),
    #[error(transparent)]
    Start(#[from] StartError),
}

/// Options of a mission.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionOptions {
    /// The formation law, by its registry name.
    pub law: String,
    pub seed: u64,
    /// Keep every metrics sample (figures, tests) instead of only the sums.
    pub keep_samples: bool,
    /// Apply the world's `montecarlo` disturbances (mass/inertia perturbation, wind),
    /// drawn from `seed`.
    pub disturbed: bool,
}

impl MissionOptions {
    /// Law `law`, seed `seed`, sums only, undisturbed.
    pub fn new(law: &str, seed: u64) -> Self {
        Self {
            law: law.to_string(),
            seed,
            keep_samples: false,
            disturbed: false,
        }
    }
}

enum Edit {
    Add(Stage, Box<dyn Component>),
    Replace(Stage, Box<dyn Component>),
}

/// Builds a mission: the standard components, then the program's additions and
/// replacements in the order given.
pub struct MissionBuilder<'a> {
    setup: &'a MissionSetup,
    opts: &'a MissionOptions,
    laws: Option<&'a LawRegistry>,
    edits: Vec<Edit>,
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
        let faults = super::faults::faults_of(&setup.world.spec, opts.disturbed, opts.seed);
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
        Ok(Mission {
            scheduler,
            state,
            law: opts.law.clone(),
            seed: opts.seed,
            stop: None,
            finished: false,
        })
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
            state.sensed = Some(SensedMap::unknown(map.nx, map.ny, map.cell, s.planner.r_f));
            scheduler.add(Stage::Map, Box::new(Mapping));
            let replanning = Replanning::new(
                Replanner::new(w, spec.horizon_m),
                setup.traj().clone(),
                setup.formation_plan().clone(),
                s.planner.replan_hz,
                s.sim.physics_hz,
                feedforward,
                s.planner.d_min,
            );
            scheduler.add(Stage::Reference, Box::new(replanning));
            let params = SafetyParams {
                horizon_s: spec.safety_horizon_s,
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
    (law, laws): (super::laws::BoxedLaw, &LawRegistry),
    control: Rate,
    faults: bool,
) {
    let mut control_law = FormationControl::new(law, control);
    if faults {
        let monitor = FaultMonitor::new(control, setup.world.spec.mission.altitude);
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
    MissionMonitor::new(
        [s.mission.goal.0, s.mission.goal.1],
        s.mission.goal_tolerance,
        s.sim.time_limit,
    )
}

/// UGV `j`'s driver from the world's `vehicles.ugv_specs()[j]`, its estimate starting
/// at `start`.
fn driver(setup: &MissionSetup, j: usize, g: &UgvSpec, start: V2, rate: Rate) -> UgvDriver {
    let s = &setup.world.spec;
    let guidance = UgvGuidance::new(UgvGains {
        max_speed: g.max_speed,
        max_steer: g.max_steer,
        ..UgvGains::default()
    });
    // Two chassis may touch when their centres are two half-diagonals apart.
    let contact = 2.0
        * s.vehicles
            .ugv_specs()
            .iter()
            .map(|g| g.body_radius())
            .fold(0.0, f64::max);
    UgvDriver::with_contact(
        UgvId(j as u32),
        guidance,
        start,
        rate,
        1.0 / s.sim.physics_hz as f64,
        contact,
    )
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
    State {
        tick: 0,
        dt,
        uavs,
        ugvs,
        formation: FormationState {
            template: setup.world.formation.clone(),
            members,
            r_max: s.formation.r_max,
            version: 0,
        },
        reference: Reference::default(),
        derived: Derived::default(),
        metrics: Metrics::new(opts.keep_samples),
        events: Vec::new(),
        scans: Vec::new(),
        mapped_scans: Vec::new(),
        scan_version: 0,
        sensed: None,
        planning: Default::default(),
        faults: Vec::new(),
        wrecks: Vec::new(),
        convoy,
        links_down: Vec::new(),
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// A mission in progress.
pub struct Mission {
    scheduler: Scheduler,
    state: State,
    law: String,
    seed: u64,
    stop: Option<Stop>,
    finished: bool,
}

impl Mission {
    /// The standard mission of `setup` with the options' law and seed.
    pub fn new(setup: &MissionSetup, opts: &MissionOptions) -> Result<Self, SimError> {
        Self::builder(setup, opts).build()
    }

    /// Start from the standard components and change them.
    pub fn builder<'a>(setup: &'a MissionSetup, opts: &'a MissionOptions) -> MissionBuilder<'a> {
        MissionBuilder {
            setup,
            opts,
            laws: None,
            edits: Vec::new(),
        }
    }

    /// The state every component reads and writes.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The kept metrics samples (empty unless the options keep them), moved out.
    pub fn take_samples(&mut self) -> Vec<crate::metrics::Sample> {
        std::mem::take(&mut self.state.metrics.samples)
    }

    /// The components in run order.
    pub fn components(&self) -> impl Iterator<Item = (Stage, &dyn Component)> {
        self.scheduler.components()
    }

    /// Simulated time (s) from the integer tick counter.
    pub fn time(&self) -> f64 {
        self.state.time()
    }

    /// One physics tick with the components due at it; `Err(stop)` once the mission has
    /// ended (and on every call after).
    pub fn step(&mut self) -> Result<(), Stop> {
        if let Some(s) = &self.stop {
            return Err(s.clone());
        }
        self.scheduler.tick(&mut self.state).inspect_err(|s| {
            self.stop = Some(s.clone());
        })
    }

    /// Run to the end and summarise (the finish hooks are not run: see [`Mission::finish`]).
    pub fn run(&mut self) -> MissionResult {
        let wall = std::time::Instant::now();
        let stop = loop {
            if let Err(s) = self.step() {
                break s;
            }
        };
        let rtf = self.time() / wall.elapsed().as_secs_f64().max(1e-9);
        self.result(&stop, rtf)
    }

    /// Run every component's finish hook once (a recorder completes its file): call it
    /// when the mission is over. Dropping an unfinished mission finishes it and prints
    /// an error it cannot return.
    pub fn finish(&mut self) -> Result<(), ComponentError> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        self.scheduler.finish(&self.state)
    }

    /// The result for a given stop.
    pub fn result(&self, stop: &Stop, real_time_factor: f64) -> MissionResult {
        let m = &self.state.metrics;
        let [gmae_x, gmae_y] = m.gmae();
        let [fse_x, fse_y] = m.fse();
        let failure = match stop {
            Stop::GoalReached => None,
            Stop::Failed(f) => Some(f.clone()),
        };
        MissionResult {
            reached_goal: matches!(stop, Stop::GoalReached),
            collisions: usize::from(matches!(failure, Some(Failure::Collision(_)))),
            numbers: MissionNumbers {
                gmae_x,
                gmae_y,
                fse_x,
                fse_y,
                ugv_min_clearance_m: m.ugv_min_clearance,
                mission_time_s: self.time(),
                rotation_drift_deg: m.rotation_drift_deg(),
                distance_flown_m: m.distance_flown,
                replans: m.replanning.replans as f64,
                replan_latency_ms_p50: m.replanning.latency_quantile(0.5),
                replan_latency_ms_p99: m.replanning.latency_quantile(0.99),
                replan_latency_ms_max: m.replanning.latency_quantile(1.0),
                emergency_stops: m.replanning.emergency_stops as f64,
                size_error_std_m: m.guidance.size_error_std(),
                ugv_steering_effort: m.guidance.steering_effort(),
                ugv_energy_j: m.guidance.energy(),
                ugv_inside_fraction: m.guidance.inside_fraction(),
                acquisition_time_s: m.guidance.acquired_at.unwrap_or(self.time()),
                ugv_ugv_min_distance_m: m.ugv_ugv_min_distance,
            },
            ugvs: self.ugv_results(),
            real_time_factor,
            controller: self.law.clone(),
            seed: self.seed,
            failure,
            faults: self.state.faults.clone(),
        }
    }
}

impl Mission {
    /// Each UGV's numbers, in id order.
    fn ugv_results(&self) -> Vec<UgvResult> {
        let m = &self.state.metrics;
        let r = &self.state.reference.now;
        self.state
            .ugvs
            .iter()
            .map(|(id, g)| {
                let j = id.0 as usize;
                let track = m.guidance.ugvs.get(j).cloned().unwrap_or_default();
                let slot = self.state.convoy.slot(j, r.leader, r);
                UgvResult {
                    ugv: id.0,
                    min_clearance_m: m.ugv_min_clearances.get(j).copied().unwrap_or(f64::NAN),
                    inside_fraction: track.inside_fraction(),
                    energy_j: track.energy,
                    steering_effort: track.steering_effort,
                    final_slot_distance_m: (g.position[0] - slot[0]).hypot(g.position[1] - slot[1]),
                }
            })
            .collect()
    }
}

impl Drop for Mission {
    fn drop(&mut self) {
        if let Err(e) = self.finish() {
            eprintln!("error: {e}");
        }
    }
}
