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
}

pub fn run(a: ReproduceArgs) -> anyhow::Result<ExitCode> {
    let md = reproduce(&ReproduceOptions {
        out: a.out.clone(),
        repeats: a.repeats,
        progress: true,
    })?;
    emit(&md)?;
    eprintln!("report: {}", a.out.join("report.md").display());
    Ok(ExitCode::SUCCESS)
}
