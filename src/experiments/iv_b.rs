//! Section IV-B as the paper ran it: RGC against APF at the IV-B limits with the UAVs
//! starting scattered and the laws reading raw measurements (`paper_iv_b.ron`), for
//! paired seeds (both laws fly the same noise and start); then the same with the
//! paper-exact options (F_r rule, ω_0 of eq. (19)), with the position filter, with wind
//! and mass perturbation, and our fast forest setting, as further rows. Means with 95 % intervals per law and the paired differences.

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

/// The laws compared, in report order.
pub const IV_B_LAWS: [&str; 2] = ["rgc", "apf"];

/// The metrics of every IV-B row (names of [`MissionNumbers`]): the whole run after the
/// hold, the same over the tracking window (from the acquisition on), and the
/// acquisition on its own.
pub const IV_B_METRICS: [&str; 14] = [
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

/// One setting of the experiment: a world, whether the disturbances are on, the runs.
#[derive(Debug, Clone)]
pub struct IvBSetting {
    pub name: &'static str,
    pub world: World,
    pub disturbed: bool,
    pub runs: usize,
}

/// The settings: the paper's protocol; the same with the paper's F_r rule and eq. (19)'s
/// ω_0 for the reference rotation; with the filter; with wind (twice the runs); and our
/// forest.ron setting.
pub fn iv_b_settings(runs: usize) -> Result<Vec<IvBSetting>, ExperimentError> {
    let paper = World::load("paper_iv_b.ron")?;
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
            name: "paper protocol",
            world: paper,
            disturbed: false,
            runs,
        },
        IvBSetting {
            name: "paper-exact options",
            world: exact,
            disturbed: false,
            runs,
        },
        IvBSetting {
            name: "with filter",
            world: filtered,
            disturbed: false,
            runs,
        },
        IvBSetting {
            name: "with wind",
            world: windy,
            disturbed: true,
            runs: 2 * runs,
        },
        IvBSetting {
            name: "ours: forest.ron",
            world: World::load("forest.ron")?,
            disturbed: false,
            runs,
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

/// RGC − APF per metric over the seeds both flew successfully.
#[derive(Debug, Clone, Serialize)]
pub struct IvBPaired {
    pub setting: String,
    pub pairs: usize,
    pub differences: Vec<(String, MeanCi)>,
}

/// The whole experiment.
pub struct IvB {
    pub rows: Vec<IvBRow>,
    pub paired: Vec<IvBPaired>,
    /// Seed-1 missions of the paper protocol, per law, with every sample (figures).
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

/// Fly every setting for both laws on paired seeds (`jobs` threads), and the figure
/// missions. `progress` is called after each mission with (done, total).
pub fn iv_b(
    runs: usize,
    jobs: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<IvB, ExperimentError> {
    let settings = iv_b_settings(runs.max(2))?;
    let setups = settings
        .iter()
        .map(|s| MissionSetup::from_world(&s.world, &SetupOptions::default()))
        .collect::<Result<Vec<_>, _>>()?;
    let jobs_list: Vec<(usize, &str, u64)> = settings
        .iter()
        .enumerate()
        .flat_map(|(k, s)| {
            let seed0 = s.world.spec.sim.seed;
            (0..s.runs as u64).flat_map(move |i| {
                IV_B_LAWS
                    .iter()
                    .map(move |law| (k, *law, run_seed(seed0, i)))
            })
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
        for law in IV_B_LAWS {
            rows.push(row(s.name, law, &of(law)));
        }
        paired.push(pair(s.name, &of("rgc"), &of("apf")));
    }
    let figures = IV_B_LAWS
        .iter()
        .map(|law| {
            let setup = setups[0].clone();
            let opts = MissionOptions {
                keep_samples: true,
                ..MissionOptions::new(law, setup.world.spec.sim.seed)
            };
            let mut m = Mission::new(&setup, &opts)?;
            m.run();
            let samples = m.take_samples();
            Ok((law.to_string(), setup, samples))
        })
        .collect::<Result<Vec<_>, ExperimentError>>()?;
    Ok(IvB {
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

fn pair(setting: &str, a: &[(u64, &MissionResult)], b: &[(u64, &MissionResult)]) -> IvBPaired {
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
        pairs: both.len(),
        differences,
    }
}
