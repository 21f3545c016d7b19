//! UGV guidance: the UGV hears the UAVs' broadcast positions and measures its horizontal
//! distance to each, estimates its own position by least squares (trilateration), and a
//! PID on the error to the formation centre gives speed and steering commands.

use crate::{norm, sub, V2};

/// Least-squares position from anchors q_i and ranges r_i: subtracting the first
/// equation |p − q_i|² = r_i² from the others gives the linear system
/// 2(q_i − q_0)·p = |q_i|² − |q_0|² − r_i² + r_0², solved by its 2×2 normal equations.
/// `None` with fewer than 3 anchors or collinear anchors.
pub fn trilaterate(anchors: &[V2], ranges: &[f64]) -> Option<V2> {
    if anchors.len() < 3 || anchors.len() != ranges.len() {
        return None;
    }
    let q0 = anchors[0];
    let r0 = ranges[0];
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (q, r) in anchors.iter().zip(ranges).skip(1) {
        let row = [2.0 * (q[0] - q0[0]), 2.0 * (q[1] - q0[1])];
        let rhs = q[0] * q[0] + q[1] * q[1] - q0[0] * q0[0] - q0[1] * q0[1] - r * r + r0 * r0;
        a11 += row[0] * row[0];
        a12 += row[0] * row[1];
        a22 += row[1] * row[1];
        b1 += row[0] * rhs;
        b2 += row[1] * rhs;
    }
    let det = a11 * a22 - a12 * a12;
    if det.abs() < 1e-9 * (a11 * a22).max(1e-12) {
        return None;
    }
    let p = [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det];
    (p[0].is_finite() && p[1].is_finite()).then_some(p)
}

/// PID gains and limits of the UGV guidance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UgvGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Steering gain on the heading error.
    pub k_steer: f64,
    pub max_speed: f64,
    pub max_steer: f64,
    /// Anti-windup limit of the integral (m·s).
    pub i_max: f64,
    /// Largest reversing speed (m/s).
    pub max_reverse: f64,
    /// Time constant (s) of each of the two cascaded first-order low-passes on the
    /// position error the PID acts on (the output of the second is the error, the
    /// difference of the two over τ its derivative); 0 = none.
    pub error_tau: f64,
    /// Look-ahead time (s) and largest distance (m) of the steering's aim point along the
    /// target's velocity (pure pursuit).
    pub lookahead_s: f64,
    pub lookahead_m: f64,
    /// A UGV within `park_enter_m` of a target at rest parks: no drive and the wheels
    /// straight, until the target moves or is `park_exit_m` away.
    pub park_enter_m: f64,
    pub park_exit_m: f64,
}

impl Default for UgvGains {
    fn default() -> Self {
        Self {
            kp: 0.8,
            ki: 0.05,
            kd: 0.0,
            k_steer: 1.5,
            max_speed: 5.0,
            max_steer: 0.6,
            i_max: 5.0,
            max_reverse: 1.5,
            error_tau: 0.25,
            lookahead_s: LOOKAHEAD_S,
            lookahead_m: LOOKAHEAD_M,
            park_enter_m: PARK_ENTER_M,
            park_exit_m: PARK_EXIT_M,
        }
    }
}

/// Bearing of the target off the nose (rad) beyond which the UGV backs up, and below
/// which it drives forward again. Driving forward cannot reach a target beside the
/// vehicle inside its turning circle (the forward speed ∝ cos(bearing) vanishes there);
/// backing up with opposite lock turns the nose towards it and opens the distance.
/// Only while the target is at rest (the formation holding at the goal): a moving
/// target the UGV has overtaken is waited for, not backed into.
pub const REVERSE_ENTER: f64 = 80.0 * std::f64::consts::PI / 180.0;
pub const REVERSE_EXIT: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// Forward speed (m/s) at which the vehicle turns round towards a moving target far off
/// its nose.
pub const CREEP_SPEED: f64 = 0.5;
/// Target speed (m/s) below which the target counts as at rest.
pub const REVERSE_TARGET_AT_REST: f64 = 0.05;

/// Speed (negative: reversing) and steering angle for the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UgvCommand {
    pub speed: f64,
    pub steer: f64,
}

