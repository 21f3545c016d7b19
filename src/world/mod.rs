//! World files: load a `.ron` scenario, validate it, and expand it into a [`World`].
//!
//! Parsing gives a [`WorldSpec`] (the file as written); validation turns it into a
//! [`World`] whose numbers are known to be finite and in range and whose obstacle list
//! is final (the random forest drawn from its seed). Errors name the file, the line and
//! the field.

mod forest;
mod index;
mod obstacle;
mod spec;
mod validate;

pub use forest::random_forest;
pub use index::KnownObstacles;
pub use obstacle::Obstacle;
pub use spec::*;
pub use validate::{MAX_CONTROL_STEPS, MAX_PHYSICS_STEPS, MAX_PLAN_S, MAX_RAYS};

use std::path::{Path, PathBuf};

/// A world file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error("world file `{name}` not found (looked for {tried})")]
    NotFound { name: String, tried: String },
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{line}:{col}: {msg}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        col: usize,
        msg: String,
    },
    #[error("{}:{line}: field `{field}`: {msg}", path.display())]
    Invalid {
        path: PathBuf,
        line: usize,
        field: String,
        msg: String,
    },
}

/// A validated scenario, ready for the planner and the simulator.
#[derive(Debug, Clone)]
pub struct World {
    /// Where it was read from (for messages and output names).
    pub source: PathBuf,
    pub spec: WorldSpec,
    /// All obstacles: the explicit ones in file order, then the random forest.
    pub obstacles: Vec<Obstacle>,
    /// The formation template (node 0 = virtual leader) with a rank-tested edge set.
    pub formation: skyguide_controllers::graph::Formation,
}

impl World {
    /// Short name for output files.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// The UGVs' layout under the formation (`vehicles.ugv_specs()` and `vehicles.convoy`).
    pub fn convoy(&self) -> skyguide_controllers::convoy::Convoy {
        let v = &self.spec.vehicles;
        let mut c = skyguide_controllers::convoy::Convoy::new(
            v.ugv_specs().len(),
            v.convoy.spacing,
            v.convoy.safety_distance,
        );
        c.reassign_gain = v.convoy.reassign_gain;
        c.follows_travel = v.convoy.follow_travel;
        c
    }

    /// The line of the world file where the dotted `field` is written (1 when the file
    /// cannot be read again or does not write it): for a set-up error that names a
    /// field, found after validation.
    pub fn field_line(&self, field: &str) -> usize {
        let src = std::fs::read_to_string(&self.source).unwrap_or_default();
        validate::locate(&src, field)
    }

    /// Validate a parsed spec. `src` is the file text (used to point at lines).
    pub fn from_spec(spec: WorldSpec, path: &Path, src: &str) -> Result<World, WorldError> {
        validate::validate(spec, path, src)
    }

    /// Parse and validate world-file text.
    pub fn from_str(src: &str, path: &Path) -> Result<World, WorldError> {
        let spec = parse(src, path)?;
        Self::from_spec(spec, path, src)
    }

    /// The same world with `obstacles.random` redrawn from `seed` (Monte-Carlo's
    /// `regenerate_forest`); the world itself when it has no random forest.
    pub fn with_forest_seed(&self, seed: u64) -> Result<World, WorldError> {
        let mut spec = self.spec.clone();
        match spec.obstacles.random.as_mut() {
            Some(r) => r.seed = seed,
            None => return Ok(self.clone()),
        }
        Self::from_spec(spec, &self.source, "")
    }

    /// Load a world by path, or by bare name looked up in `worlds/`.
    pub fn load(name: &str) -> Result<World, WorldError> {
        let path = resolve(name)?;
        let src = std::fs::read_to_string(&path).map_err(|source| WorldError::Io {
            path: path.clone(),
            source,
        })?;
        Self::from_str(&src, &path)
    }
}

/// Parse RON text into a spec, mapping errors to file:line:col.
pub fn parse(src: &str, path: &Path) -> Result<WorldSpec, WorldError> {
    ron::Options::default()
        .from_str::<WorldSpec>(src)
        .map_err(|e| WorldError::Parse {
            path: path.to_path_buf(),
            line: e.position.line,
            col: e.position.col,
            msg: migration_hint(&e.code).unwrap_or_else(|| e.code.to_string()),
        })
}

/// The fields that moved when the formation laws became registry plug-ins, with where
/// they went.
const MOVED_FIELDS: [(&str, &str); 3] = [
    ("rgc_k_v", "control: (rgc: (k_v: ...))"),
    ("rgc_k_heading", "control: (rgc: (k_heading: ...))"),
    ("apf_k_att", "control: (apf: (k_att: ...))"),
];

/// A migration message for a field of an older world format.
fn migration_hint(code: &ron::Error) -> Option<String> {
    let ron::Error::NoSuchStructField { found, .. } = code else {
        return None;
    };
    MOVED_FIELDS
        .iter()
        .find(|(old, _)| found == old)
        .map(|(old, new)| {
            format!(
                "field `control.{old}` has moved (each law has its own section now): write `{new}`"
            )
        })
}

/// Find a world file: an existing path as given, else `worlds/NAME` relative to the
/// current directory and to the crate root, with `.ron` appended when missing.
pub fn resolve(name: &str) -> Result<PathBuf, WorldError> {
    let direct = PathBuf::from(name);
    if direct.is_file() {
        return Ok(direct);
    }
    let file = if name.ends_with(".ron") {
        name.to_string()
    } else {
        format!("{name}.ron")
    };
    let candidates = [
        PathBuf::from("worlds").join(&file),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("worlds")
            .join(&file),
    ];
    for c in &candidates {
        if c.is_file() {
            return Ok(c.clone());
        }
    }
    let tried = std::iter::once(direct.display().to_string())
        .chain(candidates.iter().map(|c| c.display().to_string()))
        .collect::<Vec<_>>()
        .join(", ");
    Err(WorldError::NotFound {
        name: name.to_string(),
        tried,
    })
}
