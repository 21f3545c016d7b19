//! The cores of the Gymnasium environments: a mission whose followers fly the velocity
//! commands of an agent (the `external` law), stepped one control period at a time, with
//! its observation and reward; and a batch of them stepped in parallel without the GIL,
//! resetting as Gymnasium's vector API does by default (next step).

use crate::arrays::vector;
use crate::errors::skyguide_error;
use crate::mission::setup;
use crate::world::PyWorld;
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use skyguide::pipeline::MissionSetup;
use skyguide::sim::{BoxedLaw, Failure, LawRegistry, Mission, MissionOptions, MissionResult, Stop};
use skyguide_controllers::{ControlError, FormationLaw, FormationRef, V2};
use std::sync::{Arc, Mutex};

/// The registry name of the agent's law.
pub const EXTERNAL: &str = "external";

/// The agent's commands, handed to the mission's control component at its next tick.
#[derive(Clone, Default)]
struct Commands(Arc<Mutex<Vec<V2>>>);

/// The law that flies whatever the agent last commanded.
struct External {
    commands: Commands,
}

impl FormationLaw for External {
    fn name(&self) -> &str {
        EXTERNAL
    }

    fn step(
        &mut self,
        followers: &[V2],
        _r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        let c = self.commands.0.lock().map_err(|_| ControlError::External {
            law: EXTERNAL.into(),
            msg: "command buffer poisoned".into(),
        })?;
        if c.len() != followers.len() || out.len() != c.len() {
            return Err(ControlError::External {
                law: EXTERNAL.into(),
                msg: format!("{} commands for {} followers", c.len(), followers.len()),
            });
        }
        out.copy_from_slice(&c);
        Ok(())
    }
}

/// The reward's weights (documented in `skyguide.gym`).
#[derive(Clone, Copy, Debug)]
pub struct RewardWeights {
    pub slot_error: f64,
    pub progress: f64,
    pub collision: f64,
    pub timeout: f64,
}

/// One step's outcome.
#[derive(Clone, Debug, Default)]
pub struct StepOut {
    pub obs: Vec<f64>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    /// Mean slot error (true positions, m) after the step.
    pub slot_error: f64,
    /// Why the mission ended, when it did.
    pub stop: Option<String>,
    /// The mission's result (JSON text of `world --json`) when it ended.
    pub result: Option<String>,
}

/// One environment: a shared set-up, the mission of the current episode and its agent.
pub struct EnvCore {
    setup: Arc<MissionSetup>,
    registry: LawRegistry,
    commands: Commands,
    mission: Option<Mission>,
    followers: usize,
    ticks_per_step: u64,
    u_max: f64,
    max_steps: u64,
    steps: u64,
    weights: RewardWeights,
    last_goal_distance: f64,
    /// The next episode's seed when autoresetting (set by the vector core).
    pub next_seed: u64,
    needs_reset: bool,
}

impl EnvCore {
    pub fn new(setup: Arc<MissionSetup>, weights: RewardWeights, max_steps: Option<u64>) -> Self {
        let commands = Commands::default();
        let mut registry = LawRegistry::empty();
        let c = commands.clone();
        registry.register(EXTERNAL, move |_| -> Result<BoxedLaw, _> {
            Ok(Box::new(External {
                commands: c.clone(),
            }))
        });
        let s = &setup.world.spec.sim;
        let ticks_per_step = u64::from((s.physics_hz / s.control_hz.max(1)).max(1));
        let control_dt = ticks_per_step as f64 / f64::from(s.physics_hz.max(1));
        let limit_steps = (s.time_limit / control_dt).ceil() as u64;
        let followers = setup.world.formation.slots.len().saturating_sub(1);
        let u_max = 2.0 * setup.problem.params.v_max;
        Self {
            setup,
            registry,
            commands,
            mission: None,
            followers,
            ticks_per_step,
            u_max,
            max_steps: max_steps.unwrap_or(limit_steps).min(limit_steps),
            steps: 0,
            weights,
            last_goal_distance: 0.0,
            next_seed: 0,
            needs_reset: true,
        }
    }

    pub fn followers(&self) -> usize {
        self.followers
    }

    pub fn obs_len(&self) -> usize {
        8 * self.followers + 6
    }

