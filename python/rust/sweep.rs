//! `montecarlo(world, runs, laws, jobs, seed, out)`: the CLI's sweep from Python, the GIL
//! released while Rust flies it; the rows come back as columns.

use crate::errors::skyguide_error;
use crate::world::PyWorld;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyguide::metrics::MissionNumbers;
use skyguide::montecarlo as mc;
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::sim::LawRegistry;
use std::path::PathBuf;

/// Fly `runs` missions per law of `laws` (built-in registry names; `law@known` on a world
/// with `sensing` flies the same forest known) with the sweep seed `seed` on `jobs`
/// threads, writing `out/runs.csv` and its manifest as `skyguide montecarlo --out out`
/// does. Returns the rows ordered by run, then law, as a dict of columns named as the
/// CSV's header.
#[pyfunction]
#[pyo3(signature = (world, runs, laws, out, jobs = None, seed = 1))]
pub fn montecarlo<'py>(
    py: Python<'py>,
    world: &PyWorld,
    runs: u64,
    laws: Vec<String>,
    out: PathBuf,
    jobs: Option<usize>,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let registry = LawRegistry::default();
    registry
        .check(laws.iter().map(|l| mc::split(l).0))
        .map_err(|e| {
            pyo3::exceptions::PyValueError::new_err(format!(
                "{e} (a sweep flies built-in laws only)"
            ))
        })?;
    let w = world.world.clone();
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let rows = py
        .detach(move || -> Result<Vec<mc::RunRow>, String> {
            let setup = MissionSetup::from_world(&w, &SetupOptions::default())
                .map_err(|e| e.to_string())?;
            let sweep = mc::Sweep {
                setup: &setup,
                runs,
                controllers: laws,
                seed,
                jobs,
                shard: (0, 1),
                csv: out.join("runs.csv"),
                resume: false,
                rrd_failures: None,
                progress: false,
            };
            let mut rows = mc::run(&sweep).map_err(|e| e.to_string())?;
            mc::SweepManifest::of(&sweep).order_rows(&mut rows);
            Ok(rows)
        })
        .map_err(skyguide_error)?;
    let d = PyDict::new(py);
    d.set_item("run", rows.iter().map(|r| r.run).collect::<Vec<_>>())?;
    d.set_item("seed", rows.iter().map(|r| r.seed).collect::<Vec<_>>())?;
    d.set_item(
        "controller",
        rows.iter()
            .map(|r| r.controller.clone())
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "reached_goal",
        rows.iter().map(|r| r.reached_goal).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "collisions",
        rows.iter().map(|r| r.collisions).collect::<Vec<_>>(),
    )?;
    for (k, name) in MissionNumbers::NAMES.iter().enumerate() {
        let col: Vec<f64> = rows
            .iter()
            .map(|r| r.numbers.values().get(k).copied().unwrap_or(f64::NAN))
            .collect();
        d.set_item(*name, crate::arrays::vector(py, col))?;
    }
    d.set_item(
        "failure",
        rows.iter().map(|r| r.failure.clone()).collect::<Vec<_>>(),
    )?;
    Ok(d)
}
