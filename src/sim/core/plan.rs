//! One committed plan as a reference: [`PlanReference`] turns T_r(t), F_r(t) and the
//! rate-limited heading, starting at a given simulated time, into the leader's state at
//! any time. A leaf of the core: the state holds the committed one, the reference sources
//! make them.

use crate::traj::{FormationPlan, Trajectory};
use skyguide_controllers::{turn_rate as turn_rate_19, FormationRef};

/// Sampling step of the reference heading table (s).
const HEADING_DT: f64 = 0.1;

/// How the reference heading follows T_r.
#[derive(Debug, Clone, Copy)]
enum HeadingRule {
    /// T_r's heading, rate-limited to this turn rate (rad/s).
    RateLimited(f64),
    /// ψ̇ = ω_0 of eq. (19), integrated.
    Curvature,
}

/// The reference heading ψ̃(t), sampled every 0.1 s from `initial` (a replanned
/// trajectory continues the heading its predecessor had reached) or from ψ(0): the
/// trajectory heading ψ(t), unwrapped and rate-limited to the plan's
/// [`FormationPlan::turn_rate`] (forward pass), or with `planner.rotation_from_curvature`
/// eq. (19)'s ω_0 integrated. A sharp turn of T_r at low speed would otherwise ask the
/// whole formation to rotate almost instantly.
fn heading_table(traj: &Trajectory, rule: HeadingRule, initial: Option<f64>) -> Vec<f64> {
    let n = ((traj.duration() / HEADING_DT).ceil() as usize).max(1);
    let mut out: Vec<f64> = Vec::with_capacity(n + 1);
    if let Some(h) = initial.filter(|h| h.is_finite()) {
        out.push(h);
    }
    let HeadingRule::RateLimited(turn_rate) = rule else {
        // Eq. (19): ψ̇ = ω_0 = (v × a)/|v|², integrated (trapezoid) without a limit.
        if out.is_empty() {
            out.push(traj.heading(0.0));
        }
        let rate = |t: f64| turn_rate_19(traj.velocity(t), traj.acceleration(t));
        for k in out.len()..=n {
            let (t0, t1) = ((k - 1) as f64 * HEADING_DT, k as f64 * HEADING_DT);
            let prev = out.last().copied().unwrap_or(0.0);
            out.push(prev + 0.5 * HEADING_DT * (rate(t0) + rate(t1.min(traj.duration()))));
        }
        return out;
    };
    let step = turn_rate * HEADING_DT;
    for k in out.len()..=n {
        let raw = traj.heading((k as f64 * HEADING_DT).min(traj.duration()));
        match out.last().copied() {
            None => out.push(raw),
            Some(prev) => {
                let mut d = raw - prev;
                d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
                out.push(prev + d.clamp(-step, step));
            }
        }
    }
    out
}

/// One committed plan as a reference: T_r, F_r and the heading table, with T_r's t = 0 at
/// the simulated time `t0`.
#[derive(Debug, Clone)]
pub struct PlanReference {
    traj: Trajectory,
    formation: FormationPlan,
    headings: Vec<f64>,
    t0: f64,
    /// T_r starts moving (a replan joins a moving formation): the reference at t0 itself
    /// has the trajectory's velocity.
    moving_start: bool,
}

impl PlanReference {
    /// The plan starting at simulated time `t0`, its heading continuing from `heading`
    /// (`None`: T_r's own heading at its start).
    pub fn new(traj: Trajectory, formation: FormationPlan, t0: f64, heading: Option<f64>) -> Self {
        let v = traj.velocity(0.0);
        Self {
            headings: heading_table(
                &traj,
                if formation.rotation_from_curvature {
                    HeadingRule::Curvature
                } else {
                    HeadingRule::RateLimited(formation.turn_rate)
                },
                heading,
            ),
            moving_start: v[0] != 0.0 || v[1] != 0.0,
            traj,
            formation,
            t0,
        }
    }

    /// T_r.
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }

    /// F_r.
    pub fn formation(&self) -> &FormationPlan {
        &self.formation
    }

    /// Whether T_r starts moving (a replan joining a moving formation).
    pub fn moving_start(&self) -> bool {
        self.moving_start
    }

    /// Simulated time of T_r's start (s).
    pub fn start_time(&self) -> f64 {
        self.t0
    }

    /// Simulated time at which T_r comes to rest at its end point (s).
    pub fn end_time(&self) -> f64 {
        self.t0 + self.traj.duration()
    }

    /// T_r's own time at simulated time t (clamped to its start).
    pub fn local_time(&self, t: f64) -> f64 {
        (t - self.t0).max(0.0)
    }

    /// The reference at simulated time t: at rest at T_r(0) before t0 and at the end point
    /// after T_r ends. Heading and turn rate come from the rate-limited heading table (ω
    /// is its slope), the same for every controller and for the metrics.
    pub fn reference(&self, t: f64) -> FormationRef {
        let tr = self.local_time(t);
        // The leader moves along T_r between its start and its end; before and after it
        // the reference is at rest (no turn or size rate either).
        let started = t > self.t0 || (self.moving_start && t >= self.t0);
        let moving = started && tr < self.traj.duration();
        let v = if moving {
            self.traj.velocity(tr)
        } else {
            [0.0; 2]
        };
        // The heading rests with the leader after T_r ends.
        let last = self.headings.len().saturating_sub(1);
        let u = (tr.min(self.traj.duration()) / HEADING_DT).min(last as f64);
        // `as usize` floors (it truncates, and takes a negative to 0).
        let i = (u as usize).min(self.headings.len().saturating_sub(2));
        let j = (i + 1).min(last);
        let (hi, hj) = (
            self.headings.get(i).copied().unwrap_or(0.0),
            self.headings.get(j).copied().unwrap_or(0.0),
        );
        let f = (u - i as f64).clamp(0.0, 1.0);
        FormationRef {
            leader: self.traj.position(tr),
            velocity: v,
            omega: if moving && j > i {
                (hj - hi) / HEADING_DT
            } else {
                0.0
            },
            heading: hi + f * (hj - hi),
            scale: self.formation.scale_at(tr),
            scale_rate: if moving {
                self.formation.rate_at(tr)
            } else {
                0.0
            },
        }
    }

    /// T_r's velocity, acceleration and jerk at simulated time t, per axis (zero while
    /// the reference is at rest): the state a replan starts from.
    pub fn derivatives(&self, t: f64) -> [[f64; 3]; 2] {
        let tr = self.local_time(t);
        let started = t > self.t0 || (self.moving_start && t >= self.t0);
        if !started || tr >= self.traj.duration() {
            return [[0.0; 3]; 2];
        }
        let [v, a, j] = [1, 2, 3].map(|d| self.traj.derivative(tr, d));
        [[v[0], a[0], j[0]], [v[1], a[1], j[1]]]
    }
}
