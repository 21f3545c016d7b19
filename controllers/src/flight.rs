//! Quadrotor flight control for the model of eqs. (1)–(2): a velocity (horizontal) and
//! altitude command → desired acceleration → thrust direction and collective thrust →
//! attitude control on SO(3) (Lee et al.) → four rotor thrusts of an X-layout frame,
//! saturated.
//!
//! Frames: world z up; body x forward, z up. Rotor i sits at angle 45° + 90°·i in the
//! body frame at distance `arm`, spins with sign s_i = +1, −1, +1, −1 and produces thrust
//! f_i along body z and a reaction torque s_i·k_d·f_i about body z.

use nalgebra::{Matrix3, Matrix4, UnitQuaternion, Vector3, Vector4};
use std::f64::consts::FRAC_PI_2;

pub const GRAVITY: f64 = 9.81;

/// Physical parameters the controller needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadParams {
    pub mass: f64,
    /// Principal inertia (I_x, I_y, I_z).
    pub inertia: [f64; 3],
    pub arm: f64,
    pub rotor_thrust_max: f64,
    /// Rotor drag torque per newton of thrust, k_d (m).
    pub drag_coefficient: f64,
}

/// The X-layout mixer: rotor positions, spin signs and the allocation matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer {
    /// Rotor positions in the body frame (x, y).
    pub rotors: [[f64; 2]; 4],
    pub spin: [f64; 4],
    pub drag_coefficient: f64,
    inverse: Matrix4<f64>,
}

impl Mixer {
    pub fn new(arm: f64, drag_coefficient: f64) -> Self {
        let mut rotors = [[0.0; 2]; 4];
        for (i, r) in rotors.iter_mut().enumerate() {
            let a = std::f64::consts::FRAC_PI_4 + std::f64::consts::FRAC_PI_2 * i as f64;
            *r = [arm * a.cos(), arm * a.sin()];
        }
        let spin = [1.0, -1.0, 1.0, -1.0];
        let mut alloc = Matrix4::zeros();
        for i in 0..4 {
            alloc[(0, i)] = 1.0;
            alloc[(1, i)] = rotors[i][1];
            alloc[(2, i)] = -rotors[i][0];
            alloc[(3, i)] = spin[i] * drag_coefficient;
        }
        // The X layout with k_d > 0 is always invertible; fall back to an even split.
        let inverse = alloc
            .try_inverse()
            .unwrap_or_else(|| Matrix4::from_element(0.25));
        Self {
            rotors,
            spin,
            drag_coefficient,
            inverse,
        }
    }

