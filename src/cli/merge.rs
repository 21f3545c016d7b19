//! `skyguide merge`: the shard CSVs of a cluster sweep, checked to be one sweep and
//! complete, into the merged rows, the summary, summary.json and the box plots.

use super::{emit, BadInput};
use skyguide::montecarlo::{self as mc, merge::MergeError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct MergeArgs {
    /// Folders holding `runs*.csv` files (each with its `.json` manifest).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write merged.csv, summary.json and boxplots.png (default:
    /// out/merge-<world>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Summarise even when shards or runs are missing (they are listed in summary.json).
    #[arg(long)]
    pub partial: bool,
    /// Print the summary as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: MergeArgs) -> anyhow::Result<ExitCode> {
    let bad = |e: MergeError| match e {
        // An unreadable file is an I/O failure; everything else is the input's fault.
        MergeError::Sweep(mc::SweepError::Io { .. }) => anyhow::Error::new(e),
        e => anyhow::Error::new(BadInput(e.to_string())),
    };
    let files = mc::merge::shard_files(&a.dirs).map_err(bad)?;
    let merged = mc::merge::merge(&files).map_err(bad)?;
    let m = &merged.manifest;
    if !merged.missing.is_empty() {
        let gaps = merged.missing.describe(m.shard[1]);
        if !a.partial {
            return Err(anyhow::Error::new(BadInput(format!(
                "{} ({} shards, {} runs): incomplete; resubmit what is missing, or \
                 --partial to summarise what is there\n{gaps}",
                m.world, m.shard[1], m.runs
            ))));
        }
        eprintln!("incomplete (--partial):\n{gaps}");
    }
    let dir = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("merge-{}", m.world)));
    std::fs::create_dir_all(&dir)
        .map_err(|e| anyhow::anyhow!("{}: cannot create the folder: {e}", dir.display()))?;
    mc::merge::write_csv(&dir.join("merged.csv"), &merged.rows)?;
    let summary = mc::merge::SweepSummary::new(m, &merged.rows, merged.missing.clone());
    summary.write(&dir.join("summary.json"))?;
    let png = dir.join("boxplots.png");
    skyguide::report::sweep_plot::box_plots(&png, &merged.rows)?;
    if a.json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&summary)?))?;
    } else {
        emit(&mc::table(&summary.controllers))?;
    }
    eprintln!(
        "merged {} shard files ({} rows) into {}",
        merged.files.len(),
        merged.rows.len(),
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}
