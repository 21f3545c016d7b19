//! The reference source of a mission planned once: T_r(t) and F_r(t) fixed before the
//! flight, held at T_r(0) while the formation acquires its slots and at the end point
//! after T_r ends. Writes the reference into the state every tick and, at the control
//! rate, each member's slot acceleration as the flight controllers' feed-forward.

use super::outcome::Stop;
use super::scheduler::{Component, Rate};
use super::state::{Reference, State};
use crate::traj::{FormationPlan, Trajectory};
use skyguide_controllers::{FormationRef, V2};

/// Formation acquisition time before the leader starts along T_r (s).
pub const ACQUISITION_S: f64 = 10.0;
/// Largest turn rate of the formation's reference heading (rad/s).
pub const HEADING_RATE_MAX: f64 = 0.25;
/// Sampling step of the reference heading table (s).
const HEADING_DT: f64 = 0.1;

/// The reference heading ψ̃(t): the trajectory heading ψ(t), unwrapped and rate-limited
/// to [`HEADING_RATE_MAX`] (forward pass), sampled every 0.1 s. A sharp turn of T_r at
/// low speed would otherwise ask the whole formation to rotate almost instantly.
fn heading_table(traj: &Trajectory) -> Vec<f64> {
    let n = ((traj.duration() / HEADING_DT).ceil() as usize).max(1);
    let mut out: Vec<f64> = Vec::with_capacity(n + 1);
    let step = HEADING_RATE_MAX * HEADING_DT;
    for k in 0..=n {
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

/// T_r(t), F_r(t) and the reference heading, fixed for the whole mission.
pub struct FixedPlan {
    traj: Trajectory,
    formation: FormationPlan,
    headings: Vec<f64>,
    /// Refresh the slot accelerations every this many ticks (`None`: feed-forward off).
    feedforward: Option<Rate>,
}

impl FixedPlan {
    /// `feedforward`: the rate at which the slot accelerations are refreshed (the control
    /// rate), or `None` to give the flight controllers none.
    pub fn new(traj: Trajectory, formation: FormationPlan, feedforward: Option<Rate>) -> Self {
        Self {
            headings: heading_table(&traj),
            traj,
            formation,
            feedforward,
        }
    }

    /// Duration of T_r (s); the leader starts along it at [`ACQUISITION_S`].
    pub fn trajectory_duration(&self) -> f64 {
        self.traj.duration()
    }

    /// The reference at simulated time t: held at T_r(0) during acquisition and at the
    /// trajectory's end point after it. Heading and turn rate come from the rate-limited
    /// heading table (ω is its slope), the same for every controller and for the metrics.
    pub fn reference(&self, t: f64) -> FormationRef {
        let tr = (t - ACQUISITION_S).max(0.0);
        // The leader moves along T_r between acquisition and the trajectory's end; before
        // and after it the reference is at rest (no turn or size rate either).
        let moving = t > ACQUISITION_S && tr < self.traj.duration();
        let v = if moving {
            self.traj.velocity(tr)
        } else {
            [0.0; 2]
        };
        // The heading rests with the leader after T_r ends.
        let last = self.headings.len().saturating_sub(1);
        let u = (tr.min(self.traj.duration()) / HEADING_DT).min(last as f64);
        let i = (u.floor() as usize).min(self.headings.len().saturating_sub(2));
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

    /// Reference acceleration of the slot with offset `c` at time t: the central difference
    /// (±0.05 s) of the slot velocity v_0 + ω × F_r·Rot(ψ)·c + Ḟ_r·Rot(ψ)·c, which smooths
    /// the steps of the piecewise-linear heading table. Plan data only: no measurement
    /// enters it, so it is the same for every law.
    fn slot_acceleration(&self, r0: &FormationRef, r1: &FormationRef, h: f64, c: V2) -> V2 {
        let (v0, v1) = (r0.slot_velocity(c), r1.slot_velocity(c));
        let a = [(v1[0] - v0[0]) / h, (v1[1] - v0[1]) / h];
        if a[0].is_finite() && a[1].is_finite() {
            a
        } else {
            [0.0; 2]
        }
    }
}

impl Component for FixedPlan {
    fn name(&self) -> &str {
        "fixed plan"
    }

    fn rate(&self) -> Rate {
        Rate::EVERY_TICK
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        let t = state.time();
        state.reference = Reference {
            now: self.reference(t),
            acquisition_over: t >= ACQUISITION_S,
            arrived: t - ACQUISITION_S >= self.traj.duration(),
        };
        if self.feedforward.is_some_and(|r| r.due(state.tick)) {
            const H: f64 = 0.05;
            let (t0, t1) = ((t - H).max(0.0), t + H);
            let (r0, r1) = (self.reference(t0), self.reference(t1));
            let f = &state.formation;
            for (&id, &c) in f.members.iter().zip(f.template.slots.iter().skip(1)) {
                let a = self.slot_acceleration(&r0, &r1, t1 - t0, c);
                if let Some(u) = state.uavs.get_mut(id) {
                    u.command.acceleration = a;
                }
            }
        }
        Ok(())
    }
}
