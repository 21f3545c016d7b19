//! The world file schema: plain serde types exactly as written in a `.ron` file.
//!
//! Every struct denies unknown fields so that a typo is an error, not a silent default.
//! Units are SI (metres, seconds, kilograms, radians). See `worlds/README.md`.

use serde::{Deserialize, Serialize};

/// The whole scenario as written in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "World")]
pub struct WorldSpec {
    /// Short name used in output file names.
    pub name: String,
    pub map: MapSpec,
    #[serde(default)]
    pub obstacles: ObstaclesSpec,
    pub mission: MissionSpec,
    pub planner: PlannerSpec,
    pub formation: FormationSpec,
    #[serde(default)]
    pub vehicles: VehiclesSpec,
    #[serde(default)]
    pub sensors: SensorSpec,
    /// Range sensing: each UAV scans its surroundings and the map is built from what it
    /// sees; the planner replans in flight (Algorithm 1). Without it the map is known.
    #[serde(default)]
    pub sensing: Option<SensingSpec>,
    #[serde(default)]
    pub sim: SimSpec,
    /// Formation-law gains (RGC and the APF baseline).
    #[serde(default)]
    pub control: ControlSpec,
    /// What a Monte-Carlo sweep randomises beyond sensor noise and the initial positions.
    #[serde(default)]
    pub montecarlo: Option<MonteCarloSpec>,
    /// Faults injected during the mission, in any order.
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
}

/// A fault the simulator injects (the formation learns of it only from what it sees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum FaultSpec {
    /// UAV `uav` (0-based, in slot order at the start) loses its motors and its radio at
    /// time `at` (s): it falls under gravity and stops broadcasting.
    UavLost { uav: usize, at: f64 },
    /// UAV `uav`'s position sensor gives nothing from `at` for `duration` s: it flies on
    /// its estimate dead-reckoned from its IMU, broadcasts that, and flags it.
    SensorDropout { uav: usize, at: f64, duration: f64 },
    /// UAV `uav`'s motors stop at `at` but its radio works: it falls while it goes on
    /// broadcasting, and the formation must see it from its diverging state.
    MotorsOff { uav: usize, at: f64 },
    /// UAVs `a` and `b` stop hearing each other at `at` (each still hears the others and
    /// the ground station): each flies on the last it heard of the other until the graph
    /// is rebuilt without their edge.
    LinkLost { a: usize, b: usize, at: f64 },
}

/// Extent of the rectangular map `[0, size.0] × [0, size.1]` and its raster cell size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    pub size: (f64, f64),
    #[serde(default = "one")]
    pub cell: f64,
}

/// Obstacles: explicit shapes plus an optional seeded random forest.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesSpec {
    #[serde(default)]
    pub cylinders: Vec<CylinderSpec>,
    #[serde(default)]
    pub boxes: Vec<BoxSpec>,
    #[serde(default)]
    pub random: Option<RandomForestSpec>,
}

/// A vertical cylinder standing on the ground (a tree trunk, a pole).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderSpec {
    pub x: f64,
    pub y: f64,
    pub radius: f64,
    #[serde(default = "default_height")]
    pub height: f64,
}

/// An upright box standing on the ground (a building, a wall), rotated by `yaw` about z.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub x: f64,
    pub y: f64,
    pub half_x: f64,
    pub half_y: f64,
    #[serde(default)]
    pub yaw: f64,
    #[serde(default = "default_height")]
    pub height: f64,
}

/// Seeded random cylinders, uniformly placed, none within `keep_clear` of start or goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomForestSpec {
    pub seed: u64,
    pub count: usize,
    /// Radius range `(min, max)`, drawn uniformly.
    pub radius: (f64, f64),
    /// Height range `(min, max)`, drawn uniformly.
    #[serde(default = "default_height_range")]
    pub height: (f64, f64),
    /// No obstacle surface comes closer than this to the start or the goal.
    pub keep_clear: f64,
}

/// Where the formation centre starts and where it must go.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSpec {
    pub start: (f64, f64),
    pub goal: (f64, f64),
    /// Flight altitude of the UAV formation above the ground.
    pub altitude: f64,
    /// The mission counts as done when the formation centre is this close to the goal.
    #[serde(default = "default_goal_tolerance")]
    pub goal_tolerance: f64,
}

