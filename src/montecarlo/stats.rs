//! Sweep statistics: success rate with a 95 % Wilson interval, and mean, standard
//! deviation, median and 95th percentile of each metric over the successful runs.

use super::RunRow;
use serde::Serialize;

/// Statistics of one metric.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricStats {
    pub mean: f64,
    pub std: f64,
    pub median: f64,
    pub p95: f64,
}

/// One controller's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerSummary {
    pub controller: String,
    pub runs: usize,
    pub successes: usize,
    pub success_rate: f64,
    /// 95 % Wilson score interval of the success rate.
    pub success_ci95: [f64; 2],
    pub gmae_x: MetricStats,
    pub gmae_y: MetricStats,
    pub fse_x: MetricStats,
    pub fse_y: MetricStats,
    pub ugv_min_clearance_m: MetricStats,
    pub mission_time_s: MetricStats,
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

fn stats(mut v: Vec<f64>) -> MetricStats {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n.max(1.0);
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    MetricStats {
        mean,
        std: var.sqrt(),
        median: quantile(&v, 0.5),
        p95: quantile(&v, 0.95),
    }
}

/// Wilson score interval for k successes out of n at 95 %.
pub fn wilson(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (k, n, z) = (k as f64, n as f64, 1.959_963_984_540_054);
    let p = k / n;
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
    [(c - h).max(0.0), (c + h).min(1.0)]
}

/// Summaries per controller (in order of first appearance), rows deduplicated by
/// (run, controller) — the last one wins.
pub fn summarise(rows: &[RunRow]) -> Vec<ControllerSummary> {
    let mut by: std::collections::BTreeMap<(String, u64), &RunRow> =
        std::collections::BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    for r in rows {
        if !order.contains(&r.controller) {
            order.push(r.controller.clone());
        }
        by.insert((r.controller.clone(), r.run), r);
    }
    order
        .into_iter()
        .map(|c| {
            let rs: Vec<&RunRow> = by
                .iter()
                .filter(|((k, _), _)| *k == c)
                .map(|(_, r)| *r)
                .collect();
            let ok: Vec<&RunRow> = rs.iter().copied().filter(|r| r.succeeded()).collect();
            let col = |f: fn(&RunRow) -> f64| stats(ok.iter().map(|r| f(r)).collect());
            ControllerSummary {
                controller: c,
                runs: rs.len(),
                successes: ok.len(),
                success_rate: ok.len() as f64 / rs.len().max(1) as f64,
                success_ci95: wilson(ok.len(), rs.len()),
                gmae_x: col(|r| r.gmae_x),
                gmae_y: col(|r| r.gmae_y),
                fse_x: col(|r| r.fse_x),
                fse_y: col(|r| r.fse_y),
                ugv_min_clearance_m: col(|r| r.ugv_min_clearance_m),
                mission_time_s: col(|r| r.mission_time_s),
            }
        })
        .collect()
}

/// A human-readable table of the summaries.
pub fn table(s: &[ControllerSummary]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for c in s {
        let _ = writeln!(
            out,
            "{}: {}/{} succeeded ({:.1} %, 95 % CI {:.1}–{:.1} %)",
            c.controller,
            c.successes,
            c.runs,
            100.0 * c.success_rate,
            100.0 * c.success_ci95[0],
            100.0 * c.success_ci95[1]
        );
        let _ = writeln!(
            out,
            "  {:<20} {:>9} {:>9} {:>9} {:>9}",
            "metric (successes)", "mean", "std", "median", "p95"
        );
        for (name, m) in [
            ("gmae_x", &c.gmae_x),
            ("gmae_y", &c.gmae_y),
            ("fse_x", &c.fse_x),
            ("fse_y", &c.fse_y),
            ("ugv_min_clearance_m", &c.ugv_min_clearance_m),
            ("mission_time_s", &c.mission_time_s),
        ] {
            let _ = writeln!(
                out,
                "  {:<20} {:>9.4} {:>9.4} {:>9.4} {:>9.4}",
                name, m.mean, m.std, m.median, m.p95
            );
        }
    }
    out
}
