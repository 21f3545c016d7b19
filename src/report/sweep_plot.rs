//! Box plots of a Monte-Carlo sweep: one panel per metric, one box per controller
//! (successful runs only; whiskers at 1.5 IQR as plotters' `Quartiles` computes them).

use super::plot::{draw_err, ensure_font};
use super::ReportError;
use crate::montecarlo::RunRow;
use plotters::prelude::*;
use std::path::Path;

/// The metrics drawn, with their panel titles.
/// Reads one metric of a run.
type Metric = fn(&RunRow) -> f64;

const METRICS: [(&str, Metric); 6] = [
    ("GMAE x (m)", |r| r.numbers.gmae_x),
    ("GMAE y (m)", |r| r.numbers.gmae_y),
    ("FSE x (m)", |r| r.numbers.fse_x),
    ("FSE y (m)", |r| r.numbers.fse_y),
    ("UGV min clearance (m)", |r| r.numbers.ugv_min_clearance_m),
    ("mission time (s)", |r| r.numbers.mission_time_s),
];

/// Write the box plots of `rows` to `path` (PNG).
pub fn box_plots(path: &Path, rows: &[RunRow]) -> Result<(), ReportError> {
    let e = draw_err(path);
    ensure_font().map_err(&e)?;
    let mut names: Vec<&str> = rows.iter().map(|r| r.controller.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    let root = BitMapBackend::new(path, (1500, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let root = root
        .titled(
            "Monte-Carlo sweep: successful runs per controller",
            ("sans-serif", 24),
        )
        .map_err(|x| e(x.to_string()))?;
    let panels = root.split_evenly((2, 3));
    let colors = [
        RGBColor(214, 39, 40),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
    ];
    for (panel, (title, get)) in panels.iter().zip(METRICS) {
        let data: Vec<Vec<f32>> = names
            .iter()
            .map(|n| {
                rows.iter()
                    .filter(|r| r.succeeded() && r.controller == *n)
                    .map(get)
                    .filter(|v| v.is_finite())
                    .map(|v| v as f32)
                    .collect()
            })
            .collect();
        let all = data.iter().flatten().copied();
        let (lo, hi) = all.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let (lo, hi) = if lo.is_finite() && hi.is_finite() {
            let pad = ((hi - lo) * 0.1).max(1e-2 * hi.abs().max(1.0));
            (lo - pad, hi + pad)
        } else {
            (0.0, 1.0)
        };
        let labels = names.clone();
        let mut chart = ChartBuilder::on(panel)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f32..(names.len() as f32 - 0.5), lo..hi)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(names.len().max(1))
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-3 && i >= 0.0 {
                    labels
                        .get(i as usize)
                        .map_or(String::new(), |s| s.to_string())
                } else {
                    String::new()
                }
            })
            .draw()
            .map_err(|x| e(x.to_string()))?;
        for (i, d) in data.iter().enumerate() {
            if d.is_empty() {
                continue;
            }
            let q = Quartiles::new(d);
            let c = colors[i % colors.len()];
            chart
                .draw_series(std::iter::once(
                    Boxplot::new_vertical(i as f32, &q)
                        .width(60)
                        .whisker_width(0.5)
                        .style(c.stroke_width(2)),
                ))
                .map_err(|x| e(x.to_string()))?;
            // Outliers beyond the whiskers, jittered deterministically.
            let [lf, _, _, _, uf] = q.values();
            chart
                .draw_series(
                    d.iter()
                        .enumerate()
                        .filter(|(_, v)| **v < lf || **v > uf)
                        .map(|(k, v)| {
                            let jitter = ((k as f32 * 0.618_034).fract() - 0.5) * 0.2;
                            Circle::new((i as f32 + jitter, *v), 3, c.mix(0.6).filled())
                        }),
                )
                .map_err(|x| e(x.to_string()))?;
        }
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}