    /// Rotor thrusts for a collective thrust and body torque within [0, f_max]. When the
    /// request does not fit, attitude keeps priority over yaw and over collective thrust:
    /// first the yaw torque is scaled down, then roll/pitch torque (bisection)
    /// until every rotor is within limits; only then are rotors clamped.
    pub fn allocate(&self, thrust: f64, torque: Vector3<f64>, f_max: f64) -> [f64; 4] {
        let fits = |f: &Vector4<f64>| {
            f.iter()
                .all(|v| v.is_finite() && *v >= -1e-9 && *v <= f_max + 1e-9)
        };
        let solve = |t: f64, tau: Vector3<f64>| self.inverse * Vector4::new(t, tau.x, tau.y, tau.z);
        let thrust = thrust.clamp(0.0, 4.0 * f_max);
        let bisect = |ok: &dyn Fn(f64) -> bool| {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..20 {
                let mid = 0.5 * (lo + hi);
                if ok(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let mut f = solve(thrust, torque);
        if !fits(&f) {
            let no_yaw = Vector3::new(torque.x, torque.y, 0.0);
            f = solve(thrust, no_yaw);
            if fits(&f) {
                // Keep as much yaw torque as fits.
                let s = bisect(&|s| {
                    fits(&solve(
                        thrust,
                        Vector3::new(torque.x, torque.y, s * torque.z),
                    ))
                });
                f = solve(thrust, Vector3::new(torque.x, torque.y, s * torque.z));
            } else {
                let s = bisect(&|s| fits(&solve(thrust, no_yaw * s)));
                f = solve(thrust, no_yaw * s);
            }
        }
        let mut out = [0.0; 4];
        for (o, v) in out.iter_mut().zip(f.iter()) {
            *o = if v.is_finite() {
                v.clamp(0.0, f_max)
            } else {
                0.0
            };
        }
        out
    }

    /// Collective thrust and body torque produced by rotor thrusts.
    pub fn wrench(&self, f: [f64; 4]) -> (f64, Vector3<f64>) {
        let mut t = 0.0;
        let mut tau = Vector3::zeros();
        for ((fi, r), s) in f.iter().zip(&self.rotors).zip(&self.spin) {
            t += fi;
            tau.x += r[1] * fi;
            tau.y -= r[0] * fi;
            tau.z += s * self.drag_coefficient * fi;
        }
        (t, tau)
    }
}

/// Largest attitude error (vee of the SO(3) error) the attitude law acts on.
pub const E_R_MAX: f64 = 0.3;

/// `|(x, y)|` when it exceeds `limit`, else `None`: the exact `hypot` is taken only
/// where the squared norm is within a relative 1e-9 of `limit²` or beyond, since below
/// that the norm is surely under the limit. The answer is the one `x.hypot(y) > limit`
/// gives, at a fraction of its cost on the flight loop's 500 Hz path.
fn norm_over(x: f64, y: f64, limit: f64) -> Option<f64> {
    if limit > 0.0 && x * x + y * y < limit * limit * (1.0 - 1e-9) {
        return None;
    }
    let n = x.hypot(y);
    (n > limit).then_some(n)
}

/// Gains of the cascade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightGains {
    /// Horizontal velocity gain (1/s).
    pub k_vxy: f64,
    /// Altitude position and velocity gains.
    pub k_pz: f64,
    pub k_vz: f64,
    /// Attitude gains (multiplied by the inertia: natural frequency² and 2ζω).
    pub k_r: f64,
    pub k_w: f64,
    /// Largest tilt the controller asks for (rad).
    pub tilt_max: f64,
    /// Time constant (s) of the disturbance observer's low-pass
    /// ([`DisturbanceObserver`]); 0 = no observer.
    pub dob_tau: f64,
    /// Largest horizontal acceleration (m/s²) the observer may cancel.
    pub dob_max: f64,
}

impl Default for FlightGains {
    fn default() -> Self {
        Self {
            k_vxy: 2.5,
            k_pz: 4.0,
            k_vz: 4.0,
            k_r: 400.0,
            k_w: 36.0,
            tilt_max: 0.5,
            dob_tau: 1.0,
            dob_max: 3.0,
        }
    }
}

/// Disturbance observer on the horizontal acceleration: the acceleration the body
/// actually had over the last step (its velocity change) less the one the controller's
/// model gives for the thrust it commanded (R·e₃·Σf_i/m, nominal mass), low-passed with
/// time constant τ and bounded, is an external acceleration d̂ (wind drag, a mass the
/// controller does not know); the command then asks for a − d̂. It never reads the
/// force itself. Without it a steady 2 m/s wind left each UAV a velocity error of
/// F/(m·k_vxy) that the formation laws' position gains turned into a standing offset
/// (GMAE x four times the calm value at the IV-B protocol). In calm air d̂ stays near
/// zero (only the motor lag differs from the model), unlike an integral on the velocity
/// error, which learned the tracking lag of every manoeuvre (forest.ron GMAE +6 %).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DisturbanceObserver {
    /// Velocity and model acceleration at the last step.
    last: Option<([f64; 2], [f64; 2])>,
    estimate: [f64; 2],
}

impl DisturbanceObserver {
    /// Update d̂ from the step since [`DisturbanceObserver::record`] (`dt` long) and
    /// return it.
    pub fn update(&mut self, g: &FlightGains, s: &QuadState, dt: f64) -> [f64; 2] {
        let v = [s.velocity.x, s.velocity.y];
        if let (Some((v0, model)), true) = (self.last, g.dob_tau > 0.0 && dt > 0.0) {
            let k = (dt / g.dob_tau).min(1.0);
            let d = [
                (v[0] - v0[0]) / dt - model[0],
                (v[1] - v0[1]) / dt - model[1],
            ];
            if d[0].is_finite() && d[1].is_finite() {
                let e = [
                    self.estimate[0] + k * (d[0] - self.estimate[0]),
                    self.estimate[1] + k * (d[1] - self.estimate[1]),
                ];
                let c = match norm_over(e[0], e[1], g.dob_max) {
                    Some(n) if n > 0.0 => g.dob_max / n,
                    _ => 1.0,
                };
                self.estimate = [e[0] * c, e[1] * c];
            }
        }
        self.estimate
    }