    /// Start an episode with mission seed `seed`; returns the first observation.
    pub fn reset(&mut self, seed: u64) -> Result<Vec<f64>, String> {
        let opts = MissionOptions::new(EXTERNAL, seed);
        let mut m = Mission::builder(&self.setup, &opts)
            .laws(&self.registry)
            .build()
            .map_err(|e| e.to_string())?;
        if let Ok(mut c) = self.commands.0.lock() {
            *c = vec![[0.0; 2]; self.followers];
        }
        // One control period with zero commands, so that the first observation is the
        // state the law's first control tick sees (measurements and T_r(t) included)
        // and each step's action applies at the control tick that follows it.
        for _ in 0..self.ticks_per_step {
            if m.step().is_err() {
                break; // the next step() reports the stop
            }
        }
        self.mission = Some(m);
        self.steps = 0;
        self.needs_reset = false;
        self.last_goal_distance = self.goal_distance();
        Ok(self.observe())
    }

    /// The formation centre's distance to the goal (m).
    fn goal_distance(&self) -> f64 {
        let Some(m) = &self.mission else { return 0.0 };
        let s = m.state();
        let (mut c, mut k) = ([0.0; 2], 0.0);
        for (_, u) in s.members() {
            let p = u.position();
            c = [c[0] + p[0], c[1] + p[1]];
            k += 1.0;
        }
        let g = self.setup.problem.goal;
        if k == 0.0 {
            return 0.0;
        }
        (c[0] / k - g[0]).hypot(c[1] / k - g[1])
    }

    /// The observation (layout in `skyguide.gym`): per follower, its measured position and
    /// true velocity and its slot's position and velocity, positions relative to T_r(t);
    /// then v_0, cos ψ, sin ψ, F_r and the share of T_r's duration elapsed.
    pub fn observe(&self) -> Vec<f64> {
        let mut o = Vec::with_capacity(self.obs_len());
        let Some(m) = &self.mission else {
            o.resize(self.obs_len(), 0.0);
            return o;
        };
        let s = m.state();
        let r = &s.reference.now;
        let template = &s.formation.template.slots;
        for (i, (_, u)) in s.members().enumerate().take(self.followers) {
            let c = template.get(i + 1).copied().unwrap_or([0.0; 2]);
            let slot = r.slot(c);
            let sv = r.slot_velocity(c);
            let v = u.velocity();
            o.extend([
                u.measured[0] - r.leader[0],
                u.measured[1] - r.leader[1],
                v[0],
                v[1],
                slot[0] - r.leader[0],
                slot[1] - r.leader[1],
                sv[0],
                sv[1],
            ]);
        }
        o.resize(8 * self.followers, 0.0);
        let duration = self.setup.traj().duration().max(1e-9);
        o.extend([
            r.velocity[0],
            r.velocity[1],
            r.heading.cos(),
            r.heading.sin(),
            r.scale,
            (s.time() / duration).min(1.0),
        ]);
        o
    }

    /// Mean distance of the followers from their slots (true positions, m).
    fn slot_error(&self) -> f64 {
        let Some(m) = &self.mission else { return 0.0 };
        let s = m.state();
        let (mut sum, mut k) = (0.0, 0.0);
        for (id, u) in s.members() {
            if let Some(slot) = s.slot_of(id) {
                let p = u.position();
                sum += (p[0] - slot[0]).hypot(p[1] - slot[1]);
                k += 1.0;
            }
        }
        if k > 0.0 {
            sum / k
        } else {
            0.0
        }
    }

