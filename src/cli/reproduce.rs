//! `skyguide reproduce`: the paper's experiments into one report.

use super::emit;
use skyguide::experiments::oracle::OracleOptions;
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
    /// Regenerated forests of forest_unknown.ron in the closed loop against the oracle
    /// (each flown sensed and known by rgc and apf); 0 leaves the section out.
    #[arg(long, default_value_t = 20)]
    pub oracle_runs: u64,
    /// Trunk counts of that section's density sweep (empty: none).
    #[arg(long, value_delimiter = ',', default_value = "100,300,500")]
    pub oracle_densities: Vec<usize>,
    /// Forests per trunk count of the density sweep.
    #[arg(long, default_value_t = 6)]
    pub density_runs: u64,
}

pub fn run(a: ReproduceArgs) -> anyhow::Result<ExitCode> {
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let md = reproduce(&ReproduceOptions {
        out: a.out.clone(),
        repeats: a.repeats,
        iv_b_runs: a.iv_b_runs,
        jobs,
        progress: true,
        oracle: (a.oracle_runs > 0).then(|| OracleOptions {
            runs: a.oracle_runs,
            densities: a.oracle_densities.clone(),
            density_runs: a.density_runs,
            jobs,
        }),
    })?;
    emit(&md)?;
    eprintln!("report: {}", a.out.join("report.md").display());
    Ok(ExitCode::SUCCESS)
}
