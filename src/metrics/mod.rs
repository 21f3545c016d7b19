//! Mission metrics (DESIGN.md §3): the per-tick derived quantities ([`Derived`]: slot
//! errors e_i(t) = p_i(t) − p_i*(t) on true positions, ideal and actual formation size,
//! the UGV's obstacle distance, the formation's rotation), defined here once and read by
//! the accumulator, the CSV and the recorder alike; and their accumulation after
//! formation acquisition: GMAE (mean |e|), FSE (mean over t of the spread of e over the
//! UAVs), the UGV's smallest clearance, rotation drift.

mod guidance;
mod numbers;

pub use guidance::{inside, GuidanceMetrics, GuidanceTick, UgvGuidance, UgvTick, ACQUIRED_ERROR_M};
pub use numbers::MissionNumbers;

use crate::world::KnownObstacles;
use serde::Serialize;
use skyguide_controllers::{rotate, FormationRef, V2};

/// The quantities every consumer of a tick reads, computed once per tick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Derived {
    /// Time they were computed at (s).
    pub t: f64,
    /// Desired slot p_i*(t) = T_r + F_r·Rot(ψ)·c_i of each formation member, in node order.
    pub slots: Vec<V2>,
    /// Slot error e_i(t) = p_i(t) − p_i*(t) on true positions.
    pub errors: Vec<V2>,
    /// Ideal formation size F_r(t)·r̄: r̄ the members' mean template radius (r_max
    /// for a polygon; less for rings and lattices, whose inner UAVs sit nearer).
    pub ideal_size: f64,
    /// Actual size: mean distance of the members from T_r(t).
    pub actual_size: f64,
    /// Least-squares rotation of the formation against its slots (rad).
    pub rotation: f64,
    /// Smallest distance of a UGV centre to an obstacle surface (m).
    pub ugv_clearance: f64,
    /// Each UGV's distance to the nearest obstacle surface (m), in id order.
    pub ugv_clearances: Vec<f64>,
    /// Smallest distance between two UGV centres (m; infinite with one UGV).
    pub ugv_spacing: f64,
    /// The formation centre: the members' mean true position.
    pub centre: V2,
    /// [`full_size`] of the last offsets and r_max it was computed for (offsets change
    /// only when the formation reconfigures).
    full_size_of: (Vec<V2>, f64, f64),
}

/// What [`Derived::update`] reads: one tick of the formation and the UGVs.
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a> {
    pub t: f64,
    pub reference: &'a FormationRef,
    /// Formation radius at full size.
    pub r_max: f64,
    /// True positions of the formation members, in node order.
    pub positions: &'a [V2],
    /// Their template offsets c_i.
    pub offsets: &'a [V2],
    /// True UGV positions.
    pub ugvs: &'a [V2],
    pub obstacles: &'a KnownObstacles,
}

/// The members' mean distance from the leader at full size: exactly `r_max` when every
/// slot lies on that circle (a polygon), so that its numbers do not move by a rounding.
fn full_size(offsets: &[V2], r_max: f64) -> f64 {
    let radii = offsets.iter().map(|c| c[0].hypot(c[1]));
    if offsets.is_empty() || radii.clone().all(|r| (r - r_max).abs() <= 1e-9 * r_max) {
        return r_max;
    }
    radii.sum::<f64>() / offsets.len() as f64
}

