//! Formation laws written in Python: a registry of callables by name, and the adapter
//! that flies one in a Rust mission — called at the control rate with the followers'
//! measured positions and the reference, returning their velocity commands.

use crate::arrays::points;
use crate::errors::skyguide_error;
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyguide::sim::{BoxedLaw, LawContext, LawError, LawRegistry};
use skyguide_controllers::{ControlError, FormationLaw, FormationRef, V2};
use std::collections::BTreeMap;
use std::sync::Mutex;

/// The Python laws registered in this process, by name.
static PY_LAWS: Mutex<BTreeMap<String, Py<PyAny>>> = Mutex::new(BTreeMap::new());

fn registry_lock() -> PyResult<std::sync::MutexGuard<'static, BTreeMap<String, Py<PyAny>>>> {
    PY_LAWS
        .lock()
        .map_err(|_| skyguide_error("the Python law registry is poisoned"))
}

/// Register `law` under `name` for missions to fly. `law` is a callable
/// `law(followers, ref) -> commands` or a class whose instances are (it is then built
/// once per mission as `law(context)`, `context` a dict with `followers`, `slots`,
/// `edges`, `u_max` and `world`). The built-in names cannot be taken.
#[pyfunction]
pub fn register_law(py: Python<'_>, name: &str, law: Py<PyAny>) -> PyResult<()> {
    if LawRegistry::default().contains(name) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "`{name}` is a built-in formation law; register a Python law under another name"
        )));
    }
    if name.is_empty() || name.contains([',', '@']) || name.contains(char::is_whitespace) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "law name `{name}`: expected a non-empty name without commas, `@` or spaces"
        )));
    }
    if !law.bind(py).is_callable() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "law `{name}`: expected a callable (followers, ref) -> commands, or a class"
        )));
    }
    registry_lock()?.insert(name.to_string(), law);
    Ok(())
}

/// Remove a registered Python law (no error if it was not registered).
#[pyfunction]
pub fn unregister_law(name: &str) -> PyResult<()> {
    registry_lock()?.remove(name);
    Ok(())
}

/// Every law a mission can fly: the built-in ones, then the Python ones.
#[pyfunction]
pub fn laws() -> PyResult<Vec<String>> {
    let mut names: Vec<String> = LawRegistry::default().names().map(str::to_string).collect();
    names.extend(registry_lock()?.keys().cloned());
    Ok(names)
}

/// The standard registry plus every registered Python law.
pub fn registry(py: Python<'_>) -> PyResult<LawRegistry> {
    let mut r = LawRegistry::default();
    for (name, law) in registry_lock()?.iter() {
        let law = law.clone_ref(py);
        r.register(name, move |cx| build(cx, &law));
    }
    Ok(r)
}

/// One mission's instance of a Python law.
fn build(cx: &LawContext<'_>, law: &Py<PyAny>) -> Result<BoxedLaw, LawError> {
    let slots: Vec<V2> = cx.formation.slots.iter().skip(1).copied().collect();
    let name = cx.name.to_string();
    let fail = |msg: String| LawError::Config {
        name: name.clone(),
        msg,
    };
    let instance = Python::attach(|py| -> PyResult<Py<PyAny>> {
        let b = law.bind(py);
        if b.is_instance_of::<pyo3::types::PyType>() {
            let ctx = PyDict::new(py);
            ctx.set_item("followers", slots.len())?;
            ctx.set_item("slots", points(py, &slots))?;
            ctx.set_item("edges", cx.formation.edges.clone())?;
            ctx.set_item("u_max", cx.u_max)?;
            ctx.set_item("world", cx.world.source.display().to_string())?;
            Ok(b.call1((ctx,))?.unbind())
        } else {
            Ok(law.clone_ref(py))
        }
    })
    .map_err(|e| fail(format!("building it raised {e}")))?;
    Ok(Box::new(PyLaw {
        name,
        law: instance,
        slots,
    }))
}

/// A Python law as the simulator flies it.
struct PyLaw {
    name: String,
    law: Py<PyAny>,
    /// Template offsets of the followers (node 1 on).
    slots: Vec<V2>,
}

impl PyLaw {
    fn external(&self, msg: String) -> ControlError {
        ControlError::External {
            law: self.name.clone(),
            msg,
        }
    }

    /// The reference as the law reads it: T_r's state, F_r and each follower's slot
    /// position and velocity.
    fn reference<'py>(&self, py: Python<'py>, r: &FormationRef) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("leader", r.leader)?;
        d.set_item("velocity", r.velocity)?;
        d.set_item("omega", r.omega)?;
        d.set_item("heading", r.heading)?;
        d.set_item("scale", r.scale)?;
        d.set_item("scale_rate", r.scale_rate)?;
        let s: Vec<V2> = self.slots.iter().map(|&c| r.slot(c)).collect();
        let v: Vec<V2> = self.slots.iter().map(|&c| r.slot_velocity(c)).collect();
        d.set_item("slots", points(py, &s))?;
        d.set_item("slot_velocities", points(py, &v))?;
        Ok(d)
    }
}

impl FormationLaw for PyLaw {
    fn name(&self) -> &str {
        &self.name
    }

    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        let got = Python::attach(|py| -> PyResult<Vec<V2>> {
            let reference = self.reference(py, r)?;
            let ret = self
                .law
                .bind(py)
                .call1((points(py, followers), reference))?;
            // A float64 array of shape (n, 2), or any sequence of pairs.
            if let Ok(arr) = ret.extract::<PyReadonlyArray2<f64>>() {
                let a = arr.as_array();
                if a.ncols() != 2 {
                    return Ok(Vec::new());
                }
                return Ok(a.outer_iter().map(|row| [row[0], row[1]]).collect());
            }
            ret.extract::<Vec<V2>>()
        })
        .map_err(|e| self.external(format!("raised {e}")))?;
        if got.len() != out.len() {
            return Err(self.external(format!(
                "returned {} commands for {} followers (expected an array of shape ({}, 2))",
                got.len(),
                out.len(),
                out.len()
            )));
        }
        if got.iter().flatten().any(|c| !c.is_finite()) {
            return Err(self.external("returned a non-finite command".to_string()));
        }
        out.copy_from_slice(&got);
        Ok(())
    }
}
