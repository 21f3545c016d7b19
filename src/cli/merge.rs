//! `skyguide merge`: the shard CSVs of a sweep into one summary.

use super::{emit, BadInput};
use anyhow::Context as _;
use skyguide::montecarlo as mc;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct MergeArgs {
    /// Folders holding `runs*.csv` files.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: MergeArgs) -> anyhow::Result<ExitCode> {
    let mut rows = Vec::new();
    for d in &a.dirs {
        let entries = std::fs::read_dir(d)
            .with_context(|| format!("{}: cannot read the folder", d.display()))
            .map_err(|e| anyhow::Error::new(BadInput(format!("{e:#}"))))?;
        let mut files = Vec::new();
        for e in entries {
            let path = e
                .with_context(|| format!("{}: cannot list the folder", d.display()))?
                .path();
            let is_rows = path
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("runs") && n.ends_with(".csv"));
            if is_rows {
                files.push(path);
            }
        }
        files.sort();
        for f in files {
            rows.extend(mc::read_csv(&f)?);
        }
    }
    let summary = mc::summarise(&rows);
    if a.json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&summary)?))?;
    } else {
        emit(&mc::table(&summary))?;
    }
    Ok(ExitCode::SUCCESS)
}
