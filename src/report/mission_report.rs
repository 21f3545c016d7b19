//! `skyguide world ... --out DIR`: the mission's time series as CSV (every reported metric
//! can be recomputed from it) and Fig. 7–9-style PNGs.

use super::plot::{draw_err, ensure_font, labelled_line, legend, map_chart, uav_label, Chart};
use super::{io_err, ReportError};
use crate::metrics::Sample;
use crate::pipeline::MissionSetup;
use crate::traj::Trajectory;
use crate::world::{Obstacle, World};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The CSV: `t,after_acquisition,leader_x,leader_y`, then per UAV i
/// `uav{i}_x,uav{i}_y,meas{i}_x,meas{i}_y,slot{i}_x,slot{i}_y`, then
/// `ugv_x,ugv_y,ideal_size_m,actual_size_m,ugv_clearance_m,ugv_steering_rad` (UGV 0), then
/// `ugv{j}_x,ugv{j}_y` for each further UGV j. GMAE_x is the mean of
/// |uav_x − slot_x| over the rows with after_acquisition = 1, FSE_x the mean over those
/// rows of the population standard deviation over i of (uav_x − slot_x).
pub fn series_csv(samples: &[Sample]) -> String {
    let n = samples.first().map_or(0, |s| s.uavs.len());
    let mut s = String::from("t,after_acquisition,leader_x,leader_y");
    for i in 0..n {
        // `write!` into a `String` cannot fail (`fmt::Write for String` never errors); so
        // here and below in this file its result is discarded.
        let _ = write!(
            s,
            ",uav{i}_x,uav{i}_y,meas{i}_x,meas{i}_y,slot{i}_x,slot{i}_y"
        );
    }
    s.push_str(",ugv_x,ugv_y,ideal_size_m,actual_size_m,ugv_clearance_m,ugv_steering_rad");
    let more = samples.first().map_or(0, |s| s.more_ugvs.len());
    for j in 1..=more {
        let _ = write!(s, ",ugv{j}_x,ugv{j}_y");
    }
    s.push('\n');
    for r in samples {
        // Shortest round-trip forms: every number as the simulation had it.
        let _ = write!(
            s,
            "{},{},{},{}",
            r.t,
            u8::from(r.after_acquisition),
            r.leader[0],
            r.leader[1]
        );
        for i in 0..n {
            let (p, m, q) = (r.uavs.get(i), r.measured.get(i), r.slots.get(i));
            let f = |v: Option<&[f64; 2]>, k: usize| v.map_or(f64::NAN, |v| v[k]);
            let _ = write!(
                s,
                ",{},{},{},{},{},{}",
                f(p, 0),
                f(p, 1),
                f(m, 0),
                f(m, 1),
                f(q, 0),
                f(q, 1)
            );
        }
        let _ = write!(
            s,
            ",{},{},{},{},{},{}",
            r.ugv[0], r.ugv[1], r.ideal_size, r.actual_size, r.ugv_clearance, r.ugv_steering
        );
        for j in 0..more {
            let g = r.more_ugvs.get(j).copied().unwrap_or([f64::NAN; 2]);
            let _ = write!(s, ",{},{}", g[0], g[1]);
        }
        s.push('\n');
    }
    s
}

const UAV_COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn color(i: usize) -> RGBColor {
    UAV_COLORS[i % UAV_COLORS.len()]
}

/// Write `mission.csv`, `fig7_trajectories.png`, `fig8_errors.png`, `fig9_size_clearance.png`
/// of a mission flown from `setup`: Fig. 7 draws the obstacles of the world the mission
/// flew (a Monte-Carlo run's forest redrawn), with the plan made before the flight.
pub fn write_mission(
    dir: &Path,
    setup: &MissionSetup,
    samples: &[Sample],
    controller: &str,
) -> Result<Vec<String>, ReportError> {
    let (world, traj) = (&setup.world, setup.traj());
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut out = Vec::new();
    let p = dir.join("mission.csv");
    std::fs::write(&p, series_csv(samples)).map_err(io_err(&p))?;
    out.push(p.display().to_string());
    let p = dir.join("fig7_trajectories.png");
    fig7(&p, world, traj, samples, controller)?;
    out.push(p.display().to_string());
    let p = dir.join("fig8_errors.png");
    fig8(&p, samples, controller)?;
    out.push(p.display().to_string());
    let p = dir.join("fig9_size_clearance.png");
    fig9(&p, samples, controller)?;
    out.push(p.display().to_string());
    Ok(out)
}