/// Planner parameters of Sections III-B/III-C.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// Weight k of the distance-field term in the A* heuristic.
    pub k: f64,
    /// Exponent q of the distance-field term in the A* heuristic.
    pub q: f64,
    /// Distance threshold r_F: F_o is clamped here.
    pub r_f: f64,
    /// Minimum safe distance d_min of the formation centre to any obstacle.
    pub d_min: f64,
    /// Explored ratio above which a waypoint's segment is reconnected by LOS.
    pub explored_ratio: f64,
    /// Half-size (cells) of the square window in which the explored ratio is measured.
    pub window: usize,
    /// Number n of corridor layers of eq. (6).
    pub corridor_layers: usize,
    /// Obstacle inflation (m) for the Theta* baseline.
    pub theta_inflation: f64,
    pub v_max: f64,
    pub a_max: f64,
    pub j_max: f64,
    pub s_max: f64,
    /// Shrink constant c < 1 of the formation plan F_r = c·d_min/r_max.
    pub c: f64,
    /// Global sampling constant s of the gradient sampling density.
    #[serde(default = "one")]
    pub sampling_s: f64,
    /// Largest rate of change |Ḟ_r| of the formation scale (1/s).
    #[serde(default = "default_formation_rate")]
    pub formation_rate: f64,
    /// The formation plan as the paper writes it: F_r = 1 while d_min ≥ r_max, else
    /// c·d_min/r_max (a step from 1 to c at d_min = r_max), through the same rate limit.
    /// Default (false): F_r = min(1, c·d_min/r_max), continuous.
    #[serde(default)]
    pub paper_formation_rule: bool,
    /// The reference rotation as eq. (19) gives it: ψ̇ = ω_0 = (v × a)/|v|² (regularised
    /// below the heading speed), integrated without a turn-rate limit. Default (false):
    /// the trajectory's heading, rate-limited to `turn_rate_max`.
    #[serde(default)]
    pub rotation_from_curvature: bool,
    /// optRecon as Section III-B writes it: the farthest visible waypoint over the whole
    /// skippable run (no cut-off after 6 blocked candidates), lines of sight clear of
    /// obstacles by d_min (not by d_min plus the formation's width). Default (false): ours.
    #[serde(default)]
    pub paper_opt_recon: bool,
    /// Rate of the in-flight replans of a world with `sensing` (Hz); a replan also runs at
    /// once when the committed trajectory meets a newly seen obstacle.
    #[serde(default = "one")]
    pub replan_hz: f64,
}

/// The UAV formation: followers on a regular polygon around a virtual leader.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationSpec {
    /// Number of follower UAVs (the virtual leader is extra).
    pub followers: usize,
    /// Radius r_max of the formation's enclosing circle at full size.
    pub r_max: f64,
    /// Optional edge list over nodes 0 = leader, 1..=followers; default: a minimally rigid set.
    #[serde(default)]
    pub edges: Option<Vec<(usize, usize)>>,
    /// UAVs must never be planned closer than this to each other.
    #[serde(default = "default_safety_distance")]
    pub safety_distance: f64,
}

/// Vehicle parameters (defaults: a 1.5 kg quadrotor and a small rover).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehiclesSpec {
    #[serde(default)]
    pub uav: UavSpec,
    /// The ground vehicle when there is one.
    #[serde(default)]
    pub ugv: UgvSpec,
    /// Several ground vehicles (up to 4), in place of `ugv` when not empty: the formation
    /// guides them as a convoy (`convoy`). Write `()` for a default UGV.
    #[serde(default)]
    pub ugvs: Vec<UgvSpec>,
    #[serde(default)]
    pub convoy: ConvoySpec,
}

impl VehiclesSpec {
    /// The ground vehicles: `ugvs` when given, else the one `ugv`.
    pub fn ugv_specs(&self) -> &[UgvSpec] {
        if self.ugvs.is_empty() {
            std::slice::from_ref(&self.ugv)
        } else {
            &self.ugvs
        }
    }
}

/// The layout of several UGVs under the formation: a regular polygon (one UGV at the
/// centre, two in a column, three in a triangle, four in a diamond) whose neighbours are
/// `spacing` apart at full formation size, scaled with F_r down to 1.5 `safety_distance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConvoySpec {
    /// Distance between neighbouring UGVs at full size (m).
    pub spacing: f64,
    /// No two UGV centres closer than this (m).
    pub safety_distance: f64,
}

impl Default for ConvoySpec {
    fn default() -> Self {
        Self {
            spacing: 3.0,
            safety_distance: 1.5,
        }
    }
}

/// Quadrotor model of eqs. (1)-(2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UavSpec {
    pub mass: f64,
    /// Principal inertia (I_x, I_y, I_z), kg·m².
    pub inertia: (f64, f64, f64),
    /// Rotor arm length (centre to rotor), X layout.
    pub arm: f64,
    /// Maximum thrust of one rotor (N).
    pub rotor_thrust_max: f64,
    /// Rotor drag torque per newton of thrust (m).
    pub drag_coefficient: f64,
    /// First-order motor time constant (s).
    pub motor_tau: f64,
    /// Rotor + propeller inertia J_0 (kg·m²) for the gyroscopic term of eq. (2).
    pub rotor_inertia: f64,
    /// Body collision radius (m).
    pub radius: f64,
}

impl Default for UavSpec {
    fn default() -> Self {
        Self {
            mass: 1.5,
            inertia: (0.029, 0.029, 0.055),
            arm: 0.23,
            rotor_thrust_max: 9.0,
            drag_coefficient: 0.016,
            motor_tau: 0.02,
            rotor_inertia: 6.0e-5,
            radius: 0.3,
        }
    }
}