    /// One control period with `action` (2 per follower, in [-1, 1], scaled to the
    /// command bound); with autoreset, a call after the end starts the next episode.
    pub fn step(&mut self, action: &[f64]) -> Result<StepOut, String> {
        if self.needs_reset {
            let obs = self.reset(self.next_seed)?;
            return Ok(StepOut {
                obs,
                ..StepOut::default()
            });
        }
        if action.len() != 2 * self.followers {
            return Err(format!(
                "action of {} values; expected {} (2 per follower)",
                action.len(),
                2 * self.followers
            ));
        }
        if let Ok(mut c) = self.commands.0.lock() {
            for (i, cmd) in c.iter_mut().enumerate() {
                let a = [action.get(2 * i), action.get(2 * i + 1)];
                let clip = |x: Option<&f64>| {
                    x.copied()
                        .filter(|v| v.is_finite())
                        .unwrap_or(0.0)
                        .clamp(-1.0, 1.0)
                };
                *cmd = [self.u_max * clip(a[0]), self.u_max * clip(a[1])];
            }
        }
        let Some(m) = self.mission.as_mut() else {
            return Err("step() before reset()".into());
        };
        let mut stop = None;
        for _ in 0..self.ticks_per_step {
            if let Err(s) = m.step() {
                stop = Some(s);
                break;
            }
        }
        self.steps += 1;
        let d = self.goal_distance();
        let progress =
            (self.last_goal_distance - d) / (0.5 * self.u_max * self.control_dt()).max(1e-9);
        self.last_goal_distance = d;
        let err = self.slot_error();
        let w = self.weights;
        let mut out = StepOut {
            obs: self.observe(),
            reward: -w.slot_error * err + w.progress * progress,
            slot_error: err,
            ..StepOut::default()
        };
        match &stop {
            Some(Stop::GoalReached) => out.terminated = true,
            Some(Stop::Failed(Failure::TimeLimit { .. })) => {
                out.truncated = true;
                out.reward -= w.timeout;
            }
            Some(Stop::Failed(_)) => {
                out.terminated = true;
                out.reward -= w.collision;
            }
            None if self.steps >= self.max_steps => {
                out.truncated = true;
                out.reward -= w.timeout;
            }
            None => {}
        }
        if let Some(m) = self.mission.as_mut() {
            if out.terminated || out.truncated {
                out.stop = Some(match &stop {
                    Some(Stop::GoalReached) => "goal reached".to_string(),
                    Some(Stop::Failed(f)) => f.to_string(),
                    None => format!("episode limit of {} steps", self.max_steps),
                });
                let s = stop.unwrap_or(Stop::Failed(Failure::TimeLimit { limit_s: m.time() }));
                let r: MissionResult = m.result(&s, f64::NAN);
                m.finish().map_err(|e| e.to_string())?;
                out.result = serde_json::to_string(&r).ok();
                self.needs_reset = true;
            }
        }
        Ok(out)
    }

    fn control_dt(&self) -> f64 {
        self.ticks_per_step as f64 / f64::from(self.setup.world.spec.sim.physics_hz.max(1))
    }
}

fn weights(w: (f64, f64, f64, f64)) -> RewardWeights {
    RewardWeights {
        slot_error: w.0,
        progress: w.1,
        collision: w.2,
        timeout: w.3,
    }
}

type StepTuple<'py> = (
    Bound<'py, numpy::PyArray1<f64>>,
    f64,
    bool,
    bool,
    f64,
    Option<String>,
    Option<String>,
);

fn to_py(py: Python<'_>, o: StepOut) -> StepTuple<'_> {
    (
        vector(py, o.obs),
        o.reward,
        o.terminated,
        o.truncated,
        o.slot_error,
        o.stop,
        o.result,
    )
}

/// One environment's core (wrapped by `skyguide.gym.FormationEnv`).
#[pyclass(name = "EnvCore", module = "skyguide._skyguide")]
pub struct PyEnvCore {
    core: Mutex<EnvCore>,
}

#[pymethods]
impl PyEnvCore {
    #[new]
    #[pyo3(signature = (world, weights, max_steps = None))]
    fn new(
        py: Python<'_>,
        world: &PyWorld,
        weights: (f64, f64, f64, f64),
        max_steps: Option<u64>,
    ) -> PyResult<Self> {
        let setup = setup(py, world)?;
        Ok(Self {
            core: Mutex::new(EnvCore::new(setup, self::weights(weights), max_steps)),
        })
    }

    /// (followers, observation length, command bound u_max in m/s, control period in s).
    fn dims(&mut self) -> PyResult<(usize, usize, f64, f64)> {
        let c = self.core()?;
        Ok((c.followers(), c.obs_len(), c.u_max, c.control_dt()))
    }

    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let c = self.core()?;
        let obs = py.detach(|| c.reset(seed)).map_err(skyguide_error)?;
        Ok(vector(py, obs))
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<StepTuple<'py>> {
        let a = action.as_slice().map_err(skyguide_error)?.to_vec();
        let c = self.core()?;
        let out = py.detach(|| c.step(&a)).map_err(skyguide_error)?;
        Ok(to_py(py, out))
    }

    /// The mission's state as arrays (see `Mission.state`).
    fn state<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let c = self.core()?;
        let m = c
            .mission
            .as_ref()
            .ok_or_else(|| skyguide_error("reset() first"))?;
        crate::mission::state_dict(py, m.state())
    }
}

impl PyEnvCore {
    fn core(&mut self) -> PyResult<&mut EnvCore> {
        self.core
            .get_mut()
            .map_err(|_| skyguide_error("the environment panicked earlier"))
    }
}

