//! `skyguide plan`: the comparison of the three planners (`experiments::compare`) as a
//! table, a JSON document, and files (figure, `.npy` grids, waypoint CSVs).

use super::{io_err, npy, plot, ReportError};
use crate::experiments::compare::PlanReport;
use crate::plan::{PlanOutput, Problem};
use crate::traj::{MethodTrajectory, SAMPLE_HZ};
use std::fmt::Write as _;
use std::path::Path;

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
