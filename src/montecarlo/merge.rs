//! Merging the shards of a cluster sweep: every shard's CSV checked against its manifest,
//! all manifests against each other (same world, seed, runs, laws, shard count), the
//! missing shards and runs named by number, and the summary a one-machine sweep writes.

use super::{read_csv, summarise, ControllerSummary, RunRow, SweepError, SweepManifest};
use serde::Serialize;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("no runs*.csv in {0}")]
    NoFiles(String),
    #[error("{0}: cannot read the folder: {1}")]
    Folder(String, String),
    #[error(
        "{0}: no manifest beside it ({1}); it was not written by `skyguide montecarlo` \
         of this version, so its world and seed cannot be checked"
    )]
    NoManifest(String, String),
    #[error("{b}: {field} is {vb}, but {a} has {va}: these are shards of different sweeps")]
    Mismatch {
        a: String,
        b: String,
        field: &'static str,
        va: String,
        vb: String,
    },
    #[error("shard {k}/{m} twice: {a} and {b}")]
    DuplicateShard {
        k: u64,
        m: u64,
        a: String,
        b: String,
    },
    #[error("{path}: {msg}")]
    ForeignRow { path: String, msg: String },
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

/// Runs of one law that no shard holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissingRuns {
    pub controller: String,
    pub runs: Vec<u64>,
}

/// What a merge lacks: shard indices with no CSV, and run indices per law with no row.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Missing {
    pub shards: Vec<u64>,
    pub runs: Vec<MissingRuns>,
}

impl Missing {
    pub fn is_empty(&self) -> bool {
        self.shards.is_empty() && self.runs.iter().all(|m| m.runs.is_empty())
    }

    /// One line per gap, numbers listed (the first 20, then how many in all).
    pub fn describe(&self, shard_count: u64) -> String {
        let list = |v: &[u64]| {
            let mut s: Vec<String> = v.iter().take(20).map(u64::to_string).collect();
            if v.len() > 20 {
                s.push(format!("… ({} in all)", v.len()));
            }
            s.join(", ")
        };
        let mut out = Vec::new();
        if !self.shards.is_empty() {
            out.push(format!(
                "shards missing (of {shard_count}): {}",
                list(&self.shards)
            ));
        }
        for m in self.runs.iter().filter(|m| !m.runs.is_empty()) {
            out.push(format!("{}: runs missing: {}", m.controller, list(&m.runs)));
        }
        out.join("\n")
    }
}

/// The shards merged.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The common manifest, with `shard` = `[0, M]`.
    pub manifest: SweepManifest,
    /// Every row, by run index and then in the manifest's order of laws.
    pub rows: Vec<RunRow>,
    pub missing: Missing,
    pub files: Vec<PathBuf>,
}

/// The results CSVs (`runs*.csv`) in each folder, in name order.
pub fn shard_files(dirs: &[PathBuf]) -> Result<Vec<PathBuf>, MergeError> {
    let mut all = Vec::new();
    for d in dirs {
        let folder = |e: std::io::Error| MergeError::Folder(d.display().to_string(), e.to_string());
        let mut files = Vec::new();
        for e in std::fs::read_dir(d).map_err(folder)? {
            let path = e.map_err(folder)?.path();
            let is_rows = path
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("runs") && n.ends_with(".csv"));
            if is_rows {
                files.push(path);
            }
        }
        files.sort();
        all.extend(files);
    }
    if all.is_empty() {
        let names: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        return Err(MergeError::NoFiles(names.join(", ")));
    }
    Ok(all)
}

/// Merge shard CSVs (each with its manifest beside it).
pub fn merge(files: &[PathBuf]) -> Result<Merged, MergeError> {
    let mut first: Option<(SweepManifest, &Path)> = None;
    let mut seen: Vec<(u64, &Path)> = Vec::new();
    let mut rows = Vec::new();
    for f in files {
        let mpath = super::manifest_path(f);
        let m = SweepManifest::read(&mpath)?.ok_or_else(|| {
            MergeError::NoManifest(f.display().to_string(), mpath.display().to_string())
        })?;
        if let Some((a, apath)) = &first {
            if let Some((field, va, vb)) = a.merge_mismatch(&m) {
                return Err(MergeError::Mismatch {
                    a: apath.display().to_string(),
                    b: f.display().to_string(),
                    field,
                    va,
                    vb,
                });
            }
        }
        if let Some((_, other)) = seen.iter().find(|(k, _)| *k == m.shard[0]) {
            return Err(MergeError::DuplicateShard {
                k: m.shard[0],
                m: m.shard[1],
                a: other.display().to_string(),
                b: f.display().to_string(),
            });
        }
        seen.push((m.shard[0], f));
        for r in read_csv(f)? {
            m.owns(&r).map_err(|msg| MergeError::ForeignRow {
                path: f.display().to_string(),
                msg,
            })?;
            rows.push(r);
        }
        if first.is_none() {
            first = Some((m, f));
        }
    }
    let (mut manifest, _) = first.ok_or_else(|| MergeError::NoFiles(String::new()))?;
    manifest.shard = [0, manifest.shard[1]];
    manifest.order_rows(&mut rows);
    rows.dedup_by(|a, b| a.run == b.run && a.controller == b.controller);
    let present: BTreeSet<u64> = seen.iter().map(|(k, _)| *k).collect();
    let missing = missing(&manifest, &rows, &present);
    Ok(Merged {
        manifest,
        rows,
        missing,
        files: files.to_vec(),
    })
}

/// The shards of `0..M` not in `present`, and per law the runs of `0..runs` with no row.
pub fn missing(m: &SweepManifest, rows: &[RunRow], present: &BTreeSet<u64>) -> Missing {
    let have: BTreeSet<(&str, u64)> = rows
        .iter()
        .map(|r| (r.controller.as_str(), r.run))
        .collect();
    Missing {
        shards: (0..m.shard[1]).filter(|k| !present.contains(k)).collect(),
        runs: m
            .controllers
            .iter()
            .map(|c| MissingRuns {
                controller: c.clone(),
                runs: (0..m.runs)
                    .filter(|i| !have.contains(&(c.as_str(), *i)))
                    .collect(),
            })
            .collect(),
    }
}

/// `summary.json` of a sweep, one machine's or merged: what was flown and its statistics.
#[derive(Debug, Clone, Serialize)]
pub struct SweepSummary {
    pub world: String,
    pub world_digest: String,
    pub seed: u64,
    pub runs: u64,
    pub shards: u64,
    pub complete: bool,
    pub missing: Missing,
    pub controllers: Vec<ControllerSummary>,
}

impl SweepSummary {
    pub fn new(m: &SweepManifest, rows: &[RunRow], missing: Missing) -> Self {
        Self {
            world: m.world.clone(),
            world_digest: m.world_digest.clone(),
            seed: m.seed,
            runs: m.runs,
            shards: m.shard[1],
            complete: missing.is_empty(),
            missing,
            controllers: summarise(rows),
        }
    }

    /// Write it as pretty JSON.
    pub fn write(&self, path: &Path) -> Result<(), SweepError> {
        super::write_json(path, self)
    }
}

/// Write rows as a results CSV (header first).
pub fn write_csv(path: &Path, rows: &[RunRow]) -> Result<(), SweepError> {
    let mut text = super::header();
    text.push('\n');
    for r in rows {
        text.push_str(&r.to_csv());
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| SweepError::Io {
        path: path.display().to_string(),
        msg: e.to_string(),
    })
}
