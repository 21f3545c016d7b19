//! PNG figures drawn with plotters (bitmap backend, text via ab_glyph and a system TTF).

use super::ReportError;
use crate::plan::{Method, PlanOutput, Problem};
use crate::traj::{corridor_size, MethodTrajectory};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// Font files tried, in order, for figure text.
const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

/// Register a sans-serif font with plotters once. Figures need one for their text.
pub fn ensure_font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let env = std::env::var("SKYGUIDE_FONT").ok();
        let candidates = env.iter().map(String::as_str).chain(FONT_PATHS);
        for path in candidates {
            if let Ok(bytes) = std::fs::read(path) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return Ok(());
                }
            }
        }
        Err(format!(
            "figures need a TrueType font: install fonts-dejavu-core or set SKYGUIDE_FONT (tried {})",
            FONT_PATHS.join(", ")
        ))
    })
    .clone()
}

pub(crate) fn draw_err(path: &Path) -> impl Fn(String) -> ReportError + '_ {
    move |msg| ReportError::Draw {
        path: path.display().to_string(),
        msg,
    }
}

/// Colour of each method's path in every figure.
pub fn method_color(m: Method) -> RGBColor {
    match m {
        Method::Proposed => RGBColor(214, 39, 40),
        Method::AStar => RGBColor(31, 119, 180),
        Method::ThetaStar => RGBColor(44, 160, 44),
    }
}

/// A chart in metres on a bitmap.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A map-shaped chart of a `w` × `h` m area titled `title`, axes in metres, no grid.
pub(crate) fn map_chart<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    title: &str,
    (w, h): (f64, f64),
    e: &dyn Fn(String) -> ReportError,
) -> Result<Chart<'a, 'b>, ReportError> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..w, 0.0..h)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(|x| e(x.to_string()))?;
    Ok(chart)
}

/// A line of `width` px with a legend entry `label`.
pub(crate) fn labelled_line<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    points: impl IntoIterator<Item = (f64, f64)>,
    color: RGBColor,
    width: u32,
    label: &str,
    e: &dyn Fn(String) -> ReportError,
) -> Result<(), ReportError> {
    let series = chart
        .draw_series(LineSeries::new(points, color.stroke_width(width)))
        .map_err(|x| e(x.to_string()))?;
    if !label.is_empty() {
        series.label(label).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
        });
    }
    Ok(())
}

/// The legend label of UAV `i` of `n`: each its own up to [`LEGEND_UAVS`], else one
/// entry for all of them (on the first) so that a swarm's legend fits the figure.
pub(crate) fn uav_label(i: usize, n: usize) -> String {
    match (n > LEGEND_UAVS, i) {
        (false, _) => format!("UAV {i}"),
        (true, 0) => format!("UAVs 0-{}", n - 1),
        (true, _) => String::new(),
    }
}

/// Most UAVs that get a legend entry each.
pub(crate) const LEGEND_UAVS: usize = 12;

