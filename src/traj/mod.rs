//! Trajectory fitting (optWP) and the dynamic formation plan (genFormation), Section III-C:
//! gradient sampling of W_fin, minimum-snap fitting with corridor and kinematic
//! constraints, and F_r(t).

mod corners;
mod fit;
mod formation;
mod guard;
mod limits;
mod minsnap;
mod polynomial;
mod profile;
mod sampling;
mod stop;
mod work;

pub use corners::{round_corners, simplify, Rounded};
pub use fit::{fit, peaks, piece_peaks, Fit, FitOptions, MAX_DURATION_S, MAX_STRETCH_ROUNDS};
pub use formation::{
    corridor_size, gen_formation, gen_formation_along, turn_rate_max, FormationParams,
    FormationPlan, PLAN_DT, TURN_RATE_MAX,
};
pub use limits::Limits;
pub use minsnap::{hermite_piece, solve, NodeDerivs, PointConstraint, SolveInput};
pub use polynomial::{heading_speed, Piece, Trajectory, MAX_SAMPLES};
pub use profile::{allocate_times, full_speed_radius, node_speeds, stopping_distance, time_bound};
pub use sampling::{gradient_sampling, Nodes};
pub use stop::{stop_along, stop_length, stop_time_bound};
pub use work::{cell_in_corridor, CorridorFit};

use crate::plan::{gen_corridor, Corridor, Method, PlanOutput, Problem};
use crate::world::World;

/// Why no trajectory or formation plan came out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajError {
    #[error("a trajectory needs at least 2 distinct nodes, got {0}")]
    TooFewNodes(usize),
    #[error("non-finite value in the trajectory problem")]
    NonFinite,
    #[error("the min-snap normal equations are singular")]
    Singular,
    #[error("QP solver: {0}")]
    Solver(String),
    #[error("the corridor constraints are infeasible")]
    Infeasible,
    #[error(
        "trajectory still leaves the corridor after {rounds} rounds ({pieces} pieces outside)"
    )]
    Unsafe { rounds: usize, pieces: usize },
    #[error("from the moving start the limits are exceeded {excess:.2}-fold")]
    OverLimits { excess: f64 },
    #[error("fitting node {index} at ({x:.2}, {y:.2}) is outside the corridor")]
    NodeOutsideCorridor { index: usize, x: f64, y: f64 },
    #[error("the trajectory would take {duration:.3e} s, beyond the {limit:.0e} s a fit may take (limits too low for the path)")]
    TooLong { duration: f64, limit: f64 },
    #[error("corridor too narrow for this formation at t = {t:.1} s, ({x:.1}, {y:.1}): it allows scale {allowed:.3}, the UAVs' safety distance needs {needed:.3}")]
    CorridorTooNarrow {
        t: f64,
        x: f64,
        y: f64,
        allowed: f64,
        needed: f64,
    },
}

/// Measures of a fitted trajectory (sampled at 100 Hz, peaks on 32 points per piece).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TrajStats {
    pub traj_duration_s: f64,
    pub max_speed: f64,
    pub max_acc: f64,
    pub max_jerk: f64,
    pub max_snap: f64,
    /// ∫|j|² dt.
    pub jerk_integral: f64,
    /// Smallest F_o along the trajectory (bilinear), m.
    pub traj_min_clearance_m: f64,
    pub pieces: usize,
    pub corridor_rounds: usize,
}

/// Everything `plan` reports about one method's trajectory.
#[derive(Debug, Clone)]
pub struct MethodTrajectory {
    pub method: Method,
    pub fit: Fit,
    pub stats: TrajStats,
    /// The corridor used for F_r and the corridor size (the method's own for baselines).
    pub corridor: Corridor,
    /// F_r(t) for the proposed method.
    pub formation: Option<FormationPlan>,
}

/// Smallest largest fillet radius, in cells.
const FILLET_CELLS: f64 = 10.0;

/// Sampling rate of stats and CSV output.
pub const SAMPLE_HZ: f64 = 100.0;

