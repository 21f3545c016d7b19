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
//! | Drive | [`ConvoySlots`] (with several UGVs), then [`UgvDriver`], one per UGV | `sim.control_hz` | `vehicles.ugv`, `vehicles.ugvs`, `vehicles.convoy` |
//! | Metrics | [`Accumulate`] | `sim.control_hz` | — |
//! | Log | a recorder, when one is added | `sim.log_hz` | — |
//! | Physics | [`Physics`] (motors, wind, rapier, copy back; the range scans at `sensing.rate_hz`) | `sim.physics_hz` | `vehicles`, `montecarlo`, `sensing` |

pub mod builder;
pub mod start;

pub use builder::MissionBuilder;

use crate::metrics::MissionNumbers;
use crate::pipeline::MissionSetup;
use crate::sim::control::LawError;
use crate::sim::core::{Component, ComponentError, Failure, Scheduler, Stage, State, Stop};
use crate::sim::observe::{MissionResult, UgvResult};
use start::StartError;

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

    /// The mission of a built scheduler and state.
    pub(super) fn assembled(scheduler: Scheduler, state: State, opts: &MissionOptions) -> Self {
        Self {
            scheduler,
            state,
            law: opts.law.clone(),
            seed: opts.seed,
            stop: None,
            finished: false,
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
        let (gmae_t, fse_t) = (m.tracking.gmae(), m.tracking.fse());
        let window = m.tracking.ticks() > 0;
        let tracking = |v: f64| if window { v } else { f64::NAN };
        // A mission that flew on through collisions failed on its first.
        let failure = match stop {
            Stop::GoalReached => self
                .state
                .collisions
                .first()
                .map(|&c| Failure::Collision(c)),
            Stop::Failed(f) => Some(f.clone()),
        };
        MissionResult {
            reached_goal: matches!(stop, Stop::GoalReached),
            collisions: self.state.collisions.len(),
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
                tracking_gmae_x: tracking(gmae_t[0]),
                tracking_gmae_y: tracking(gmae_t[1]),
                tracking_fse_x: tracking(fse_t[0]),
                tracking_fse_y: tracking(fse_t[1]),
                tracking_size_error_std_m: tracking(m.guidance.tracking_size.std()),
                acquisition_max_error_m: m.guidance.acquisition_max_error,
                brakes: m.replanning.brakes as f64,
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
