//! The replanner as the reference source (Algorithm 1 closed): it follows the committed
//! plan, plans again at `planner.replan_hz` and at once when the committed trajectory
//! passes within d_min of a newly seen obstacle or the safety monitor asks, swaps each
//! new plan in at the tick it was made (from that tick's reference state, so T_r and its
//! first three derivatives are continuous), keeps the old plan when a replan fails, and
//! commands the safety monitor's stops. It publishes the committed plan in
//! `State::planning`.

use super::fixed::{write_feedforward, ACQUISITION_S};
use crate::replan::{ReplanError, Replanner, StartState};
use crate::sensing::SensedMap;
use crate::sim::core::PlanReference;
use crate::sim::core::{Component, Rate};
use crate::sim::core::{Failure, Stop};
use crate::sim::core::{PlanKind, PlanRequest, Reference, State, Tick};
use crate::traj::{FormationPlan, Trajectory};
use std::sync::Arc;
use std::time::Instant;

/// Least time between two attempts a request or a map change triggers (s).
const RETRY_S: f64 = 0.25;
/// Failed attempts in a row at rest after which the mission fails (the map only grows,
/// so a plan that cannot be found from rest will not be found later).
const AT_REST_ATTEMPTS: usize = 5;
/// A refit slower than the committed plan by more than this factor is not taken.
const SLOWER_TOLERANCE: f64 = 1.01;
/// Spacing of the committed trajectory's points checked against new obstacles (m).
const CHECK_SPACING_M: f64 = 0.5;

/// The reference source of a mission whose map is sensed.
pub struct Replanning {
    replanner: Replanner,
    plan: Arc<PlanReference>,
    reaches_goal: bool,
    kind: PlanKind,
    version: u32,
    /// Ticks between periodic replans, and between triggered attempts.
    period: u64,
    retry: u64,
    last_attempt: Option<Tick>,
    /// The sensed map's version the committed plan was last checked against.
    map_seen: u64,
    feedforward: Option<Rate>,
    failures_at_rest: usize,
    d_min: f64,
    /// The route the committed plan follows to the goal (`None` before the first plan in
    /// flight), and the segment of it the reference was last found on.
    route: Option<crate::traj::Rounded>,
    route_seg: usize,
    /// The committed route's search counted the true room ([`crate::replan::NewPlan::exact_room`]).
    route_exact_room: bool,
    /// The F_o the committed route is held to ([`crate::replan::Replanner::route_floor`]).
    route_floor: f64,
    /// The last attempt's refit failed: the next attempt searches the route again.
    reroute_next: bool,
    /// Formation acquisition before T_r starts (s).
    acquisition_s: f64,
    /// Since when every search for a route has been refused while the formation moved
    /// (`None` after any success, a refit kept because it was slower included).
    searches_refused_since: Option<f64>,
    /// `planner.replan_brake_s` (0: never brake).
    brake_s: f64,
}

impl Replanning {
    /// Start from the plan made before the flight (on the map as it was known then); it
    /// starts at the end of formation acquisition, and the first replan is made there.
    pub fn new(
        replanner: Replanner,
        traj: Trajectory,
        formation: FormationPlan,
        replan_hz: f64,
        physics_hz: u32,
        feedforward: Option<Rate>,
        d_min: f64,
    ) -> Self {
        let hz = f64::from(physics_hz);
        Self {
            replanner,
            plan: Arc::new(PlanReference::new(traj, formation, ACQUISITION_S, None)),
            reaches_goal: true,
            kind: PlanKind::Initial,
            version: 0,
            period: ((hz / replan_hz).round() as u64).max(1),
            retry: ((hz * RETRY_S).round() as u64).max(1),
            last_attempt: None,
            map_seen: 0,
            feedforward,
            failures_at_rest: 0,
            d_min,
            route: None,
            route_seg: 0,
            route_exact_room: false,
            route_floor: f64::INFINITY,
            reroute_next: false,
            acquisition_s: ACQUISITION_S,
            searches_refused_since: None,
            brake_s: 0.0,
        }
    }

    /// The formation acquires its slots for `seconds` before T_r starts (default
    /// [`ACQUISITION_S`]; the world's `mission.acquisition_s`).
    pub fn acquiring_for(mut self, seconds: f64) -> Self {
        let (traj, formation) = (self.plan.trajectory(), self.plan.formation());
        self.plan = Arc::new(PlanReference::new(
            traj.clone(),
            formation.clone(),
            seconds,
            None,
        ));
        self.acquisition_s = seconds;
        self
    }

    /// Brake along the committed path once searches for a route have been refused for
    /// `seconds` in a row while moving (`planner.replan_brake_s`; 0 never brakes).
    pub fn braking_after(mut self, seconds: f64) -> Self {
        self.brake_s = seconds;
        self
    }

    fn commit(&mut self, plan: PlanReference, kind: PlanKind, reaches_goal: bool) {
        self.plan = Arc::new(plan);
        self.kind = kind;
        self.reaches_goal = reaches_goal;
        self.version += 1;
    }

    fn since_attempt(&self, tick: Tick) -> u64 {
        self.last_attempt
            .map_or(u64::MAX, |k| tick.saturating_sub(k))
    }

