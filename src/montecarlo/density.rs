//! The density sweep of the closed loop against the oracle: a sensing world's random
//! forest redrawn at each trunk count of a list, every run flown sensed and known, and
//! each law's pairing per count (the field's success-and-cost-against-density figure).

use super::{pair, run, OracleSummary, Sweep, SweepError};
use crate::pipeline::{MissionSetup, SetupOptions};
use crate::world::World;
use std::path::Path;

/// One density of the sweep: the trunk count and each law's pairing.
#[derive(Debug, Clone, PartialEq)]
pub struct DensityRow {
    pub trunks: usize,
    pub oracle: Vec<OracleSummary>,
}

/// What a density sweep flies: `controllers` holds the laws and their `@known` twins.
pub struct DensitySweep<'a> {
    pub world: &'a World,
    pub counts: &'a [usize],
    pub runs: u64,
    pub controllers: Vec<String>,
    pub seed: u64,
    pub jobs: usize,
    pub resume: bool,
    pub progress: bool,
}

/// Why a density sweep stopped.
#[derive(Debug, thiserror::Error)]
pub enum DensityError {
    #[error("{0} has no `obstacles.random` forest to make denser")]
    NoForest(String),
    #[error("{trunks} trunks: {source}")]
    Setup {
        trunks: usize,
        source: crate::pipeline::SetupError,
    },
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

/// Fly the sweep into `dir/density-<count>/runs.csv`, one count after the other, and
/// return the pairing per count (`each` is called as each count finishes).
pub fn density_sweep(
    d: &DensitySweep<'_>,
    dir: &Path,
    each: &mut dyn FnMut(&DensityRow),
) -> Result<Vec<DensityRow>, DensityError> {
    if d.world.spec.obstacles.random.is_none() {
        return Err(DensityError::NoForest(d.world.source.display().to_string()));
    }
    let mut rows = Vec::with_capacity(d.counts.len());
    for &trunks in d.counts {
        let mut w = d.world.clone();
        if let Some(r) = w.spec.obstacles.random.as_mut() {
            r.count = trunks;
        }
        let setup = MissionSetup::from_world(&w, &SetupOptions::default())
            .map_err(|source| DensityError::Setup { trunks, source })?;
        let sweep = Sweep {
            setup: &setup,
            runs: d.runs,
            controllers: d.controllers.clone(),
            seed: d.seed,
            jobs: d.jobs,
            shard: (0, 1),
            csv: dir.join(format!("density-{trunks}")).join("runs.csv"),
            resume: d.resume,
            rrd_failures: None,
            progress: d.progress,
        };
        let row = DensityRow {
            trunks,
            oracle: pair(&run(&sweep)?),
        };
        each(&row);
        rows.push(row);
    }
    Ok(rows)
}
