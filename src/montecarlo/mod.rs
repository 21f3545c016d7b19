//! Monte-Carlo robustness sweeps: many missions per controller, each with its own seed
//! derived from (S, run index), run in parallel (rayon), written to CSV as they finish
//! (so an interrupted sweep keeps what it did and resumes), sliced into shards for a
//! cluster, and summarised with confidence intervals.

mod density;
mod manifest;
pub mod merge;
mod oracle;
mod stats;

pub use density::{density_sweep, DensityError, DensityRow, DensitySweep};
pub use manifest::{manifest_path, world_digest, SweepManifest};
pub use oracle::{known, oracle_table, pair, split, OracleSummary, RatioStats, KNOWN};

pub use stats::{summarise, table, wilson, ControllerSummary, MetricStats};

use crate::metrics::MissionNumbers;
use crate::pipeline::{MissionSetup, SetupError, SetupOptions};
use crate::sim::{Mission, MissionOptions, MissionResult, SimError};
use crate::world::World;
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
    #[error(
        "{path}: its rows belong to another sweep ({field} {theirs} there, {ours} here); \
         give another --out or remove the file"
    )]
    OtherSweep {
        path: String,
        field: &'static str,
        ours: String,
        theirs: String,
    },
    #[error("{path}: {msg}; it belongs to another sweep")]
    ForeignRow { path: String, msg: String },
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
    pub numbers: MissionNumbers,
    /// Empty when the mission succeeded.
    pub failure: String,
}

/// The columns before and after the numbers.
const ID_COLUMNS: [&str; 5] = ["run", "seed", "controller", "reached_goal", "collisions"];

/// The CSV header: the id columns, [`MissionNumbers::NAMES`], `failure`.
pub fn header() -> String {
    let mut cols: Vec<&str> = ID_COLUMNS.to_vec();
    cols.extend(MissionNumbers::NAMES);
    cols.push("failure");
    cols.join(",")
}

impl RunRow {
    /// Success: goal reached, no collision, every metric finite.
    pub fn succeeded(&self) -> bool {
        self.failure.is_empty()
    }

    /// The row of a finished mission; a non-finite metric makes it a failure.
    pub fn from_result(run: u64, r: &MissionResult) -> Self {
        let failure = match (&r.failure, r.numbers.all_finite()) {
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
            numbers: r.numbers,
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
            numbers: MissionNumbers::missing(),
            failure: why,
        }
    }

    /// The CSV line (no newline), in the order of [`header`]. Floats use Rust's shortest
    /// round-trip form, so a row read back is bit-identical.
    pub fn to_csv(&self) -> String {
        let mut f: Vec<String> = vec![
            self.run.to_string(),
            self.seed.to_string(),
            self.controller.clone(),
            self.reached_goal.to_string(),
            self.collisions.to_string(),
        ];
        f.extend(self.numbers.values().iter().map(f64::to_string));
        f.push(self.failure.replace([',', '\n', '\r'], ";"));
        f.join(",")
    }

    /// Parse a line written by [`RunRow::to_csv`] under the header [`header`].
    pub fn from_csv(line: &str) -> Result<Self, String> {
        Columns::current().row(line)
    }
}

/// Where each field of a row stands in a CSV's header: the current one, or an older one
/// with fewer numbers (the missing ones read as NaN).
struct Columns {
    count: usize,
    /// Column of each of [`MissionNumbers::NAMES`].
    numbers: Vec<Option<usize>>,
}

impl Columns {
    fn current() -> Self {
        let n = MissionNumbers::NAMES.len();
        Self {
            count: ID_COLUMNS.len() + n + 1,
            numbers: (0..n).map(|i| Some(ID_COLUMNS.len() + i)).collect(),
        }
    }

    /// The layout of `header`: the id columns first and `failure` last, numbers between.
    fn of(header: &str) -> Option<Self> {
        let cols: Vec<&str> = header.split(',').collect();
        let (ids, rest) = cols.split_at_checked(ID_COLUMNS.len())?;
        let (failure, numbers) = rest.split_last()?;
        if ids != ID_COLUMNS || *failure != "failure" {
            return None;
        }
        Some(Self {
            count: cols.len(),
            numbers: MissionNumbers::NAMES
                .iter()
                .map(|n| {
                    numbers
                        .iter()
                        .position(|c| c == n)
                        .map(|i| i + ID_COLUMNS.len())
                })
                .collect(),
        })
    }

    fn row(&self, line: &str) -> Result<RunRow, String> {
        let f: Vec<&str> = line.splitn(self.count, ',').collect();
        if f.len() != self.count {
            return Err(format!("expected {} fields, got {}", self.count, f.len()));
        }
        let field = |i: usize| f.get(i).copied().unwrap_or_default();
        let mut values = Vec::with_capacity(self.numbers.len());
        for (name, col) in MissionNumbers::NAMES.iter().zip(&self.numbers) {
            values.push(match col {
                Some(i) => field(*i)
                    .parse::<f64>()
                    .map_err(|e| format!("{name}: {e}"))?,
                None => f64::NAN,
            });
        }
        Ok(RunRow {
            run: field(0).parse().map_err(|e| format!("run: {e}"))?,
            seed: field(1).parse().map_err(|e| format!("seed: {e}"))?,
            controller: field(2).to_string(),
            reached_goal: field(3).parse().map_err(|e| format!("reached_goal: {e}"))?,
            collisions: field(4).parse().map_err(|e| format!("collisions: {e}"))?,
            numbers: MissionNumbers::from_values(&values),
            failure: field(self.count - 1).to_string(),
        })
    }
}

