//! The reference source of a mission planned once: [`FixedPlan`] holds T_r(0) while the
//! formation acquires its slots and the end point after T_r ends. Reference sources
//! write, at the control rate, each member's slot acceleration as the flight
//! controllers' feed-forward ([`write_feedforward`]).

use crate::sim::core::{Component, PlanReference, Rate, Reference, State, Stop};
use crate::traj::{FormationPlan, Trajectory};
use skyguide_controllers::{FormationRef, V2};

/// Formation acquisition time before the leader starts along T_r by default (s; the
/// world's `mission.acquisition_s`).
pub const ACQUISITION_S: f64 = 10.0;
/// Half-width of the central difference of the slot feed-forward (s).
const FEEDFORWARD_H: f64 = 0.05;

/// Reference acceleration of the slot with offset `c` between two references h apart:
/// the difference of the slot velocity v_0 + ω × F_r·Rot(ψ)·c + Ḟ_r·Rot(ψ)·c, which
/// smooths the steps of the piecewise-linear heading table. Plan data only: no
/// measurement enters it, so it is the same for every law.
fn slot_acceleration(r0: &FormationRef, r1: &FormationRef, h: f64, c: V2) -> V2 {
    let (v0, v1) = (r0.slot_velocity(c), r1.slot_velocity(c));
    let a = [(v1[0] - v0[0]) / h, (v1[1] - v0[1]) / h];
    if a[0].is_finite() && a[1].is_finite() {
        a
    } else {
        [0.0; 2]
    }
}

/// Each member's slot acceleration at the state's time as its flight controller's
/// feed-forward: the central difference (±0.05 s) of the plan's slot velocity, one-sided
/// where the difference would reach before the plan's start.
pub fn write_feedforward(plan: &PlanReference, state: &mut State) {
    let t = state.time();
    let (t0, t1) = ((t - FEEDFORWARD_H).max(0.0), t + FEEDFORWARD_H);
    let t0 = if plan.moving_start() {
        t0.max(plan.start_time())
    } else {
        t0
    };
    let (r0, r1) = (plan.reference(t0), plan.reference(t1));
    let f = &state.formation;
    for (&id, &c) in f.members.iter().zip(f.template.slots.iter().skip(1)) {
        let a = slot_acceleration(&r0, &r1, t1 - t0, c);
        if let Some(u) = state.uavs.get_mut(id) {
            u.command.acceleration = a;
        }
    }
}

/// T_r(t), F_r(t) and the reference heading, fixed for the whole mission; T_r starts at
/// the end of formation acquisition.
pub struct FixedPlan {
    plan: PlanReference,
    /// Formation acquisition before T_r starts (s).
    acquisition_s: f64,
    /// Refresh the slot accelerations every this many ticks (`None`: feed-forward off).
    feedforward: Option<Rate>,
}

impl FixedPlan {
    /// `feedforward`: the rate at which the slot accelerations are refreshed (the control
    /// rate), or `None` to give the flight controllers none; T_r starts after
    /// `acquisition_s` of formation acquisition.
    pub fn new(
        traj: Trajectory,
        formation: FormationPlan,
        feedforward: Option<Rate>,
        acquisition_s: f64,
    ) -> Self {
        Self {
            plan: PlanReference::new(traj, formation, acquisition_s, None),
            acquisition_s,
            feedforward,
        }
    }

    /// When the leader starts along T_r (s).
    pub fn acquisition_s(&self) -> f64 {
        self.acquisition_s
    }

    /// Duration of T_r (s); the leader starts along it at [`FixedPlan::acquisition_s`].
    pub fn trajectory_duration(&self) -> f64 {
        self.plan.trajectory().duration()
    }

    /// The reference at simulated time t.
    pub fn reference(&self, t: f64) -> FormationRef {
        self.plan.reference(t)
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
            now: self.plan.reference(t),
            acquisition_over: t >= self.acquisition_s,
            arrived: self.plan.local_time(t) >= self.trajectory_duration(),
        };
        if self.feedforward.is_some_and(|r| r.due(state.tick)) {
            write_feedforward(&self.plan, state);
        }
        Ok(())
    }
}
