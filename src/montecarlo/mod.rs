//! Monte-Carlo robustness sweeps: many missions per controller, each with its own seed
//! derived from (S, run index), run in parallel (rayon), written to CSV as they finish
//! (so an interrupted sweep keeps what it did and resumes), sliced into shards for a
//! cluster, and summarised with confidence intervals.

mod stats;

pub use stats::{summarise, table, wilson, ControllerSummary, MetricStats};

use crate::pipeline::{MissionSetup, SetupError, SetupOptions};
use crate::sim::{Mission, MissionOptions, MissionResult, SimError};
use std::borrow::Cow;
use std::collections::BTreeSet;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A failed sweep set-up or I/O.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{path}: {msg}")]
    Io { path: String, msg: String },
    #[error("{path}:{line}: {msg}")]
    BadRow {
        path: String,
        line: usize,
        msg: String,
    },
    #[error("shard must be K/M with 0 <= K < M, got {0}")]
    BadShard(String),
    #[error("thread pool: {0}")]
    Pool(String),
}

/// Why one run of a sweep could not fly (a row with this reason; the sweep goes on).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("set-up: {0}")]
    Setup(#[from] SetupError),
    #[error("set-up: {0}")]
    Sim(#[from] SimError),
}

/// One row of the results CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    pub run: u64,
    pub seed: u64,
    pub controller: String,
    pub reached_goal: bool,
    pub collisions: usize,
    pub gmae_x: f64,
    pub gmae_y: f64,
    pub fse_x: f64,
    pub fse_y: f64,
    pub ugv_min_clearance_m: f64,
    pub mission_time_s: f64,
    /// Empty when the mission succeeded.
    pub failure: String,
}

/// The CSV header.
pub const HEADER: &str = "run,seed,controller,reached_goal,collisions,gmae_x,gmae_y,fse_x,fse_y,ugv_min_clearance_m,mission_time_s,failure";

impl RunRow {
    /// Success: goal reached, no collision, every metric finite.
    pub fn succeeded(&self) -> bool {
        self.failure.is_empty()
    }

    /// The row of a finished mission; a non-finite metric makes it a failure.
    pub fn from_result(run: u64, r: &MissionResult) -> Self {
        let finite = [
            r.gmae_x,
            r.gmae_y,
            r.fse_x,
            r.fse_y,
            r.ugv_min_clearance_m,
            r.mission_time_s,
        ]
        .iter()
        .all(|v| v.is_finite());
        let failure = match (&r.failure, finite) {
            (Some(f), _) => f.to_string(),
            (None, false) => "non-finite metric".to_string(),
            (None, true) => String::new(),
        };
        Self {
            run,
            seed: r.seed,
            controller: r.controller.clone(),
            reached_goal: r.reached_goal,
            collisions: r.collisions,
            gmae_x: r.gmae_x,
            gmae_y: r.gmae_y,
            fse_x: r.fse_x,
            fse_y: r.fse_y,
            ugv_min_clearance_m: r.ugv_min_clearance_m,
            mission_time_s: r.mission_time_s,
            failure,
        }
    }

    fn failed(run: u64, seed: u64, controller: &str, why: String) -> Self {
        Self {
            run,
            seed,
            controller: controller.to_string(),
            reached_goal: false,
            collisions: 0,
            gmae_x: f64::NAN,
            gmae_y: f64::NAN,
            fse_x: f64::NAN,
            fse_y: f64::NAN,
            ugv_min_clearance_m: f64::NAN,
            mission_time_s: f64::NAN,
            failure: why,
        }
    }

    /// The CSV line (no newline). Floats use Rust's shortest round-trip form, so a
    /// row read back is bit-identical.
    pub fn to_csv(&self) -> String {
        let failure = self.failure.replace([',', '\n', '\r'], ";");
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            self.run,
            self.seed,
            self.controller,
            self.reached_goal,
            self.collisions,
            self.gmae_x,
            self.gmae_y,
            self.fse_x,
            self.fse_y,
            self.ugv_min_clearance_m,
            self.mission_time_s,
            failure
        )
    }

    /// Parse a CSV line written by [`RunRow::to_csv`].
    pub fn from_csv(line: &str) -> Result<Self, String> {
        let f: Vec<&str> = line.splitn(12, ',').collect();
        if f.len() != 12 {
            return Err(format!("expected 12 fields, got {}", f.len()));
        }
        let num = |i: usize| {
            f[i].parse::<f64>()
                .map_err(|e| format!("field {}: {e}", i + 1))
        };
        Ok(Self {
            run: f[0].parse().map_err(|e| format!("run: {e}"))?,
            seed: f[1].parse().map_err(|e| format!("seed: {e}"))?,
            controller: f[2].to_string(),
            reached_goal: f[3].parse().map_err(|e| format!("reached_goal: {e}"))?,
            collisions: f[4].parse().map_err(|e| format!("collisions: {e}"))?,
            gmae_x: num(5)?,
            gmae_y: num(6)?,
            fse_x: num(7)?,
            fse_y: num(8)?,
            ugv_min_clearance_m: num(9)?,
            mission_time_s: num(10)?,
            failure: f[11].to_string(),
        })
    }
}