    /// Remember the state and the model's horizontal acceleration for the rotor thrusts
    /// just commanded.
    pub fn record(&mut self, p: &QuadParams, s: &QuadState, rotors: [f64; 4]) {
        let b3 = s
            .attitude
            .to_rotation_matrix()
            .into_inner()
            .column(2)
            .into_owned();
        let total: f64 = rotors.iter().sum();
        let m = p.mass.max(1e-9);
        self.last = Some((
            [s.velocity.x, s.velocity.y],
            [b3.x * total / m, b3.y * total / m],
        ));
    }
}

/// True (or estimated) rigid-body state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadState {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub attitude: UnitQuaternion<f64>,
    /// Angular velocity in the body frame.
    pub body_rates: Vector3<f64>,
}

impl Default for QuadState {
    /// At rest at the origin, level.
    fn default() -> Self {
        Self {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            body_rates: Vector3::zeros(),
        }
    }
}

/// What to fly: horizontal velocity (with optional feed-forward acceleration), altitude,
/// yaw.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlightCommand {
    pub velocity: [f64; 2],
    pub acceleration: [f64; 2],
    pub altitude: f64,
    pub yaw: f64,
}

/// The cascade controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightController {
    pub params: QuadParams,
    pub gains: FlightGains,
    pub mixer: Mixer,
}

impl FlightController {
    pub fn new(params: QuadParams, gains: FlightGains) -> Self {
        Self {
            mixer: Mixer::new(params.arm, params.drag_coefficient),
            params,
            gains,
        }
    }

    /// Hover thrust of one rotor.
    pub fn hover_rotor_thrust(&self) -> f64 {
        self.params.mass * GRAVITY / 4.0
    }

    /// Rotor thrusts for the command.
    pub fn rotor_thrusts(&self, s: &QuadState, c: &FlightCommand) -> [f64; 4] {
        let g = &self.gains;
        let p = &self.params;
        let mut a_xy = [
            c.acceleration[0] + g.k_vxy * (c.velocity[0] - s.velocity.x),
            c.acceleration[1] + g.k_vxy * (c.velocity[1] - s.velocity.y),
        ];
        let a_z = g.k_pz * (c.altitude - s.position.z) - g.k_vz * s.velocity.z;
        let a_z = a_z.clamp(-0.6 * GRAVITY, 0.8 * GRAVITY);
        // Tilt limit: |a_xy| ≤ (g + a_z)·tan(tilt_max). Since tan x ≥ x on [0, π/2), a
        // command under (g + a_z)·tilt_max is within it without taking the tangent.
        let low = (GRAVITY + a_z) * g.tilt_max;
        let surely_within =
            (0.0..FRAC_PI_2).contains(&g.tilt_max) && norm_over(a_xy[0], a_xy[1], low).is_none();
        if !surely_within {
            let lim = (GRAVITY + a_z) * g.tilt_max.tan();
            if let Some(n) = norm_over(a_xy[0], a_xy[1], lim).filter(|&n| n > 0.0) {
                a_xy = [a_xy[0] * lim / n, a_xy[1] * lim / n];
            }
        }
        let f_des = Vector3::new(a_xy[0], a_xy[1], a_z + GRAVITY) * p.mass;
        let rot = s.attitude.to_rotation_matrix().into_inner();
        let b3 = rot.column(2).into_owned();
        let thrust = f_des.dot(&b3).max(0.0);
        let b3_d = f_des.try_normalize(1e-9).unwrap_or_else(Vector3::z);
        let x_c = Vector3::new(c.yaw.cos(), c.yaw.sin(), 0.0);
        let b2_d = b3_d
            .cross(&x_c)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::y);
        let b1_d = b2_d.cross(&b3_d);
        let r_d = Matrix3::from_columns(&[b1_d, b2_d, b3_d]);
        let e = 0.5 * (r_d.transpose() * rot - rot.transpose() * r_d);
        let mut e_r = Vector3::new(e[(2, 1)], e[(0, 2)], e[(1, 0)]);
        // Bound the attitude error the loop acts on (≈ 17°), tilt and yaw separately so a
        // yaw error never starves the tilt correction: large errors are corrected at a
        // bounded rate instead of with saturating torques.
        if let Some(tilt) = norm_over(e_r.x, e_r.y, E_R_MAX) {
            e_r.x *= E_R_MAX / tilt;
            e_r.y *= E_R_MAX / tilt;
        }
        e_r.z = e_r.z.clamp(-E_R_MAX, E_R_MAX);
        let j = Vector3::new(p.inertia[0], p.inertia[1], p.inertia[2]);
        let w = s.body_rates;
        let tau = -(e_r * g.k_r).component_mul(&j) - (w * g.k_w).component_mul(&j)
            + w.cross(&w.component_mul(&j));
        self.mixer.allocate(thrust, tau, p.rotor_thrust_max)
    }
}