    /// The committed plan ends at the goal and the reference is within half a horizon of
    /// it: what is left has been seen (the sensors reach further), so only a conflict or
    /// the safety monitor makes a new plan (periodic replans there, from ever slower
    /// states, re-timed the last metres again and again).
    fn final_leg(&self, t: f64) -> bool {
        let goal = self.replanner.goal();
        let p = self.plan.reference(t).leader;
        self.reaches_goal
            && (p[0] - goal[0]).hypot(p[1] - goal[1]) < 0.5 * self.replanner.horizon_m()
    }

    /// `traj` (starting now) takes longer than the committed plan to cover the next
    /// stretch of path (a quarter horizon, or what the shorter of them has).
    fn slower(&self, traj: &Trajectory, t: f64) -> bool {
        let old = self.plan.trajectory();
        let tau = self.plan.local_time(t);
        let len = |tr: &Trajectory, from: f64| tr.arc_length(from, tr.duration());
        let l = (0.25 * self.replanner.horizon_m())
            .min(len(traj, 0.0))
            .min(len(old, tau));
        let new_t = traj.time_to_cover(0.0, l);
        let old_t = old.time_to_cover(tau, l) - tau;
        new_t > old_t * SLOWER_TOLERANCE + 1e-9
    }

    /// The rest of the committed trajectory passes within d_min of an obstacle of the map.
    fn meets_obstacle(&self, map: &SensedMap, t: f64) -> bool {
        let traj = self.plan.trajectory();
        let mut tau = self.plan.local_time(t);
        let end = traj.duration();
        let mut prev = traj.position(tau);
        while tau < end {
            if map.f_o.sample(prev) < self.d_min {
                return true;
            }
            let v = traj.velocity(tau);
            let dt = (CHECK_SPACING_M / v[0].hypot(v[1]).max(0.1)).min(1.0);
            tau = (tau + dt).min(end);
            prev = traj.position(tau);
        }
        map.f_o.sample(prev) < self.d_min
    }

    /// One replan from the reference state at time t; a failure keeps the old plan.
    fn attempt(
        &mut self,
        state: &mut State,
        t: f64,
        triggered: bool,
        urgent: bool,
    ) -> Result<(), Stop> {
        self.last_attempt = Some(state.tick);
        let Some(map) = state.sensed.as_ref() else {
            return Ok(());
        };
        let now = self.plan.reference(t);
        if self.reaches_goal && self.replanner.at_goal(now.leader) {
            // Arriving: the committed plan ends at the goal, nothing is left to plan.
            return Ok(());
        }
        let from = StartState {
            position: now.leader,
            derivs: self.plan.derivatives(t),
            scale: now.scale,
            urgent,
        };
        let at_rest = from.derivs.iter().flatten().all(|v| *v == 0.0);
        let clock = Instant::now();
        // The committed route, where the map still leaves it clear, is fitted again from
        // here (its first leg continues the motion); otherwise it is searched again.
        let rest = self
            .route
            .as_ref()
            .and_then(|r| r.rest_from(now.leader, self.route_seg, map.grid.cell))
            .filter(|(rest, _)| self.replanner.route_clear(map, rest, self.route_floor));
        // A refit that fails is followed by a search of the route at the next attempt,
        // a retry interval later, not in the same one (the two together made the
        // slowest attempts). With `planner.replan_search_over_limits: false`, a refit
        // refused only because from this moving start it cannot meet the limits is not:
        // the route is still clear and the committed plan flies it (decision 081).
        let refit = rest.as_ref().filter(|_| !self.reroute_next);
        let result = match refit {
            Some((rest, _)) => self
                .replanner
                .refit(map, &from, rest, self.route_exact_room),
            None => self.replanner.reroute(map, &from),
        };
        self.reroute_next = refit.is_some()
            && result
                .as_ref()
                .is_err_and(|e| self.replanner.searches_after(e));
        // At rest and refused for the last time before the mission would end, the search
        // is made once more, its fit with the pre-flight budget (decisions 077, 084).
        let last = at_rest && self.failures_at_rest + 1 >= AT_REST_ATTEMPTS;
        let result = match result {
            Err(_) if last => self.replanner.reroute_last(map, &from),
            other => other,
        };
        let ms = clock.elapsed().as_secs_f64() * 1e3;
        let m = &mut state.metrics.replanning;
        m.latencies_ms.push(ms);
        // A periodic refit of a route that is still clear replaces the committed plan only
        // if it is not slower over the next stretch: the map only gained obstacles, so a
        // slower refit is the fit's own variation, and committing each one let the speed
        // drift down.
        let result = result.and_then(|p| {
            let periodic = !(triggered || p.rerouted) && self.kind != PlanKind::Stop;
            match periodic && self.slower(&p.traj, t) {
                true => Err(ReplanError::Slower),
                false => Ok(p),
            }
        });
        match result {
            // The route is clear and fits: the formation is not flying down a route it
            // has given up, so the clock of refused searches starts again (decision 085).
            Err(ReplanError::Slower) => {
                m.kept += 1;
                self.searches_refused_since = None;
            }
            Ok(p) => {
                self.searches_refused_since = None;
                m.replans += 1;
                m.reroutes += usize::from(p.rerouted);
                self.failures_at_rest = 0;
                if p.rerouted {
                    self.route_floor = self
                        .replanner
                        .route_floor(self.replanner.route_room(map, &p.route));
                    self.route = Some(p.route);
                    self.route_seg = 0;
                    self.route_exact_room = p.exact_room;
                } else if let Some((_, seg)) = rest {
                    self.route_seg = seg;
                }
                let next = PlanReference::new(p.traj, p.formation, t, Some(now.heading));
                self.commit(next, PlanKind::Replan, p.reaches_goal);
                state.planning.corridor = Some(Arc::new(p.corridor));
            }
            Err(e) => return self.refused(state, t, &e, refit.is_none(), at_rest),
        }
        Ok(())
    }

