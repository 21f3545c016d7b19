//! `plan(world)`: the three methods of `skyguide plan` on one world, as arrays — their
//! paths, the proposed method's stages and corridor, F_o and F_u — with the numbers of
//! `plan --json`.

use crate::arrays::{grid, points, vector};
use crate::errors::skyguide_error;
use crate::world::PyWorld;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyguide::map::GridMap;

/// Cell indices as cell-centre points (m).
fn centres(map: &GridMap, cells: &[usize]) -> Vec<[f64; 2]> {
    cells.iter().map(|&i| map.center(map.cell_at(i))).collect()
}

/// Plan `world` with the proposed method, A* and Theta* (Section IV-A) and fit each plan.
/// Returns a dict: `report` (the JSON document of `plan --json`, as text), the grid
/// (`occupied`, `f_o`, `cell_m`, `start`, `goal`), per method `paths[name]` (sparse
/// waypoints, m) and `trajectories[name]` (`t`, `xy` sampled every 0.05 s), and the proposed
/// method's `w_ini`, `w_opt`, `w_fin_raw` (cell centres), `corridor` (bool grid), `layers`
/// (B_i index per cell, 65535 outside) and `f_u`. Grids are indexed `[y, x]`.
#[pyfunction]
pub fn plan<'py>(py: Python<'py>, world: &PyWorld) -> PyResult<Bound<'py, PyDict>> {
    let w = world.world.clone();
    let c = py.detach(move || skyguide::experiments::compare::compare(&w));
    if let Some(e) = &c.failure {
        return Err(skyguide_error(format!("{}: {e}", world.world.name())));
    }
    let pb = &c.problem;
    let map = &pb.map;
    let d = PyDict::new(py);
    d.set_item(
        "report",
        serde_json::to_string_pretty(&c.report).map_err(skyguide_error)?,
    )?;
    d.set_item("cell_m", map.cell)?;
    d.set_item("start", pb.start)?;
    d.set_item("goal", pb.goal)?;
    d.set_item("occupied", grid(py, map.nx, map.ny, &map.occupied)?)?;
    d.set_item("f_o", grid(py, pb.f_o.nx, pb.f_o.ny, &pb.f_o.values)?)?;
    let paths = PyDict::new(py);
    for p in &c.plans {
        paths.set_item(p.method.name(), points(py, &p.waypoints))?;
        if let Some(det) = &p.detail {
            d.set_item("w_ini", points(py, &centres(map, &det.w_ini)))?;
            d.set_item("w_opt", points(py, &centres(map, &det.w_opt)))?;
            d.set_item("w_fin_raw", points(py, &centres(map, &det.w_fin_raw)))?;
            let cor = &det.corridor;
            d.set_item("corridor", grid(py, map.nx, map.ny, &cor.mask)?)?;
            d.set_item("layers", grid(py, map.nx, map.ny, &cor.layer_map())?)?;
            d.set_item("f_u", grid(py, cor.f_u.nx, cor.f_u.ny, &cor.f_u.values)?)?;
        }
    }
    d.set_item("paths", paths)?;
    let trajs = PyDict::new(py);
    for t in &c.trajs {
        let traj = &t.fit.traj;
        let times = traj.sample_times(0.05);
        let xy: Vec<[f64; 2]> = times.iter().map(|&s| traj.position(s)).collect();
        let one = PyDict::new(py);
        one.set_item("t", vector(py, times))?;
        one.set_item("xy", points(py, &xy))?;
        trajs.set_item(t.method.name(), one)?;
    }
    d.set_item("trajectories", trajs)?;
    Ok(d)
}
