//! The numbers one mission reports, by name, declared once: the fields of `skyguide world
//! --json`, the columns of a sweep's `runs.csv` and the metrics a sweep summarises all come
//! from [`MissionNumbers::NAMES`]. Adding a metric is one line here.

use serde::Serialize;

macro_rules! mission_numbers {
    ($($(#[doc = $doc:literal])* $name:ident,)*) => {
        /// The numbers of one mission (NaN where a run recorded none).
        #[derive(Debug, Clone, Copy, PartialEq, Serialize)]
        pub struct MissionNumbers {
            $($(#[doc = $doc])* pub $name: f64,)*
        }

        impl MissionNumbers {
            /// Their names, in column order.
            pub const NAMES: [&'static str; [$(stringify!($name)),*].len()] =
                [$(stringify!($name)),*];

            /// Their values, in the order of [`MissionNumbers::NAMES`].
            pub fn values(&self) -> [f64; Self::NAMES.len()] {
                [$(self.$name),*]
            }

            /// From values in the order of [`MissionNumbers::NAMES`]; a missing one is NaN.
            pub fn from_values(v: &[f64]) -> Self {
                let mut it = v.iter().copied();
                Self {
                    $($name: it.next().unwrap_or(f64::NAN),)*
                }
            }
        }
    };
}

mission_numbers! {
    /// Mean |e_x| over the UAVs and the steps after acquisition (m).
    gmae_x,
    /// Mean |e_y| (m).
    gmae_y,
    /// Mean over the steps of the spread of e_x over the UAVs (m).
    fse_x,
    /// The same for e_y (m).
    fse_y,
    /// Smallest distance of a UGV centre to an obstacle surface (m; over the UGVs).
    ugv_min_clearance_m,
    /// Simulated time at the end (s).
    mission_time_s,
    /// Mean |rotation| of the formation against its slots after acquisition (deg).
    rotation_drift_deg,
    /// Path length of the formation centre (the members' mean true position) (m).
    distance_flown_m,
    /// Plans committed in flight on the sensed map (0 when the map is known).
    replans,
    /// Median, 99th percentile and largest wall-clock time of one replan attempt (ms; 0
    /// without replans). Wall-clock, like `real_time_factor`: not deterministic.
    replan_latency_ms_p50,
    replan_latency_ms_p99,
    replan_latency_ms_max,
    /// Stop trajectories the safety monitor commanded.
    emergency_stops,
    /// Standard deviation of actual − ideal formation size after acquisition (m): the
    /// size fluctuation of the paper's Fig. 9a.
    size_error_std_m,
    /// ∫|δ̇| dt of the UGV's steering angle (rad), Fig. 9b's steering (summed over the
    /// UGVs).
    ugv_steering_effort,
    /// ∫ max(0, F·v) dt of the UGV's wheel force F and speed v (J; summed over the UGVs).
    ugv_energy_j,
    /// Share of the control steps after acquisition with the UGV inside the polygon of
    /// the members' true positions (the smallest over the UGVs).
    ugv_inside_fraction,
    /// First time every slot error was at most 0.5 m (s; the mission's end when it
    /// never was).
    acquisition_time_s,
    /// Smallest distance between two UGV centres (m; +∞ with one UGV, `null` in JSON).
    ugv_ugv_min_distance_m,
    /// GMAE x over the tracking window: after the hold and from the acquisition on (m;
    /// NaN, `null` in JSON, when the formation was never acquired after the hold).
    tracking_gmae_x,
    /// GMAE y over the tracking window (m).
    tracking_gmae_y,
    /// FSE x over the tracking window (m).
    tracking_fse_x,
    /// FSE y over the tracking window (m).
    tracking_fse_y,
    /// Standard deviation of actual − ideal formation size over the tracking window (m).
    tracking_size_error_std_m,
    /// Largest slot error before the acquisition (m; over the whole run when the
    /// formation was never acquired).
    acquisition_max_error_m,
    /// Stops along the committed path the replanner commanded after its searches for a
    /// route had been refused for `planner.replan_brake_s` in a row (decision 083).
    brakes,
}

impl MissionNumbers {
    /// The numbers that are wall-clock measurements (everything else is deterministic).
    pub const WALL_CLOCK: [&'static str; 3] = [
        "replan_latency_ms_p50",
        "replan_latency_ms_p99",
        "replan_latency_ms_max",
    ];

    /// Every number as NaN (a run that recorded nothing).
    pub fn missing() -> Self {
        Self::from_values(&[])
    }

    /// GMAE x, GMAE y, FSE x, FSE y: the accuracy numbers of Section IV-B.
    pub fn accuracy(&self) -> [f64; 4] {
        [self.gmae_x, self.gmae_y, self.fse_x, self.fse_y]
    }

    /// The numbers that are +∞ where they do not apply (one UGV has no UGV–UGV distance).
    pub const MAY_NOT_APPLY: [&'static str; 1] = ["ugv_ugv_min_distance_m"];

    /// The numbers of the tracking window, NaN when the window is empty (a formation
    /// never acquired after the hold).
    pub const TRACKING: [&'static str; 5] = [
        "tracking_gmae_x",
        "tracking_gmae_y",
        "tracking_fse_x",
        "tracking_fse_y",
        "tracking_size_error_std_m",
    ];

    /// Whether every number is finite (those of [`MissionNumbers::MAY_NOT_APPLY`] may also
    /// be +∞, those of [`MissionNumbers::TRACKING`] NaN).
    pub fn all_finite(&self) -> bool {
        Self::NAMES.iter().zip(self.values()).all(|(name, v)| {
            v.is_finite()
                || (v == f64::INFINITY && Self::MAY_NOT_APPLY.contains(name))
                || (v.is_nan() && Self::TRACKING.contains(name))
        })
    }
}