/// `num_envs` environments of one world stepped together on a thread pool.
#[pyclass(name = "VecEnvCore", module = "skyguide._skyguide")]
pub struct PyVecEnvCore {
    envs: Mutex<Vec<EnvCore>>,
    pool: rayon::ThreadPool,
}

#[pymethods]
impl PyVecEnvCore {
    #[new]
    #[pyo3(signature = (world, num_envs, weights, max_steps = None, threads = None))]
    fn new(
        py: Python<'_>,
        world: &PyWorld,
        num_envs: usize,
        weights: (f64, f64, f64, f64),
        max_steps: Option<u64>,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "num_envs must be at least 1",
            ));
        }
        let setup = setup(py, world)?;
        let envs = (0..num_envs)
            .map(|_| EnvCore::new(setup.clone(), self::weights(weights), max_steps))
            .collect();
        let threads =
            threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.clamp(1, num_envs))
            .build()
            .map_err(skyguide_error)?;
        Ok(Self {
            envs: Mutex::new(envs),
            pool,
        })
    }

    /// Reset every environment: env i with `seeds[i]`; returns (num_envs, obs) rows.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<u64>,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let (envs, pool) = self.parts()?;
        if seeds.len() != envs.len() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "{} seeds for {} environments",
                seeds.len(),
                envs.len()
            )));
        }
        let obs: Result<Vec<Vec<f64>>, String> = py.detach(|| {
            use rayon::prelude::*;
            pool.install(|| {
                envs.par_iter_mut()
                    .zip(seeds)
                    .map(|(e, s)| e.reset(s))
                    .collect()
            })
        });
        rows(py, obs.map_err(skyguide_error)?)
    }

    /// Step every environment with its row of `actions`; an environment whose episode
    /// ended at the last step starts its next episode (seed from `next_seeds[i]`) and
    /// returns its first observation with reward 0. Returns (obs, rewards, terminated,
    /// truncated, slot_errors, stops, results).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        next_seeds: Vec<u64>,
    ) -> PyResult<(
        Bound<'py, numpy::PyArray2<f64>>,
        Vec<f64>,
        Vec<bool>,
        Vec<bool>,
        Vec<f64>,
        Vec<Option<String>>,
        Vec<Option<String>>,
    )> {
        let a = actions.as_array();
        let (envs, pool) = self.parts()?;
        if a.nrows() != envs.len() || next_seeds.len() != envs.len() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "actions of {} rows and {} seeds for {} environments",
                a.nrows(),
                next_seeds.len(),
                envs.len()
            )));
        }
        let acts: Vec<Vec<f64>> = a.outer_iter().map(|r| r.to_vec()).collect();
        let outs: Result<Vec<StepOut>, String> = py.detach(|| {
            use rayon::prelude::*;
            pool.install(|| {
                envs.par_iter_mut()
                    .zip(acts)
                    .zip(next_seeds)
                    .map(|((e, act), seed)| {
                        e.next_seed = seed;
                        e.step(&act)
                    })
                    .collect()
            })
        });
        let outs = outs.map_err(skyguide_error)?;
        let mut obs = Vec::with_capacity(outs.len());
        let (mut rew, mut term, mut trunc, mut err, mut stops, mut results) = (
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
        );
        for o in outs {
            rew.push(o.reward);
            term.push(o.terminated);
            trunc.push(o.truncated);
            err.push(o.slot_error);
            stops.push(o.stop);
            results.push(o.result);
            obs.push(o.obs);
        }
        Ok((rows(py, obs)?, rew, term, trunc, err, stops, results))
    }

    fn dims(&mut self) -> PyResult<(usize, usize, usize, f64, f64)> {
        let (envs, _) = self.parts()?;
        let e = envs.first();
        Ok((
            envs.len(),
            e.map_or(0, EnvCore::followers),
            e.map_or(0, EnvCore::obs_len),
            e.map_or(0.0, |e| e.u_max),
            e.map_or(0.0, EnvCore::control_dt),
        ))
    }
}

impl PyVecEnvCore {
    fn parts(&mut self) -> PyResult<(&mut Vec<EnvCore>, &rayon::ThreadPool)> {
        let envs = self
            .envs
            .get_mut()
            .map_err(|_| skyguide_error("an environment panicked earlier"))?;
        Ok((envs, &self.pool))
    }
}

/// Equal-length rows as a 2-D array.
fn rows(py: Python<'_>, rows: Vec<Vec<f64>>) -> PyResult<Bound<'_, numpy::PyArray2<f64>>> {
    let n = rows.first().map_or(0, Vec::len);
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    crate::arrays::grid(py, n, rows.len(), &flat)
}
