//! The three planners compared on one world (`skyguide plan`, Section IV-A): their
//! plans, fitted trajectories and measures, as data; `report::plan_report` writes them.

use crate::pipeline::SetupError;
use crate::plan::{gen_corridor, path_stats, Method, PlanError, PlanOutput, Problem};
use crate::traj::{fit_method, MethodTrajectory, TrajStats};
use crate::world::World;
use serde::Serialize;

/// One method's numbers.
#[derive(Debug, Clone, Serialize)]
pub struct MethodReport {
    pub name: &'static str,
    pub path_length_m: f64,
    pub waypoints: usize,
    pub turning_deg: f64,
    pub min_clearance_m: f64,
    pub mean_clearance_m: f64,
    pub plan_time_ms: f64,
    /// Time of each stage, ms, in pipeline order.
    pub stages_ms: Vec<(String, f64)>,
    pub explored_cells: usize,
    /// F_u along the path: half-width of the safe corridor grown around this path.
    pub corridor_half_width_min_m: f64,
    pub corridor_half_width_mean_m: f64,
    /// Cells in that corridor.
    pub corridor_cells: usize,
    /// The fitted trajectory's measures.
    #[serde(flatten)]
    pub traj: Option<TrajStats>,
    /// min and mean of F_r(t) (proposed method).
    pub formation_scale_min: Option<f64>,
    pub formation_scale_mean: Option<f64>,
}

/// Result of `skyguide plan` for one world.
#[derive(Debug, Clone, Serialize)]
pub struct PlanReport {
    pub world: String,
    pub map_cells: [usize; 2],
    pub cell_m: f64,
    pub obstacles: usize,
    pub distance_field_ms: f64,
    pub methods: Vec<MethodReport>,
    /// Proposed pipeline sizes: W_ini, W_opt, W_fin waypoints, W_fin raw cells.
    pub proposed_waypoints: Option<[usize; 4]>,
}

/// Run all three planners. Any planner error is returned (no partial comparison).
pub fn run_all(problem: &Problem) -> Result<Vec<PlanOutput>, PlanError> {
    Method::ALL
        .iter()
        .map(|m| m.planner().plan(problem))
        .collect()
}

/// The three methods on one world: their plans, their fitted trajectories and the report,
/// as far as they got.
pub struct Comparison {
    pub world: World,
    pub problem: Problem,
    /// The plans that came out (all three unless one failed).
    pub plans: Vec<PlanOutput>,
    /// The trajectories fitted to them (those that could be).
    pub trajs: Vec<MethodTrajectory>,
    pub report: PlanReport,
    /// The first stage that failed, if one did: what came before it is kept, so that the
    /// map, the fields and the paths can still be written and looked at.
    pub failure: Option<SetupError>,
}

/// Plan with every method, fit every plan, and evaluate them (`skyguide plan`, Section
/// IV-A), keeping what came out before a failure.
pub fn compare(world: &World) -> Comparison {
    let problem = Problem::from_world(world);
    let mut failure = None;
    let mut plans = Vec::new();
    for m in Method::ALL {
        match m.planner().plan(&problem) {
            Ok(p) => plans.push(p),
            Err(e) => {
                failure.get_or_insert(SetupError::Plan(e));
            }
        }
    }
    let mut trajs = Vec::new();
    for out in &plans {
        match fit_method(&problem, world, out) {
            Ok(t) => trajs.push(t),
            Err(reason) => {
                failure.get_or_insert(SetupError::Fit {
                    method: out.method.name(),
                    reason,
                });
            }
        }
    }
    let report = evaluate(
        world.name(),
        world.obstacles.len(),
        &problem,
        &plans,
        &trajs,
    );
    Comparison {
        world: world.clone(),
        problem,
        plans,
        trajs,
        report,
        failure,
    }
}

/// Evaluate plans into a report.
pub fn evaluate(
    world: &str,
    obstacles: usize,
    problem: &Problem,
    plans: &[PlanOutput],
    trajs: &[MethodTrajectory],
) -> PlanReport {
    let methods = plans
        .iter()
        .map(|out| {
            let tr = trajs.iter().find(|t| t.method == out.method);
            let st = path_stats(&out.waypoints, &problem.f_o);
            let sparse: Vec<usize> = match &out.detail {
                Some(d) => d.w_opt.clone(),
                None => out.cells.clone(),
            };
            let own;
            let corridor = match &out.detail {
                Some(d) => &d.corridor,
                None => {
                    own = gen_corridor(
                        &sparse,
                        &problem.f_o,
                        problem.params.d_min,
                        problem.params.corridor_layers,
                    );
                    &own
                }
            };
            let widths: Vec<f64> = out
                .cells
                .iter()
                .map(|&i| corridor.f_u.values.get(i).copied().unwrap_or(0.0) as f64)
                .collect();
            let (wmin, wmean) = min_mean(&widths);
            MethodReport {
                name: out.method.name(),
                path_length_m: st.length_m,
                waypoints: st.waypoints,
                turning_deg: st.turning_deg,
                min_clearance_m: st.min_clearance_m,
                mean_clearance_m: st.mean_clearance_m,
                plan_time_ms: out.total_time().as_secs_f64() * 1e3,
                stages_ms: out
                    .stages
                    .iter()
                    .map(|s| (s.name.to_string(), s.time.as_secs_f64() * 1e3))
                    .collect(),
                explored_cells: out.explored_count,
                corridor_half_width_min_m: wmin,
                corridor_half_width_mean_m: wmean,
                corridor_cells: corridor.cells,
                traj: tr.map(|t| t.stats),
                formation_scale_min: tr.and_then(|t| t.formation.as_ref().map(|f| f.min())),
                formation_scale_mean: tr.and_then(|t| t.formation.as_ref().map(|f| f.mean())),
            }
        })
        .collect();
    PlanReport {
        world: world.to_string(),
        map_cells: [problem.map.nx, problem.map.ny],
        cell_m: problem.map.cell,
        obstacles,
        distance_field_ms: problem.build_time.as_secs_f64() * 1e3,
        methods,
        proposed_waypoints: plans.iter().find_map(|o| {
            o.detail.as_ref().map(|d| {
                [
                    d.w_ini.len(),
                    d.w_opt.len(),
                    o.waypoints.len(),
                    d.w_fin_raw.len(),
                ]
            })
        }),
    }
}

fn min_mean(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    (min, v.iter().sum::<f64>() / v.len() as f64)
}
