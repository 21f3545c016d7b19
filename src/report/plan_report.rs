//! `skyguide plan`: evaluate the three planners on one world and report them as a
//! table, a JSON document, and files (figure, `.npy` grids, waypoint CSVs).

use super::{io_err, npy, plot, ReportError};
use crate::pipeline::SetupError;
use crate::plan::{gen_corridor, path_stats, Method, PlanError, PlanOutput, Problem};
use crate::traj::{fit_method, MethodTrajectory, TrajStats, SAMPLE_HZ};
use crate::world::World;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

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

impl PlanReport {
    /// The human-readable comparison table.
    pub fn table(&self) -> String {
        let mut s = String::new();
        // `write!` into a `String` cannot fail (`fmt::Write for String` never errors); so
        // here and below in this file its result is discarded.
        let _ = writeln!(
            s,
            "world {}: {}x{} cells of {} m, {} obstacles, raster + F_o {:.2} ms",
            self.world,
            self.map_cells[0],
            self.map_cells[1],
            self.cell_m,
            self.obstacles,
            self.distance_field_ms
        );
        let _ = writeln!(
            s,
            "{:<11} {:>9} {:>5} {:>9} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9}",
            "method",
            "length_m",
            "wps",
            "turn_deg",
            "clr_min",
            "clr_mean",
            "sc_min",
            "sc_mean",
            "explored",
            "time_ms"
        );
        for m in &self.methods {
            let _ = writeln!(
                s,
                "{:<11} {:>9.1} {:>5} {:>9.1} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>9} {:>9.3}",
                m.name,
                m.path_length_m,
                m.waypoints,
                m.turning_deg,
                m.min_clearance_m,
                m.mean_clearance_m,
                m.corridor_half_width_min_m,
                m.corridor_half_width_mean_m,
                m.explored_cells,
                m.plan_time_ms
            );
        }
        if self.methods.iter().any(|m| m.traj.is_some()) {
            let _ = writeln!(
                s,
                "{:<11} {:>8} {:>6} {:>6} {:>6} {:>6} {:>9} {:>8} {:>6} {:>11}",
                "trajectory",
                "dur_s",
                "v_max",
                "a_max",
                "j_max",
                "s_max",
                "int_j2",
                "clr_min",
                "pieces",
                "F_r min/mean"
            );
            for m in &self.methods {
                if let Some(t) = &m.traj {
                    let fr = match (m.formation_scale_min, m.formation_scale_mean) {
                        (Some(a), Some(b)) => format!("{a:.2}/{b:.2}"),
                        _ => "-".into(),
                    };
                    let _ = writeln!(
                        s,
                        "{:<11} {:>8.1} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>9.3} {:>8.2} {:>6} {:>11}",
                        m.name, t.traj_duration_s, t.max_speed, t.max_acc, t.max_jerk, t.max_snap, t.jerk_integral, t.traj_min_clearance_m, t.pieces, fr
                    );
                }
            }
        }
        if let Some(w) = &self.proposed_waypoints {
            let _ = writeln!(
                s,
                "  proposed waypoints: W_ini {}, W_opt {}, W_fin {} (A* in R_s: {} cells)",
                w[0], w[1], w[2], w[3]
            );
        }
        for m in &self.methods {
            let stages: Vec<String> = m
                .stages_ms
                .iter()
                .map(|(n, t)| format!("{n} {t:.3}"))
                .collect();
            let _ = writeln!(s, "  {} stages (ms): {}", m.name, stages.join(", "));
        }
        let _ = writeln!(s, "clr = clearance to obstacles from F_o (clamped at r_F); sc = safe-corridor half-width F_u along the path");
        s
    }
}

