//! Section IV-B as the paper ran it: RGC (both forms) against [30] in both readings (the
//! slot-tracking and the pairwise APF) at the IV-B limits with the UAVs starting
//! scattered and the laws reading raw measurements (`paper_iv_b.ron`), for paired seeds
//! (every law flies the same noise and start), at the world's gains and at each law's
//! gains tuned on seeds of their own; then RGC against APF with the paper-exact options
//! (F_r rule, ω_0 of eq. (19)), with the position filter, with wind and mass
//! perturbation, and our fast forest setting, as further rows. Means with 95 % intervals
//! per law and the paired differences.

use super::tune::{tune, Candidate, Objective, TuneOptions, Tuned};
use super::ExperimentError;
use crate::metrics::{MissionNumbers, Sample};
use crate::montecarlo::run_seed;
use crate::pipeline::{MissionSetup, SetupOptions};
use crate::sim::{Mission, MissionOptions, MissionResult};
use crate::world::{ControlSpec, MonteCarloSpec, WindSpec, World};
use rayon::prelude::*;
use serde::Serialize;

/// Section IV-B of the paper: GMAE x/y and FSE x/y of the proposed scheme and of \[30\].
pub const PAPER_IV_B_RGC: [f64; 4] = [0.043, 0.089, 0.054, 0.109];
pub const PAPER_IV_B_APF: [f64; 4] = [0.070, 0.148, 0.091, 0.188];

/// The laws of the protocol rows, in report order: the proposed law in the forms of
/// eq. (15) and eq. (20), then [30] read as slot tracking and as pairwise potentials.
pub const IV_B_LAWS: [&str; 4] = ["rgc", "rgc_distributed", "apf", "apf_pairwise"];
/// The laws of the further settings.
pub const IV_B_PAIR: [&str; 2] = ["rgc", "apf"];
/// The proposed laws and the baselines of the paired differences (proposed − baseline).
pub const IV_B_PROPOSED: [&str; 2] = ["rgc", "rgc_distributed"];
pub const IV_B_BASELINES: [&str; 2] = ["apf", "apf_pairwise"];
/// The setting at the world's gains, and the one at the tuned gains the claims are
/// checked on.
pub const PROTOCOL: &str = "paper protocol";
pub const PROTOCOL_TUNED: &str = "paper protocol, tuned gains";

/// How `reproduce` tunes each law before the protocol rows.
#[derive(Debug, Clone)]
pub struct IvBTuning {
    /// Run indices of the tuning seeds (disjoint from the report's runs 0..).
    pub runs: std::ops::Range<u64>,
    /// Each tuning mission stops at this simulated time (s).
    pub time_limit_s: f64,
    /// Candidate gain sets per law.
    pub evaluations: usize,
}

impl Default for IvBTuning {
    /// Runs 100..103, missions to 300 s (the formation acquired by about 50 s, then
    /// 250 s of tracking), 16 candidates per law.
    fn default() -> Self {
        Self {
            runs: 100..103,
            time_limit_s: 300.0,
            evaluations: 16,
        }
    }
}

/// The objective `reproduce` tunes `law` on: GMAE, but the formation size for
/// `apf_pairwise`, which keeps no heading (its slot errors measure the formation's free
/// rotation).
pub fn tuning_objective(law: &str) -> Objective {
    if law == "apf_pairwise" {
        Objective::Size
    } else {
        Objective::Gmae
    }
}

/// Tune every law of [`IV_B_LAWS`] on `paper_iv_b.ron` (`jobs` threads), reporting
/// each candidate as (law, candidate).
pub fn iv_b_tuning(
    t: &IvBTuning,
    jobs: usize,
    progress: &(dyn Fn(&str, &Candidate) + Sync),
) -> Result<Vec<Tuned>, ExperimentError> {
    let paper = World::load("paper_iv_b.ron")?;
    IV_B_LAWS
        .iter()
        .map(|law| {
            let opts = TuneOptions {
                law: law.to_string(),
                objective: tuning_objective(law),
                runs: t.runs.clone(),
                time_limit_s: Some(t.time_limit_s),
                max_evaluations: t.evaluations,
                max_acquisition_s: None,
                jobs,
            };
            tune(&paper, &opts, &|c| progress(law, c))
        })
        .collect()
}

