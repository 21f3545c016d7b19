//! `skyguide tune`: one law's gains searched on a world over tuning seeds.

use super::{check_laws, emit, BadInput};
use skyguide::experiments::tune::{tune, Candidate, Objective, Standing, TuneOptions};
use skyguide::World;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct TuneArgs {
    /// World file, or a bare name looked up in worlds/.
    pub world: String,
    /// The law whose gains are searched (rgc, rgc_distributed, apf, apf_pairwise).
    #[arg(long)]
    pub law: String,
    /// What the search minimises over the tracking window: gmae (GMAE x + y) or size
    /// (the formation-size error's std, for a law that keeps no heading).
    #[arg(long, value_enum, default_value = "gmae")]
    pub objective: Objective,
    /// Tuning runs A..B: run indices A to B−1 of the world's seed stream, the stream
    /// `montecarlo` and `reproduce` draw runs 0, 1, … from (keep them apart from the
    /// runs you report on; `reproduce` tunes on 100..103).
    #[arg(long, default_value = "100..103")]
    pub seeds: String,
    /// Stop each tuning mission at this simulated time (s); default: the world's
    /// `sim.time_limit` (whole missions).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Candidate gain sets to evaluate at most (each flies every tuning seed).
    #[arg(long, default_value_t = 16)]
    pub evaluations: usize,
    /// Reject gains whose slowest acquisition over the seeds exceeds this (s); default:
    /// twice that of the world's own gains.
    #[arg(long)]
    pub max_acquisition: Option<f64>,
    /// Threads (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub jobs: Option<usize>,
    /// Print one JSON document (the start, the best and every candidate) on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `A..B` as a non-empty range of run indices.
pub fn runs(s: &str) -> Result<std::ops::Range<u64>, BadInput> {
    let bad = || {
        BadInput(format!(
            "--seeds `{s}`: expected A..B with A < B (run indices)"
        ))
    };
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let (a, b): (u64, u64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a < b {
        Ok(a..b)
    } else {
        Err(bad())
    }
}

fn line(c: &Candidate) -> String {
    let g: Vec<String> = c.gains.iter().map(|(n, v)| format!("{n} {v}")).collect();
    let head = format!("{:.5}  {}", c.objective, g.join(", "));
    match (&c.why, c.standing) {
        (None, _) => format!("{head} (acquired by {:.1} s)", c.acquisition_s),
        (Some(w), Standing::Failed) => format!("failed  {} ({w})", g.join(", ")),
        (Some(w), _) => format!("{head} (not valid: {w})"),
    }
}

pub fn run(a: TuneArgs) -> anyhow::Result<ExitCode> {
    let world = World::load(&a.world)?;
    check_laws([a.law.as_str()])?;
    let runs = runs(&a.seeds)?;
    for (flag, v) in [
        ("--time-limit", a.time_limit),
        ("--max-acquisition", a.max_acquisition),
    ] {
        if let Some(t) = v.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(BadInput(format!("{flag} {t}: expected seconds > 0")).into());
        }
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let opts = TuneOptions {
        law: a.law.clone(),
        objective: a.objective,
        runs,
        time_limit_s: a.time_limit,
        max_evaluations: a.evaluations.max(1),
        max_acquisition_s: a.max_acquisition,
        jobs,
    };
    let quiet = a.json;
    let t = tune(&world, &opts, &|c: &Candidate| {
        if !quiet {
            eprintln!("  {}", line(c));
        }
    })?;
    if a.json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&t)?))?;
    } else {
        emit(&format!(
            "{} on {} (runs {}..{}, seeds {:?}, missions to {} s, acquisition within {:.1} s), {} over the tracking window:\n  start {}\n  best  {}\n{}\n",
            t.law,
            world.name(),
            t.runs[0],
            t.runs[1],
            t.seeds,
            t.time_limit_s,
            t.max_acquisition_s,
            t.objective.name(),
            line(&t.start),
            line(&t.best),
            t.ron()
        ))?;
    }
    Ok(ExitCode::SUCCESS)
}
