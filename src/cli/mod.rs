//! The `skyguide` command line: one file per command, the exit statuses (0 ok, 1 the plan
//! or the mission failed, 2 bad input), and stdout that a closed pipe does not break.

pub mod merge;
pub mod montecarlo;
pub mod plan;
pub mod reproduce;
pub mod tune;
pub mod world;

use clap::{Parser, Subcommand};
use skyguide::pipeline::SetupError;
use skyguide::plan::PlanError;
use skyguide::report::reproduce::ReproduceError;
use skyguide::sim::{LawError, LawRegistry, SimError};
use skyguide::WorldError;

#[derive(Parser)]
#[command(
    name = "skyguide",
    version,
    about = "UAV formations guiding UGVs through obstacle-laden terrain"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Plan with the proposed method, A* and Theta*, and compare them.
    Plan(plan::PlanArgs),
    /// Fly many missions per controller with seeded disturbances and summarise them.
    Montecarlo(montecarlo::MonteCarloArgs),
    /// Merge the results CSVs of several shards (folders) into one summary.
    Merge(merge::MergeArgs),
    /// Run the paper's experiments (Tables I and II, Sections IV-A and IV-B) and write a
    /// Markdown report with our numbers beside the paper's, and the figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Search one law's gains on a world over tuning seeds (a compass search on the
    /// tracking GMAE) and print them as the world file's `control` section.
    Tune(tune::TuneArgs),
    /// Plan and fly a whole mission in the rapier simulation.
    World(world::WorldArgs),
}

/// Run one command; `Ok` carries the exit status of a command that ran.
pub fn run(cli: Cli) -> anyhow::Result<std::process::ExitCode> {
    match cli.command {
        Command::Plan(a) => plan::run(a),
        Command::Montecarlo(a) => montecarlo::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Tune(a) => tune::run(a),
        Command::World(a) => world::run(a),
    }
}

/// How a failure maps to an exit status: 2 for bad input, 1 for a plan or mission that
/// failed.
pub fn exit_code(err: &anyhow::Error) -> u8 {
    let bad_plan_input =
        |e: &PlanError| matches!(e, PlanError::OutsideMap { .. } | PlanError::TooClose { .. });
    let bad_law = |e: &LawError| matches!(e, LawError::Unknown { .. } | LawError::Config { .. });
    let bad = err.downcast_ref::<WorldError>().is_some()
        || err.downcast_ref::<BadInput>().is_some()
        || matches!(
            err.downcast_ref::<skyguide::montecarlo::SweepError>(),
            Some(
                skyguide::montecarlo::SweepError::OtherSweep { .. }
                    | skyguide::montecarlo::SweepError::ForeignRow { .. }
                    | skyguide::montecarlo::SweepError::BadRow { .. }
            )
        )
        || err.downcast_ref::<PlanError>().is_some_and(bad_plan_input)
        || err.downcast_ref::<LawError>().is_some_and(bad_law)
        || matches!(err.downcast_ref::<SimError>(), Some(SimError::Law(e)) if bad_law(e))
        || matches!(err.downcast_ref::<SimError>(), Some(SimError::Start(_)))
        || match err.downcast_ref::<SetupError>() {
            Some(SetupError::World(_)) => true,
            Some(SetupError::Plan(e)) => bad_plan_input(e),
            _ => false,
        }
        || matches!(
            err.downcast_ref::<ReproduceError>(),
            Some(ReproduceError::Experiment(
                skyguide::experiments::ExperimentError::World(_)
            ))
        );
    if bad {
        2
    } else {
        1
    }
}

/// Write to stdout; a closed pipe (`skyguide plan ... | head`) is not an error.
pub fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

/// Check formation-law names against the standard registry (a bad `--controller` is bad
/// input).
pub fn check_laws<'a>(names: impl IntoIterator<Item = &'a str>) -> anyhow::Result<()> {
    LawRegistry::default()
        .check(names)
        .map_err(|e| anyhow::Error::new(BadInput(e.to_string())))
}

/// A bad-input error raised by the binary itself (exit status 2).
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}