/// Statistics of a trajectory against F_o.
pub fn traj_stats(fit: &Fit, problem: &Problem) -> TrajStats {
    let traj = &fit.traj;
    let dt = 1.0 / SAMPLE_HZ;
    let times = traj.sample_times(dt);
    let mut jerk_integral = 0.0;
    let mut min_c = f64::INFINITY;
    let mut prev: Option<(f64, f64)> = None;
    for &t in &times {
        let j = traj.jerk(t);
        let j2 = j[0] * j[0] + j[1] * j[1];
        if let Some((tp, jp)) = prev {
            jerk_integral += 0.5 * (j2 + jp) * (t - tp);
        }
        prev = Some((t, j2));
        min_c = min_c.min(problem.f_o.sample(traj.position(t)));
    }
    TrajStats {
        traj_duration_s: traj.duration(),
        max_speed: fit.peaks[0],
        max_acc: fit.peaks[1],
        max_jerk: fit.peaks[2],
        max_snap: fit.peaks[3],
        jerk_integral,
        traj_min_clearance_m: min_c,
        pieces: traj.pieces.len(),
        corridor_rounds: fit.rounds,
    }
}

/// Formation-plan parameters from the world.
pub fn formation_params(world: &World) -> FormationParams {
    FormationParams {
        c: world.spec.planner.c,
        r_max: world.spec.formation.r_max,
        min_pair_full: world.formation.min_follower_distance(),
        safety_distance: world.spec.formation.safety_distance,
        rate: world.spec.planner.formation_rate,
        turn_rate: turn_rate_max(world.spec.planner.v_max, world.spec.formation.r_max),
        paper_rule: world.spec.planner.paper_formation_rule,
        rotation_from_curvature: world.spec.planner.rotation_from_curvature,
    }
}

/// The proposed method's trajectory: T_r(t) fitted inside its corridor, its measures, and
/// the formation plan F_r(t) that only the proposed method has.
#[derive(Debug, Clone)]
pub struct ProposedTrajectory {
    pub fit: Fit,
    pub stats: TrajStats,
    pub formation: FormationPlan,
}

/// How a proposed fit joins the formation (the default: from rest, F_r from the corridor
/// alone). A replan's receding horizon is the route it is given ([`cut_route`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Join {
    /// (v, a, j) per axis at the start: a replan joins the formation where it flies.
    pub start: Option<NodeDerivs>,
    /// The formation's current scale F_r(0) (a replan continues it).
    pub scale: Option<f64>,
    /// Corridor rounds the fit may take ([`FIT_ROUNDS`] when `None`): a replan in flight
    /// has a smaller budget, and keeps its old plan when that runs out.
    pub rounds: Option<usize>,
    /// Stretch rounds the fit may take ([`MAX_STRETCH_ROUNDS`] when `None`): a periodic
    /// replan in flight takes `planner.replan_stretch_rounds`.
    pub stretch_rounds: Option<usize>,
    /// No node is pinned within this arclength of the start (a moving start's first
    /// piece bends from its velocity onto the route).
    pub free_m: Option<f64>,
}

/// Corridor rounds of a fit made before the flight.
pub const FIT_ROUNDS: usize = 64;

/// Fit the proposed plan: W_fin (`waypoints`) prepared as [`fit_route`], gradient-sampled
/// nodes on it, min-snap inside the corridor, then genFormation on that corridor.
pub fn fit_proposed(
    problem: &Problem,
    world: &World,
    waypoints: &[[f64; 2]],
    corridor: &Corridor,
) -> Result<ProposedTrajectory, TrajError> {
    let route = fit_route(problem, world, waypoints, corridor);
    fit_along(problem, world, &route, corridor, &Join::default())
}