/// The PID guidance law with its state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UgvGuidance {
    pub gains: UgvGains,
    integral: V2,
    /// The two stages of the low-passed error (see [`UgvGains::error_tau`]).
    filtered: Option<[V2; 2]>,
    prev_error: Option<V2>,
    reversing: bool,
    /// Parked beside a target at rest (see [`UgvGains::park_enter_m`]).
    parked: bool,
    /// The heading error (rad) of the last step's aim; 0 when it gave no command.
    heading_error: f64,
}

/// The default look-ahead time (s) and largest distance (m) of the steering's aim point
/// along the target's velocity ([`UgvGains::lookahead_s`], [`UgvGains::lookahead_m`]).
pub const LOOKAHEAD_S: f64 = 8.0;
pub const LOOKAHEAD_M: f64 = 2.0;

/// The default parking distances ([`UgvGains::park_enter_m`], [`UgvGains::park_exit_m`]):
/// a UGV within this distance (m) of a target at rest parks: no drive and the wheels
/// straight, until the target moves or is [`PARK_EXIT_M`] away. Without it the error
/// direction was the localisation noise, and the steering banged from lock to lock at
/// the control rate all through acquisition and after arrival.
pub const PARK_ENTER_M: f64 = 0.8;
pub const PARK_EXIT_M: f64 = 1.5;

impl UgvGuidance {
    pub fn new(gains: UgvGains) -> Self {
        Self {
            gains,
            integral: [0.0; 2],
            filtered: None,
            prev_error: None,
            reversing: false,
            parked: false,
            heading_error: 0.0,
        }
    }

    /// The heading error (rad, positive to the left) of the direction the last step
    /// steered for; 0 when it gave no command.
    pub fn heading_error(&self) -> f64 {
        self.heading_error
    }

    /// The two-stage low-pass of the error and its rate ((f₁ − f₂)/τ); `None` on the
    /// first step or without a filter (τ = 0).
    fn filter(&mut self, raw: V2, dt: f64) -> Option<(V2, V2)> {
        let g = self.gains;
        let lp = |f: V2, x: V2| {
            let k = (dt / g.error_tau).min(1.0);
            [f[0] + k * (x[0] - f[0]), f[1] + k * (x[1] - f[1])]
        };
        match self.filtered {
            Some([f1, f2]) if g.error_tau > 0.0 => {
                let f1 = lp(f1, raw);
                let f2 = lp(f2, f1);
                self.filtered = Some([f1, f2]);
                let r = 1.0 / g.error_tau;
                Some((f2, [(f1[0] - f2[0]) * r, (f1[1] - f2[1]) * r]))
            }
            _ => {
                self.filtered = Some([raw, raw]);
                None
            }
        }
    }

    /// One step: `estimate` of the UGV position, its `heading`, the `target` (formation
    /// centre) and the target's velocity as feed-forward.
    pub fn step(
        &mut self,
        estimate: V2,
        heading: f64,
        target: V2,
        target_vel: V2,
        dt: f64,
    ) -> UgvCommand {
        self.step_avoiding(estimate, heading, target, target_vel, dt, &[])
    }

