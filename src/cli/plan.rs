//! `skyguide plan`: the proposed pipeline, A* and Theta* on one world, compared.

use super::emit;
use anyhow::Context as _;
use skyguide::report::plan_report;
use skyguide::World;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct PlanArgs {
    /// World file, or a bare name looked up in worlds/ (e.g. forest.ron).
    pub world: String,
    /// Print one JSON document on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the figure and the data behind it (npy, csv) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: PlanArgs) -> anyhow::Result<ExitCode> {
    let world = World::load(&a.world)?;
    let mut c = skyguide::experiments::compare::compare(&world);
    if c.failure.is_none() {
        if a.json {
            emit(&format!("{}\n", serde_json::to_string_pretty(&c.report)?))?;
        } else {
            emit(&c.report.table())?;
        }
    }
    // The map, the fields and whatever paths came out are written even when a later
    // stage failed: they are what shows why.
    if let Some(dir) = &a.out {
        let files = plan_report::write_files(dir, &c.problem, &c.plans, &c.trajs)
            .with_context(|| format!("writing results to {}", dir.display()))?;
        eprintln!("wrote {} files to {}", files.len(), dir.display());
    }
    match c.failure.take() {
        Some(e) => Err(e.into()),
        None => Ok(ExitCode::SUCCESS),
    }
}