/// The polyline of cell centres the planner validated, joined to the exact start and
/// goal inside their cells; simplifying it later straightens those joins where the
/// corridor allows (a last node at the goal cell's centre with the goal half a cell to
/// the side made T_r hook back at the very end).
fn joined_centres(problem: &Problem, waypoints: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut centres = waypoints.to_vec();
    let ends = [
        (0usize, problem.start),
        (centres.len().saturating_sub(1), problem.goal),
    ];
    for (k, exact) in ends {
        if let (Some(c), Some(q)) = (problem.map.cell_of(exact), centres.get_mut(k)) {
            *q = problem.map.center(c);
        }
    }
    centres.insert(0, problem.start);
    centres.push(problem.goal);
    centres.dedup_by(|a, b| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-9);
    centres
}

/// The first `horizon` metres of a polyline (the whole of it when the rest would be
/// shorter than half the horizon).
fn cut_at(path: &[[f64; 2]], horizon: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(path.len());
    let total: f64 = path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    if !(horizon.is_finite() && total > 1.5 * horizon) {
        return path.to_vec();
    }
    let mut acc = 0.0;
    for w in path.windows(2) {
        out.push(w[0]);
        let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        if acc + l >= horizon && l > 0.0 {
            let t = ((horizon - acc) / l).clamp(0.0, 1.0);
            out.push([
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ]);
            break;
        }
        acc += l;
    }
    out.dedup_by(|a, b| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-9);
    out
}

/// The first `horizon` metres of a route, its arcs kept (all of it when the rest would be
/// shorter than half the horizon).
pub fn cut_route(route: &Rounded, horizon: f64) -> Rounded {
    let path = cut_at(&route.path, horizon);
    let end: f64 = path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    Rounded {
        arcs: route.arcs.iter().filter(|a| a[0] < end).copied().collect(),
        path,
    }
}

/// The route the fit follows: W_fin joined to the exact start and goal, simplified where
/// the corridor keeps the formation's width, and its corners rounded where the corridor
/// leaves room for an arc.
pub fn fit_route(
    problem: &Problem,
    world: &World,
    waypoints: &[[f64; 2]],
    corridor: &Corridor,
) -> Rounded {
    let p = &problem.params;
    let centres = joined_centres(problem, waypoints);
    let lim = Limits::of(p);
    // The rounded path's own points keep a tenth of a cell above the fit's floor.
    let cell = problem.map.cell;
    let floor = problem.fit_floor() + 0.1 * cell;
    let admits = |q: [f64; 2]| cell_in_corridor(corridor, q) && corridor.f_u.sample(q) >= floor;
    // Corners may be cut where that keeps the formation's size: F_u counts up to the
    // half-width at which F_r = c·F_u/r_max reaches 1.
    let full = world.spec.formation.r_max / p.c;
    let width = |q: [f64; 2]| corridor.f_u.sample(q).min(full);
    let simple = simplify(&centres, cell, admits, width);
    // Arcs up to the radius the lateral limit allows full speed on, and at least ten
    // cells: a pinned sharp vertex forces a tight turn at any speed.
    let r_max = full_speed_radius(&lim).max(FILLET_CELLS * cell);
    round_corners(&simple, r_max, cell, cell, admits, width)
}

/// The proposed fit along a prepared route ([`fit_route`], or the rest of one): nodes
/// gradient-sampled on it (arcs pinned at their middle only; a node the corridor does not
/// admit left out, the ends kept), min-snap inside the corridor from `join`'s start state
/// up to its horizon, then genFormation on the corridor from its scale.
pub fn fit_along(
    problem: &Problem,
    world: &World,
    route: &Rounded,
    corridor: &Corridor,
    join: &Join,
) -> Result<ProposedTrajectory, TrajError> {
    let (fit, formation) = fit_plan_along(problem, world, route, corridor, join)?;
    let stats = traj_stats(&fit, problem);
    Ok(ProposedTrajectory {
        fit,
        stats,
        formation,
    })
}

