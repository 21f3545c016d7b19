//! `Mission`: one mission of a world with a law (built-in or Python) and a seed, run to
//! the end or stepped tick by tick, its state and time series as arrays and its result
//! as the JSON document of `world --json`.

use crate::arrays::{points, points3, vector};
use crate::errors::skyguide_error;
use crate::pylaw;
use crate::world::PyWorld;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::sim::{Mission, MissionOptions, MissionResult, State, Stop};
use std::sync::{Arc, Mutex};

/// A mission in progress.
#[pyclass(name = "Mission", module = "skyguide._skyguide")]
pub struct PyMission {
    mission: Mutex<Mission>,
    stop: Option<Stop>,
    result: Option<MissionResult>,
    wall_s: f64,
}

/// Plan and fit the world's mission (without the GIL).
pub fn setup(py: Python<'_>, world: &PyWorld) -> PyResult<Arc<MissionSetup>> {
    let w = world.world.clone();
    py.detach(move || MissionSetup::from_world(&w, &SetupOptions::default()))
        .map(Arc::new)
        .map_err(skyguide_error)
}

impl PyMission {
    fn inner(&mut self) -> PyResult<&mut Mission> {
        self.mission
            .get_mut()
            .map_err(|_| skyguide_error("the mission panicked earlier"))
    }

    /// Step until the end or `n` ticks, without the GIL (a Python law takes it back at each
    /// control tick); `Some(stop)` once it has ended.
    fn advance(&mut self, py: Python<'_>, n: Option<u64>) -> PyResult<Option<Stop>> {
        if let Some(s) = &self.stop {
            return Ok(Some(s.clone()));
        }
        let m = self
            .mission
            .get_mut()
            .map_err(|_| skyguide_error("the mission panicked earlier"))?;
        let wall = std::time::Instant::now();
        let stop = py.detach(|| {
            let mut k = 0u64;
            loop {
                if n.is_some_and(|n| k >= n) {
                    return None;
                }
                if let Err(s) = m.step() {
                    return Some(s);
                }
                k += 1;
            }
        });
        self.wall_s += wall.elapsed().as_secs_f64();
        if let Some(s) = &stop {
            let rtf = m.time() / self.wall_s.max(1e-9);
            let result = m.result(s, rtf);
            m.finish().map_err(skyguide_error)?;
            self.result = Some(result);
            self.stop = Some(s.clone());
        }
        Ok(stop)
    }
}

#[pymethods]
impl PyMission {
    /// Set up `world`'s mission flown by `law` (default: the world's `control.law`) with
    /// `seed` (default: the world's `sim.seed`). `keep_samples` keeps every control tick's
    /// sample for `samples()`; `disturbed` applies the world's `montecarlo` disturbances.
    #[new]
    #[pyo3(signature = (world, law = None, seed = None, keep_samples = false, disturbed = false))]
    fn new(
        py: Python<'_>,
        world: &PyWorld,
        law: Option<String>,
        seed: Option<u64>,
        keep_samples: bool,
        disturbed: bool,
    ) -> PyResult<Self> {
        let law = law.unwrap_or_else(|| world.world.spec.control.law.clone());
        let seed = seed.unwrap_or(world.world.spec.sim.seed);
        let registry = pylaw::registry(py)?;
        registry
            .check([law.as_str()])
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        let setup = setup(py, world)?;
        let opts = MissionOptions {
            keep_samples,
            disturbed,
            ..MissionOptions::new(&law, seed)
        };
        let mission = Mission::builder(&setup, &opts)
            .laws(&registry)
            .build()
            .map_err(skyguide_error)?;
        Ok(Self {
            mission: Mutex::new(mission),
            stop: None,
            result: None,
            wall_s: 0.0,
        })
    }

    /// Run to the end; returns the result as the JSON text of `world --json`.
    fn run(&mut self, py: Python<'_>) -> PyResult<String> {
        self.advance(py, None)?;
        self.result_json()
    }

