//! The closed loop against the oracle over forest density: success rate, and the
//! sensed/known time and distance ratios, against the number of trunks, sensed beside
//! known (a CSV and a PNG).

use super::plot::{draw_err, ensure_font};
use super::{io_err, ReportError};
use crate::montecarlo::OracleSummary;
use plotters::prelude::*;
use std::path::Path;

pub use crate::montecarlo::DensityRow;

fn ratio_cells(r: Option<crate::montecarlo::RatioStats>) -> String {
    r.map_or(",,".to_string(), |r| {
        format!("{},{},{}", r.median, r.p95, r.worst)
    })
}

/// `density.csv`: one line per (trunks, law).
pub fn density_csv(path: &Path, rows: &[DensityRow]) -> Result<(), ReportError> {
    let mut s = String::from(
        "trunks,controller,runs,sensed_successes,known_successes,paired,\
         time_ratio_median,time_ratio_p95,time_ratio_worst,\
         distance_ratio_median,distance_ratio_p95,distance_ratio_worst\n",
    );
    for d in rows {
        for o in &d.oracle {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{}\n",
                d.trunks,
                o.controller,
                o.runs,
                o.sensed_successes,
                o.known_successes,
                o.paired,
                ratio_cells(o.time_ratio),
                ratio_cells(o.distance_ratio)
            ));
        }
    }
    std::fs::write(path, s).map_err(io_err(path))
}

/// Reads the two curves (thick, thin) of one panel from a law's pairing.
type Get = fn(&OracleSummary) -> [Option<f64>; 2];

/// Line colours, one per law.
const COLORS: [RGBColor; 4] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// One panel: `get`'s two curves per law against the trunk count.
fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    rows: &[DensityRow],
    laws: &[&str],
    (title, y_desc, get): (&str, &str, Get),
    e: &dyn Fn(String) -> ReportError,
) -> Result<(), ReportError> {
    let xs: Vec<f64> = rows.iter().map(|d| d.trunks as f64).collect();
    let (x0, x1) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let (x0, x1) = if x0 < x1 {
        (x0, x1)
    } else {
        (x0 - 1.0, x0 + 1.0)
    };
    let ys: Vec<f64> = rows
        .iter()
        .flat_map(|d| d.oracle.iter().flat_map(|o| get(o).into_iter().flatten()))
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() {
        (lo.min(1.0) - 0.05, hi.max(1.0) + 0.05)
    } else {
        (0.0, 1.5)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, lo..hi)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("trunks")
        .y_desc(y_desc)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    for (k, law) in laws.iter().enumerate() {
        let c = COLORS[k % COLORS.len()];
        for (which, thin) in [(0usize, false), (1, true)] {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|d| {
                    let o = d.oracle.iter().find(|o| o.controller == *law)?;
                    get(o)[which].map(|v| (d.trunks as f64, v))
                })
                .collect();
            let style = if thin {
                c.stroke_width(1)
            } else {
                c.stroke_width(3)
            };
            let s = chart
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(|x| e(x.to_string()))?;
            if !thin {
                s.label(*law).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
                });
            }
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
                .map_err(|x| e(x.to_string()))?;
        }
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()
        .map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// `density.png`: success rate (sensed thick, known thin) and the time and distance
/// ratios (median thick, p95 thin) against the trunk count, a colour per law.
pub fn density_plot(path: &Path, rows: &[DensityRow]) -> Result<(), ReportError> {
    let e = draw_err(path);
    ensure_font().map_err(&e)?;
    let mut laws: Vec<&str> = rows
        .iter()
        .flat_map(|d| d.oracle.iter().map(|o| o.controller.as_str()))
        .collect();
    laws.sort_unstable();
    laws.dedup();
    let root = BitMapBackend::new(path, (1500, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let root = root
        .titled(
            "Closed loop against the oracle: sensed map vs the same forest known",
            ("sans-serif", 24),
        )
        .map_err(|x| e(x.to_string()))?;
    let panels = root.split_evenly((1, 3));
    let series: [(&str, &str, Get); 3] = [
        (
            "success rate",
            "to the goal: sensed (thick), known (thin)",
            |o| {
                let n = o.runs.max(1) as f64;
                [
                    Some(o.sensed_successes as f64 / n),
                    Some(o.known_successes as f64 / n),
                ]
            },
        ),
        ("time, sensed / known", "median (thick), p95 (thin)", |o| {
            [o.time_ratio.map(|r| r.median), o.time_ratio.map(|r| r.p95)]
        }),
        (
            "distance, sensed / known",
            "median (thick), p95 (thin)",
            |o| {
                [
                    o.distance_ratio.map(|r| r.median),
                    o.distance_ratio.map(|r| r.p95),
                ]
            },
        ),
    ];
    for (area, (title, y_desc, get)) in panels.iter().zip(series) {
        panel(area, rows, &laws, (title, y_desc, get), &e)?;
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}
