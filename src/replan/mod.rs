//! Algorithm 1 in the loop: the plan made again while the formation flies, from where its
//! reference is, on the map sensed so far — genAStar → optRecon → genCorridor → W_fin on
//! the sensed F_o, the min-snap fit joining the reference's position, velocity,
//! acceleration and jerk (so the swap is C³), up to a receding horizon, and genFormation
//! continuing the current F_r — and the stop trajectory the safety monitor commands.

use crate::plan::{gen_corridor, Corridor, PlanError, Problem, Proposed};
use crate::sensing::SensedMap;
use crate::traj::{
    cut_route, fit_plan_along, fit_route, formation_params, gen_formation_along, stop_along,
    FormationParams, FormationPlan, Join, Limits, NodeDerivs, Rounded, TrajError, Trajectory,
};
use crate::world::World;

/// Corridor rounds a replan's fit may take (before the flight: [`crate::traj::FIT_ROUNDS`]): a fit
/// that needs more rarely succeeds, and the failing ones were the slowest attempts.
pub const REPLAN_ROUNDS: usize = 6;

/// From a moving start the fit pins no node over the first `FREE_S` seconds at the
/// current speed (and a cell): the route's first leg leaves the reference where the
/// committed trajectory had cut its corners, at an angle to the velocity, and nodes
/// pinned on it forced a turn the limits do not allow.
const FREE_S: f64 = 1.5;

/// How much (cells) below its narrowest at the commit a route committed narrower than the
/// fit's clearance may be read later ([`Replanner::route_floor`]): its samples, a cell
/// apart, shift as the route's start moves, and F_o changes by at most a cell per cell.
const ROUTE_SHIFT_CELLS: f64 = 0.5;

/// How far (cells) a replan looks for a start with the route searches' clearance.
const ESCAPE_CELLS: usize = 6;

