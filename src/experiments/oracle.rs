//! The closed loop against the oracle (issue 26's comparison, beyond the paper): the
//! sensed forest of `forest_unknown.ron` flown over regenerated forests, each run also
//! flown with the map known, and the same forest redrawn at several trunk counts.

use super::ExperimentError;
use crate::montecarlo::{self as mc, DensityRow, DensitySweep, OracleSummary, Sweep};
use crate::pipeline::{MissionSetup, SetupOptions};
use crate::world::World;
use std::path::Path;

/// The sensing world the comparison flies.
pub const ORACLE_WORLD: &str = "forest_unknown.ron";
/// The laws compared (each also flown with the map known).
pub const ORACLE_LAWS: [&str; 2] = ["rgc", "apf"];

/// How much of the comparison to fly.
#[derive(Debug, Clone)]
pub struct OracleOptions {
    /// Regenerated forests at the world's own density.
    pub runs: u64,
    /// Trunk counts of the density sweep (empty: none).
    pub densities: Vec<usize>,
    /// Forests per trunk count.
    pub density_runs: u64,
    pub jobs: usize,
}

/// The comparison's numbers.
#[derive(Debug, Clone)]
pub struct OracleExperiment {
    pub world: World,
    pub runs: u64,
    /// Each law's pairing at the world's own density.
    pub pairing: Vec<OracleSummary>,
    /// The laws' worst replan p99 over the sensed runs (ms), and how many runs' p99
    /// exceeded 10 ms.
    pub replan_p99_worst_ms: f64,
    pub replan_p99_over_10ms: usize,
    /// Collisions over every row, sensed and known.
    pub collisions: usize,
    pub density_runs: u64,
    pub density: Vec<DensityRow>,
}

fn laws() -> Vec<String> {
    let mut v: Vec<String> = ORACLE_LAWS.iter().map(|l| l.to_string()).collect();
    v.extend(ORACLE_LAWS.iter().map(|l| mc::known(l)));
    v
}

/// Fly the comparison, its runs' rows into `dir` (`runs.csv`, `density-<n>/runs.csv`).
pub fn closed_loop_oracle(
    opts: &OracleOptions,
    dir: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<OracleExperiment, ExperimentError> {
    let world = World::load(ORACLE_WORLD)?;
    let setup = MissionSetup::from_world(&world, &SetupOptions::default())?;
    progress("closed loop against the oracle: forest_unknown");
    let rows = mc::run(&Sweep {
        setup: &setup,
        runs: opts.runs,
        controllers: laws(),
        seed: 1,
        jobs: opts.jobs,
        shard: (0, 1),
        csv: dir.join("runs.csv"),
        resume: false,
        rrd_failures: None,
        progress: false,
    })?;
    let p99: Vec<f64> = rows
        .iter()
        .filter(|r| !mc::split(&r.controller).1)
        .map(|r| r.numbers.replan_latency_ms_p99)
        .filter(|v| v.is_finite())
        .collect();
    let density = if opts.densities.is_empty() {
        Vec::new()
    } else {
        mc::density_sweep(
            &DensitySweep {
                world: &world,
                counts: &opts.densities,
                runs: opts.density_runs,
                controllers: laws(),
                seed: 1,
                jobs: opts.jobs,
                resume: false,
                progress: false,
            },
            dir,
            &mut |d| {
                progress(&format!(
                    "closed loop against the oracle: {} trunks",
                    d.trunks
                ))
            },
        )?
    };
    Ok(OracleExperiment {
        pairing: mc::pair(&rows),
        collisions: rows.iter().map(|r| r.collisions).sum(),
        replan_p99_worst_ms: p99.iter().copied().fold(0.0, f64::max),
        replan_p99_over_10ms: p99.iter().filter(|v| **v > 10.0).count(),
        runs: opts.runs,
        density_runs: opts.density_runs,
        density,
        world,
    })
}
