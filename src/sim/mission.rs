//! One mission on a fixed-timestep scheduler with an integer tick counter. Each tick runs
//! the stages in a fixed order — sense → plan → control → actuate → physics step →
//! metrics — each at its own rate (a divisor of the physics rate). The same `step()`
//! serves the CLI, tests, benches and Monte-Carlo.

use super::control::{make_law, ControllerKind};
use super::disturbance::{mass_factors, Wind};
use super::physics::{self, Bodies, GROUP_GROUND};
use super::quad::{quad_params, quad_state, QuadActuator};
use super::sensors::{PositionFilter, PositionSensors};
use crate::metrics::{Metrics, MissionResult, Sample};
use crate::traj::{FormationPlan, Trajectory};
use crate::world::World;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;
use skyguide_controllers::apf::{Apf, ApfGains};
use skyguide_controllers::flight::{FlightCommand, FlightController, FlightGains};
use skyguide_controllers::kinematic::FormationLaw;
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::ugv::{trilaterate, UgvGains, UgvGuidance};
use skyguide_controllers::{FormationRef, V2};
use std::sync::mpsc::{channel, Receiver};

/// Largest turn rate of the formation's reference heading (rad/s).
pub const HEADING_RATE_MAX: f64 = 0.25;
/// Sampling step of the reference heading table (s).
const HEADING_DT: f64 = 0.1;

/// The reference heading ψ̃(t): the trajectory heading ψ(t), unwrapped and rate-limited
/// to [`HEADING_RATE_MAX`] (forward pass), sampled every 0.1 s. A sharp turn of T_r at
/// low speed would otherwise ask the whole formation to rotate almost instantly.
fn heading_table(traj: &Trajectory) -> Vec<f64> {
    let n = ((traj.duration() / HEADING_DT).ceil() as usize).max(1);
    let mut out: Vec<f64> = Vec::with_capacity(n + 1);
    let step = HEADING_RATE_MAX * HEADING_DT;
    for k in 0..=n {
        let raw = traj.heading((k as f64 * HEADING_DT).min(traj.duration()));
        match out.last().copied() {
            None => out.push(raw),
            Some(prev) => {
                let mut d = raw - prev;
                d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
                out.push(prev + d.clamp(-step, step));
            }
        }
    }
    out
}

/// Formation acquisition time before the leader starts along T_r (s).
pub const ACQUISITION_S: f64 = 10.0;

/// UGV speed loop gain (1/s).
const UGV_SPEED_GAIN: f64 = 4.0;
/// UGV drive acceleration limit (m/s²).
const UGV_ACCEL_MAX: f64 = 6.0;

/// What can stop a mission from being set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("formation controller: {0}")]
    Control(#[from] skyguide_controllers::ControlError),
}

/// How a mission ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    GoalReached,
    Collision(String),
    TimeLimit,
    NonFinite(String),
    Controller(String),
}

/// Options of a mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionOptions {
    pub controller: ControllerKind,
    pub seed: u64,
    /// Keep every metrics sample (figures, tests) instead of only the sums.
    pub keep_samples: bool,
    /// Apply the world's `montecarlo` disturbances (mass/inertia perturbation, wind),
    /// drawn from `seed`.
    pub disturbed: bool,
}

/// The scheduler's log stage: called after each physics step at the log rate.
pub trait MissionLog {
    fn log(&mut self, mission: &Mission);
}

/// A mission in progress.
pub struct Mission {
    tick: u64,
    dt: f64,
    sensor_every: u64,
    control_every: u64,
    pw: PhysicsWorld,
    bodies: Bodies,
    actuators: Vec<QuadActuator>,
    flight: FlightController,
    law: Box<dyn FormationLaw + Send>,
    sensors: PositionSensors,
    filter: PositionFilter,
    wind: Option<Wind>,
    ugv: UgvGuidance,
    ugv_estimate: V2,
    traj: Trajectory,
    headings: Vec<f64>,
    formation: FormationPlan,
    slots: Vec<V2>,
    r_max: f64,
    altitude: f64,
    goal: V2,
    goal_tolerance: f64,
    time_limit: f64,
    obstacles: Vec<crate::world::Obstacle>,
    measured: Vec<V2>,
    commands: Vec<V2>,
    /// Reference acceleration of each UAV's slot, held between control steps (zero when
    /// `control.acceleration_feedforward` is off).
    feedforward: Vec<V2>,
    feedforward_on: bool,
    events: Receiver<CollisionEvent>,
    collector: ChannelEventCollector,
    pub metrics: Metrics,
    log_every: u64,
    sink: Option<Box<dyn MissionLog + Send>>,
    pub collisions: usize,
    pub controller: ControllerKind,
    pub seed: u64,
}