    /// An attempt found no plan (the committed one is kept): at rest, the mission fails
    /// after [`AT_REST_ATTEMPTS`] in a row; in motion, a refused search may brake.
    fn refused(
        &mut self,
        state: &mut State,
        t: f64,
        e: &ReplanError,
        searched: bool,
        at_rest: bool,
    ) -> Result<(), Stop> {
        let m = &mut state.metrics.replanning;
        m.failures += 1;
        m.last_failure = Some(e.to_string());
        if !at_rest {
            if searched {
                self.search_refused(state, t);
            }
            return Ok(());
        }
        self.failures_at_rest += 1;
        if self.failures_at_rest >= AT_REST_ATTEMPTS {
            return Err(Failure::NoPlan {
                reason: e.to_string(),
            }
            .into());
        }
        Ok(())
    }

    /// A search for a route was refused while the formation moved: once they have all
    /// been refused for `brake_s`, the committed route given up (or its refit refused)
    /// and no other found, brake along the committed path and search on from the slower
    /// states (decision 083).
    fn search_refused(&mut self, state: &mut State, t: f64) {
        if self.brake_s <= 0.0 {
            return;
        }
        let since = *self.searches_refused_since.get_or_insert(t);
        if t - since >= self.brake_s && self.kind != PlanKind::Stop {
            self.searches_refused_since = None;
            if self.brake(state, t) {
                state.metrics.replanning.brakes += 1;
            }
        }
    }

    /// The stop along the committed path the safety monitor asked for (once: a stop in
    /// progress is not stopped again).
    fn stop(&mut self, state: &mut State, t: f64) {
        if self.brake(state, t) {
            state.metrics.replanning.emergency_stops += 1;
        }
    }

    /// Commit the stop along the committed path ([`Replanner::stop`]); whether one was
    /// committed (not when a stop is in progress, T_r is at rest, or it failed).
    fn brake(&mut self, state: &mut State, t: f64) -> bool {
        if self.kind == PlanKind::Stop {
            return false;
        }
        let Some(map) = state.sensed.as_ref() else {
            return false;
        };
        let now = self.plan.reference(t);
        let tau = self.plan.local_time(t);
        match self
            .replanner
            .stop(self.plan.trajectory(), tau, now.scale, map)
        {
            Ok(Some((traj, formation))) => {
                let reaches = self.replanner.reaches(&traj);
                let next = PlanReference::new(traj, formation, t, Some(now.heading));
                self.commit(next, PlanKind::Stop, reaches);
                true
            }
            Ok(None) => false,
            Err(e) => {
                state.metrics.replanning.last_failure = Some(format!("stop: {e}"));
                false
            }
        }
    }
}

impl Component for Replanning {
    fn name(&self) -> &str {
        "replanner"
    }

    fn rate(&self) -> Rate {
        Rate::EVERY_TICK
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        let t = state.time();
        if t >= self.acquisition_s {
            let request = state.planning.request.take();
            if request == Some(PlanRequest::Stop) {
                self.stop(state, t);
            } else {
                let changed = state.sensed.as_ref().filter(|m| m.version != self.map_seen);
                let conflict = changed.is_some_and(|m| self.meets_obstacle(m, t));
                if let Some(m) = changed {
                    self.map_seen = m.version;
                }
                let since = self.since_attempt(state.tick);
                let triggered =
                    conflict || self.reroute_next || request == Some(PlanRequest::Replan);
                let periodic = since >= self.period && !self.final_leg(t);
                if periodic || (triggered && since >= self.retry) {
                    let urgent = conflict || request == Some(PlanRequest::Replan);
                    self.attempt(state, t, triggered, urgent)?;
                }
            }
        }
        let traj_end = self.plan.trajectory().duration();
        state.reference = Reference {
            now: self.plan.reference(t),
            acquisition_over: t >= self.acquisition_s,
            arrived: self.reaches_goal && self.plan.local_time(t) >= traj_end,
        };
        if self.feedforward.is_some_and(|r| r.due(state.tick)) {
            write_feedforward(&self.plan, state);
        }
        if state.planning.committed.is_none() || state.planning.version != self.version {
            state.planning.committed = Some(self.plan.clone());
            state.planning.version = self.version;
            state.planning.kind = self.kind;
        }
        Ok(())
    }
}
