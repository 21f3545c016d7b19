//! Fig. 8- and Fig. 9-style panels of one mission per law side by side: one column per
//! law, one row per panel, each row on one y range so the laws read against each other.

use super::mission_report::{fig8_series, fig9_series, padded_range, time_panel, Line};
use super::plot::{draw_err, ensure_font};
use super::ReportError;
use crate::metrics::Sample;
use plotters::prelude::*;
use std::path::Path;

/// Panels by row, per law (column): (law, [(panel title, lines)]).
type Columns<'a> = [(&'a str, Vec<(&'static str, Vec<Line>)>)];

fn grid(path: &Path, title: &str, columns: &Columns<'_>) -> Result<(), ReportError> {
    let e = draw_err(path);
    ensure_font().map_err(&e)?;
    let rows = columns.first().map_or(0, |(_, p)| p.len());
    let (w, h) = (
        560 * columns.len().max(1) as u32,
        330 * rows.max(1) as u32 + 40,
    );
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let (top, rest) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 22))
        .map_err(|x| e(x.to_string()))?;
    let t_end = columns
        .iter()
        .flat_map(|(_, p)| {
            p.iter()
                .flat_map(|(_, l)| l.iter().flat_map(|x| x.2.iter()))
        })
        .map(|q| q.0)
        .fold(1.0, f64::max);
    let ranges: Vec<(f64, f64)> = (0..rows)
        .map(|r| {
            padded_range(columns.iter().flat_map(|(_, p)| {
                p.get(r)
                    .into_iter()
                    .flat_map(|(_, l)| l.iter().flat_map(|x| x.2.iter().map(|q| q.1)))
            }))
        })
        .collect();
    let areas = rest.split_evenly((rows, columns.len()));
    for (k, area) in areas.iter().enumerate() {
        let (r, c) = (k / columns.len().max(1), k % columns.len().max(1));
        let (Some((law, panels)), Some(range)) = (columns.get(c), ranges.get(r)) else {
            continue;
        };
        let Some((name, lines)) = panels.get(r) else {
            continue;
        };
        time_panel(
            area,
            &format!("{law}: {name}"),
            t_end,
            *range,
            lines,
            false,
            &e,
        )?;
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// Write `<prefix>fig8_laws.png` (each UAV's errors after acquisition) and
/// `<prefix>fig9_laws.png` (formation size, UGV clearance and steering) for the missions
/// `runs` = [(law, samples)], one column per law.
pub fn write_laws_figures(
    dir: &Path,
    prefix: &str,
    runs: &[(&str, &[Sample])],
) -> Result<Vec<String>, ReportError> {
    let f8: Vec<_> = runs.iter().map(|(l, s)| (*l, fig8_series(s))).collect();
    let f9: Vec<_> = runs.iter().map(|(l, s)| (*l, fig9_series(s))).collect();
    let p8 = dir.join(format!("{prefix}fig8_laws.png"));
    grid(
        &p8,
        "Formation error of each UAV after acquisition, per law (cf. Fig. 8)",
        &f8,
    )?;
    let p9 = dir.join(format!("{prefix}fig9_laws.png"));
    grid(
        &p9,
        "Formation size, UGV clearance and steering, per law (cf. Fig. 9)",
        &f9,
    )?;
    Ok(vec![p8.display().to_string(), p9.display().to_string()])
}
