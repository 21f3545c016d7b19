//! `skyguide reproduce`: the paper's experiments into one report.

use super::{emit, BadInput};
use skyguide::experiments::iv_b::IvBTuning;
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
    /// Paired seeds per law in the Section IV-B protocol settings (the claims).
    #[arg(long, default_value_t = 20, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(2..))]
    pub iv_b_runs: usize,
    /// Paired seeds per law in the further IV-B settings (paper-exact options, filter,
    /// wind, forest.ron).
    #[arg(long, default_value_t = 10, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(2..))]
    pub iv_b_further_runs: usize,
    /// Threads for the Section IV-B missions (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub jobs: Option<usize>,
    /// Tuning runs A..B of the IV-B gain search (run indices of paper_iv_b.ron's seed
    /// stream; must not overlap the report's runs).
    #[arg(long, default_value = "100..103")]
    pub tune_seeds: String,
    /// Simulated time (s) each tuning mission flies.
    #[arg(long, default_value_t = 300.0)]
    pub tune_time_limit: f64,
    /// Candidate gain sets per law (1: fly the world file's gains).
    #[arg(long, default_value_t = 16, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub tune_evaluations: usize,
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
    let tune_runs = super::tune::runs(&a.tune_seeds)?;
    let report_end = a.iv_b_runs.max(a.iv_b_further_runs) as u64;
    if tune_runs.start < report_end {
        return Err(BadInput(format!(
            "--tune-seeds {}: the tuning runs must not overlap the report's runs 0..{report_end}",
            a.tune_seeds
        ))
        .into());
    }
    if !(a.tune_time_limit.is_finite() && a.tune_time_limit > 0.0) {
        return Err(BadInput(format!(
            "--tune-time-limit {}: expected seconds > 0",
            a.tune_time_limit
        ))
        .into());
    }
    let md = reproduce(&ReproduceOptions {
        out: a.out.clone(),
        repeats: a.repeats,
        iv_b_runs: a.iv_b_runs,
        iv_b_further_runs: a.iv_b_further_runs,
        jobs,
        tuning: IvBTuning {
            runs: tune_runs,
            time_limit_s: a.tune_time_limit,
            evaluations: a.tune_evaluations,
        },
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
