//! The world file schema: plain serde types exactly as written in a `.ron` file.
//!
//! Every struct denies unknown fields so that a typo is an error, not a silent default.
//! Units are SI (metres, seconds, kilograms, radians). See `worlds/README.md`.

mod control;
mod sim;
mod vehicles;

pub use control::*;
pub use sim::*;
pub use vehicles::*;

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
    /// How the ground station detects faults and rebuilds the formation.
    #[serde(default)]
    pub fault_monitor: FaultMonitorSpec,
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
    /// The formation acquires its slots for this long (s) before the leader starts along
    /// T_r; tracking errors count from its end.
    #[serde(default = "default_acquisition_s")]
    pub acquisition_s: f64,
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
    /// once when the committed trajectory meets a newly seen obstacle. The shipped 5-UAV
    /// sensing worlds set 10; the default, 1, is what the 20-UAV sensed swarm flies
    /// faster and cheaper (decision 083).
    #[serde(default = "one")]
    pub replan_hz: f64,
    /// Rounds of local stretching the fit of a periodic replan in flight (from a moving
    /// start) may take to meet the limits before it is refused and the committed plan
    /// kept (1..=256; default [`STRETCH_ROUNDS`], as every other fit). A
    /// replan the committed plan cannot wait for (it meets a newly seen obstacle, or the
    /// safety monitor asked) always has the full budget. Each round is one min-snap
    /// solve, through clarabel when corridor constraints are active, so the slowest
    /// replans are those that use many (decision 080).
    #[serde(default = "default_replan_stretch_rounds")]
    pub replan_stretch_rounds: usize,
    /// A refit in flight refused only because from its moving start it could not meet
    /// the limits within its stretch rounds sends the next attempt into a search of the
    /// route (default `true`, as before decision 081). With `false` the committed route is
    /// kept and fitted again at the next periodic replan. Measured at 1 Hz refits, before
    /// decision 083: forest_unknown then took 1.21× its known-map time instead of 1.39×,
    /// but apf's worst forest of 100, the dense forest and the sensed swarm got slower,
    /// so it is not the default.
    #[serde(default = "yes")]
    pub replan_search_over_limits: bool,
    /// A moving formation whose committed route is no longer clear, and whose searches
    /// for another have all been refused for this long (s), brakes along its committed
    /// path (the stop the safety monitor would command) and goes on searching from ever
    /// slower states, instead of flying on at speed down a route it has given up
    /// (default 2; 0 never brakes; decision 083).
    #[serde(default = "two")]
    pub replan_brake_s: f64,
}

/// The UAV formation: followers around a virtual leader, on a regular polygon unless
/// `shape` says otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationSpec {
    /// Number of follower UAVs (the virtual leader is extra).
    pub followers: usize,
    /// Radius r_max of the formation's enclosing circle at full size.
    pub r_max: f64,
    /// Where the followers sit: `Polygon` (default, the paper's), `Rings`, `Lattice` or
    /// `Slots([(x, y), ...])` (offsets from the leader in m, one per follower, within r_max).
    #[serde(default)]
    pub shape: ShapeSpec,
    /// Optional edge list over nodes 0 = leader, 1..=followers; default: a minimally
    /// rigid set (the polygon's fan, or the Henneberg graph grown over the shape's slots,
    /// whose node order it sets).
    #[serde(default)]
    pub edges: Option<Vec<(usize, usize)>>,
    /// UAVs must never be planned closer than this to each other.
    #[serde(default = "default_safety_distance")]
    pub safety_distance: f64,
}

/// The formation's shape in the world file (see `skyguide_controllers::shapes::Shape`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum ShapeSpec {
    #[default]
    Polygon,
    Rings,
    Lattice,
    Slots(Vec<(f64, f64)>),
}

impl ShapeSpec {
    pub fn shape(&self) -> skyguide_controllers::shapes::Shape {
        use skyguide_controllers::shapes::Shape;
        match self {
            Self::Polygon => Shape::Polygon,
            Self::Rings => Shape::Rings,
            Self::Lattice => Shape::Lattice,
            Self::Slots(s) => Shape::Slots(s.iter().map(|&(x, y)| [x, y]).collect()),
        }
    }
}

pub(super) fn default_gust_tau() -> f64 {
    2.0
}
pub(super) fn default_wind_drag() -> f64 {
    0.3
}

/// Rounds of local stretching a fit takes to meet the limits before the uniform scale
/// takes over (from rest) or the fit is refused (from a moving start): every fit's
/// budget (`traj::MAX_STRETCH_ROUNDS`), and the default of
/// `planner.replan_stretch_rounds`.
pub const STRETCH_ROUNDS: usize = 24;

fn yes() -> bool {
    true
}

fn default_replan_stretch_rounds() -> usize {
    STRETCH_ROUNDS
}
pub(super) fn one() -> f64 {
    1.0
}
fn two() -> f64 {
    2.0
}
pub(super) fn default_height() -> f64 {
    15.0
}
pub(super) fn default_height_range() -> (f64, f64) {
    (8.0, 20.0)
}
pub(super) fn default_formation_rate() -> f64 {
    0.1
}
pub(super) fn default_goal_tolerance() -> f64 {
    2.0
}
pub(super) fn default_safety_distance() -> f64 {
    1.5
}
pub(super) fn default_acquisition_s() -> f64 {
    10.0
}