/// The seed of run `i` of a sweep with seed `s` (SplitMix64 of both).
pub fn run_seed(s: u64, i: u64) -> u64 {
    let mut z = s.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(i.wrapping_add(1)));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Parse `K/M`.
pub fn parse_shard(s: &str) -> Result<(u64, u64), SweepError> {
    let bad = || SweepError::BadShard(s.to_string());
    let (k, m) = s.split_once('/').ok_or_else(bad)?;
    let (k, m): (u64, u64) = (
        k.trim().parse().map_err(|_| bad())?,
        m.trim().parse().map_err(|_| bad())?,
    );
    if m == 0 || k >= m {
        return Err(bad());
    }
    Ok((k, m))
}

/// What to sweep.
pub struct Sweep<'a> {
    /// The mission every run flies (planned again per run with `regenerate_forest`).
    pub setup: &'a MissionSetup,
    pub runs: u64,
    /// Formation laws by registry name.
    pub controllers: Vec<String>,
    pub seed: u64,
    pub jobs: usize,
    pub shard: (u64, u64),
    /// Results CSV (appended to; rows already there are skipped when resuming).
    pub csv: PathBuf,
    pub resume: bool,
    /// Write a recording for each failed run into this folder.
    pub rrd_failures: Option<PathBuf>,
    pub progress: bool,
}

/// Rows of a results CSV (header checked; blank lines skipped).
pub fn read_csv(path: &Path) -> Result<Vec<RunRow>, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|e| SweepError::Io {
        path: path.display().to_string(),
        msg: e.to_string(),
    })?;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if n == 0 {
            if line != HEADER {
                return Err(SweepError::BadRow {
                    path: path.display().to_string(),
                    line: 1,
                    msg: format!("expected the header `{HEADER}`"),
                });
            }
            continue;
        }
        if line.trim().is_empty() {
            continue;
        }
        // A line cut by an interrupted write is dropped; the run is simply redone.
        match RunRow::from_csv(line) {
            Ok(r) => rows.push(r),
            // The last line alone may be cut short: its run is simply redone.
            Err(_) if n + 1 == text.lines().count() => {}
            Err(msg) => {
                return Err(SweepError::BadRow {
                    path: path.display().to_string(),
                    line: n + 1,
                    msg,
                })
            }
        }
    }
    Ok(rows)
}

/// The mission one run flies: the sweep's own, or, with `montecarlo.regenerate_forest`,
/// a forest redrawn from the run's seed and planned again.
fn setup<'a>(s: &'a Sweep<'_>, seed: u64) -> Result<Cow<'a, MissionSetup>, SetupError> {
    let world = &s.setup.world;
    let regenerate = world
        .spec
        .montecarlo
        .as_ref()
        .is_some_and(|m| m.regenerate_forest);
    if !regenerate {
        return Ok(Cow::Borrowed(s.setup));
    }
    let opts = SetupOptions {
        forest_seed: Some(seed),
    };
    Ok(Cow::Owned(MissionSetup::from_world(world, &opts)?))
}

/// How every sweep mission flies: sums only, the world's disturbances on.
fn sweep_options(controller: &str, seed: u64) -> MissionOptions {
    MissionOptions {
        keep_samples: false,
        disturbed: true,
        ..MissionOptions::new(controller, seed)
    }
}

/// Fly run `run` with law `law` and seed `seed`: the mission as the sweep describes it.
/// [`run_with`] takes any function of this shape.
pub fn fly_mission(
    s: &Sweep<'_>,
    _run: u64,
    law: &str,
    seed: u64,
) -> Result<MissionResult, RunError> {
    let set = setup(s, seed)?;
    let mut m = Mission::new(&set, &sweep_options(law, seed))?;
    Ok(m.run())
}