impl Derived {
    /// Recompute in place (no allocation once the buffers have grown).
    pub fn update(&mut self, s: &Snapshot<'_>) {
        let r = s.reference;
        self.t = s.t;
        self.slots.clear();
        self.errors.clear();
        for (p, c) in s.positions.iter().zip(s.offsets) {
            let q = r.slot(*c);
            self.slots.push(q);
            self.errors.push([p[0] - q[0], p[1] - q[1]]);
        }
        let (offsets, r_max, size) = &mut self.full_size_of;
        if offsets.as_slice() != s.offsets || *r_max != s.r_max || offsets.is_empty() {
            offsets.clear();
            offsets.extend_from_slice(s.offsets);
            *r_max = s.r_max;
            *size = full_size(s.offsets, s.r_max);
        }
        self.ideal_size = r.scale * *size;
        let n = s.positions.len().max(1) as f64;
        self.centre = s
            .positions
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
        self.actual_size = s
            .positions
            .iter()
            .map(|p| (p[0] - r.leader[0]).hypot(p[1] - r.leader[1]))
            .sum::<f64>()
            / s.positions.len().max(1) as f64;
        self.ugv_clearances.clear();
        self.ugv_clearances
            .extend(s.ugvs.iter().map(|&g| s.obstacles.clearance(g)));
        self.ugv_clearance = self
            .ugv_clearances
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        self.ugv_spacing = f64::INFINITY;
        for (j, a) in s.ugvs.iter().enumerate() {
            for b in s.ugvs.iter().skip(j + 1) {
                self.ugv_spacing = self.ugv_spacing.min((a[0] - b[0]).hypot(a[1] - b[1]));
            }
        }
        let (mut sn, mut cs) = (0.0, 0.0);
        for (p, c) in s.positions.iter().zip(s.offsets) {
            let want = rotate(*c, r.heading);
            let have = [p[0] - r.leader[0], p[1] - r.leader[1]];
            sn += want[0] * have[1] - want[1] * have[0];
            cs += want[0] * have[0] + want[1] * have[1];
        }
        self.rotation = sn.atan2(cs);
    }
}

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
    /// The UGV's front-wheel steering angle (rad; set by the metrics component).
    pub ugv_steering: f64,
    /// The positions of UGVs 1, 2, ... when there are several (`ugv` is UGV 0's; set by
    /// the metrics component).
    pub more_ugvs: Vec<[f64; 2]>,
}

impl Sample {
    /// A sample of one tick: its derived quantities, the reference leader, the members'
    /// true and measured positions and the UGV's position.
    pub fn of(d: &Derived, after: bool, leader: V2, uavs: &[V2], measured: &[V2], ugv: V2) -> Self {
        Self {
            t: d.t,
            ideal_size: d.ideal_size,
            actual_size: d.actual_size,
            ugv_clearance: d.ugv_clearance,
            rotation: d.rotation,
            after_acquisition: after,
            leader,
            uavs: uavs.to_vec(),
            measured: measured.to_vec(),
            slots: d.slots.clone(),
            ugv,
            ugv_steering: 0.0,
            more_ugvs: Vec::new(),
        }
    }
}

/// Running sums of the slot errors over a window of ticks: GMAE and FSE.
#[derive(Debug, Clone, Default)]
pub struct ErrorSums {
    abs_sum: [f64; 2],
    abs_count: usize,
    fse_sum: [f64; 2],
    fse_count: usize,
}

impl ErrorSums {
    /// Add one tick's slot errors (true positions).
    fn add(&mut self, errors: &[[f64; 2]]) {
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

    /// Ticks added.
    pub fn ticks(&self) -> usize {
        self.fse_count
    }

    /// GMAE_x, GMAE_y (0 over no tick).
    pub fn gmae(&self) -> [f64; 2] {
        let n = self.abs_count.max(1) as f64;
        [self.abs_sum[0] / n, self.abs_sum[1] / n]
    }

    /// FSE_x, FSE_y (0 over no tick).
    pub fn fse(&self) -> [f64; 2] {
        let n = self.fse_count.max(1) as f64;
        [self.fse_sum[0] / n, self.fse_sum[1] / n]
    }
}

/// Running sums of the metrics.
#[derive(Debug, Clone, Default)]
pub struct Metrics {
    /// Slot errors after the hold at the start (`mission.acquisition_s`).
    errors: ErrorSums,
    /// Slot errors in the tracking window: after the hold and once the formation is
    /// acquired (every slot error within [`ACQUIRED_ERROR_M`]), so that a scattered
    /// start's fly-in is not counted as tracking.
    pub tracking: ErrorSums,
    rot_abs_sum: f64,
    pub ugv_min_clearance: f64,
    /// Each UGV's smallest clearance (m), in id order.
    pub ugv_min_clearances: Vec<f64>,
    /// Smallest distance between two UGV centres so far (m; infinite with one UGV).
    pub ugv_ugv_min_distance: f64,
    /// Path length of the formation centre so far (m), and where it was last.
    pub distance_flown: f64,
    last_centre: Option<V2>,
    /// The in-flight replanning.
    pub replanning: ReplanMetrics,
    /// Formation size and UGV guidance (the paper's Fig. 9 claims).
    pub guidance: GuidanceMetrics,
    pub samples: Vec<Sample>,
    /// Keep every sample (figures, tests) or only the sums (Monte-Carlo).
    pub keep_samples: bool,
}

impl Metrics {
    pub fn new(keep_samples: bool) -> Self {
        Self {
            ugv_min_clearance: f64::INFINITY,
            ugv_ugv_min_distance: f64::INFINITY,
            keep_samples,
            ..Default::default()
        }
    }