/// Write `value` to `path` as pretty JSON with a final newline.
fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), SweepError> {
    let io = |msg: String| SweepError::Io {
        path: path.display().to_string(),
        msg,
    };
    let text = serde_json::to_string_pretty(value).map_err(|e| io(e.to_string()))?;
    std::fs::write(path, format!("{text}\n")).map_err(|e| io(e.to_string()))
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
    let mut columns = None;
    for (n, line) in text.lines().enumerate() {
        if n == 0 {
            columns = Columns::of(line);
            if columns.is_none() {
                return Err(SweepError::BadRow {
                    path: path.display().to_string(),
                    line: 1,
                    msg: format!("expected the header `{}`", header()),
                });
            }
            continue;
        }
        if line.trim().is_empty() {
            continue;
        }
        let parsed = match &columns {
            Some(c) => c.row(line),
            None => Err("no header".to_string()),
        };
        // A line cut by an interrupted write is dropped; the run is simply redone.
        match parsed {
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
/// a forest redrawn from the run's seed and planned again; with `known`, the same world
/// with its `sensing` section removed (the oracle: the map given).
fn setup<'a>(
    s: &'a Sweep<'_>,
    seed: u64,
    known: bool,
) -> Result<Cow<'a, MissionSetup>, SetupError> {
    let world = &s.setup.world;
    let opts = run_setup_options(world, seed);
    let oracle = known && world.spec.sensing.is_some();
    if !(opts.forest_seed.is_some() || oracle) {
        return Ok(Cow::Borrowed(s.setup));
    }
    if oracle {
        let mut w = world.clone();
        w.spec.sensing = None;
        return Ok(Cow::Owned(MissionSetup::from_world(&w, &opts)?));
    }
    Ok(Cow::Owned(MissionSetup::from_world(world, &opts)?))
}

/// How a run with seed `seed` sets up `world`: with `montecarlo.regenerate_forest`, its
/// forest redrawn from that seed.
pub fn run_setup_options(world: &World, seed: u64) -> SetupOptions {
    let regenerate = world
        .spec
        .montecarlo
        .as_ref()
        .is_some_and(|m| m.regenerate_forest);
    SetupOptions {
        forest_seed: regenerate.then_some(seed),
    }
}

/// How every sweep mission flies: sums only, the world's disturbances on.
pub fn sweep_options(controller: &str, seed: u64) -> MissionOptions {
    MissionOptions {
        keep_samples: false,
        disturbed: true,
        ..MissionOptions::new(controller, seed)
    }
}

/// Fly run `run` with law `law` and seed `seed`: the mission as the sweep describes it
/// (`law@known`: law with the map known, see [`oracle`]). [`run_with`] takes any
/// function of this shape.
pub fn fly_mission(
    s: &Sweep<'_>,
    _run: u64,
    law: &str,
    seed: u64,
) -> Result<MissionResult, RunError> {
    let (law, known) = split(law);
    let set = setup(s, seed, known)?;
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
        Ok(Ok(r)) => RunRow {
            // The sweep's entry (`law@known` for an oracle twin), not only the law.
            controller: law.to_string(),
            ..RunRow::from_result(run, &r)
        },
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
    let (flown_law, known) = split(law);
    let set = setup(s, seed, known).map_err(|e| e.to_string())?;
    let path = dir.join(format!(
        "{}-{law}-run{run}-seed{seed}.rrd",
        set.world.name()
    ));
    let rec = crate::log::Recorder::create(&path, &set).map_err(|e| e.to_string())?;
    let opts = sweep_options(flown_law, seed);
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

/// Refuse to resume rows of another sweep: the manifest beside the CSV (when there is
/// one; older CSVs have none) must name the same world, seed and shard, and every row
/// must be a run of this shard with the seed this sweep gives it.
fn check_resumed(m: &SweepManifest, csv: &Path, rows: &[RunRow]) -> Result<(), SweepError> {
    let path = csv.display().to_string();
    if !rows.is_empty() {
        if let Some(old) = SweepManifest::read(&manifest_path(csv))? {
            if let Some((field, ours, theirs)) = m.resume_mismatch(&old) {
                return Err(SweepError::OtherSweep {
                    path,
                    field,
                    ours,
                    theirs,
                });
            }
        }
    }
    for r in rows {
        m.owns(r).map_err(|msg| SweepError::ForeignRow {
            path: path.clone(),
            msg,
        })?;
    }
    Ok(())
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
    let manifest = SweepManifest::of(s);
    check_resumed(&manifest, &s.csv, &existing)?;
    manifest.write(&manifest_path(&s.csv))?;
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
    writeln!(file, "{}", header()).map_err(io)?;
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