/// Write the figure and the data behind it into `dir`.
pub fn write_files(
    dir: &Path,
    problem: &Problem,
    plans: &[PlanOutput],
    trajs: &[MethodTrajectory],
) -> Result<Vec<String>, ReportError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let (nx, ny) = (problem.map.nx, problem.map.ny);
    let mut written = Vec::new();
    let occ: Vec<u8> = problem.map.occupied.iter().map(|&o| u8::from(o)).collect();
    let p = dir.join("occupancy.npy");
    npy::write(&p, &occ, ny, nx)?;
    written.push(p.display().to_string());
    let p = dir.join("f_o.npy");
    npy::write(&p, &problem.f_o.values, ny, nx)?;
    written.push(p.display().to_string());
    if let Some(d) = plans.iter().find_map(|o| o.detail.as_ref()) {
        let mask: Vec<u8> = d.corridor.mask.iter().map(|&m| u8::from(m)).collect();
        let p = dir.join("corridor.npy");
        npy::write(&p, &mask, ny, nx)?;
        written.push(p.display().to_string());
        let p = dir.join("f_u.npy");
        npy::write(&p, &d.corridor.f_u.values, ny, nx)?;
        written.push(p.display().to_string());
    }
    let meta = serde_json::json!({
        "cell_m": problem.map.cell,
        "origin_m": [0.0, 0.0],
        "shape": [ny, nx],
        "layout": "row = y, column = x; cell (x, y) covers [x*cell, (x+1)*cell) x [y*cell, (y+1)*cell)",
        "files": {"occupancy.npy": "1 = obstacle", "f_o.npy": "distance to nearest obstacle, m, clamped at r_F",
                  "corridor.npy": "1 = inside the proposed safe corridor R_s", "f_u.npy": "distance to the corridor boundary, m"},
        "r_f": problem.params.r_f,
    });
    let p = dir.join("map.json");
    std::fs::write(&p, serde_json::to_string_pretty(&meta).unwrap_or_default())
        .map_err(io_err(&p))?;
    written.push(p.display().to_string());
    for out in plans {
        let p = dir.join(format!("waypoints_{}.csv", out.method.name()));
        let mut s = String::from("x,y\n");
        for w in &out.waypoints {
            let _ = writeln!(s, "{},{}", w[0], w[1]);
        }
        std::fs::write(&p, s).map_err(io_err(&p))?;
        written.push(p.display().to_string());
        if let Some(d) = &out.detail {
            for (name, cells) in [("w_ini", &d.w_ini), ("w_opt", &d.w_opt)] {
                let p = dir.join(format!("waypoints_proposed_{name}.csv"));
                let mut s = String::from("x,y\n");
                for &c in cells {
                    let w = problem.map.center(problem.map.cell_at(c));
                    let _ = writeln!(s, "{},{}", w[0], w[1]);
                }
                std::fs::write(&p, s).map_err(io_err(&p))?;
                written.push(p.display().to_string());
            }
        }
    }
    let p = dir.join("plan.png");
    plot::plan_figure(&p, problem, plans, &[])?;
    written.push(p.display().to_string());
    for tr in trajs {
        let p = dir.join(format!("trajectory_{}.csv", tr.method.name()));
        std::fs::write(&p, trajectory_csv(tr, problem)).map_err(io_err(&p))?;
        written.push(p.display().to_string());
        let p = dir.join(format!("nodes_{}.csv", tr.method.name()));
        let mut s = String::from("x,y\n");
        for n in &tr.fit.nodes {
            let _ = writeln!(s, "{},{}", n[0], n[1]);
        }
        std::fs::write(&p, s).map_err(io_err(&p))?;
        written.push(p.display().to_string());
    }
    if !trajs.is_empty() {
        let p = dir.join("fig5_trajectories.png");
        plot::plan_figure(&p, problem, plans, trajs)?;
        written.push(p.display().to_string());
        let p = dir.join("fig6_profiles.png");
        plot::profiles_figure(&p, trajs)?;
        written.push(p.display().to_string());
    }
    Ok(written)
}

/// The trajectory at 100 Hz: `t,x,y,vx,vy,ax,ay,jx,jy,scale,corridor_m`.
pub fn trajectory_csv(tr: &MethodTrajectory, problem: &Problem) -> String {
    let traj = &tr.fit.traj;
    let mut s = String::from("t,x,y,vx,vy,ax,ay,jx,jy,scale,corridor_m\n");
    for t in traj.sample_times(1.0 / SAMPLE_HZ) {
        let (p, v, a, j) = (
            traj.position(t),
            traj.velocity(t),
            traj.acceleration(t),
            traj.jerk(t),
        );
        let corridor = crate::traj::corridor_size(traj, &tr.corridor, t);
        let scale = match &tr.formation {
            Some(f) => f.scale_at(t),
            None => (problem.params.c * corridor / problem.r_max).min(1.0),
        };
        // Shortest round-trip forms: a finite difference of the positions gives the
        // velocities to rounding.
        let _ = writeln!(
            s,
            "{t},{},{},{},{},{},{},{},{},{scale},{corridor}",
            p[0], p[1], v[0], v[1], a[0], a[1], j[0], j[1]
        );
    }
    s
}
