//! The world file's `control` section (the laws' gains), `montecarlo` and its wind, and
//! the `fault_monitor`.

use super::*;
use serde::{Deserialize, Serialize};

/// The formation laws of a mission: which one flies, and one section of configuration
/// per law of the registry (`skyguide::sim::LawRegistry`). The default gains are each
/// law's best on forest.ron under the paper's noise through the default position filter
/// (τ = 3 s), with the acceleration feed-forward on, over seeds 101-102 (a grid over k_v
/// 0.3-1.0, k_heading 0.1-4 and k_att 1.0-4.0; every reported seed is another). For raw
/// measurements (`sensors.filter_tau_s: 0`) the best were RGC k_v 0.2, k_heading 1.2 and
/// APF k_att 0.4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlSpec {
    /// The law `skyguide world` flies unless `--controller` names another (a registry
    /// name: `rgc`, `rgc_distributed`, `apf`, or one registered by a program).
    pub law: String,
    /// RGC, eq. (15) (R_F⁺ with a virtual leader).
    pub rgc: RgcSpec,
    /// RGC in the per-agent gradient form of eq. (20) (Rᵀ in place of R⁺).
    pub rgc_distributed: RgcDistributedSpec,
    /// The slot-tracking APF baseline.
    pub apf: ApfSpec,
    /// The textbook pairwise-potential baseline (`controllers/src/apf_pairwise.rs`).
    pub apf_pairwise: ApfPairwiseSpec,
    /// Give each flight controller its slot's reference acceleration as feed-forward
    /// (the same for every law). Off: the flight controllers track the commanded
    /// velocity alone, as the paper's velocity-level laws assume.
    pub acceleration_feedforward: bool,
    /// Configuration of laws a program registers itself, by law name, as RON values
    /// (read by the law's factory).
    pub plugins: std::collections::BTreeMap<String, ron::Value>,
}

impl Default for ControlSpec {
    fn default() -> Self {
        Self {
            law: "rgc".to_string(),
            rgc: RgcSpec::default(),
            rgc_distributed: RgcDistributedSpec::default(),
            apf: ApfSpec::default(),
            apf_pairwise: ApfPairwiseSpec::default(),
            acceleration_feedforward: true,
            plugins: Default::default(),
        }
    }
}

/// Gains of RGC, eq. (15).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RgcSpec {
    /// k_v (1/s): distance errors decay as e^{−2k_v t}.
    pub k_v: f64,
    /// Weak heading gain (1/s) that fixes the rotation distances leave free; 0 = off.
    pub k_heading: f64,
    /// Acquisition: slot attraction gain (1/s) for a UAV farther than `acquire_radius`
    /// from its slot (zero in the formation; our departure, see `controllers/src/rgc.rs`);
    /// 0 = the paper's law alone. UAVs closer than `formation.safety_distance` also repel.
    pub k_acquire: f64,
    /// Slot distance (m) below which the acquisition term is off.
    pub acquire_radius: f64,
    /// γ (1/s) of the safety barrier between UAVs (`controllers/src/barrier.rs`): no
    /// pair closes below `formation.safety_distance`, nor on it faster than
    /// γ(d² − d_s²)/(2d); zero in the formation (our departure); 0 = off.
    pub barrier: f64,
}

impl Default for RgcSpec {
    fn default() -> Self {
        Self {
            k_v: 1.4,
            k_heading: 2.0,
            k_acquire: 0.5,
            acquire_radius: 1.0,
            barrier: DEFAULT_BARRIER,
        }
    }
}

/// The barrier's default γ (1/s), for both forms of RGC.
pub const DEFAULT_BARRIER: f64 = 1.0;

/// Gains of RGC's per-agent form, eq. (20). Its k_v multiplies z_ab·p̄_ab, so it has
/// units 1/(m²·s) and its effective gain grows with the square of the formation's size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RgcDistributedSpec {
    /// k_v (1/(m²·s)).
    pub k_v: f64,
    /// Weak heading gain (1/s); 0 = off.
    pub k_heading: f64,
    /// Acquisition gain (1/s) and radius (m), as for `rgc`.
    pub k_acquire: f64,
    pub acquire_radius: f64,
    /// γ (1/s) of the safety barrier between UAVs, as for `rgc`.
    pub barrier: f64,
}

impl Default for RgcDistributedSpec {
    fn default() -> Self {
        Self {
            k_v: 0.01,
            k_heading: 2.0,
            k_acquire: 0.5,
            acquire_radius: 1.0,
            barrier: DEFAULT_BARRIER,
        }
    }
}

/// Gains of the slot-tracking APF baseline (`controllers/src/apf.rs` has the law).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApfSpec {
    /// Attraction gain k_att (1/s).
    pub k_att: f64,
    /// Saturation of the attraction error (m).
    pub e_max: f64,
    /// Inter-UAV repulsion gain (m³/s) and range (m).
    pub k_rep: f64,
    pub rho: f64,
    /// Obstacle repulsion gain (m³/s) and range (m).
    pub k_obs: f64,
    pub rho_obs: f64,
}

