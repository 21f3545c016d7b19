//! The `skyguide` command line: plan, fly and report missions from world files.

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use skyguide::plan::{PlanError, Problem};
use skyguide::report::plan_report;
use skyguide::{World, WorldError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "skyguide",
    version,
    about = "UAV formations guiding UGVs through obstacle-laden terrain"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan with the proposed method, A* and Theta*, and compare them.
    Plan {
        /// World file, or a bare name looked up in worlds/ (e.g. forest.ron).
        world: String,
        /// Print one JSON document on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Write the figure and the data behind it (npy, csv) into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Plan and fly a whole mission (simulation not built yet: plans and says so).
    World {
        /// World file, or a bare name looked up in worlds/.
        world: String,
        #[arg(long)]
        json: bool,
    },
}

/// How a failure maps to an exit status: 2 for bad input, 1 for a mission that failed.
fn exit_code(err: &anyhow::Error) -> u8 {
    if err.downcast_ref::<WorldError>().is_some() {
        return 2;
    }
    match err.downcast_ref::<PlanError>() {
        Some(PlanError::OutsideMap { .. } | PlanError::TooClose { .. }) => 2,
        Some(PlanError::NoPath { .. }) => 1,
        None => 1,
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(exit_code(&err))
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Plan { world, json, out } => plan(&world, json, out),
        Command::World { world, json } => {
            let code = plan(&world, json, None)?;
            eprintln!("note: the simulation (physics, formation control) is not built yet; this printed the plan only");
            Ok(code)
        }
    }
}

fn plan(name: &str, json: bool, out: Option<PathBuf>) -> anyhow::Result<ExitCode> {
    let world = World::load(name)?;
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
    if json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&report)?))?;
    } else {
        emit(&report.table())?;
    }
    if let Some(dir) = out {
        let files = plan_report::write_files(&dir, &problem, &plans, &trajs)
            .with_context(|| format!("writing results to {}", dir.display()))?;
        eprintln!("wrote {} files to {}", files.len(), dir.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Write to stdout; a closed pipe (`skyguide plan ... | head`) is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}
