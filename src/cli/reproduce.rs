//! `skyguide reproduce`: the paper's experiments into one report.

use super::emit;
use skyguide::report::reproduce::{reproduce, ReproduceOptions};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ReproduceArgs {
    /// Output folder (report.md and the figures).
    #[arg(long, default_value = "out/reproduce")]
    pub out: PathBuf,
    /// Repetitions per timed cell (medians are reported).
    #[arg(long, default_value_t = 7)]
    pub repeats: usize,
    /// Paired seeds per law in each Section IV-B setting (twice as many with wind).
    #[arg(long, default_value_t = 20, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(2..))]
    pub iv_b_runs: usize,
    /// Threads for the Section IV-B missions (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub jobs: Option<usize>,
}

pub fn run(a: ReproduceArgs) -> anyhow::Result<ExitCode> {
    let md = reproduce(&ReproduceOptions {
        out: a.out.clone(),
        repeats: a.repeats,
        iv_b_runs: a.iv_b_runs,
        jobs: a
            .jobs
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        progress: true,
    })?;
    emit(&md)?;
    eprintln!("report: {}", a.out.join("report.md").display());
    Ok(ExitCode::SUCCESS)
}