    /// Record one tick's derived quantities; its slot errors and rotation count once
    /// the hold at the start is over, and in the tracking window once the formation is
    /// also `acquired`.
    pub fn record(&mut self, d: &Derived, after_acquisition: bool, acquired: bool) {
        if after_acquisition {
            self.errors.add(&d.errors);
            if acquired {
                self.tracking.add(&d.errors);
            }
        }
        self.ugv_min_clearance = self.ugv_min_clearance.min(d.ugv_clearance);
        self.ugv_ugv_min_distance = self.ugv_ugv_min_distance.min(d.ugv_spacing);
        if self.ugv_min_clearances.len() < d.ugv_clearances.len() {
            self.ugv_min_clearances
                .resize(d.ugv_clearances.len(), f64::INFINITY);
        }
        for (m, c) in self.ugv_min_clearances.iter_mut().zip(&d.ugv_clearances) {
            *m = m.min(*c);
        }
        if let Some(c) = self.last_centre {
            self.distance_flown += (d.centre[0] - c[0]).hypot(d.centre[1] - c[1]);
        }
        self.last_centre = Some(d.centre);
        if after_acquisition {
            self.rot_abs_sum += d.rotation.abs();
        }
    }

    /// GMAE_x, GMAE_y after the hold.
    pub fn gmae(&self) -> [f64; 2] {
        self.errors.gmae()
    }

    /// FSE_x, FSE_y after the hold.
    pub fn fse(&self) -> [f64; 2] {
        self.errors.fse()
    }

    /// Mean |rotation| after acquisition, degrees.
    pub fn rotation_drift_deg(&self) -> f64 {
        (self.rot_abs_sum / self.errors.ticks().max(1) as f64).to_degrees()
    }
}

/// What the in-flight replanning did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplanMetrics {
    /// Plans committed in flight.
    pub replans: usize,
    /// Of them, those whose route was searched again (the others re-fitted the committed
    /// route from where the reference was).
    pub reroutes: usize,
    /// Attempts that found no plan (the old one was kept).
    pub failures: usize,
    /// Periodic refits not taken because they were slower than the committed plan.
    pub kept: usize,
    /// Wall-clock time of every attempt (ms).
    pub latencies_ms: Vec<f64>,
    /// Stop trajectories commanded by the safety monitor.
    pub emergency_stops: usize,
    /// Stops along the committed path after the searches for a new route had been
    /// refused for `planner.replan_brake_s` in a row.
    pub brakes: usize,
    /// Why the last failed attempt failed.
    pub last_failure: Option<String>,
}

impl ReplanMetrics {
    /// The q-quantile (0..=1, nearest rank) of the attempts' latencies; 0 without any.
    pub fn latency_quantile(&self, q: f64) -> f64 {
        let mut v = self.latencies_ms.clone();
        v.retain(|x| x.is_finite());
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(f64::total_cmp);
        let rank = (q.clamp(0.0, 1.0) * v.len() as f64).ceil() as usize;
        v[rank.clamp(1, v.len()) - 1]
    }
}
