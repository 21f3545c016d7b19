//! Mission metrics (DESIGN.md §3): slot errors e_i(t) = p_i(t) − p_i*(t) on true
//! positions after formation acquisition, GMAE (mean |e|) and FSE (mean over t of the
//! spread of e over the UAVs), formation sizes, the UGV's obstacle distance, rotation drift.

use serde::Serialize;

/// One metrics sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sample {
    pub t: f64,
    /// Ideal formation radius F_r(t)·r_max and the actual mean UAV distance from T_r(t).
    pub ideal_size: f64,
    pub actual_size: f64,
    /// UGV centre to the nearest obstacle surface (m).
    pub ugv_clearance: f64,
    /// Least-squares rotation of the formation against its slots (rad).
    pub rotation: f64,
    /// Errors count from here on (formation acquisition is over).
    pub after_acquisition: bool,
    /// T_r(t), the true, measured and desired UAV positions, the UGV position.
    pub leader: [f64; 2],
    pub uavs: Vec<[f64; 2]>,
    pub measured: Vec<[f64; 2]>,
    pub slots: Vec<[f64; 2]>,
    pub ugv: [f64; 2],
}

/// Running sums of the metrics.
#[derive(Debug, Clone, Default)]
pub struct Metrics {
    abs_sum: [f64; 2],
    abs_count: usize,
    fse_sum: [f64; 2],
    fse_count: usize,
    rot_abs_sum: f64,
    pub ugv_min_clearance: f64,
    pub samples: Vec<Sample>,
    /// Keep every sample (figures, tests) or only the sums (Monte-Carlo).
    pub keep_samples: bool,
}

impl Metrics {
    pub fn new(keep_samples: bool) -> Self {
        Self {
            ugv_min_clearance: f64::INFINITY,
            keep_samples,
            ..Default::default()
        }
    }

    /// Record slot errors (true positions) once formation acquisition is over.
    pub fn record_errors(&mut self, errors: &[[f64; 2]]) {
        if errors.is_empty() {
            return;
        }
        let n = errors.len() as f64;
        for k in 0..2 {
            let mean = errors.iter().map(|e| e[k]).sum::<f64>() / n;
            let var = errors.iter().map(|e| (e[k] - mean).powi(2)).sum::<f64>() / n;
            self.fse_sum[k] += var.sqrt();
            self.abs_sum[k] += errors.iter().map(|e| e[k].abs()).sum::<f64>();
        }
        self.abs_count += errors.len();
        self.fse_count += 1;
    }

    pub fn record(&mut self, s: Sample, after_acquisition: bool) {
        self.ugv_min_clearance = self.ugv_min_clearance.min(s.ugv_clearance);
        if after_acquisition {
            self.rot_abs_sum += s.rotation.abs();
        }
        if self.keep_samples {
            self.samples.push(s);
        }
    }

    /// GMAE_x, GMAE_y.
    pub fn gmae(&self) -> [f64; 2] {
        let n = self.abs_count.max(1) as f64;
        [self.abs_sum[0] / n, self.abs_sum[1] / n]
    }

    /// FSE_x, FSE_y.
    pub fn fse(&self) -> [f64; 2] {
        let n = self.fse_count.max(1) as f64;
        [self.fse_sum[0] / n, self.fse_sum[1] / n]
    }

    /// Mean |rotation| after acquisition, degrees.
    pub fn rotation_drift_deg(&self) -> f64 {
        (self.rot_abs_sum / self.fse_count.max(1) as f64).to_degrees()
    }
}

/// The outcome of one mission (the `--json` document of `skyguide world`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionResult {
    pub reached_goal: bool,
    pub collisions: usize,
    pub gmae_x: f64,
    pub gmae_y: f64,
    pub fse_x: f64,
    pub fse_y: f64,
    pub ugv_min_clearance_m: f64,
    pub mission_time_s: f64,
    /// Simulated time over wall time (the only wall-clock number; not used in results).
    pub real_time_factor: f64,
    pub controller: String,
    pub seed: u64,
    pub rotation_drift_deg: f64,
    /// Why the mission failed, if it did.
    pub failure: Option<String>,
}