    /// Step `n` physics ticks (fewer if the mission ends); True while it goes on.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<bool> {
        Ok(self.advance(py, Some(n))?.is_none())
    }

    /// Whether the mission has ended.
    #[getter]
    fn done(&self) -> bool {
        self.stop.is_some()
    }

    /// Why it ended (`None` while it goes on): "goal reached" or the failure.
    #[getter]
    fn stop_reason(&self) -> Option<String> {
        self.stop.as_ref().map(|s| match s {
            Stop::GoalReached => "goal reached".to_string(),
            Stop::Failed(f) => f.to_string(),
        })
    }

    /// The result (JSON text of `world --json`) once the mission has ended.
    fn result_json(&self) -> PyResult<String> {
        let r = self
            .result
            .as_ref()
            .ok_or_else(|| skyguide_error("the mission has not ended: run() or step() it"))?;
        serde_json::to_string(r).map_err(skyguide_error)
    }

    /// The state now as arrays (see `state_dict`).
    fn state<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner()?;
        state_dict(py, m.state())
    }

    /// The kept samples (with `keep_samples=True`) as columns: `t`, `leader`, `ideal_size`,
    /// `actual_size`, `rotation`, `ugv_clearance`, `after_acquisition`, `ugv`, and per
    /// UAV (n, T, 2) arrays `uavs`, `measured`, `slots`.
    fn samples<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner()?;
        let s = &m.state().metrics.samples;
        let d = PyDict::new(py);
        let col =
            |f: &dyn Fn(&skyguide::metrics::Sample) -> f64| s.iter().map(f).collect::<Vec<f64>>();
        d.set_item("t", vector(py, col(&|x| x.t)))?;
        d.set_item("ideal_size", vector(py, col(&|x| x.ideal_size)))?;
        d.set_item("actual_size", vector(py, col(&|x| x.actual_size)))?;
        d.set_item("rotation", vector(py, col(&|x| x.rotation)))?;
        d.set_item("ugv_clearance", vector(py, col(&|x| x.ugv_clearance)))?;
        d.set_item(
            "after_acquisition",
            s.iter().map(|x| x.after_acquisition).collect::<Vec<bool>>(),
        )?;
        let pts = |f: &dyn Fn(&skyguide::metrics::Sample) -> [f64; 2]| {
            s.iter().map(f).collect::<Vec<[f64; 2]>>()
        };
        d.set_item("leader", points(py, &pts(&|x| x.leader)))?;
        d.set_item("ugv", points(py, &pts(&|x| x.ugv)))?;
        let n = s.first().map_or(0, |x| x.uavs.len());
        for (key, get) in [
            (
                "uavs",
                (|x: &skyguide::metrics::Sample| &x.uavs)
                    as fn(&skyguide::metrics::Sample) -> &Vec<[f64; 2]>,
            ),
            ("measured", |x| &x.measured),
            ("slots", |x| &x.slots),
        ] {
            let per: Vec<_> = (0..n)
                .map(|i| {
                    let track: Vec<[f64; 2]> = s
                        .iter()
                        .map(|x| get(x).get(i).copied().unwrap_or([f64::NAN; 2]))
                        .collect();
                    points(py, &track)
                })
                .collect();
            d.set_item(key, per)?;
        }
        Ok(d)
    }
}

/// The state as arrays: `time`, `tick`; per formation member in node order `uav_ids`,
/// `positions` (true, (n, 3)), `velocities` (true, (n, 3)), `measured` ((n, 2)), `slots`
/// (desired, (n, 2)); the reference `leader`, `leader_velocity`, `heading`, `scale`,
/// `scale_rate`, `omega`; the UGVs' `ugv_positions`, `ugv_headings`, `ugv_speeds`; and
/// the `collisions` so far as text.
pub fn state_dict<'py>(py: Python<'py>, s: &State) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time", s.time())?;
    d.set_item("tick", s.tick)?;
    let members: Vec<_> = s.members().collect();
    d.set_item(
        "uav_ids",
        members.iter().map(|(id, _)| id.0).collect::<Vec<u32>>(),
    )?;
    let pos: Vec<[f64; 3]> = members
        .iter()
        .map(|(_, u)| [u.body.position.x, u.body.position.y, u.body.position.z])
        .collect();
    let vel: Vec<[f64; 3]> = members
        .iter()
        .map(|(_, u)| [u.body.velocity.x, u.body.velocity.y, u.body.velocity.z])
        .collect();
    let measured: Vec<[f64; 2]> = members.iter().map(|(_, u)| u.measured).collect();
    let slots: Vec<[f64; 2]> = members
        .iter()
        .map(|(id, _)| s.slot_of(*id).unwrap_or([f64::NAN; 2]))
        .collect();
    d.set_item("positions", points3(py, &pos))?;
    d.set_item("velocities", points3(py, &vel))?;
    d.set_item("measured", points(py, &measured))?;
    d.set_item("slots", points(py, &slots))?;
    let r = &s.reference.now;
    d.set_item("leader", r.leader)?;
    d.set_item("leader_velocity", r.velocity)?;
    d.set_item("heading", r.heading)?;
    d.set_item("scale", r.scale)?;
    d.set_item("scale_rate", r.scale_rate)?;
    d.set_item("omega", r.omega)?;
    let ugvs: Vec<[f64; 2]> = s.ugvs.values().map(|g| g.position).collect();
    d.set_item("ugv_positions", points(py, &ugvs))?;
    d.set_item(
        "ugv_headings",
        vector(py, s.ugvs.values().map(|g| g.heading).collect()),
    )?;
    d.set_item(
        "ugv_speeds",
        vector(py, s.ugvs.values().map(|g| g.speed).collect()),
    )?;
    d.set_item(
        "collisions",
        s.collisions
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>(),
    )?;
    Ok(d)
}
