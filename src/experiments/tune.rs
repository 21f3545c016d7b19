//! `skyguide tune`: a documented search for one law's gains on a world, over tuning
//! seeds the caller keeps apart from the seeds it reports on. A compass search on a
//! log scale (each gain ×s and ÷s in turn, the step s halved in log after a pass that
//! improves nothing), deterministic for a given world and seed list.

use super::ExperimentError;
use crate::montecarlo::run_seed;
use crate::pipeline::{MissionSetup, SetupOptions};
use crate::sim::{Failure, Mission, MissionOptions, MissionResult};
use crate::world::{ControlSpec, World};
use rayon::prelude::*;
use serde::Serialize;

/// One tunable gain of a law: its name in the law's `control` section, how to read and
/// write it, and the bounds the search keeps it in.
pub struct Gain {
    pub name: &'static str,
    pub get: fn(&ControlSpec) -> f64,
    pub set: fn(&mut ControlSpec, f64),
    pub min: f64,
    pub max: f64,
}

macro_rules! gain {
    ($law:ident . $field:ident, $min:expr, $max:expr) => {
        Gain {
            name: stringify!($field),
            get: |c| c.$law.$field,
            set: |c, v| c.$law.$field = v,
            min: $min,
            max: $max,
        }
    };
}

const RGC: [Gain; 3] = [
    gain!(rgc.k_v, 0.02, 10.0),
    gain!(rgc.k_heading, 0.05, 10.0),
    gain!(rgc.k_acquire, 0.05, 5.0),
];
const RGC_DISTRIBUTED: [Gain; 3] = [
    gain!(rgc_distributed.k_v, 5e-4, 1.0),
    gain!(rgc_distributed.k_heading, 0.05, 10.0),
    gain!(rgc_distributed.k_acquire, 0.05, 5.0),
];
const APF: [Gain; 2] = [gain!(apf.k_att, 0.05, 10.0), gain!(apf.e_max, 0.1, 10.0)];
const APF_PAIRWISE: [Gain; 2] = [
    gain!(apf_pairwise.k_d, 0.05, 10.0),
    gain!(apf_pairwise.k_c, 0.05, 10.0),
];

/// The gains `tune` searches for `law` (the laws of the default registry): the tracking
/// gains. The separation terms (RGC's is the formation's safety distance, the APFs'
/// k_rep and rho) stay at the world file's: a few tuning seeds free of collisions do
/// not show that a weaker repulsion is safe (a search that lowered apf_pairwise's k_rep
/// from 1 to 0.25 flew its tuning seeds clean, then collided in 3 of 20 report runs).
pub fn gains_of(law: &str) -> Result<&'static [Gain], ExperimentError> {
    match law {
        "rgc" => Ok(&RGC),
        "rgc_distributed" => Ok(&RGC_DISTRIBUTED),
        "apf" => Ok(&APF),
        "apf_pairwise" => Ok(&APF_PAIRWISE),
        other => Err(ExperimentError::Tune(format!(
            "no tunable gains for law `{other}` (expected rgc, rgc_distributed, apf or apf_pairwise)"
        ))),
    }
}

/// What the search minimises, per mission, averaged over the seeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// GMAE x + y (m) over the tracking window (the paper's headline metric).
    Gmae,
    /// The formation-size error's standard deviation (m) over the tracking window
    /// (Fig. 9a): for a law that keeps no heading (`apf_pairwise`), whose slot errors
    /// measure the formation's free rotation rather than its tracking.
    Size,
}

impl Objective {
    /// The name `--objective` takes.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Gmae => "gmae",
            Objective::Size => "size",
        }
    }
}

/// What to tune and how.
#[derive(Debug, Clone)]
pub struct TuneOptions {
    pub law: String,
    pub objective: Objective,
    /// Run indices of the world's seed stream (`run_seed(sim.seed, i)`, the stream
    /// `montecarlo` and `reproduce` draw their runs from); each run is flown as
    /// `montecarlo` flies it, with the world's `montecarlo` disturbances (wind, mass,
    /// faults) drawn from its seed; a `regenerate_forest` is not redrawn: every run
    /// flies the world's own forest and plan.
    pub runs: std::ops::Range<u64>,
    /// Stop each tuning mission at this simulated time (s) instead of the world's
    /// `sim.time_limit`: the objective is then the tracking window up to it.
    pub time_limit_s: Option<f64>,
    /// Candidate gain sets to evaluate at most (the start counts as one).
    pub max_evaluations: usize,
    /// A candidate whose slowest acquisition over the seeds exceeds this (s) is
    /// rejected, so that tracking accuracy is not bought with a slower acquisition
    /// (default: twice the start gains' slowest, or half the time limit when the start
    /// fails).
    pub max_acquisition_s: Option<f64>,
    pub jobs: usize,
}