/// The metrics of every IV-B row (names of [`MissionNumbers`]): the whole run after the
/// hold, the same over the tracking window (from the acquisition on), and the
/// acquisition on its own.
pub const IV_B_METRICS: [&str; 15] = [
    "gmae_x",
    "gmae_y",
    "fse_x",
    "fse_y",
    "size_error_std_m",
    "tracking_gmae_x",
    "tracking_gmae_y",
    "tracking_fse_x",
    "tracking_fse_y",
    "tracking_size_error_std_m",
    "ugv_steering_effort",
    "ugv_energy_j",
    "acquisition_time_s",
    "acquisition_max_error_m",
    "rotation_drift_deg",
];

/// The wind of the disturbed rows: the Monte-Carlo robustness setting of
/// forest_windy.ron (mean 2 m/s, gusts 1 m/s, mass ±15 %).
pub fn iv_b_wind() -> MonteCarloSpec {
    MonteCarloSpec {
        regenerate_forest: false,
        mass_perturbation: 0.15,
        wind: Some(WindSpec {
            mean: (2.0, 0.0),
            gust_std: 1.0,
            gust_tau: 2.0,
            drag: 0.3,
        }),
        lose_uav: None,
        lose_uav_keeps_radio: false,
        lose_link: None,
        drop_sensor: None,
    }
}

/// One setting of the experiment: a world, whether the disturbances are on, the runs
/// and the laws flown.
#[derive(Debug, Clone)]
pub struct IvBSetting {
    pub name: &'static str,
    pub world: World,
    pub disturbed: bool,
    pub runs: usize,
    pub laws: &'static [&'static str],
}

/// The settings: the paper's protocol at the world's gains for RGC and APF and at the
/// `tuned` gains for every law; then for RGC and APF the same with the paper's F_r rule
/// and eq. (19)'s ω_0 for the reference rotation, with the filter, with wind, and our
/// forest.ron setting. The protocol settings fly `runs` paired seeds, the further ones
/// `further` (runs 0.. of the same seed stream).
pub fn iv_b_settings(
    runs: usize,
    further: usize,
    tuned: &[Tuned],
) -> Result<Vec<IvBSetting>, ExperimentError> {
    let paper = World::load("paper_iv_b.ron")?;
    let mut at_tuned = paper.clone();
    for t in tuned {
        t.apply(&mut at_tuned.spec.control)?;
    }
    let mut filtered = paper.clone();
    filtered.spec.sensors.filter_tau_s = 3.0;
    filtered.spec.control = ControlSpec::default();
    let mut windy = paper.clone();
    windy.spec.montecarlo = Some(iv_b_wind());
    let mut exact = paper.clone();
    exact.spec.planner.paper_formation_rule = true;
    exact.spec.planner.rotation_from_curvature = true;
    exact.spec.planner.paper_opt_recon = true;
    Ok(vec![
        IvBSetting {
            name: PROTOCOL,
            world: paper,
            disturbed: false,
            runs,
            laws: &IV_B_PAIR,
        },
        IvBSetting {
            name: PROTOCOL_TUNED,
            world: at_tuned,
            disturbed: false,
            runs,
            laws: &IV_B_LAWS,
        },
        IvBSetting {
            name: "paper-exact options",
            world: exact,
            disturbed: false,
            runs: further,
            laws: &IV_B_PAIR,
        },
        IvBSetting {
            name: "with filter",
            world: filtered,
            disturbed: false,
            runs: further,
            laws: &IV_B_PAIR,
        },
        IvBSetting {
            name: "with wind",
            world: windy,
            disturbed: true,
            runs: further,
            laws: &IV_B_PAIR,
        },
        IvBSetting {
            name: "ours: forest.ron",
            world: World::load("forest.ron")?,
            disturbed: false,
            runs: further,
            laws: &IV_B_PAIR,
        },
    ])
}

/// Mean and 95 % interval (Student t) of one metric over the runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeanCi {
    pub mean: f64,
    pub ci95: [f64; 2],
    pub n: usize,
}

impl MeanCi {
    /// Of the finite values in `v` (NaN mean and interval when none).
    pub fn of(v: &[f64]) -> Self {
        let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let half = if n > 1 {
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            t975(n - 1) * (var / n as f64).sqrt()
        } else {
            f64::NAN
        };
        Self {
            mean,
            ci95: [mean - half, mean + half],
            n,
        }
    }