/// [`fit_along`] without the statistics of the fitted trajectory (a replan needs only
/// T_r and F_r; the statistics sample it at [`SAMPLE_HZ`]).
pub fn fit_plan_along(
    problem: &Problem,
    world: &World,
    route: &Rounded,
    corridor: &Corridor,
    join: &Join,
) -> Result<(Fit, FormationPlan), TrajError> {
    let p = &problem.params;
    let centres = &route.path;
    let nodes = fit_nodes(problem, route, corridor, join.free_m);
    let opts = FitOptions {
        limits: Limits::of(p),
        start: join.start,
        corridor: Some(CorridorFit {
            corridor,
            floor: problem.fit_floor(),
            path: centres,
            node_s: &nodes.s,
        }),
        max_rounds: join.rounds.unwrap_or(FIT_ROUNDS),
        stretch_rounds: join.stretch_rounds.unwrap_or(MAX_STRETCH_ROUNDS),
    };
    // From a moving start a fit over the limits is refused ([`TrajError::OverLimits`]):
    // the replanner keeps the committed plan, so none exceeds the world's limits.
    let fit = fit(&nodes.points, &opts)?;
    let formation = gen_formation_along(
        &fit.traj,
        |q| corridor.f_u.sample(q),
        &formation_params(world),
        join.scale,
    )?;
    Ok((fit, formation))
}

/// The fit's nodes along `route`: gradient-sampled, each kept where the corridor admits
/// it at the fit's floor (or on a vertex of the route), none inside an arc or within
/// `free_m` of the start; the first and last exactly at the route's ends.
fn fit_nodes(
    problem: &Problem,
    route: &Rounded,
    corridor: &Corridor,
    free_m: Option<f64>,
) -> sampling::Nodes {
    let centres = &route.path;
    let origin = centres.first().copied().unwrap_or(problem.start);
    let end = centres.last().copied().unwrap_or(problem.goal);
    let mut nodes = gradient_sampling(centres, &problem.f_o, problem.params.sampling_s);
    let fit_floor = problem.fit_floor();
    let is_vertex = |q: &[f64; 2]| centres.iter().any(|c| c == q);
    let last = nodes.points.len().saturating_sub(1);
    let keep: Vec<bool> = nodes
        .s
        .iter()
        .zip(&nodes.points)
        .enumerate()
        .map(|(i, (&s, q))| {
            let admitted = cell_in_corridor(corridor, *q) && corridor.f_u.sample(*q) >= fit_floor;
            let free = free_m.is_some_and(|f| s < f);
            i == 0 || i == last || (!free && !route.inside_arc(s) && (admitted || is_vertex(q)))
        })
        .collect();
    let mut k = keep.iter();
    nodes.points.retain(|_| k.next().copied().unwrap_or(true));
    let mut k = keep.iter();
    nodes.s.retain(|_| k.next().copied().unwrap_or(true));
    if let Some(first) = nodes.points.first_mut() {
        *first = origin;
    }
    if let Some(last) = nodes.points.last_mut() {
        *last = end;
    }
    nodes
}

/// Fit a method's plan for the comparison: the proposed method as [`fit_proposed`]; the
/// baselines through their own waypoints, unconstrained, with the corridor eq. (6) grows
/// around their paths (for its size along them).
pub fn fit_method(
    problem: &Problem,
    world: &World,
    out: &PlanOutput,
) -> Result<MethodTrajectory, TrajError> {
    let p = &problem.params;
    match &out.detail {
        Some(d) => {
            let t = fit_proposed(problem, world, &out.waypoints, &d.corridor)?;
            Ok(MethodTrajectory {
                method: out.method,
                fit: t.fit,
                stats: t.stats,
                corridor: d.corridor.clone(),
                formation: Some(t.formation),
            })
        }
        None => {
            let opts = FitOptions {
                limits: Limits::of(p),
                start: None,
                corridor: None,
                max_rounds: 0,
                stretch_rounds: MAX_STRETCH_ROUNDS,
            };
            let fit = fit(&out.waypoints, &opts)?;
            let corridor = gen_corridor(&out.cells, &problem.f_o, p.d_min, p.corridor_layers);
            let stats = traj_stats(&fit, problem);
            Ok(MethodTrajectory {
                method: out.method,
                fit,
                stats,
                corridor,
                formation: None,
            })
        }
    }
}