/// The legend box at `position`.
pub(crate) fn legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    position: SeriesLabelPosition,
    e: &dyn Fn(String) -> ReportError,
) -> Result<(), ReportError> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// Fig. 3/5-style map: obstacles, the explored region of the first A*, the proposed
/// safe corridor, and the three paths.
pub fn plan_figure(
    path: &Path,
    pb: &Problem,
    plans: &[PlanOutput],
    trajs: &[MethodTrajectory],
) -> Result<(), ReportError> {
    let e = draw_err(path);
    ensure_font().map_err(&e)?;
    let (w, h) = (
        pb.map.nx as f64 * pb.map.cell,
        pb.map.ny as f64 * pb.map.cell,
    );
    let px_w = 1400u32;
    let px_h = ((px_w as f64 - 80.0) * h / w + 110.0).clamp(300.0, 1600.0) as u32;
    let root = BitMapBackend::new(path, (px_w, px_h)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let title = if trajs.is_empty() {
        "Safe corridor and paths (proposed, A*, Theta*)"
    } else {
        "Fitted trajectories T_r(t) over the safe corridor (cf. Fig. 5)"
    };
    let mut chart = map_chart(&root, title, (w, h), &e)?;
    draw_cells(&mut chart, pb, plans, &e)?;
    for out in plans.iter().filter(|_| trajs.is_empty()) {
        let pts = out.waypoints.iter().map(|p| (p[0], p[1]));
        labelled_line(
            &mut chart,
            pts,
            method_color(out.method),
            2,
            out.method.name(),
            &e,
        )?;
    }
    for tr in trajs {
        let color = method_color(tr.method);
        let traj = &tr.fit.traj;
        let pts = traj.sample_times(0.2).into_iter().map(|t| {
            let p = traj.position(t);
            (p[0], p[1])
        });
        let label = format!("{} T_r(t)", tr.method.name());
        labelled_line(&mut chart, pts, color, 2, &label, &e)?;
        if tr.method == Method::Proposed {
            chart
                .draw_series(
                    tr.fit
                        .nodes
                        .iter()
                        .map(|n| Circle::new((n[0], n[1]), 2, color.filled())),
                )
                .map_err(|x| e(x.to_string()))?;
        }
    }
    chart
        .draw_series(
            [pb.start, pb.goal]
                .iter()
                .map(|p| Circle::new((p[0], p[1]), 5, BLACK.filled())),
        )
        .map_err(|x| e(x.to_string()))?;
    legend(&mut chart, SeriesLabelPosition::UpperLeft, &e)?;
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// The grid cells of the plan figure: the region genAStar explored, the corridor, the
/// obstacles.
fn draw_cells<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    pb: &Problem,
    plans: &[PlanOutput],
    e: &dyn Fn(String) -> ReportError,
) -> Result<(), ReportError> {
    let cell = pb.map.cell;
    let rect = |i: usize, color: RGBColor| {
        let (x, y) = pb.map.cell_at(i);
        let (x0, y0) = (x as f64 * cell, y as f64 * cell);
        Rectangle::new([(x0, y0), (x0 + cell, y0 + cell)], color.filled())
    };
    let mut layer = |cells: &[bool], color: RGBColor, label: &str| -> Result<(), ReportError> {
        chart
            .draw_series(
                cells
                    .iter()
                    .enumerate()
                    .filter(|(_, &c)| c)
                    .map(|(i, _)| rect(i, color)),
            )
            .map_err(|x| e(x.to_string()))?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled()));
        Ok(())
    };
    if let Some(first) = plans.iter().find(|p| p.method == Method::Proposed) {
        layer(
            &first.explored,
            RGBColor(205, 225, 245),
            "explored by genAStar",
        )?;
        if let Some(d) = &first.detail {
            layer(
                &d.corridor.mask,
                RGBColor(190, 235, 190),
                "safe corridor R_s",
            )?;
        }
    }
    layer(&pb.map.occupied, RGBColor(60, 60, 60), "obstacles")
}

/// Fig. 6-style profiles: |v|, |a|, |j| and the corridor size along each method's
/// trajectory against time.
pub fn profiles_figure(path: &Path, trajs: &[MethodTrajectory]) -> Result<(), ReportError> {
    let e = draw_err(path);
    ensure_font().map_err(&e)?;
    let root = BitMapBackend::new(path, (1200, 1300)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let panels = root.split_evenly((4, 1));
    let names = [
        "(a) speed |v| (m/s)",
        "(b) acceleration |a| (m/s²)",
        "(c) jerk |j| (m/s³)",
        "(d) safe-corridor size F_u(T_r(t)) (m)",
    ];
    let t_end = trajs
        .iter()
        .map(|t| t.fit.traj.duration())
        .fold(1.0, f64::max);
    for (k, (area, name)) in panels.iter().zip(names).enumerate() {
        let series: Vec<(Method, Vec<(f64, f64)>)> = trajs
            .iter()
            .map(|tr| {
                let traj = &tr.fit.traj;
                let pts = traj
                    .sample_times(0.1)
                    .into_iter()
                    .map(|t| {
                        let y = match k {
                            0..=2 => {
                                let d = traj.derivative(t, k + 1);
                                d[0].hypot(d[1])
                            }
                            _ => corridor_size(traj, &tr.corridor, t),
                        };
                        (t, y)
                    })
                    .collect();
                (tr.method, pts)
            })
            .collect();
        let y_max = series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.1))
            .fold(1e-6, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(area)
            .caption(name, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..t_end, 0.0..y_max)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .draw()
            .map_err(|x| e(x.to_string()))?;
        for (m, pts) in series {
            labelled_line(&mut chart, pts, method_color(m), 2, m.name(), &e)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, &e)?;
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}
