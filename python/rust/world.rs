//! `World`: a validated world file, its spec as JSON for the Python side's attributes,
//! its obstacles as arrays, and changed copies validated again.

use crate::errors::{skyguide_error, world_error};
use pyo3::prelude::*;
use skyguide::world::{Obstacle, WorldSpec};
use skyguide::World;
use std::path::Path;
use std::sync::Arc;

/// A validated world (immutable: `with_changes` gives a changed copy).
#[pyclass(name = "World", module = "skyguide._skyguide", frozen)]
pub struct PyWorld {
    pub world: Arc<World>,
}

impl PyWorld {
    pub fn new(world: World) -> Self {
        Self {
            world: Arc::new(world),
        }
    }
}

#[pymethods]
impl PyWorld {
    /// Load a world by path, or by bare name looked up in `worlds/` (`forest.ron`,
    /// `forest`).
    #[staticmethod]
    fn load(name: &str) -> PyResult<Self> {
        World::load(name)
            .map(Self::new)
            .map_err(|e| world_error(&e))
    }

    /// Validate RON text as if it were the file `path`.
    #[staticmethod]
    #[pyo3(signature = (text, path = "<string>.ron"))]
    fn from_str(text: &str, path: &str) -> PyResult<Self> {
        World::from_str(text, Path::new(path))
            .map(Self::new)
            .map_err(|e| world_error(&e))
    }

    /// The spec (the file as written, defaults filled in) as a JSON document.
    fn spec_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.world.spec).map_err(skyguide_error)
    }

    /// A copy with the spec replaced by `spec_json` (the Python side merges the changes
    /// into `spec_json()`), validated again: a bad value raises `WorldFileError` naming
    /// the field.
    fn with_spec_json(&self, spec_json: &str) -> PyResult<Self> {
        let spec: WorldSpec = serde_json::from_str(spec_json).map_err(|e| {
            world_error(&skyguide::WorldError::Parse {
                path: self.world.source.clone(),
                line: e.line(),
                col: e.column(),
                msg: format!("in the changed spec: {e}"),
            })
        })?;
        World::from_spec(spec, &self.world.source, "")
            .map(Self::new)
            .map_err(|e| world_error(&e))
    }

    /// The file it was read from.
    #[getter]
    fn source(&self) -> String {
        self.world.source.display().to_string()
    }

    /// Its short name (the file stem).
    #[getter]
    fn name(&self) -> String {
        self.world.name().to_string()
    }

    /// Every obstacle (explicit ones, then the random forest) as
    /// `(kind, x, y, a, b, yaw, height)`: a cylinder `("cylinder", x, y, r, r, 0, h)`,
    /// a box `("box", x, y, half_x, half_y, yaw, h)`.
    #[allow(clippy::type_complexity)]
    fn obstacles(&self) -> Vec<(&'static str, f64, f64, f64, f64, f64, f64)> {
        self.world
            .obstacles
            .iter()
            .map(|o| match *o {
                Obstacle::Cylinder {
                    center,
                    radius,
                    height,
                } => (
                    "cylinder", center[0], center[1], radius, radius, 0.0, height,
                ),
                Obstacle::Box {
                    center,
                    half,
                    yaw,
                    height,
                } => ("box", center[0], center[1], half[0], half[1], yaw, height),
            })
            .collect()
    }

    /// The formation template: slot offsets (node 0 = the virtual leader) and edges.
    fn formation(&self) -> (Vec<[f64; 2]>, Vec<(usize, usize)>) {
        let f = &self.world.formation;
        (f.slots.clone(), f.edges.clone())
    }

    fn __repr__(&self) -> String {
        format!("World({:?})", self.world.source.display().to_string())
    }
}