    /// Half-width of the interval.
    pub fn half(&self) -> f64 {
        0.5 * (self.ci95[1] - self.ci95[0])
    }
}

/// The 97.5 % quantile of Student's t with `df` degrees of freedom (table to 30, then
/// the normal's 1.96 with the first-order correction).
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        d if d <= 30 => T[d - 1],
        d => 1.959_964 + 2.4 / d as f64,
    }
}

/// One law in one setting.
#[derive(Debug, Clone, Serialize)]
pub struct IvBRow {
    pub setting: String,
    pub law: String,
    pub runs: usize,
    /// Runs that reached the goal without a collision.
    pub successes: usize,
    /// Runs in which every slot error came within 0.5 m before the mission ended (a run
    /// that never did reports its mission time as `acquisition_time_s`).
    pub acquired: usize,
    /// Mean and interval of each of [`IV_B_METRICS`] over the successful runs.
    pub metrics: Vec<(String, MeanCi)>,
    /// Failures, as "seed: reason".
    pub failures: Vec<String>,
}

impl IvBRow {
    /// The statistics of metric `name`.
    pub fn get(&self, name: &str) -> Option<&MeanCi> {
        self.metrics.iter().find(|(n, _)| n == name).map(|(_, m)| m)
    }
}

/// Proposed − baseline per metric over the seeds both flew successfully.
#[derive(Debug, Clone, Serialize)]
pub struct IvBPaired {
    pub setting: String,
    pub proposed: String,
    pub baseline: String,
    pub pairs: usize,
    pub differences: Vec<(String, MeanCi)>,
}

/// The whole experiment.
pub struct IvB {
    /// Each law's tuning, in [`IV_B_LAWS`] order.
    pub tuned: Vec<Tuned>,
    pub tuning: IvBTuning,
    pub rows: Vec<IvBRow>,
    pub paired: Vec<IvBPaired>,
    /// Seed-1 missions of the protocol at the tuned gains, per law, with every sample
    /// (figures).
    pub figures: Vec<(String, MissionSetup, Vec<Sample>)>,
}

/// One mission of the experiment: (setting index, law, seed, result).
type Flown<'a> = (usize, &'a str, u64, MissionResult);

fn value(n: &MissionNumbers, name: &str) -> f64 {
    MissionNumbers::NAMES
        .iter()
        .position(|m| *m == name)
        .and_then(|i| n.values().get(i).copied())
        .unwrap_or(f64::NAN)
}

fn ok(r: &MissionResult) -> bool {
    r.reached_goal && r.collisions == 0 && r.failure.is_none()
}

