//! A stop along a trajectory: T_r re-timed by a braking time map σ(t), so the formation
//! stays exactly on the committed path and comes to rest within the limits. σ̇ falls
//! from 1 to 0 as 1 − S(t/T) with S the C³ smoothstep 35u⁴ − 84u⁵ + 70u⁶ − 20u⁷, so the
//! stop starts with T_r's own velocity, acceleration and jerk and ends at rest; it covers
//! half of T (in T_r's time) and T is the shortest (within 1 %) that keeps every limit.
//! The re-timed curve is sampled into septic Hermite pieces with its exact derivatives
//! at their ends (the chain rule below), so it is C³ and follows the path to within the
//! Hermite interpolation's error.

use super::fit::peaks;
use super::limits::Limits;
use super::minsnap::hermite_piece;
use super::polynomial::Trajectory;

/// Pieces of the sampled stop (s).
const PIECE_S: f64 = 0.2;
/// S'(u) is largest at u = ½: 35/16; |S''| and |S'''| are largest at about 7.513 and
/// 52.5.
const S1_MAX: f64 = 35.0 / 16.0;
const S2_MAX: f64 = 7.5132;
const S3_MAX: f64 = 52.5;

/// The shortest stop duration T the warp allows at speed `v` along a straight path (σ̈·v,
/// σ⃛·v and σ⁗·v within a_max, j_max and s_max); curvature and T_r's own acceleration
/// can ask for more, which [`stop_along`] finds. The stop covers v·T/2 of path.
pub fn stop_time_bound(v: f64, lim: &Limits) -> f64 {
    (S1_MAX * v / lim.a)
        .max((S2_MAX * v / lim.j).sqrt())
        .max((S3_MAX * v / lim.s).cbrt())
}

/// How much of `traj`'s path the stop from `tau` covers (m): its arclength over the
/// half of the stop's duration in T_r's time (0 at rest).
pub fn stop_length(traj: &Trajectory, tau: f64, lim: &Limits) -> f64 {
    let Some(stop) = stop_along(traj, tau, lim) else {
        return 0.0;
    };
    let end = (tau + 0.5 * stop.duration()).min(traj.duration());
    traj.arc_length(tau, end)
}

/// σ̇ = 1 − S(u) and its derivatives in u: (σ(u) − τ0)/T, 1 − S, −S', −S''.
fn warp(u: f64) -> [f64; 4] {
    let u = u.clamp(0.0, 1.0);
    let (u2, u3, u4) = (u * u, u * u * u, u * u * u * u);
    let s_int = u4 * u * (7.0 - 14.0 * u + 10.0 * u2 - 2.5 * u3);
    let s = u4 * (35.0 - 84.0 * u + 70.0 * u2 - 20.0 * u3);
    let s1 = u3 * (140.0 - 420.0 * u + 420.0 * u2 - 140.0 * u3);
    let s2 = u2 * (420.0 - 1680.0 * u + 2100.0 * u2 - 840.0 * u3);
    [u - s_int, 1.0 - s, -s1, -s2]
}

/// The stop of duration `t` from T_r's time `tau`.
fn stop_of(traj: &Trajectory, tau: f64, t: f64) -> Trajectory {
    let n = ((t / PIECE_S).ceil() as usize).max(1);
    let h = t / n as f64;
    let state = |k: usize| -> [[f64; 4]; 2] {
        let u = k as f64 / n as f64;
        let [si, sd1, sd2, sd3] = warp(u);
        // σ in T_r's time and its time derivatives σ̇, σ̈, σ⃛.
        let sigma = tau + t * si;
        let (s1, s2, s3) = (sd1, sd2 / t, sd3 / (t * t));
        let p = traj.position(sigma);
        let [v, a, j] = [1, 2, 3].map(|d| traj.derivative(sigma, d));
        let axis = |i: usize| {
            [
                p[i],
                v[i] * s1,
                a[i] * s1 * s1 + v[i] * s2,
                j[i] * s1 * s1 * s1 + 3.0 * a[i] * s1 * s2 + v[i] * s3,
            ]
        };
        [axis(0), axis(1)]
    };
    let mut pieces = Vec::with_capacity(n);
    let mut from = state(0);
    for k in 0..n {
        let to = state(k + 1);
        pieces.push(hermite_piece(k as f64 * h, h, from, to));
        from = to;
    }
    Trajectory {
        pieces,
        rest_heading: traj.heading(tau),
        end_heading: traj.heading(tau + 0.5 * t),
        heading_speed: traj.heading_speed,
    }
}

/// Stop along `traj` from its time `tau` within `lim`; `None` when it is at rest there.
pub fn stop_along(traj: &Trajectory, tau: f64, lim: &Limits) -> Option<Trajectory> {
    let v = traj.velocity(tau);
    let speed = v[0].hypot(v[1]);
    if !(speed > 1e-9 && tau < traj.duration()) {
        return None;
    }
    // From the braking term alone: |σ̈|·|v| ≤ a_max.
    let mut t = (S1_MAX * speed / lim.a).max(PIECE_S);
    for _ in 0..40 {
        let stop = stop_of(traj, tau, t);
        let k = lim.excess(peaks(&stop));
        if !k.is_finite() {
            return None;
        }
        if k <= 1.0 {
            return Some(stop);
        }
        t *= k.max(1.01);
    }
    None
}