/// How a candidate stands: the search prefers a lower standing, then a lower objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Standing {
    /// Every mission flew without failing and acquired its formation within the bound.
    Valid,
    /// Some mission acquired too slowly or never (its objective then counts the
    /// whole run after the hold, so the search can still walk toward acquiring).
    SlowAcquisition,
    /// Some mission failed (a collision, or a failure other than the tuning time limit).
    Failed,
}

/// One evaluated gain set.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    pub gains: Vec<(String, f64)>,
    pub standing: Standing,
    /// Mean over the seeds of the [`Objective`] over the tracking window (the whole run
    /// after the hold for a mission that never acquired); infinite when one failed.
    pub objective: f64,
    /// The slowest acquisition over the seeds (s).
    pub acquisition_s: f64,
    /// Why the candidate is not valid, as "seed: reason".
    pub why: Option<String>,
}

impl Candidate {
    /// Whether `self` is better than `other`.
    pub fn beats(&self, other: &Candidate) -> bool {
        (self.standing, self.objective) < (other.standing, other.objective)
    }
}

/// The outcome of a search.
#[derive(Debug, Clone, Serialize)]
pub struct Tuned {
    pub law: String,
    pub objective: Objective,
    pub seeds: Vec<u64>,
    pub runs: [u64; 2],
    pub time_limit_s: f64,
    pub max_acquisition_s: f64,
    pub start: Candidate,
    pub best: Candidate,
    /// Every candidate in the order evaluated.
    pub trace: Vec<Candidate>,
}

impl Tuned {
    /// Write the best gains into `spec`.
    pub fn apply(&self, spec: &mut ControlSpec) -> Result<(), ExperimentError> {
        for g in gains_of(&self.law)? {
            if let Some((_, v)) = self.best.gains.iter().find(|(n, _)| n == g.name) {
                (g.set)(spec, *v);
            }
        }
        Ok(())
    }

    /// The best gains as the RON of the world file's `control` section.
    pub fn ron(&self) -> String {
        let fields: Vec<String> = self
            .best
            .gains
            .iter()
            .map(|(n, v)| format!("{n}: {}", short(*v)))
            .collect();
        format!("control: ({}: ({}))", self.law, fields.join(", "))
    }
}

/// A gain to four significant digits, as the world file would hold it.
pub fn short(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(3 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// The tuning objective of one mission over the tracking window (over the whole run
/// after the hold when the formation was never acquired), or `Err` with why the mission
/// does not count (a collision or any failure but the tuning time limit).
fn mission_objective(r: &MissionResult, objective: Objective, limit_s: f64) -> Result<f64, String> {
    match &r.failure {
        None => {}
        Some(Failure::TimeLimit { limit_s: l }) if (*l - limit_s).abs() < 1e-9 => {}
        Some(f) => return Err(f.to_string()),
    }
    if r.collisions > 0 {
        return Err("collision".to_string());
    }
    let n = &r.numbers;
    let (tracking, whole) = match objective {
        Objective::Gmae => (n.tracking_gmae_x + n.tracking_gmae_y, n.gmae_x + n.gmae_y),
        Objective::Size => (n.tracking_size_error_std_m, n.size_error_std_m),
    };
    let v = if tracking.is_finite() {
        tracking
    } else {
        whole
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err("no error measured".to_string())
    }
}

/// Flies candidate gain sets on the tuning seeds.
struct Evaluator<'a> {
    base: MissionSetup,
    gains: &'static [Gain],
    seeds: Vec<u64>,
    pool: rayon::ThreadPool,
    opts: &'a TuneOptions,
    limit: f64,
}

impl Evaluator<'_> {
    /// Fly every candidate of `batch` on every seed; a candidate whose slowest
    /// acquisition exceeds `bound` (s) is not valid.
    fn evaluate(&self, batch: &[Vec<f64>], bound: f64) -> Result<Vec<Candidate>, ExperimentError> {
        let jobs: Vec<(&Vec<f64>, usize, u64)> = batch
            .iter()
            .enumerate()
            .flat_map(|(k, v)| self.seeds.iter().map(move |s| (v, k, *s)))
            .collect();
        let flown: Vec<Result<(usize, u64, MissionResult), ExperimentError>> =
            self.pool.install(|| {
                jobs.par_iter()
                    .map(|&(values, k, seed)| {
                        let mut setup = self.base.clone();
                        for (g, v) in self.gains.iter().zip(values) {
                            (g.set)(&mut setup.world.spec.control, *v);
                        }
                        // As `montecarlo` flies the run: with the world's disturbances.
                        let opts = MissionOptions {
                            disturbed: setup.world.spec.montecarlo.is_some(),
                            ..MissionOptions::new(&self.opts.law, seed)
                        };
                        Ok((k, seed, Mission::new(&setup, &opts)?.run()))
                    })
                    .collect()
            });
        let flown = flown.into_iter().collect::<Result<Vec<_>, _>>()?;
        Ok(batch
            .iter()
            .enumerate()
            .map(|(k, values)| {
                let runs: Vec<(u64, &MissionResult)> = flown
                    .iter()
                    .filter(|(kk, _, _)| *kk == k)
                    .map(|(_, seed, r)| (*seed, r))
                    .collect();
                self.judge(values, &runs, bound)
            })
            .collect())
    }

    /// The candidate `values` from its missions.
    fn judge(&self, values: &[f64], runs: &[(u64, &MissionResult)], bound: f64) -> Candidate {
        let mut sum = 0.0;
        let mut acquisition = 0.0f64;
        let (mut failed, mut slow) = (None, None);
        for (seed, r) in runs {
            let t = r.numbers.acquisition_time_s;
            acquisition = acquisition.max(t);
            if !r.numbers.tracking_gmae_x.is_finite() {
                slow.get_or_insert(format!("{seed}: never acquired its formation"));
            } else if t > bound {
                slow.get_or_insert(format!("{seed}: acquired at {t:.1} s, beyond {bound:.1} s"));
            }
            match mission_objective(r, self.opts.objective, self.limit) {
                Ok(v) => sum += v,
                Err(why) => {
                    failed.get_or_insert(format!("{seed}: {why}"));
                }
            }
        }
        let (standing, why) = match (failed, slow) {
            (Some(f), _) => (Standing::Failed, Some(f)),
            (None, Some(s)) => (Standing::SlowAcquisition, Some(s)),
            (None, None) => (Standing::Valid, None),
        };
        Candidate {
            gains: self
                .gains
                .iter()
                .zip(values)
                .map(|(g, v)| (g.name.to_string(), *v))
                .collect(),
            standing,
            objective: if standing == Standing::Failed {
                f64::INFINITY
            } else {
                sum / runs.len().max(1) as f64
            },
            acquisition_s: acquisition,
            why,
        }
    }
}