fn fly_one<F, E>(s: &Sweep<'_>, fly: &F, run: u64, law: &str) -> RunRow
where
    F: Fn(&Sweep<'_>, u64, &str, u64) -> Result<MissionResult, E>,
    E: std::fmt::Display,
{
    let seed = run_seed(s.seed, run);
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| fly(s, run, law, seed)));
    let row = match outcome {
        Ok(Ok(r)) => RunRow::from_result(run, &r),
        Ok(Err(e)) => RunRow::failed(run, seed, law, e.to_string()),
        Err(p) => RunRow::failed(run, seed, law, format!("panic: {}", panic_text(&*p))),
    };
    if !row.succeeded() {
        if let Some(dir) = &s.rrd_failures {
            if let Err(e) = record_failure(s, dir, run, seed, law) {
                eprintln!("run {run} ({law}, seed {seed}): no recording of the failure: {e}");
            }
        }
    }
    row
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}

/// Re-fly a failed run with a recording (deterministic: same seed, same mission).
fn record_failure(s: &Sweep<'_>, dir: &Path, run: u64, seed: u64, law: &str) -> Result<(), String> {
    let set = setup(s, seed).map_err(|e| e.to_string())?;
    let path = dir.join(format!(
        "{}-{law}-run{run}-seed{seed}.rrd",
        set.world.name()
    ));
    let rec = crate::log::Recorder::create(&path, &set).map_err(|e| e.to_string())?;
    let opts = sweep_options(law, seed);
    let mut m = Mission::builder(&set, &opts)
        .add(crate::sim::Stage::Log, rec)
        .build()
        .map_err(|e| e.to_string())?;
    let flown = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| m.run()));
    m.finish().map_err(|e| e.to_string())?;
    flown
        .map(|_| ())
        .map_err(|p| format!("panic: {}", panic_text(&*p)))
}

/// Run the sweep; returns every row of the CSV afterwards (old and new).
pub fn run(s: &Sweep<'_>) -> Result<Vec<RunRow>, SweepError> {
    run_with(s, fly_mission)
}

/// Run the sweep with `fly` in place of [`fly_mission`] (a panic or an `Err` from it
/// becomes a failure row with its reason; the sweep goes on).
pub fn run_with<F, E>(s: &Sweep<'_>, fly: F) -> Result<Vec<RunRow>, SweepError>
where
    F: Fn(&Sweep<'_>, u64, &str, u64) -> Result<MissionResult, E> + Sync,
    E: std::fmt::Display,
{
    let io = |e: std::io::Error| SweepError::Io {
        path: s.csv.display().to_string(),
        msg: e.to_string(),
    };
    if let Some(dir) = s.csv.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let existing = if s.resume && s.csv.is_file() {
        read_csv(&s.csv)?
    } else {
        Vec::new()
    };
    let done: BTreeSet<(u64, String)> = existing
        .iter()
        .map(|r| (r.run, r.controller.clone()))
        .collect();
    let todo: Vec<(u64, &str)> = (0..s.runs)
        .filter(|i| i % s.shard.1 == s.shard.0)
        .flat_map(|i| s.controllers.iter().map(move |c| (i, c.as_str())))
        .filter(|(i, c)| !done.contains(&(*i, c.to_string())))
        .collect();
    // Rewrite the kept rows (drops a line cut by an interruption), then append.
    let mut file = std::fs::File::create(&s.csv).map_err(io)?;
    writeln!(file, "{HEADER}").map_err(io)?;
    for r in &existing {
        writeln!(file, "{}", r.to_csv()).map_err(io)?;
    }
    file.flush().map_err(io)?;
    let file = Mutex::new(file);
    let bar = if s.progress {
        indicatif::ProgressBar::new(todo.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {msg} failed, ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message("0");
    let failures = std::sync::atomic::AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(s.jobs.max(1))
        .build()
        .map_err(|e| SweepError::Pool(e.to_string()))?;
    let written: Result<(), SweepError> = pool.install(|| {
        use rayon::prelude::*;
        todo.par_iter().try_for_each(|&(i, c)| {
            let row = fly_one(s, &fly, i, c);
            if !row.succeeded() {
                let n = failures.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                bar.set_message(n.to_string());
            }
            let mut f = file
                .lock()
                .map_err(|_| SweepError::Pool("results file lock poisoned".into()))?;
            writeln!(f, "{}", row.to_csv())
                .and_then(|()| f.flush())
                .map_err(io)?;
            bar.inc(1);
            Ok(())
        })
    });
    bar.finish_and_clear();
    written?;
    read_csv(&s.csv)
}