/// Fly every setting for its laws on paired seeds (`runs` for the protocol, `further`
/// for the further settings; `jobs` threads) at the gains `tuned` found, and the figure
/// missions. `progress` is called after each mission with (done, total).
pub fn iv_b(
    [runs, further]: [usize; 2],
    jobs: usize,
    tuned: Vec<Tuned>,
    tuning: IvBTuning,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<IvB, ExperimentError> {
    let (runs, further) = (runs.max(2), further.max(2));
    let report_runs = 0..runs.max(further) as u64;
    if tuning.runs.start < report_runs.end && report_runs.start < tuning.runs.end {
        return Err(ExperimentError::Tune(format!(
            "tuning runs {}..{} overlap the report's runs {}..{}",
            tuning.runs.start, tuning.runs.end, report_runs.start, report_runs.end
        )));
    }
    let settings = iv_b_settings(runs, further, &tuned)?;
    let setups = settings
        .iter()
        .map(|s| MissionSetup::from_world(&s.world, &SetupOptions::default()))
        .collect::<Result<Vec<_>, _>>()?;
    let jobs_list: Vec<(usize, &str, u64)> = settings
        .iter()
        .enumerate()
        .flat_map(|(k, s)| {
            let seed0 = s.world.spec.sim.seed;
            (0..s.runs as u64)
                .flat_map(move |i| s.laws.iter().map(move |law| (k, *law, run_seed(seed0, i))))
        })
        .collect();
    let total = jobs_list.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| ExperimentError::Pool(e.to_string()))?;
    let flown: Vec<Result<Flown<'_>, ExperimentError>> = pool.install(|| {
        jobs_list
            .par_iter()
            .map(|&(k, law, seed)| {
                let opts = MissionOptions {
                    disturbed: settings[k].disturbed,
                    ..MissionOptions::new(law, seed)
                };
                let r = Mission::new(&setups[k], &opts)?.run();
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(d, total);
                Ok((k, law, seed, r))
            })
            .collect()
    });
    let flown = flown.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut rows = Vec::new();
    let mut paired = Vec::new();
    for (k, s) in settings.iter().enumerate() {
        let of = |law: &str| -> Vec<(u64, &MissionResult)> {
            flown
                .iter()
                .filter(|(kk, l, _, _)| *kk == k && *l == law)
                .map(|(_, _, seed, r)| (*seed, r))
                .collect()
        };
        for law in s.laws {
            rows.push(row(s.name, law, &of(law)));
        }
        for p in IV_B_PROPOSED.iter().filter(|l| s.laws.contains(l)) {
            for b in IV_B_BASELINES.iter().filter(|l| s.laws.contains(l)) {
                paired.push(pair(s.name, [p, b], &of(p), &of(b)));
            }
        }
    }
    let tuned_setup = settings
        .iter()
        .position(|s| s.name == PROTOCOL_TUNED)
        .and_then(|k| setups.get(k))
        .ok_or_else(|| ExperimentError::Tune("no tuned setting".into()))?;
    let figures = pool.install(|| {
        IV_B_LAWS
            .par_iter()
            .map(|law| {
                let setup = tuned_setup.clone();
                let opts = MissionOptions {
                    keep_samples: true,
                    ..MissionOptions::new(law, setup.world.spec.sim.seed)
                };
                let mut m = Mission::new(&setup, &opts)?;
                m.run();
                let samples = m.take_samples();
                Ok((law.to_string(), setup, samples))
            })
            .collect::<Result<Vec<_>, ExperimentError>>()
    })?;
    Ok(IvB {
        tuned,
        tuning,
        rows,
        paired,
        figures,
    })
}

fn row(setting: &str, law: &str, runs: &[(u64, &MissionResult)]) -> IvBRow {
    let good: Vec<&MissionResult> = runs.iter().map(|(_, r)| *r).filter(|r| ok(r)).collect();
    let metrics = IV_B_METRICS
        .iter()
        .map(|m| {
            let v: Vec<f64> = good.iter().map(|r| value(&r.numbers, m)).collect();
            (m.to_string(), MeanCi::of(&v))
        })
        .collect();
    IvBRow {
        setting: setting.to_string(),
        law: law.to_string(),
        runs: runs.len(),
        successes: good.len(),
        acquired: runs
            .iter()
            .filter(|(_, r)| r.numbers.acquisition_time_s < r.numbers.mission_time_s)
            .count(),
        metrics,
        failures: runs
            .iter()
            .filter(|(_, r)| !ok(r))
            .map(|(seed, r)| {
                let why = r
                    .failure
                    .as_ref()
                    .map_or("collision".to_string(), |f| f.to_string());
                format!("{seed}: {why}")
            })
            .collect(),
    }
}

fn pair(
    setting: &str,
    [proposed, baseline]: [&str; 2],
    a: &[(u64, &MissionResult)],
    b: &[(u64, &MissionResult)],
) -> IvBPaired {
    let both: Vec<(&MissionResult, &MissionResult)> = a
        .iter()
        .filter_map(|(s, ra)| b.iter().find(|(sb, _)| sb == s).map(|(_, rb)| (*ra, *rb)))
        .filter(|(ra, rb)| ok(ra) && ok(rb))
        .collect();
    let differences = IV_B_METRICS
        .iter()
        .map(|m| {
            let d: Vec<f64> = both
                .iter()
                .map(|(ra, rb)| value(&ra.numbers, m) - value(&rb.numbers, m))
                .collect();
            (m.to_string(), MeanCi::of(&d))
        })
        .collect();
    IvBPaired {
        setting: setting.to_string(),
        proposed: proposed.to_string(),
        baseline: baseline.to_string(),
        pairs: both.len(),
        differences,
    }
}