/// Why a replan found nothing (the old plan is kept).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplanError {
    #[error("route: {0}")]
    Plan(#[from] PlanError),
    #[error("trajectory: {0}")]
    Traj(#[from] TrajError),
    /// The new plan would be slower than the committed one (which is kept).
    #[error("slower than the committed plan")]
    Slower,
}

impl ReplanError {
    /// The refusal of a refit says the committed route no longer serves: the corridor
    /// along it or the room in it fell short. Not so when the fit only could not meet the
    /// limits from this moving start within its stretch rounds, or came out slower: the
    /// route is still clear, and the committed plan can fly it until the next periodic
    /// refit (decision 081).
    pub fn faults_route(&self) -> bool {
        !matches!(
            self,
            ReplanError::Traj(TrajError::OverLimits { .. }) | ReplanError::Slower
        )
    }
}

/// The reference state a plan starts from.
#[derive(Debug, Clone, PartialEq)]
pub struct StartState {
    pub position: [f64; 2],
    /// (v, a, j) per axis.
    pub derivs: NodeDerivs,
    /// F_r now.
    pub scale: f64,
    /// The committed plan cannot wait for this one (it meets a newly seen obstacle, or
    /// the safety monitor asked): from a moving start its fit may take the full
    /// [`crate::traj::MAX_STRETCH_ROUNDS`] to meet the limits, where a periodic replan takes
    /// `planner.replan_stretch_rounds` (a periodic replan refused keeps a plan that is
    /// still clear; an urgent one refused leaves the formation to a stop).
    pub urgent: bool,
}

impl StartState {
    fn moving(&self) -> bool {
        self.derivs.iter().flatten().any(|v| *v != 0.0)
    }

    fn speed(&self) -> f64 {
        self.derivs[0][0].hypot(self.derivs[1][0])
    }
}

/// A new plan: T_r from the start state, F_r, the corridor it was fitted in and the route
/// it follows to the goal (rounded, as the fit follows it).
#[derive(Debug, Clone)]
pub struct NewPlan {
    pub traj: Trajectory,
    pub formation: FormationPlan,
    pub corridor: Corridor,
    pub route: Rounded,
    /// T_r ends at the goal (not at the horizon).
    pub reaches_goal: bool,
    /// The route was searched again (genAStar → W_fin), not only re-fitted.
    pub rerouted: bool,
    /// The route's corridor counts the true clearance beyond d_min (the search's last
    /// attempt, [`crate::plan::ProposedDetail::exact_room`]): its refits are fitted in a
    /// corridor widened the same way.
    pub exact_room: bool,
}

/// The planner the formation carries: the world's planner section, formation and limits.
#[derive(Debug, Clone)]
pub struct Replanner {
    world: World,
    horizon_m: f64,
    limits: Limits,
    formation: FormationParams,
}

impl Replanner {
    /// The planner of `world`, fitting `horizon_m` of each route.
    pub fn new(world: &World, horizon_m: f64) -> Self {
        Self {
            limits: Limits::of(&world.spec.planner),
            formation: formation_params(world),
            world: world.clone(),
            horizon_m,
        }
    }

    /// The kinematic limits.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The planning problem on `map` from `start`; with `search`, genAStar's cost field
    /// too (unseen ground at the typical clearance, when the world asks for it; the fit
    /// does not read it).
    fn problem(&self, map: &SensedMap, start: [f64; 2], search: bool) -> Problem {
        let mut pb = Problem::on_map(&self.world, map.grid.clone(), map.f_o.clone(), start);
        // The known-map planner's rule for room, in flight too (decision 084).
        pb.exact_room_fallback = true;
        let typical = self
            .world
            .spec
            .sensing
            .as_ref()
            .is_some_and(|s| s.unknown_as_typical);
        if search && typical {
            pb.search_field = map.expected_field();
        }
        pb
    }

    fn join(&self, from: &StartState, ahead: &Rounded) -> Join {
        Join {
            start: from.moving().then_some(from.derivs),
            scale: Some(from.scale),
            rounds: Some(REPLAN_ROUNDS),
            stretch_rounds: (from.moving() && !from.urgent)
                .then_some(self.world.spec.planner.replan_stretch_rounds),
            free_m: from.moving().then(|| self.free_stretch(from, ahead)),
        }
    }

    /// How much of the route's start a fit from a moving start leaves free of nodes:
    /// [`FREE_S`] at the current speed and a cell, and the arc of the turn from the
    /// velocity onto the route at the limits, |v|²/a_max · θ, for the angle θ (up to 90°)
    /// between the velocity and the route's direction over that first stretch. With
    /// only the first, a route leaving at an angle to the velocity pinned a node where
    /// the turn could not reach it: the fit overshot, stopped and came back to the node,
    /// and that loop was committed (forest_unknown at 10 Hz, 30 s in: 11 m back and forth;
    /// decision 083).
    fn free_stretch(&self, from: &StartState, ahead: &Rounded) -> f64 {
        let speed = from.speed();
        let base = FREE_S * speed + self.world.spec.map.cell;
        let Some(q) = cut_route(ahead, base).path.last().copied() else {
            return base;
        };
        let d = [q[0] - from.position[0], q[1] - from.position[1]];
        let (len, v) = (d[0].hypot(d[1]), [from.derivs[0][0], from.derivs[1][0]]);
        if len < 1e-9 || speed < 1e-9 {
            return base;
        }
        let cos = ((v[0] * d[0] + v[1] * d[1]) / (speed * len)).clamp(-1.0, 1.0);
        let theta = cos.acos().min(std::f64::consts::FRAC_PI_2);
        base + speed * speed / self.limits.a * theta
    }

    /// Whether the refusal of a refit sends the next attempt into a search of the route:
    /// when [`ReplanError::faults_route`], or always with the world's
    /// `planner.replan_search_over_limits` (decision 081).
    pub fn searches_after(&self, refused: &ReplanError) -> bool {
        self.world.spec.planner.replan_search_over_limits || refused.faults_route()
    }

    /// The mission's goal.
    pub fn goal(&self) -> [f64; 2] {
        let m = &self.world.spec.mission;
        [m.goal.0, m.goal.1]
    }

    /// How much of each route a replan fits (m).
    pub fn horizon_m(&self) -> f64 {
        self.horizon_m
    }

    /// `p` is within the mission's goal tolerance of the goal.
    pub fn at_goal(&self, p: [f64; 2]) -> bool {
        let m = &self.world.spec.mission;
        (p[0] - m.goal.0).hypot(p[1] - m.goal.1) <= m.goal_tolerance
    }

    /// T_r ends at the goal (within the mission's tolerance).
    pub fn reaches(&self, traj: &Trajectory) -> bool {
        self.at_goal(traj.position(traj.duration()))
    }

    /// Search the route again from `from` to the goal on `map` (genAStar → optRecon →
    /// genCorridor → W_fin, unknown cells free, in the known-map planner's attempts: the
    /// last counts the corridor's true room, decision 084) and fit its first horizon.
    pub fn reroute(&self, map: &SensedMap, from: &StartState) -> Result<NewPlan, ReplanError> {
        self.reroute_with(
            self.problem(map, from.position, true),
            from,
            Budget::InFlight,
        )
    }

    /// [`Replanner::reroute`] for the last attempt of a formation at rest before the
    /// mission would end with no plan (decision 077): nothing waits on it, so its fit
    /// takes the pre-flight budget of corridor rounds.
    pub fn reroute_last(&self, map: &SensedMap, from: &StartState) -> Result<NewPlan, ReplanError> {
        self.reroute_with(self.problem(map, from.position, true), from, Budget::Full)
    }

    fn reroute_with(
        &self,
        pb: Problem,
        from: &StartState,
        budget: Budget,
    ) -> Result<NewPlan, ReplanError> {
        let (plan, escape) = match Proposed.plan_proposed(&pb) {
            Err(PlanError::TooClose { what: "start", .. }) => {
                // The formation stopped (or flew) where the route searches' clearance is
                // not met, though the fit's is: search from the nearest cell that meets
                // it, and start with the straight leg to there.
                let escape = self.escape(&pb).ok_or(PlanError::TooClose {
                    method: "proposed",
                    what: "start",
                    x: from.position[0],
                    y: from.position[1],
                    clearance: pb.f_o.sample(from.position),
                    needed: pb.route_clearance(),
                })?;
                let mut moved = pb.clone();
                moved.start = escape;
                (Proposed.plan_proposed(&moved)?, Some(escape))
            }
            other => (other?, None),
        };
        let mut waypoints = plan.output.waypoints;
        if escape.is_some() {
            waypoints.insert(0, from.position);
        }
        let route = fit_route(&pb, &self.world, &waypoints, &plan.detail.corridor);
        let how = Ahead {
            rerouted: true,
            exact_room: plan.detail.exact_room,
            budget,
        };
        self.fit_ahead(&pb, from, &route, how)
    }

    /// Where the formation already is narrower than the fit's floor (it stopped there at
    /// its smallest scale, which the safety monitor checks against the sensed map), the
    /// corridor cells within [`ESCAPE_CELLS`] of it with F_o ≥ d_min get F_u up to just
    /// above the floor, so that the fit and genFormation may leave from there; elsewhere
    /// the corridor is as grown.
    fn grant_start(&self, pb: &Problem, corridor: &mut Corridor, start: [f64; 2]) {
        let floor = pb.fit_floor() + 0.2 * pb.map.cell;
        if corridor.f_u.sample(start) >= floor {
            return;
        }
        let Some(c) = pb.map.cell_of(start) else {
            return;
        };
        for (_, _, i) in window(pb, c, ESCAPE_CELLS) {
            let inside = corridor.mask.get(i).copied().unwrap_or(false);
            let clear = pb
                .f_o
                .values
                .get(i)
                .is_some_and(|f| f64::from(*f) >= pb.params.d_min);
            if let (true, true, Some(v)) = (inside, clear, corridor.f_u.values.get_mut(i)) {
                *v = v.max(floor as f32);
            }
        }
    }

    /// The centre of the nearest cell within [`ESCAPE_CELLS`] of the start with the
    /// route searches' (larger) clearance, reached from the start by a straight leg that keeps
    /// d_min.
    fn escape(&self, pb: &Problem) -> Option<[f64; 2]> {
        // The clearance of the searches' second attempt (which the first falls back on).
        let need = pb.route_clearance() as f32;
        let c = pb.map.cell_of(pb.start)?;
        let mut best: Option<(f64, [f64; 2])> = None;
        for (x, y, i) in window(pb, c, ESCAPE_CELLS) {
            if pb.f_o.values.get(i).is_none_or(|f| *f < need) {
                continue;
            }
            let q = pb.map.center((x, y));
            let d = (q[0] - pb.start[0]).hypot(q[1] - pb.start[1]);
            let n = ((d / (0.25 * pb.map.cell)).ceil() as usize).max(1);
            let clear = (0..=n).all(|k| {
                let t = k as f64 / n as f64;
                let p = [
                    pb.start[0] + t * (q[0] - pb.start[0]),
                    pb.start[1] + t * (q[1] - pb.start[1]),
                ];
                pb.f_o.sample(p) >= pb.params.d_min
            });
            if clear && best.is_none_or(|b| d < b.0) {
                best = Some((d, q));
            }
        }
        best.map(|b| b.1)
    }

    /// The clearance a fit along a route needs: d_min and the smallest formation's
    /// corridor half-width with the fit's margin (0.3 cell).
    fn fit_clearance(&self) -> f64 {
        let p = &self.formation;
        let width = p.safety_distance / p.min_pair_full * p.r_max / p.c;
        self.world.spec.planner.d_min + width + 0.3 * self.world.spec.map.cell
    }

    /// The least F_o the route keeps on `map`, at points a cell apart.
    pub fn route_room(&self, map: &SensedMap, route: &Rounded) -> f64 {
        let step = map.grid.cell;
        let mut least = f64::INFINITY;
        for w in route.path.windows(2) {
            let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            let n = ((l / step).ceil() as usize).max(1);
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let q = [
                    w[0][0] + t * (w[1][0] - w[0][0]),
                    w[0][1] + t * (w[1][1] - w[0][1]),
                ];
                least = least.min(map.f_o.sample(q));
            }
        }
        least
    }

    /// The floor [`Replanner::route_clear`] holds a route to once it is committed with
    /// `room` ([`Replanner::route_room`] then): the fit's clearance, or, for a route
    /// committed narrower than that, half a cell (the samples' shift as the route's start
    /// moves) below its own narrowest, and never below d_min. A route found by the
    /// search's last attempt, whose corridor counts the true room, or one leaving a stop
    /// at the smallest scale, is narrower than the fit's clearance from the start; held
    /// to it, it was given up at the next attempt, every search in flight was refused
    /// and the formation braked on it again and again (dense_forest_unknown's runs 1 and
    /// 4: 168 brakes in 900 s; decision 084). So a committed route is given up when the
    /// map narrows it, not for the room it was granted.
    pub fn route_floor(&self, room: f64) -> f64 {
        let fit = self.fit_clearance();
        let d_min = self.world.spec.planner.d_min;
        match room >= fit {
            true => fit,
            false => (room - ROUTE_SHIFT_CELLS * self.world.spec.map.cell).max(d_min),
        }
    }

    /// Whether the route keeps F_o ≥ `floor` on `map` ([`Replanner::route_floor`]), at
    /// points a cell apart.
    pub fn route_clear(&self, map: &SensedMap, route: &Rounded, floor: f64) -> bool {
        self.route_room(map, route) >= floor
    }

    /// Fit the first horizon of `route` (the rest of the committed route, starting where
    /// the reference is) again from `from`; with `exact_room` (the route's search counted
    /// the true clearance, [`NewPlan::exact_room`]) in a corridor widened the same way.
    pub fn refit(
        &self,
        map: &SensedMap,
        from: &StartState,
        route: &Rounded,
        exact_room: bool,
    ) -> Result<NewPlan, ReplanError> {
        let how = Ahead {
            rerouted: false,
            exact_room,
            budget: Budget::InFlight,
        };
        self.fit_ahead(&self.problem(map, from.position, false), from, route, how)
    }

    /// Fit `route` (starting where the reference is) up to the horizon, in a corridor
    /// grown around that stretch on the problem's map, joining the start state.
    fn fit_ahead(
        &self,
        pb: &Problem,
        from: &StartState,
        route: &Rounded,
        how: Ahead,
    ) -> Result<NewPlan, ReplanError> {
        let ahead = cut_route(route, self.horizon_m);
        let mut cells: Vec<usize> = ahead
            .path
            .iter()
            .filter_map(|q| pb.map.cell_of(*q).map(|c| pb.map.index(c)))
            .collect();
        cells.dedup();
        let p = &pb.params;
        let mut corridor = gen_corridor(&cells, &pb.f_o, p.d_min, p.corridor_layers);
        if how.exact_room {
            // Without the widened horizon corridor, a route found by the last attempt
            // was not fitted ("trajectory still leaves the corridor after 6 rounds").
            corridor.widen_to_clearance(&pb.f_o, p.d_min);
        }
        self.grant_start(pb, &mut corridor, from.position);
        let mut join = self.join(from, &ahead);
        if how.budget == Budget::Full {
            join.rounds = None;
        }
        let (fit, formation) = fit_plan_along(pb, &self.world, &ahead, &corridor, &join)?;
        Ok(NewPlan {
            reaches_goal: self.reaches(&fit.traj),
            traj: fit.traj,
            formation,
            corridor,
            route: route.clone(),
            rerouted: how.rerouted,
            exact_room: how.exact_room,
        })
    }

    /// A stop along `traj` from its time `tau` ([`stop_along`]: the committed path
    /// re-timed to come to rest within the limits); F_r continues from `scale` and
    /// shrinks where the sensed clearance beyond d_min asks it to (never below the UAVs'
    /// safety floor). `None` when T_r is at rest there.
    pub fn stop(
        &self,
        traj: &Trajectory,
        tau: f64,
        scale: f64,
        map: &SensedMap,
    ) -> Result<Option<(Trajectory, FormationPlan)>, TrajError> {
        let Some(stop) = stop_along(traj, tau, &self.limits) else {
            return Ok(None);
        };
        let d_min = self.world.spec.planner.d_min;
        let p = &self.formation;
        let least = p.safety_distance / p.min_pair_full * p.r_max / p.c;
        let formation = gen_formation_along(
            &stop,
            |q| (map.f_o.sample(q) - d_min).max(least),
            p,
            Some(scale),
        )?;
        Ok(Some((stop, formation)))
    }
}

/// The corridor rounds a fit may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Budget {
    /// [`REPLAN_ROUNDS`]: the formation flies on while the replan is made.
    InFlight,
    /// The pre-flight budget ([`crate::traj::FIT_ROUNDS`]).
    Full,
}

/// What a fit of a route's first horizon is for.
#[derive(Debug, Clone, Copy)]
struct Ahead {
    rerouted: bool,
    /// Widen the horizon corridor to the true clearance beyond d_min.
    exact_room: bool,
    budget: Budget,
}

/// The cells (x, y, row-major index) of the square of half-size `r` round cell `c`
/// that lie on the map.
fn window(
    pb: &Problem,
    c: (usize, usize),
    r: usize,
) -> impl Iterator<Item = (usize, usize, usize)> {
    let (nx, ny) = (pb.map.nx, pb.map.ny);
    let xs = c.0.saturating_sub(r)..=(c.0 + r).min(nx.saturating_sub(1));
    let ys = c.1.saturating_sub(r)..=(c.1 + r).min(ny.saturating_sub(1));
    ys.flat_map(move |y| xs.clone().map(move |x| (x, y, y * nx + x)))
}