impl Mission {
    /// Set up the mission: UAVs hovering at altitude around the start, each displaced
    /// from its slot by up to 15 % of the formation radius (seeded), the UGV at the start.
    pub fn new(
        world: &World,
        traj: Trajectory,
        formation: FormationPlan,
        opts: MissionOptions,
    ) -> Result<Self, SimError> {
        let s = &world.spec;
        let dt = 1.0 / s.sim.physics_hz as f64;
        let slots: Vec<V2> = world.formation.slots[1..].to_vec();
        let r0 = FormationRef {
            leader: traj.position(0.0),
            heading: heading_table(&traj).first().copied().unwrap_or(0.0),
            scale: formation.scale_at(0.0),
            ..FormationRef::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x005e_ed0f_1417);
        let amp = 0.15 * s.formation.r_max * r0.scale;
        let start: Vec<[f64; 3]> = slots
            .iter()
            .map(|c| {
                let p = r0.slot(*c);
                [
                    p[0] + rng.random_range(-amp..=amp),
                    p[1] + rng.random_range(-amp..=amp),
                    s.mission.altitude,
                ]
            })
            .collect();
        let mc = world.spec.montecarlo.as_ref().filter(|_| opts.disturbed);
        let factors = mc.map_or_else(
            || vec![1.0; slots.len()],
            |m| mass_factors(m.mass_perturbation, slots.len(), opts.seed),
        );
        let wind = mc
            .and_then(|m| m.wind.as_ref())
            .map(|w| Wind::new(w, opts.seed));
        let (pw, bodies) = physics::build(world, &start, &factors, r0.leader, r0.heading, dt);
        let u = &s.vehicles.uav;
        let flight = FlightController::new(quad_params(world), FlightGains::default());
        let actuators = (0..slots.len())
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
        let rgc = Rgc::new(
            world.formation.clone(),
            RgcGains {
                k_v: s.control.rgc_k_v,
                k_heading: s.control.rgc_k_heading,
                u_max: 2.0 * s.planner.v_max,
            },
            RgcForm::Pseudoinverse,
        )?;
        let apf = Apf::new(
            world.formation.clone(),
            ApfGains {
                u_max: 2.0 * s.planner.v_max,
                k_att: s.control.apf_k_att,
                ..ApfGains::default()
            },
        )?;
        let law = make_law(opts.controller, rgc, apf, world.obstacles.clone());
        let sn = &s.sensors;
        let sensors =
            PositionSensors::new(slots.len(), sn.sigma_s, sn.sigma_eps2, sn.beta, opts.seed);
        let g = &s.vehicles.ugv;
        let ugv = UgvGuidance::new(UgvGains {
            max_speed: g.max_speed,
            max_steer: g.max_steer,
            ..UgvGains::default()
        });
        let (tx, rx) = channel();
        let (ftx, _) = channel();
        let (ttx, _) = channel();
        let n = slots.len();
        Ok(Self {
            tick: 0,
            dt,
            sensor_every: (s.sim.physics_hz / s.sim.sensor_hz) as u64,
            control_every: (s.sim.physics_hz / s.sim.control_hz) as u64,
            pw,
            bodies,
            actuators,
            flight,
            law,
            sensors,
            filter: PositionFilter::new(n, sn.filter_tau_s),
            wind,
            ugv,
            ugv_estimate: r0.leader,
            headings: heading_table(&traj),
            traj,
            formation,
            slots,
            r_max: s.formation.r_max,
            altitude: s.mission.altitude,
            goal: [s.mission.goal.0, s.mission.goal.1],
            goal_tolerance: s.mission.goal_tolerance,
            time_limit: s.sim.time_limit,
            obstacles: world.obstacles.clone(),
            measured: vec![[0.0; 2]; n],
            commands: vec![[0.0; 2]; n],
            feedforward: vec![[0.0; 2]; n],
            feedforward_on: world.spec.control.acceleration_feedforward,
            events: rx,
            collector: ChannelEventCollector::new(tx, ftx, ttx),
            metrics: Metrics::new(opts.keep_samples),
            log_every: (s.sim.physics_hz / s.sim.log_hz) as u64,
            sink: None,
            collisions: 0,
            controller: opts.controller,
            seed: opts.seed,
        })
    }

