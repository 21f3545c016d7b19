//! Quadrotor adapter: turns rotor thrust commands from the flight controller into rapier
//! forces and torques (eqs. (1)–(2)): first-order motor lag and saturation, thrust along
//! body z at each rotor position (rapier produces the roll/pitch torques), rotor drag
//! torque about body z, and the rotor gyroscopic term −J_0·N·(ω × b_3).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use skyguide_controllers::flight::{Mixer, QuadState};

/// Rotor speed at full thrust (rad/s); with f = k_f·Ω² it fixes k_f.
pub const ROTOR_SPEED_MAX: f64 = 1000.0;

/// The motors of one quadrotor.
#[derive(Debug, Clone)]
pub struct QuadActuator {
    pub mixer: Mixer,
    pub motor_tau: f64,
    pub thrust_max: f64,
    pub rotor_inertia: f64,
    /// Current rotor thrusts after the motor lag (N).
    pub thrust: [f64; 4],
    /// The motor lag's step factor 1 − exp(−dt/τ) for the last step length and τ.
    lag: Option<(f64, f64, f64)>,
}

impl QuadActuator {
    pub fn new(
        mixer: Mixer,
        motor_tau: f64,
        thrust_max: f64,
        rotor_inertia: f64,
        hover: f64,
    ) -> Self {
        Self {
            mixer,
            motor_tau,
            thrust_max,
            rotor_inertia,
            thrust: [hover; 4],
            lag: None,
        }
    }

    /// Advance the motors by dt towards `cmd` and write this step's wrench on the body
    /// (forces are reset first: rapier keeps them until reset).
    pub fn apply(&mut self, body: &mut RigidBody, cmd: [f64; 4], dt: f64) {
        let alpha = match self.lag {
            Some((d, tau, a)) if d == dt && tau == self.motor_tau => a,
            _ => {
                let a = 1.0 - (-dt / self.motor_tau).exp();
                self.lag = Some((dt, self.motor_tau, a));
                a
            }
        };
        for (f, c) in self.thrust.iter_mut().zip(cmd) {
            let c = if c.is_finite() {
                c.clamp(0.0, self.thrust_max)
            } else {
                0.0
            };
            *f += (c - *f) * alpha;
        }
        body.reset_forces(false);
        body.reset_torques(false);
        let pose = *body.position();
        let rot = pose.rotation;
        let b3 = rot * Vector::Z;
        let mut yaw = 0.0;
        let mut spin_sum = 0.0;
        let k_f = self.thrust_max / (ROTOR_SPEED_MAX * ROTOR_SPEED_MAX);
        for i in 0..4 {
            let r = self.mixer.rotors[i];
            let point = pose.translation + rot * Vector::new(r[0] as f32, r[1] as f32, 0.0);
            body.add_force_at_point(b3 * self.thrust[i] as f32, point, false);
            yaw += self.mixer.spin[i] * self.mixer.drag_coefficient * self.thrust[i];
            spin_sum += self.mixer.spin[i] * (self.thrust[i] / k_f).sqrt();
        }
        let w_body = rot.inverse() * body.angvel();
        let gyro =
            Vector::new(w_body.y, -w_body.x, 0.0) * (-(self.rotor_inertia * spin_sum) as f32);
        body.add_torque(rot * (Vector::new(0.0, 0.0, yaw as f32) + gyro), false);
    }
}

/// The flight controller's parameters of the world's UAV type.
pub fn quad_params(world: &crate::world::World) -> skyguide_controllers::flight::QuadParams {
    let u = &world.spec.vehicles.uav;
    skyguide_controllers::flight::QuadParams {
        mass: u.mass,
        inertia: [u.inertia.0, u.inertia.1, u.inertia.2],
        arm: u.arm,
        rotor_thrust_max: u.rotor_thrust_max,
        drag_coefficient: u.drag_coefficient,
    }
}

/// The flight controller's view of a body (an ideal IMU).
pub fn quad_state(body: &RigidBody) -> QuadState {
    let p = body.translation();
    let v = body.linvel();
    let q = body.position().rotation;
    let w = q.inverse() * body.angvel();
    QuadState {
        position: Vector3::new(p.x as f64, p.y as f64, p.z as f64),
        velocity: Vector3::new(v.x as f64, v.y as f64, v.z as f64),
        attitude: UnitQuaternion::from_quaternion(Quaternion::new(
            q.w as f64, q.x as f64, q.y as f64, q.z as f64,
        )),
        body_rates: Vector3::new(w.x as f64, w.y as f64, w.z as f64),
    }
}
