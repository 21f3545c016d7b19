//! The manifest beside each results CSV: which sweep its rows belong to (world, seed,
//! runs, laws, shard), so a resumed shard and a merge refuse rows of another sweep.

use super::{run_seed, RunRow, Sweep, SweepError};
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What a results CSV holds, written as `<csv stem>.json` beside it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepManifest {
    /// The world's `name`.
    pub world: String,
    /// The file it was read from (informative; two copies of one world agree).
    pub world_file: String,
    /// FNV-1a 64 of the parsed world spec: equal for the same world, whatever the file's
    /// comments and layout, different when any field differs.
    pub world_digest: String,
    /// The sweep seed S (run i flies with `run_seed(S, i)`).
    pub seed: u64,
    /// Run indices 0..runs before sharding.
    pub runs: u64,
    /// The laws flown, in the sweep's order.
    pub controllers: Vec<String>,
    /// This file's slice `[K, M]` of the run indices (i mod M = K).
    pub shard: [u64; 2],
    /// The skyguide version that wrote it.
    pub version: String,
}

/// The digest of a world as a sweep flies it (see [`SweepManifest::world_digest`]).
pub fn world_digest(world: &World) -> String {
    let text = format!("{:?}", world.spec);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The manifest's path for a results CSV: same folder and stem, `.json`.
pub fn manifest_path(csv: &Path) -> PathBuf {
    csv.with_extension("json")
}

impl SweepManifest {
    /// The manifest of a sweep.
    pub fn of(s: &Sweep<'_>) -> Self {
        let w = &s.setup.world;
        Self {
            world: w.name().to_string(),
            world_file: w.source.display().to_string(),
            world_digest: world_digest(w),
            seed: s.seed,
            runs: s.runs,
            controllers: s.controllers.clone(),
            shard: [s.shard.0, s.shard.1],
            version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }

    /// Read a manifest; `Ok(None)` when there is none.
    pub fn read(path: &Path) -> Result<Option<Self>, SweepError> {
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(path).map_err(|e| SweepError::Io {
            path: path.display().to_string(),
            msg: e.to_string(),
        })?;
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| SweepError::BadRow {
                path: path.display().to_string(),
                line: e.line(),
                msg: format!("not a sweep manifest: {e}"),
            })
    }

    /// Write it (pretty JSON).
    pub fn write(&self, path: &Path) -> Result<(), SweepError> {
        super::write_json(path, self)
    }

    /// The first field in which `other` belongs to a different sweep than `self` when
    /// resuming: (field, ours, theirs). Runs and laws may grow on resume, so only the
    /// world, the seed and the shard are compared.
    pub fn resume_mismatch(&self, other: &Self) -> Option<(&'static str, String, String)> {
        let shard = |m: &Self| format!("{}/{}", m.shard[0], m.shard[1]);
        if self.world_digest != other.world_digest {
            return Some((
                "world",
                format!("{} ({})", self.world, self.world_digest),
                format!("{} ({})", other.world, other.world_digest),
            ));
        }
        if self.seed != other.seed {
            return Some(("seed", self.seed.to_string(), other.seed.to_string()));
        }
        if self.shard != other.shard {
            return Some(("shard", shard(self), shard(other)));
        }
        None
    }

    /// The first field in which two shards' manifests disagree for a merge: every field
    /// but the shard index must be equal.
    pub fn merge_mismatch(&self, other: &Self) -> Option<(&'static str, String, String)> {
        if let Some(m) = self.resume_mismatch(other).filter(|m| m.0 != "shard") {
            return Some(m);
        }
        if self.shard[1] != other.shard[1] {
            let n = |m: &Self| m.shard[1].to_string();
            return Some(("shard count", n(self), n(other)));
        }
        if self.runs != other.runs {
            return Some(("runs", self.runs.to_string(), other.runs.to_string()));
        }
        if self.controllers != other.controllers {
            let c = |m: &Self| m.controllers.join(",");
            return Some(("controllers", c(self), c(other)));
        }
        None
    }

    /// Order rows by run index, then by this sweep's order of laws (rows of a law it
    /// does not name first, by name): the order of a merge and of a one-machine
    /// summary, whichever thread finished first.
    pub fn order_rows(&self, rows: &mut [RunRow]) {
        let order = |c: &str| self.controllers.iter().position(|x| x == c);
        rows.sort_by_key(|r| (r.run, order(&r.controller), r.controller.clone()));
    }

    /// Whether `row` is one of this file's runs: its index in the shard, its seed the
    /// sweep's seed for that index. Otherwise the reason.
    pub fn owns(&self, row: &RunRow) -> Result<(), String> {
        let [k, m] = self.shard;
        if m == 0 || row.run % m != k {
            return Err(format!(
                "run {} ({}) is not in shard {k}/{m}",
                row.run, row.controller
            ));
        }
        let seed = run_seed(self.seed, row.run);
        if row.seed != seed {
            return Err(format!(
                "run {} ({}) flew seed {}, but sweep seed {} gives it {seed}",
                row.run, row.controller, row.seed, self.seed
            ));
        }
        Ok(())
    }
}