    /// [`UgvGuidance::step`], steering clear of the points in `avoid` (other vehicles, a
    /// wreck): the direction it steers for is turned just enough that its ray passes
    /// each point ahead at least that point's radius away ([`deflect`]).
    pub fn step_avoiding(
        &mut self,
        estimate: V2,
        heading: f64,
        target: V2,
        target_vel: V2,
        dt: f64,
        avoid: &[Avoid],
    ) -> UgvCommand {
        let g = self.gains;
        self.heading_error = 0.0;
        let raw = sub(target, estimate);
        if !(raw[0].is_finite() && raw[1].is_finite() && heading.is_finite() && dt > 0.0) {
            return UgvCommand::default();
        }
        // Target and estimate both come from the UAVs' noisy broadcasts: at the paper's
        // noise and 0.25 m/s the raw error's derivative term outweighed the feed-forward
        // and the steering banged lock to lock (34 000 rad of steering effort on
        // paper_iv_b.ron with APF); two low-passes take the white part out of the error
        // and of its derivative.
        let filtered_rate = self.filter(raw, dt);
        let e = filtered_rate.map_or(raw, |(e, _)| e);
        self.integral = crate::clamp_norm(
            [self.integral[0] + e[0] * dt, self.integral[1] + e[1] * dt],
            g.i_max,
        );
        let de = match (filtered_rate, self.prev_error) {
            (Some((_, rate)), _) => rate,
            (None, Some(pe)) => [(e[0] - pe[0]) / dt, (e[1] - pe[1]) / dt],
            (None, None) => [0.0, 0.0],
        };
        self.prev_error = Some(e);
        let v = [
            target_vel[0] + g.kp * e[0] + g.ki * self.integral[0] + g.kd * de[0],
            target_vel[1] + g.kp * e[1] + g.ki * self.integral[1] + g.kd * de[1],
        ];
        let speed_des = norm(v);
        let at_rest = norm(target_vel) < REVERSE_TARGET_AT_REST;
        let limit = if self.parked {
            g.park_exit_m
        } else {
            g.park_enter_m
        };
        self.parked = at_rest && norm(e) < limit;
        if speed_des < 1e-3 || self.parked {
            return UgvCommand::default();
        }
        // Steer for the point the target will be at in lookahead_s, at most lookahead_m
        // ahead (pure pursuit; a farther point cut the forest's corners): at
        // 0.25 m/s the direction of v was the broadcast noise on e, and the steering
        // swung lock to lock; the look-ahead point is metres away, so the same noise
        // turns it by a few degrees. At rest it is the target itself.
        let tv = norm(target_vel);
        let ahead = if tv > 1e-9 {
            (g.lookahead_s * tv).min(g.lookahead_m) / tv
        } else {
            0.0
        };
        let aim = [e[0] + ahead * target_vel[0], e[1] + ahead * target_vel[1]];
        let aim = deflect(aim, estimate, avoid);
        let err = wrap_angle(aim[1].atan2(aim[0]) - heading);
        self.heading_error = err;
        self.reversing = at_rest
            && if self.reversing {
                err.abs() > REVERSE_EXIT
            } else {
                err.abs() > REVERSE_ENTER
            };
        if self.reversing {
            // Opposite lock while backing turns the nose towards the target.
            return UgvCommand {
                speed: -speed_des.min(g.max_reverse),
                steer: -g.max_steer * err.signum(),
            };
        }
        let steer = (g.k_steer * err).clamp(-g.max_steer, g.max_steer);
        if err.abs() > REVERSE_ENTER {
            // A moving target far off the nose (the formation turned sharply): cos(bearing)
            // would stop the vehicle, which cannot turn on the spot, and it waited there
            // while the formation flew on (55 s on a forest sweep). Creep round on the
            // turning circle instead.
            return UgvCommand {
                speed: speed_des.min(CREEP_SPEED),
                steer,
            };
        }
        UgvCommand {
            speed: (speed_des * err.cos()).clamp(0.0, g.max_speed),
            steer,
        }
    }
}

/// An angle wrapped into (−π, π].
fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - (a / tau).round() * tau;
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// A point a UGV keeps clear of by `radius` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Avoid {
    pub point: V2,
    pub radius: f64,
}

/// How far ahead (m) [`deflect`] looks along the aim, beyond the aim point itself.
pub const AVOID_AHEAD_M: f64 = 6.0;

/// Turn `aim` (from the UGV at `from`) so that its ray passes every point of `avoid`
/// that lies ahead within [`AVOID_AHEAD_M`] (or the aim's length) at least its radius
/// away: onto the tangent of that point's circle on the side the aim already passes.
/// Inside a circle the aim points straight out of it. Points are taken in order.
pub fn deflect(aim: V2, from: V2, avoid: &[Avoid]) -> V2 {
    let mut a = aim;
    for o in avoid {
        let len = norm(a);
        let q = sub(o.point, from);
        let d = norm(q);
        if len < 1e-9 || d < 1e-9 || o.radius.is_nan() || o.radius <= 0.0 {
            continue;
        }
        let along = (q[0] * a[0] + q[1] * a[1]) / len;
        // Signed distance of the point from the aim's ray (> 0: left of it).
        let side = (a[0] * q[1] - a[1] * q[0]) / len;
        if along <= 0.0 || along > len.max(AVOID_AHEAD_M) + o.radius || side.abs() >= o.radius {
            continue;
        }
        if d <= o.radius {
            a = [-q[0] * len / d, -q[1] * len / d];
            continue;
        }
        let half = (o.radius / d).asin();
        let bearing = q[1].atan2(q[0]);
        let angle = if side > 0.0 {
            bearing - half
        } else {
            bearing + half
        };
        a = [len * angle.cos(), len * angle.sin()];
    }
    a
}