fn fig7(
    path: &Path,
    world: &World,
    traj: &Trajectory,
    samples: &[Sample],
    controller: &str,
) -> Result<(), ReportError> {
    let e = draw_err(path);
    ensure_font().map_err(&e)?;
    let (w, h) = world.spec.map.size;
    let root = BitMapBackend::new(
        path,
        (1400, ((1320.0 * h / w) as u32 + 110).clamp(300, 1600)),
    )
    .into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let title = format!("Formation trajectories, ideal vs actual ({controller}; cf. Fig. 7)");
    let mut chart = map_chart(&root, &title, (w, h), &e)?;
    draw_obstacles(&mut chart, &world.obstacles, &e)?;
    // The reference as the formation followed it: on a sensing world every committed
    // replan, not only the first (straight) plan.
    let ideal: Vec<(f64, f64)> = if samples.is_empty() {
        traj.sample_times(0.5)
            .into_iter()
            .map(|t| {
                let p = traj.position(t);
                (p[0], p[1])
            })
            .collect()
    } else {
        samples.iter().map(|s| (s.leader[0], s.leader[1])).collect()
    };
    labelled_line(&mut chart, ideal, BLACK, 2, "ideal T_r(t)", &e)?;
    let n = samples.first().map_or(0, |s| s.uavs.len());
    for i in 0..n {
        let track = samples
            .iter()
            .filter_map(|s| s.uavs.get(i).map(|p| (p[0], p[1])));
        labelled_line(&mut chart, track, color(i), 1, &uav_label(i, n), &e)?;
    }
    let ugv = samples.iter().map(|s| (s.ugv[0], s.ugv[1]));
    let more = samples.first().map_or(0, |s| s.more_ugvs.len());
    let name = if more > 0 { "UGV 0" } else { "UGV" };
    labelled_line(&mut chart, ugv, RGBColor(230, 160, 20), 2, name, &e)?;
    for j in 0..more {
        let track = samples
            .iter()
            .filter_map(|s| s.more_ugvs.get(j).map(|p| (p[0], p[1])));
        let k = (j % 3) as u8;
        let shade = RGBColor(150 - 45 * k, 100 - 30 * k, 30 - 10 * k);
        labelled_line(&mut chart, track, shade, 2, &format!("UGV {}", j + 1), &e)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft, &e)?;
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// Axis-aligned boxes as rectangles, everything else as a 16-gon of its radius.
fn draw_obstacles<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    obstacles: &[Obstacle],
    e: &dyn Fn(String) -> ReportError,
) -> Result<(), ReportError> {
    let grey = RGBColor(70, 70, 70);
    for o in obstacles {
        let c = o.center();
        let r = match *o {
            Obstacle::Cylinder { radius, .. } => radius,
            Obstacle::Box { .. } => o.bounding_radius(),
        };
        match *o {
            Obstacle::Box {
                center,
                half,
                yaw: 0.0,
                ..
            } => {
                chart
                    .draw_series([Rectangle::new(
                        [
                            (center[0] - half[0], center[1] - half[1]),
                            (center[0] + half[0], center[1] + half[1]),
                        ],
                        grey.filled(),
                    )])
                    .map_err(|x| e(x.to_string()))?;
            }
            _ => {
                let n = 16;
                let pts: Vec<(f64, f64)> = (0..n)
                    .map(|k| {
                        let a = k as f64 / n as f64 * std::f64::consts::TAU;
                        (c[0] + r * a.cos(), c[1] + r * a.sin())
                    })
                    .collect();
                chart
                    .draw_series([Polygon::new(pts, grey.filled())])
                    .map_err(|x| e(x.to_string()))?;
            }
        }
    }
    Ok(())
}

/// One labelled, coloured line of a time-series panel.
pub(crate) type Line = (String, RGBColor, Vec<(f64, f64)>);

/// The y range of `values` with 5 % room either side ((−1, 1) when there is none).
pub(crate) fn padded_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = super::min_max(values);
    if lo.is_finite() && hi > lo {
        (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
    } else {
        (-1.0, 1.0)
    }
}