/// The ground vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UgvSpec {
    pub mass: f64,
    pub length: f64,
    pub width: f64,
    pub max_speed: f64,
    pub max_steer: f64,
}

impl UgvSpec {
    /// Half the chassis diagonal: the radius of ground it covers (m).
    pub fn body_radius(&self) -> f64 {
        0.5 * self.length.hypot(self.width)
    }
}

impl Default for UgvSpec {
    fn default() -> Self {
        Self {
            mass: 20.0,
            length: 1.0,
            width: 0.6,
            max_speed: 5.0,
            max_steer: 0.6,
        }
    }
}

/// Position sensor interference p_M = p_0 + N(0, σ_s²) + R(t), R(t) = β·R(t−1) + ε_t.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    pub sigma_s: f64,
    /// Variance σ_ε² of the perturbation innovation ε_t.
    pub sigma_eps2: f64,
    pub beta: f64,
    /// Time constant τ (s) of the velocity-aided position filter the formation laws read
    /// their positions through (default 3 s); 0 = the laws see raw measurements p_M.
    pub filter_tau_s: f64,
}

impl Default for SensorSpec {
    fn default() -> Self {
        Self {
            sigma_s: 0.2,
            sigma_eps2: 0.1,
            beta: 0.6,
            filter_tau_s: 3.0,
        }
    }
}

/// A range sensor on every UAV (a scanning lidar simulated by ray casts against the
/// obstacles' colliders), the map built from it, and the safety monitor that checks the
/// committed trajectory against that map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensingSpec {
    /// Largest range of a return (m).
    pub range: f64,
    /// Rays per ring, evenly spaced over 360°.
    pub rays: usize,
    /// Scans per second (a divisor of `sim.physics_hz`).
    pub rate_hz: u32,
    /// Elevation of each ring (degrees above the horizontal; 0 = a planar lidar).
    pub elevations_deg: Vec<f64>,
    /// Standard deviation of the range noise (m).
    pub range_noise: f64,
    /// Probability that a ray returns nothing.
    pub dropout: f64,
    /// Rate of the safety monitor (Hz, a divisor of `sim.physics_hz`).
    pub safety_hz: u32,
    /// How far ahead the safety monitor checks the committed trajectory (s).
    pub safety_horizon_s: f64,
    /// Length of the trajectory fitted at each replan along the new route (m); the rest
    /// of the route is fitted by the next replans (a receding horizon).
    pub horizon_m: f64,
}

impl Default for SensingSpec {
    fn default() -> Self {
        Self {
            range: 15.0,
            rays: 360,
            rate_hz: 10,
            elevations_deg: vec![0.0],
            range_noise: 0.03,
            dropout: 0.01,
            safety_hz: 20,
            safety_horizon_s: 3.0,
            horizon_m: 60.0,
        }
    }
}

/// Simulation rates, seed and limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSpec {
    pub physics_hz: u32,
    pub control_hz: u32,
    pub sensor_hz: u32,
    pub log_hz: u32,
    pub seed: u64,
    pub time_limit: f64,
    /// Where the UAVs start (drawn from the mission's seed).
    pub start: StartSpec,
}

impl Default for SimSpec {
    fn default() -> Self {
        Self {
            physics_hz: 500,
            control_hz: 50,
            sensor_hz: 50,
            log_hz: 25,
            seed: 1,
            time_limit: 600.0,
            start: StartSpec::default(),
        }
    }
}

/// The UAVs' initial state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum StartSpec {
    /// Each UAV at its slot of the reference's start, pushed by up to `jitter`·r_max per
    /// axis, at the flight altitude.
    Slots { jitter: f64 },
    /// The paper's chaotic initial state: each UAV drawn uniformly over a disc of radius
    /// `spread`·r_max around the leader's start, at least r_max from its own slot, at
    /// least twice the safety distance from every other UAV and d_min from every
    /// obstacle, at the flight altitude ± `altitude` m; the formation is acquired in flight.
    Scattered { spread: f64, altitude: f64 },
}

impl Default for StartSpec {
    fn default() -> Self {
        Self::Slots { jitter: 0.15 }
    }
}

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
}

impl Default for RgcSpec {
    fn default() -> Self {
        Self {
            k_v: 1.4,
            k_heading: 2.0,
            k_acquire: 0.5,
            acquire_radius: 1.0,
        }
    }
}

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
}

impl Default for RgcDistributedSpec {
    fn default() -> Self {
        Self {
            k_v: 0.01,
            k_heading: 2.0,
            k_acquire: 0.5,
            acquire_radius: 1.0,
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

fn default_gust_tau() -> f64 {
    2.0
}
fn default_wind_drag() -> f64 {
    0.3
}

fn one() -> f64 {
    1.0
}
fn default_height() -> f64 {
    15.0
}
fn default_height_range() -> (f64, f64) {
    (8.0, 20.0)
}
fn default_formation_rate() -> f64 {
    0.1
}
fn default_goal_tolerance() -> f64 {
    2.0
}
fn default_safety_distance() -> f64 {
    1.5
}
