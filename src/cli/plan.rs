//! `skyguide plan`: the proposed pipeline, A* and Theta* on one world, compared.

use super::emit;
use anyhow::Context as _;
use skyguide::plan::Problem;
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
    let problem = Problem::from_world(&world);
    let plans = plan_report::run_all(&problem)?;
    let trajs = plans
        .iter()
        .map(|out| {
            skyguide::traj::fit_method(&problem, &world, out)
                .with_context(|| format!("fitting the {} trajectory", out.method.name()))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let report = plan_report::evaluate(
        world.name(),
        world.obstacles.len(),
        &problem,
        &plans,
        &trajs,
    );
    if a.json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&report)?))?;
    } else {
        emit(&report.table())?;
    }
    if let Some(dir) = a.out {
        let files = plan_report::write_files(&dir, &problem, &plans, &trajs)
            .with_context(|| format!("writing results to {}", dir.display()))?;
        eprintln!("wrote {} files to {}", files.len(), dir.display());
    }
    Ok(ExitCode::SUCCESS)
}