impl Default for ApfSpec {
    /// The law's own defaults, with the attraction tuned for missions (3 /s).
    fn default() -> Self {
        let g = skyguide_controllers::apf::ApfGains::default();
        Self {
            k_att: 3.0,
            e_max: g.e_max,
            k_rep: g.k_rep,
            rho: g.rho,
            k_obs: g.k_obs,
            rho_obs: g.rho_obs,
        }
    }
}

/// Gains of the pairwise-potential baseline: springs toward d_ab(t) on the graph's
/// edges, centroid attraction, FIRAS repulsion between UAVs and from obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApfPairwiseSpec {
    /// Spring gain k_d (1/s).
    pub k_d: f64,
    /// Centroid attraction k_c (1/s).
    pub k_c: f64,
    pub k_rep: f64,
    pub rho: f64,
    pub k_obs: f64,
    pub rho_obs: f64,
}

impl Default for ApfPairwiseSpec {
    fn default() -> Self {
        let g = skyguide_controllers::apf_pairwise::ApfPairwiseGains::default();
        Self {
            k_d: g.k_d,
            k_c: g.k_c,
            k_rep: g.k_rep,
            rho: g.rho,
            k_obs: g.k_obs,
            rho_obs: g.rho_obs,
        }
    }
}

/// Per-run randomisation of a Monte-Carlo sweep (each run draws from its own seed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MonteCarloSpec {
    /// Redraw `obstacles.random` with the run's seed and plan again for every run.
    pub regenerate_forest: bool,
    /// Each UAV's mass and inertia are scaled by a factor drawn uniformly from
    /// [1 − p, 1 + p]; the flight controller keeps the nominal values.
    pub mass_perturbation: f64,
    /// Wind acting on the UAVs as a horizontal drag force.
    pub wind: Option<WindSpec>,
    /// Lose one UAV per run, drawn uniformly, at a time drawn uniformly from this window
    /// (s), in place of the world's `UavLost` faults.
    #[serde(default)]
    pub lose_uav: Option<(f64, f64)>,
    /// The drawn loss keeps its radio on (`MotorsOff`: seen from its fall, not its
    /// silence).
    #[serde(default)]
    pub lose_uav_keeps_radio: bool,
    /// Lose the radio link between two UAVs per run, the pair drawn uniformly, at a time
    /// drawn uniformly from this window (s), in place of the world's `LinkLost` faults.
    #[serde(default)]
    pub lose_link: Option<(f64, f64)>,
    /// Silence one UAV's position sensor per run for `duration` s, the UAV drawn
    /// uniformly, from a time drawn uniformly from the window `(t0, t1, duration)`, in
    /// place of the world's `SensorDropout` faults.
    #[serde(default)]
    pub drop_sensor: Option<(f64, f64, f64)>,
}

impl Default for MonteCarloSpec {
    fn default() -> Self {
        Self {
            regenerate_forest: false,
            mass_perturbation: 0.0,
            wind: None,
            lose_uav: None,
            lose_uav_keeps_radio: false,
            lose_link: None,
            drop_sensor: None,
        }
    }
}

/// Wind w(t) = mean + g(t), the gust g an Ornstein–Uhlenbeck process per axis (standard
/// deviation `gust_std`, correlation time `gust_tau`); each UAV feels the force
/// drag·(w − v) in the horizontal plane, v its velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// Mean wind velocity (m/s).
    pub mean: (f64, f64),
    /// Gust standard deviation (m/s).
    pub gust_std: f64,
    /// Gust correlation time (s).
    #[serde(default = "default_gust_tau")]
    pub gust_tau: f64,
    /// Horizontal drag coefficient of a UAV (N·s/m).
    #[serde(default = "default_wind_drag")]
    pub drag: f64,
}

/// The fault monitor (`fault_monitor`): when the ground station declares a UAV or a link
/// lost from the broadcasts alone, how it rebuilds the formation, and how recovery is
/// timed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultMonitorSpec {
    /// Silence (s) after which a member, or a link, is declared lost.
    pub silence_s: f64,
    /// A broadcast altitude `diverge_altitude_m` (m) from the command and moving further
    /// away at `diverge_rate` (m/s) or faster, for `diverge_s` (s), is a UAV falling.
    pub diverge_altitude_m: f64,
    pub diverge_rate: f64,
    pub diverge_s: f64,
    /// Rotations of the rebuilt polygon tried over one symmetry period.
    pub polygon_turns: usize,
    /// Window (s) of the pre-fault mean slot error, and of the moving mean after
    /// detection; recovered when the moving mean is within `recovered_within` times the
    /// pre-fault mean.
    pub pre_fault_s: f64,
    pub recovery_mean_s: f64,
    pub recovered_within: f64,
}

impl Default for FaultMonitorSpec {
    fn default() -> Self {
        Self {
            silence_s: 0.3,
            diverge_altitude_m: 1.0,
            diverge_rate: 1.5,
            diverge_s: 0.1,
            polygon_turns: skyguide_controllers::reconfigure::POLYGON_TURNS,
            pre_fault_s: 10.0,
            recovery_mean_s: 1.0,
            recovered_within: 1.1,
        }
    }
}