/// One time-series panel over [0, `t_end`] × `range` on `area`, with its lines and,
/// when asked, their legend.
pub(crate) fn time_panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    caption: &str,
    t_end: f64,
    (lo, hi): (f64, f64),
    lines: &[Line],
    with_legend: bool,
    e: &dyn Fn(String) -> ReportError,
) -> Result<(), ReportError> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .draw()
        .map_err(|x| e(x.to_string()))?;
    for (label, c, pts) in lines {
        labelled_line(&mut chart, pts.iter().copied(), *c, 1, label, e)?;
    }
    if with_legend {
        legend(&mut chart, SeriesLabelPosition::UpperRight, e)?;
    }
    Ok(())
}

/// Time-series panels sharing one x axis.
fn panels(path: &Path, title: &str, series: &[(&str, Vec<Line>)]) -> Result<(), ReportError> {
    let e = draw_err(path);
    ensure_font().map_err(&e)?;
    let root = BitMapBackend::new(path, (1200, 380 * series.len() as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let (top, rest) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 22))
        .map_err(|x| e(x.to_string()))?;
    let t_end = series
        .iter()
        .flat_map(|(_, s)| s.iter().flat_map(|(_, _, p)| p.iter().map(|q| q.0)))
        .fold(1.0, f64::max);
    for ((name, lines), area) in series.iter().zip(rest.split_evenly((series.len(), 1))) {
        let range = padded_range(lines.iter().flat_map(|(_, _, p)| p.iter().map(|q| q.1)));
        time_panel(&area, name, t_end, range, lines, true, &e)?;
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// Fig. 8's panels: each UAV's e_y and e_x after acquisition.
pub(crate) fn fig8_series(samples: &[Sample]) -> Vec<(&'static str, Vec<Line>)> {
    let n = samples.first().map_or(0, |s| s.uavs.len());
    let after: Vec<&Sample> = samples.iter().filter(|s| s.after_acquisition).collect();
    let axis = |k: usize| -> Vec<Line> {
        (0..n)
            .map(|i| {
                let pts = after
                    .iter()
                    .filter_map(|s| Some((s.t, s.uavs.get(i)?[k] - s.slots.get(i)?[k])))
                    .collect();
                (uav_label(i, n), color(i), pts)
            })
            .collect()
    };
    vec![("(a) e_y (m)", axis(1)), ("(b) e_x (m)", axis(0))]
}

fn fig8(path: &Path, samples: &[Sample], controller: &str) -> Result<(), ReportError> {
    panels(
        path,
        &format!("Formation error of each UAV after acquisition ({controller}; cf. Fig. 8)"),
        &fig8_series(samples),
    )
}

/// Fig. 9's panels: formation size, UGV clearance, UGV steering.
pub(crate) fn fig9_series(samples: &[Sample]) -> Vec<(&'static str, Vec<Line>)> {
    let size = vec![
        (
            "ideal F_r(t)·mean slot radius (r_max on a polygon)".to_string(),
            BLACK,
            samples.iter().map(|s| (s.t, s.ideal_size)).collect(),
        ),
        (
            "actual mean radius".to_string(),
            RGBColor(214, 39, 40),
            samples.iter().map(|s| (s.t, s.actual_size)).collect(),
        ),
    ];
    let clear = vec![(
        "UGV to nearest obstacle".to_string(),
        RGBColor(230, 160, 20),
        samples.iter().map(|s| (s.t, s.ugv_clearance)).collect(),
    )];
    let steer = vec![(
        "UGV steering angle".to_string(),
        RGBColor(31, 119, 180),
        samples.iter().map(|s| (s.t, s.ugv_steering)).collect(),
    )];
    vec![
        ("(a) formation size (m)", size),
        ("(b) UGV distance to the nearest obstacle (m)", clear),
        ("(c) UGV steering angle (rad)", steer),
    ]
}

fn fig9(path: &Path, samples: &[Sample], controller: &str) -> Result<(), ReportError> {
    panels(
        path,
        &format!("Formation size, UGV clearance and steering ({controller}; cf. Fig. 9)"),
        &fig9_series(samples),
    )
}
