//! The world file's `vehicles`, `sensors` and `sensing` sections: the quadrotor model,
//! the UGVs and their convoy, the position sensors, the range sensing.

use serde::{Deserialize, Serialize};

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
    /// The UGVs take each other's slots when that lowers the sum of their squared
    /// distances to the slots by this fraction (and by more than the safety distance
    /// squared): as the layout turns under a reversing route, two UGVs whose slots swap
    /// sides swap slots instead of crossing. 0 keeps every UGV on its slot. Default 0.25.
    pub reassign_gain: f64,
    /// The layout turns with the formation's direction of travel (true, the default)
    /// or with its heading ψ, which turns at its rate limit (false, as before issue 26).
    pub follow_travel: bool,
}

impl Default for ConvoySpec {
    fn default() -> Self {
        Self {
            spacing: 3.0,
            safety_distance: 1.5,
            reassign_gain: skyguide_controllers::convoy::DEFAULT_REASSIGN_GAIN,
            follow_travel: true,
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
    /// Its driver's guidance and speed loop.
    pub drive: UgvDriveSpec,
    /// Its wheels (rapier's ray-cast vehicle).
    pub wheels: WheelSpec,
}

impl UgvSpec {
    /// The axles sit this fraction of the half-length ahead of and behind the centre.
    pub const AXLE_FRACTION: f64 = 0.8;

    /// Distance between the axles (m).
    pub fn wheelbase(&self) -> f64 {
        Self::AXLE_FRACTION * self.length
    }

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
            drive: UgvDriveSpec::default(),
            wheels: WheelSpec::default(),
        }
    }
}

/// A UGV driver's tuning (`vehicles.ugv.drive`): the PID guidance towards its convoy slot
/// (`skyguide_controllers::ugv`), the speed loop, and how it keeps clear of wrecks and the
/// other UGVs (`skyguide_controllers::drive`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UgvDriveSpec {
    /// PID gains on the (low-passed) position error.
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Steering gain on the heading error.
    pub k_steer: f64,
    /// Anti-windup limit of the integral (m·s).
    pub i_max: f64,
    /// Largest reversing speed (m/s).
    pub max_reverse: f64,
    /// Time constant of each of the two low-passes on the error (s); 0 = none.
    pub error_tau: f64,
    /// Pure pursuit: the aim point is the target's position lookahead_s ahead along its
    /// velocity, at most lookahead_m (s, m).
    pub lookahead_s: f64,
    pub lookahead_m: f64,
    /// Parks within park_enter_m of a target at rest, until it moves or is park_exit_m
    /// away (m).
    pub park_enter_m: f64,
    pub park_exit_m: f64,
    /// Speed loop gain (1/s) and acceleration limit (m/s²).
    pub speed_gain: f64,
    pub accel_max: f64,
    /// Brake per wheel held while standing.
    pub hold_brake: f64,
    /// Passes a lost UAV's expected wreck wreck_clear_m beside it, shifting for one up to
    /// wreck_ahead_m ahead; pushed away wreck_push m per metre inside wreck_clear_m; its
    /// course passes a wreck at least wreck_avoid_m away (m).
    pub wreck_clear_m: f64,
    pub wreck_ahead_m: f64,
    pub wreck_push: f64,
    pub wreck_avoid_m: f64,
    /// Push away from another UGV too close (m per metre inside the convoy's reach).
    pub spacing_push: f64,
    /// Another UGV within in_line_deg of the heading, beyond the UGV's target and
    /// closing at most in_line_closing m/s, is followed in line, not steered round.
    pub in_line_deg: f64,
    pub in_line_closing: f64,
    /// The arc guard: a command whose arc over the next guard_horizon_s would bring the
    /// UGV under the convoy's safety distance of another is turned into driving the other
    /// way (the same turn), held guard_back_s, or a stop (s; guard_horizon_s 0: no guard);
    /// it keeps guard_margin_m beyond the safety distance, for the estimates' errors (m).
    pub guard_horizon_s: f64,
    pub guard_back_s: f64,
    pub guard_margin_m: f64,
    /// The UGV's own short-range obstacle sensor sees the obstacles within
    /// obstacle_sense_m of it, and its course passes each at least obstacle_avoid_m from
    /// its footprint (m; 0: it steers past none, as before decision 082).
    pub obstacle_sense_m: f64,
    pub obstacle_avoid_m: f64,
}