    /// Attach the log stage (e.g. a rerun recorder).
    pub fn set_log(&mut self, sink: Box<dyn MissionLog + Send>) {
        self.sink = Some(sink);
    }

    /// Detach the log stage (a recorder finishes its file when dropped).
    pub fn take_log(&mut self) -> Option<Box<dyn MissionLog + Send>> {
        self.sink.take()
    }

    /// UAV poses: position (x, y, z) and attitude quaternion (x, y, z, w).
    pub fn uav_poses(&self) -> Vec<([f32; 3], [f32; 4])> {
        self.bodies
            .uavs
            .iter()
            .map(|&h| pose_of(&self.pw.bodies[h]))
            .collect()
    }

    /// UGV pose: position and attitude quaternion (x, y, z, w).
    pub fn ugv_pose3(&self) -> ([f32; 3], [f32; 4]) {
        pose_of(&self.pw.bodies[self.bodies.ugv])
    }

    /// Latest noisy position measurements.
    pub fn measured(&self) -> &[V2] {
        &self.measured
    }

    /// Template slot offsets c_i of the followers.
    pub fn slots(&self) -> &[V2] {
        &self.slots
    }

    /// UGV centre to the nearest obstacle surface.
    pub fn ugv_clearance(&self) -> f64 {
        let (p, _) = self.ugv_pose();
        self.obstacles
            .iter()
            .map(|o| o.signed_distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// Full-size formation radius r_max.
    pub fn r_max(&self) -> f64 {
        self.r_max
    }

    /// Duration of T_r (s); the leader starts along it at ACQUISITION_S.
    pub fn trajectory_duration(&self) -> f64 {
        self.traj.duration()
    }

    /// Simulated time (s) from the integer tick counter.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.dt
    }

    /// The reference at simulated time t: held at T_r(0) during acquisition and at the
    /// trajectory's end point after it. Heading
    /// and turn rate come from the rate-limited heading table (ω is its slope), the
    /// same for every controller and for the metrics.
    pub fn reference(&self, t: f64) -> FormationRef {
        let tr = (t - ACQUISITION_S).max(0.0);
        // The leader moves along T_r between acquisition and the trajectory's end; before
        // and after it the reference is at rest (no turn or size rate either).
        let moving = t > ACQUISITION_S && tr < self.traj.duration();
        let v = if moving {
            self.traj.velocity(tr)
        } else {
            [0.0; 2]
        };
        let u = (tr / HEADING_DT).min((self.headings.len().saturating_sub(1)) as f64);
        let i = (u.floor() as usize).min(self.headings.len().saturating_sub(2));
        let j = (i + 1).min(self.headings.len().saturating_sub(1));
        let (hi, hj) = (
            self.headings.get(i).copied().unwrap_or(0.0),
            self.headings.get(j).copied().unwrap_or(0.0),
        );
        let f = (u - i as f64).clamp(0.0, 1.0);
        FormationRef {
            leader: self.traj.position(tr),
            velocity: v,
            omega: if moving && j > i {
                (hj - hi) / HEADING_DT
            } else {
                0.0
            },
            heading: hi + f * (hj - hi),
            scale: self.formation.scale_at(tr),
            scale_rate: if moving {
                self.formation.rate_at(tr)
            } else {
                0.0
            },
        }
    }

    /// Reference acceleration of every slot at time t, into `self.feedforward`: the
    /// central difference (±0.05 s) of the slot velocity v_0 + ω × F_r·Rot(ψ)·c + Ḟ_r·Rot(ψ)·c,
    /// which smooths the steps of the piecewise-linear heading table. Plan data only: no
    /// measurement enters it, so it is the same for every law.
    fn slot_accelerations(&mut self, t: f64) {
        const H: f64 = 0.05;
        let (t0, t1) = ((t - H).max(0.0), t + H);
        let (r0, r1) = (self.reference(t0), self.reference(t1));
        for (a, &c) in self.feedforward.iter_mut().zip(&self.slots) {
            let (v0, v1) = (r0.slot_velocity(c), r1.slot_velocity(c));
            *a = [(v1[0] - v0[0]) / (t1 - t0), (v1[1] - v0[1]) / (t1 - t0)];
            if !(a[0].is_finite() && a[1].is_finite()) {
                *a = [0.0; 2];
            }
        }
    }

    /// True horizontal UAV positions.
    pub fn uav_positions(&self) -> Vec<V2> {
        self.uav_horizontal(|b| b.translation())
    }

    /// True horizontal velocities of the UAVs (what the flight controllers also use).
    pub fn uav_velocities(&self) -> Vec<V2> {
        self.uav_horizontal(|b| b.linvel())
    }

    /// The horizontal part of one vector of every UAV body, in body order.
    fn uav_horizontal(&self, of: impl Fn(&RigidBody) -> Vector) -> Vec<V2> {
        self.bodies
            .uavs
            .iter()
            .map(|&h| {
                let v = of(&self.pw.bodies[h]);
                [v.x as f64, v.y as f64]
            })
            .collect()
    }

    /// Flight state of UAV `i` (true).
    pub fn uav_state(&self, i: usize) -> Option<skyguide_controllers::flight::QuadState> {
        self.bodies
            .uavs
            .get(i)
            .map(|&h| quad_state(&self.pw.bodies[h]))
    }

    /// UGV speed along its heading.
    pub fn ugv_speed(&self) -> f64 {
        let b = &self.pw.bodies[self.bodies.ugv];
        b.linvel().dot(b.position().rotation * Vector::X) as f64
    }

    /// Altitude of UAV `i`.
    pub fn uav_z(&self, i: usize) -> f64 {
        self.bodies
            .uavs
            .get(i)
            .map_or(f64::NAN, |&h| self.pw.bodies[h].translation().z as f64)
    }

    /// UGV position and heading.
    pub fn ugv_pose(&self) -> (V2, f64) {
        let b = &self.pw.bodies[self.bodies.ugv];
        let p = b.translation();
        let fwd = b.position().rotation * Vector::X;
        ([p.x as f64, p.y as f64], (fwd.y as f64).atan2(fwd.x as f64))
    }

    /// One physics tick with the stages due at it. `Some(stop)` ends the mission.
    pub fn step(&mut self) -> Option<Stop> {
        let t = self.time();
        let r = self.reference(t);
        let truth = self.uav_positions();
        // sense
        if self.tick.is_multiple_of(self.sensor_every) {
            self.sensors.measure(&truth, &mut self.measured);
            if self.filter.active() {
                let velocities = self.uav_velocities();
                let sdt = self.sensor_every as f64 * self.dt;
                self.filter.update(&mut self.measured, &velocities, sdt);
            }
        }
        // control (formation law on measurements, UGV guidance)
        if self.tick.is_multiple_of(self.control_every) {
            if let Err(e) = self.law.step(&self.measured, &r, &mut self.commands) {
                return Some(Stop::Controller(e.to_string()));
            }
            if self.feedforward_on {
                self.slot_accelerations(t);
            }
            let cdt = self.control_every as f64 * self.dt;
            let (ugv_p, ugv_heading) = self.ugv_pose();
            let ranges: Vec<f64> = truth
                .iter()
                .map(|q| (q[0] - ugv_p[0]).hypot(q[1] - ugv_p[1]))
                .collect();
            if let Some(est) = trilaterate(&self.measured, &ranges) {
                self.ugv_estimate = est;
            }
            let n = self.measured.len() as f64;
            let centre = [
                self.measured.iter().map(|m| m[0]).sum::<f64>() / n,
                self.measured.iter().map(|m| m[1]).sum::<f64>() / n,
            ];
            let cmd = self
                .ugv
                .step(self.ugv_estimate, ugv_heading, centre, r.velocity, cdt);
            let b = &self.pw.bodies[self.bodies.ugv];
            let fwd = b.position().rotation * Vector::X;
            let speed = b.linvel().dot(fwd) as f64;
            let mass = b.mass() as f64;
            // Speed loop with the drive's acceleration limit: a sharper loop or a higher
            // limit lifts the chassis' nose (the drive force acts below its centre of mass).
            let force = (UGV_SPEED_GAIN * mass * (cmd.speed - speed))
                .clamp(-UGV_ACCEL_MAX * mass, UGV_ACCEL_MAX * mass);
            for (i, w) in self.bodies.vehicle.wheels_mut().iter_mut().enumerate() {
                w.engine_force = (force / 4.0) as f32;
                w.steering = if i < 2 { cmd.steer as f32 } else { 0.0 };
                w.brake = if cmd.speed.abs() < 0.05 && speed.abs() < 0.2 {
                    5.0
                } else {
                    0.0
                };
            }
            self.record_metrics(t, &r, &truth, ugv_p);
        }
        // actuate: flight controllers at the physics rate, then the wind.
        if let Some(w) = &mut self.wind {
            w.step(self.dt);
        }
        for (k, (&h, act)) in self
            .bodies
            .uavs
            .iter()
            .zip(self.actuators.iter_mut())
            .enumerate()
        {
            let body = &mut self.pw.bodies[h];
            let st = quad_state(body);
            if !(st.position.iter().all(|v| v.is_finite())) {
                return Some(Stop::NonFinite(format!("UAV {k} state")));
            }
            let cmd = FlightCommand {
                velocity: self.commands[k],
                acceleration: self.feedforward.get(k).copied().unwrap_or([0.0; 2]),
                altitude: self.altitude,
                yaw: 0.0,
            };
            let thrusts = self.flight.rotor_thrusts(&st, &cmd);
            act.apply(body, thrusts, self.dt);
            if let Some(w) = &self.wind {
                let v = body.linvel();
                let f = w.force([v.x as f64, v.y as f64]);
                body.add_force(Vector::new(f[0] as f32, f[1] as f32, 0.0), false);
            }
        }
        let q = self.pw.broad_phase.as_query_pipeline_mut(
            self.pw.narrow_phase.query_dispatcher(),
            &mut self.pw.bodies,
            &mut self.pw.colliders,
            QueryFilter::exclude_dynamic().exclude_rigid_body(self.bodies.ugv),
        );
        self.bodies.vehicle.update_vehicle(self.dt as f32, q);
        // physics step
        self.pw.step_with_events(&(), &self.collector);
        self.tick += 1;
        // log
        if self.tick.is_multiple_of(self.log_every) {
            if let Some(mut sink) = self.sink.take() {
                sink.log(self);
                self.sink = Some(sink);
            }
        }
        // metrics: collisions from contact events.
        while let Ok(ev) = self.events.try_recv() {
            if let CollisionEvent::Started(a, b, _) = ev {
                if let Some(what) = self.classify(a, b) {
                    self.collisions += 1;
                    return Some(Stop::Collision(what));
                }
            }
        }
        let tr = t - ACQUISITION_S;
        if tr >= self.traj.duration() {
            let (ugv_p, _) = self.ugv_pose();
            let c = truth.iter().fold([0.0, 0.0], |a, p| {
                [
                    a[0] + p[0] / truth.len() as f64,
                    a[1] + p[1] / truth.len() as f64,
                ]
            });
            let near =
                |p: V2| (p[0] - self.goal[0]).hypot(p[1] - self.goal[1]) <= self.goal_tolerance;
            if near(ugv_p) && near(c) {
                return Some(Stop::GoalReached);
            }
        }
        if self.time() >= self.time_limit {
            return Some(Stop::TimeLimit);
        }
        None
    }

    /// Name the pair if a contact between these colliders is a collision.
    fn classify(&self, a: ColliderHandle, b: ColliderHandle) -> Option<String> {
        let uav = |h: ColliderHandle| self.bodies.uav_colliders.iter().position(|&c| c == h);
        let ground = |h: ColliderHandle| {
            self.pw
                .colliders
                .get(h)
                .is_some_and(|c| c.collision_groups().memberships == GROUP_GROUND)
        };
        let ugv = |h: ColliderHandle| h == self.bodies.ugv_collider;
        match (uav(a), uav(b)) {
            (Some(i), Some(j)) => Some(format!("UAV {i} hit UAV {j}")),
            (Some(i), None) | (None, Some(i)) => Some(if ground(a) || ground(b) {
                format!("UAV {i} hit the ground")
            } else {
                format!("UAV {i} hit an obstacle")
            }),
            (None, None) if (ugv(a) || ugv(b)) && !(ground(a) || ground(b)) => {
                Some("UGV hit an obstacle".into())
            }
            _ => None,
        }
    }

    fn record_metrics(&mut self, t: f64, r: &FormationRef, truth: &[V2], ugv_p: V2) {
        let after = t >= ACQUISITION_S;
        let errors: Vec<V2> = truth
            .iter()
            .zip(&self.slots)
            .map(|(p, c)| {
                let s = r.slot(*c);
                [p[0] - s[0], p[1] - s[1]]
            })
            .collect();
        if after {
            self.metrics.record_errors(&errors);
        }
        let actual = truth
            .iter()
            .map(|p| (p[0] - r.leader[0]).hypot(p[1] - r.leader[1]))
            .sum::<f64>()
            / truth.len().max(1) as f64;
        let clearance = self
            .obstacles
            .iter()
            .map(|o| o.signed_distance(ugv_p))
            .fold(f64::INFINITY, f64::min);
        let (mut sn, mut cs) = (0.0, 0.0);
        for (p, c) in truth.iter().zip(&self.slots) {
            let want = skyguide_controllers::rotate(*c, r.heading);
            let have = [p[0] - r.leader[0], p[1] - r.leader[1]];
            sn += want[0] * have[1] - want[1] * have[0];
            cs += want[0] * have[0] + want[1] * have[1];
        }
        let slots: Vec<V2> = self.slots.iter().map(|c| r.slot(*c)).collect();
        self.metrics.record(
            Sample {
                t,
                ideal_size: r.scale * self.r_max,
                actual_size: actual,
                ugv_clearance: clearance,
                rotation: sn.atan2(cs),
                after_acquisition: after,
                leader: r.leader,
                uavs: if self.metrics.keep_samples {
                    truth.to_vec()
                } else {
                    Vec::new()
                },
                measured: if self.metrics.keep_samples {
                    self.measured.clone()
                } else {
                    Vec::new()
                },
                slots: if self.metrics.keep_samples {
                    slots
                } else {
                    Vec::new()
                },
                ugv: ugv_p,
            },
            after,
        );
    }

    /// Run to the end and summarise.
    pub fn run(&mut self) -> MissionResult {
        let wall = std::time::Instant::now();
        let stop = loop {
            if let Some(s) = self.step() {
                break s;
            }
        };
        let sim_t = self.time();
        let rtf = sim_t / wall.elapsed().as_secs_f64().max(1e-9);
        self.result(&stop, rtf)
    }

    /// The result for a given stop.
    pub fn result(&self, stop: &Stop, real_time_factor: f64) -> MissionResult {
        let g = self.metrics.gmae();
        let f = self.metrics.fse();
        let failure = match stop {
            Stop::GoalReached => None,
            Stop::Collision(w) => Some(format!("collision: {w}")),
            Stop::TimeLimit => Some(format!(
                "time limit of {} s reached before the goal",
                self.time_limit
            )),
            Stop::NonFinite(w) => Some(format!("non-finite {w}")),
            Stop::Controller(w) => Some(format!("controller: {w}")),
        };
        MissionResult {
            reached_goal: matches!(stop, Stop::GoalReached),
            collisions: self.collisions,
            gmae_x: g[0],
            gmae_y: g[1],
            fse_x: f[0],
            fse_y: f[1],
            ugv_min_clearance_m: self.metrics.ugv_min_clearance,
            mission_time_s: self.time(),
            real_time_factor,
            controller: self.controller.name().to_string(),
            seed: self.seed,
            rotation_drift_deg: self.metrics.rotation_drift_deg(),
            failure,
        }
    }
}

fn pose_of(b: &RigidBody) -> ([f32; 3], [f32; 4]) {
    let p = b.translation();
    let q = b.position().rotation;
    ([p.x, p.y, p.z], [q.x, q.y, q.z, q.w])
}
