//! Validation of a [`WorldSpec`] into a [`World`]: ranges, finiteness, feasibility of the
//! start and goal, each section in its own module ([`scene`], [`vehicles`], [`control`]).

mod control;
mod scene;
mod vehicles;

use super::{World, WorldError, WorldSpec};
use control::{check_control, check_faults, check_montecarlo};
use scene::{check_formation, check_map, check_mission, check_planner, obstacles};
use std::path::Path;
use vehicles::{check_sensing, check_sensors, check_sim, check_vehicles};

/// Longest straight-line trajectory the limits may imply (s); the fit refuses one of more
/// than `traj::MAX_DURATION_S`.
pub const MAX_PLAN_S: f64 = 1.0e5;
/// Most physics steps and control steps (metrics samples) a mission may take.
pub const MAX_PHYSICS_STEPS: f64 = 2.0e8;
pub const MAX_CONTROL_STEPS: f64 = 2.0e6;
/// Most rays the range sensors of a mission may cast (all UAVs, the whole time limit).
pub const MAX_RAYS: f64 = 5.0e9;

/// Collects the first problem found, with the line of the offending field.
pub(super) struct Checker<'a> {
    path: &'a Path,
    src: &'a str,
}

impl Checker<'_> {
    pub(super) fn fail(&self, field: &str, msg: impl Into<String>) -> WorldError {
        WorldError::Invalid {
            path: self.path.to_path_buf(),
            line: locate(self.src, field),
            field: field.to_string(),
            msg: msg.into(),
        }
    }

    pub(super) fn positive(&self, field: &str, v: f64) -> Result<(), WorldError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.fail(field, format!("expected a finite number > 0, got {v}")))
        }
    }

    pub(super) fn non_negative(&self, field: &str, v: f64) -> Result<(), WorldError> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.fail(field, format!("expected a finite number >= 0, got {v}")))
        }
    }

    pub(super) fn finite(&self, field: &str, v: f64) -> Result<(), WorldError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.fail(field, format!("expected a finite number, got {v}")))
        }
    }

    pub(super) fn within(&self, field: &str, v: f64, lo: f64, hi: f64) -> Result<(), WorldError> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(self.fail(field, format!("expected a number in [{lo}, {hi}], got {v}")))
        }
    }

    pub(super) fn inside_map(
        &self,
        field: &str,
        p: (f64, f64),
        size: (f64, f64),
    ) -> Result<(), WorldError> {
        self.finite(field, p.0)?;
        self.finite(field, p.1)?;
        if p.0 < 0.0 || p.1 < 0.0 || p.0 > size.0 || p.1 > size.1 {
            return Err(self.fail(
                field,
                format!(
                    "({}, {}) is outside the map [0, {}] x [0, {}]",
                    p.0, p.1, size.0, size.1
                ),
            ));
        }
        Ok(())
    }
}

/// Line (1-based) of the field named by a dotted path such as `planner.k`: each
/// component is searched as `name:` after the previous one. Falls back to line 1.
pub(crate) fn locate(src: &str, dotted: &str) -> usize {
    let mut pos = 0usize;
    for part in dotted.split('.') {
        let name = part.split('[').next().unwrap_or(part);
        let mut found = None;
        let mut from = pos;
        while let Some(off) = src.get(from..).and_then(|s| s.find(name)) {
            let at = from + off;
            let before_ok = at == 0
                || !src[..at]
                    .chars()
                    .next_back()
                    .is_some_and(|c| c.is_alphanumeric() || c == '_');
            let after = src[at + name.len()..].trim_start();
            if before_ok && after.starts_with(':') {
                found = Some(at);
                break;
            }
            from = at + name.len();
        }
        match found {
            Some(at) => pos = at,
            None => break,
        }
    }
    src[..pos.min(src.len())].matches('\n').count() + 1
}

pub(super) fn validate(spec: WorldSpec, path: &Path, src: &str) -> Result<World, WorldError> {
    let ck = Checker { path, src };
    check_map(&ck, &spec)?;
    check_mission(&ck, &spec)?;
    check_planner(&ck, &spec)?;
    let formation = check_formation(&ck, &spec)?;
    check_vehicles(&ck, &spec)?;
    check_sensors(&ck, &spec)?;
    check_sim(&ck, &spec)?;
    check_sensing(&ck, &spec)?;
    check_control(&ck, &spec)?;
    check_montecarlo(&ck, &spec)?;
    check_faults(&ck, &spec)?;
    let obstacles = obstacles(&ck, &spec)?;
    Ok(World {
        source: path.to_path_buf(),
        spec,
        obstacles,
        formation,
    })
}
