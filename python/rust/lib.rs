//! `skyguide._skyguide`: the native module behind the `skyguide` Python package: worlds,
//! plans, missions (with laws written in Python), sweeps and the environments' cores.
//! The Python side (`python/skyguide/`) wraps it in the documented API.

mod arrays;
mod env;
mod errors;
mod mission;
mod plan;
mod pylaw;
mod sweep;
mod world;

use pyo3::prelude::*;

#[pymodule]
fn _skyguide(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("WorldFileError", py.get_type::<errors::WorldFileError>())?;
    m.add("SkyguideError", py.get_type::<errors::SkyguideError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<world::PyWorld>()?;
    m.add_class::<mission::PyMission>()?;
    m.add_class::<env::PyEnvCore>()?;
    m.add_class::<env::PyVecEnvCore>()?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(pylaw::register_law, m)?)?;
    m.add_function(wrap_pyfunction!(pylaw::unregister_law, m)?)?;
    m.add_function(wrap_pyfunction!(pylaw::laws, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::montecarlo, m)?)?;
    Ok(())
}