/// The compass search's next candidates: gain `i` of `best` ×`step` and ÷`step`, within
/// its bounds (a candidate that the bounds leave equal to `best` is skipped).
fn neighbours(best: &[f64], i: usize, g: &Gain, step: f64) -> Vec<Vec<f64>> {
    [step, 1.0 / step]
        .iter()
        .filter_map(|f| {
            let now = *best.get(i)?;
            let x = (now * f).clamp(g.min, g.max);
            (x != now).then(|| {
                let mut v = best.to_vec();
                if let Some(slot) = v.get_mut(i) {
                    *slot = short(x);
                }
                v
            })
        })
        .collect()
}

/// Search `opts.law`'s gains on `world`, starting from the world's own.
pub fn tune(
    world: &World,
    opts: &TuneOptions,
    progress: &(dyn Fn(&Candidate) + Sync),
) -> Result<Tuned, ExperimentError> {
    let gains = gains_of(&opts.law)?;
    if opts.runs.is_empty() {
        return Err(ExperimentError::Tune(
            "no tuning seeds (an empty range)".into(),
        ));
    }
    let mut base = MissionSetup::from_world(world, &SetupOptions::default())?;
    let limit = opts.time_limit_s.unwrap_or(base.world.spec.sim.time_limit);
    base.world.spec.sim.time_limit = limit;
    let ev = Evaluator {
        base,
        gains,
        seeds: opts
            .runs
            .clone()
            .map(|i| run_seed(world.spec.sim.seed, i))
            .collect(),
        pool: rayon::ThreadPoolBuilder::new()
            .num_threads(opts.jobs.max(1))
            .build()
            .map_err(|e| ExperimentError::Pool(e.to_string()))?,
        opts,
        limit,
    };
    let start_values: Vec<f64> = gains.iter().map(|g| (g.get)(&world.spec.control)).collect();
    let unbounded = opts.max_acquisition_s.unwrap_or(f64::INFINITY);
    let start = ev
        .evaluate(std::slice::from_ref(&start_values), unbounded)?
        .pop()
        .ok_or_else(|| ExperimentError::Tune("no start".into()))?;
    progress(&start);
    let bound = opts
        .max_acquisition_s
        .unwrap_or(if start.standing == Standing::Valid {
            2.0 * start.acquisition_s
        } else {
            0.5 * limit
        });
    let mut trace = vec![start.clone()];
    let mut best = (start_values, start.clone());
    let mut step = 2.0f64;
    while trace.len() < opts.max_evaluations && step > 1.05 {
        let mut improved = false;
        for (i, g) in gains.iter().enumerate() {
            let mut batch = neighbours(&best.0, i, g, step);
            batch.truncate(opts.max_evaluations.saturating_sub(trace.len()));
            let results = ev.evaluate(&batch, bound)?;
            for (v, c) in batch.into_iter().zip(results) {
                progress(&c);
                if c.beats(&best.1) {
                    best = (v, c.clone());
                    improved = true;
                }
                trace.push(c);
            }
        }
        if !improved {
            step = step.sqrt();
        }
    }
    Ok(Tuned {
        law: opts.law.clone(),
        objective: opts.objective,
        seeds: ev.seeds,
        runs: [opts.runs.start, opts.runs.end],
        time_limit_s: limit,
        max_acquisition_s: bound,
        start,
        best: best.1,
        trace,
    })
}