impl Default for UgvDriveSpec {
    fn default() -> Self {
        let g = skyguide_controllers::ugv::UgvGains::default();
        let d = skyguide_controllers::drive::DriveGains::default();
        Self {
            kp: g.kp,
            ki: g.ki,
            kd: g.kd,
            k_steer: g.k_steer,
            i_max: g.i_max,
            max_reverse: g.max_reverse,
            error_tau: g.error_tau,
            lookahead_s: g.lookahead_s,
            lookahead_m: g.lookahead_m,
            park_enter_m: g.park_enter_m,
            park_exit_m: g.park_exit_m,
            speed_gain: d.speed_gain,
            accel_max: d.accel_max,
            hold_brake: d.hold_brake,
            wreck_clear_m: d.wreck_clear_m,
            wreck_ahead_m: d.wreck_ahead_m,
            wreck_push: d.wreck_push,
            wreck_avoid_m: d.wreck_avoid_m,
            spacing_push: d.spacing_push,
            in_line_deg: d.in_line_deg,
            in_line_closing: d.in_line_closing,
            guard_horizon_s: d.guard_horizon_s,
            guard_back_s: d.guard_back_s,
            guard_margin_m: d.guard_margin_m,
            obstacle_sense_m: d.obstacle_sense_m,
            obstacle_avoid_m: d.obstacle_avoid_m,
        }
    }
}

/// A UGV's wheels (`vehicles.ugv.wheels`): rapier's ray-cast vehicle tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WheelSpec {
    pub suspension_stiffness: f64,
    pub suspension_damping: f64,
    /// Longitudinal friction limit of a tyre.
    pub friction_slip: f64,
    pub side_friction_stiffness: f64,
    /// Suspension rest length and wheel radius (m).
    pub rest_length: f64,
    pub radius: f64,
}

impl Default for WheelSpec {
    fn default() -> Self {
        Self {
            suspension_stiffness: 100.0,
            suspension_damping: 10.0,
            friction_slip: 2.5,
            side_friction_stiffness: 1.0,
            rest_length: 0.25,
            radius: 0.15,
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
    /// How the map weighs hits and misses.
    pub occupancy: OccupancyModel,
    /// genAStar's cost counts an unknown cell at the mean clearance of the known free
    /// cells (`false`: at full clearance, unseen ground the cheapest there is).
    pub unknown_as_typical: bool,
    /// Rate of the safety monitor (Hz, a divisor of `sim.physics_hz`).
    pub safety_hz: u32,
    /// How far ahead the safety monitor checks the committed trajectory (s), and at least
    /// this many times its estimate of the stop's length.
    pub safety_horizon_s: f64,
    pub safety_reach_stops: f64,
    /// Added to every stopping distance the safety monitor estimates, beyond the distance
    /// covered between two checks (m).
    pub safety_margin_m: f64,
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
            occupancy: OccupancyModel::default(),
            unknown_as_typical: true,
            safety_hz: 20,
            safety_horizon_s: 3.0,
            safety_reach_stops: 1.5,
            safety_margin_m: 1.0,
            horizon_m: 60.0,
        }
    }
}
/// How the sensed map turns hits and misses into occupancy (`sensing.occupancy`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum OccupancyModel {
    /// Log-odds per cell, as OctoMap: a scan's return in a cell adds `hit` (> 0), a scan's
    /// ray through it adds `miss` (< 0), clamped to [`min`, `max`]; occupied while > 0.
    LogOdds {
        hit: f64,
        miss: f64,
        min: f64,
        max: f64,
    },
    /// A cell once hit stays occupied (the first model; noise fattens trunks for good).
    Sticky,
}

impl Default for OccupancyModel {
    /// Log-odds at OctoMap's defaults ([`OccupancyModel::log_odds`]).
    fn default() -> Self {
        Self::log_odds()
    }
}

impl OccupancyModel {
    /// Log-odds at OctoMap's defaults: P(hit) 0.7, P(miss) 0.4, clamped to [0.12, 0.97].
    pub fn log_odds() -> Self {
        OccupancyModel::LogOdds {
            hit: 0.85,
            miss: -0.4,
            min: -2.0,
            max: 3.5,
        }
    }
}
