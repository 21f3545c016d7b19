//! Sweep statistics: success rate with a 95 % Wilson interval, and mean, standard
//! deviation, median and 95th percentile of each metric over the successful runs.

use super::RunRow;
use crate::metrics::MissionNumbers;
use serde::Serialize;

/// Statistics of one metric (all NaN when no run had a value).
#[derive(Debug, Clone, Serialize)]
pub struct MetricStats {
    pub mean: f64,
    pub std: f64,
    pub median: f64,
    pub p95: f64,
}

/// Equal bit for bit: the statistics of the same runs are the same, NaN included.
impl PartialEq for MetricStats {
    fn eq(&self, o: &Self) -> bool {
        [
            (self.mean, o.mean),
            (self.std, o.std),
            (self.median, o.median),
            (self.p95, o.p95),
        ]
        .iter()
        .all(|(a, b)| a.to_bits() == b.to_bits())
    }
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
    /// Statistics of each of `MissionNumbers::NAMES` over the successful runs, flattened
    /// into the JSON under their names.
    #[serde(flatten)]
    pub metrics: MetricsStats,
}

/// Statistics per metric, in the order of [`MissionNumbers::NAMES`].
#[derive(Debug, Clone, PartialEq)]
pub struct MetricsStats(pub Vec<MetricStats>);

impl MetricsStats {
    /// The statistics of the metric `name`.
    pub fn get(&self, name: &str) -> Option<&MetricStats> {
        let i = MissionNumbers::NAMES.iter().position(|n| *n == name)?;
        self.0.get(i)
    }

    /// (name, statistics) in column order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &MetricStats)> {
        MissionNumbers::NAMES.iter().copied().zip(&self.0)
    }
}

impl Serialize for MetricsStats {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap as _;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (name, st) in self.iter() {
            m.serialize_entry(name, st)?;
        }
        m.end()
    }
}

/// The q-quantile of sorted values, linearly interpolated (NaN when empty).
pub(super) fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

fn stats(mut v: Vec<f64>) -> MetricStats {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        // Nothing to summarise (a metric that does not apply, such as the UGV–UGV
        // distance with one UGV): NaN throughout, `null` in JSON.
        return MetricStats {
            mean: f64::NAN,
            std: f64::NAN,
            median: f64::NAN,
            p95: f64::NAN,
        };
    }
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
            let metrics = (0..MissionNumbers::NAMES.len())
                .map(|k| {
                    stats(
                        ok.iter()
                            .filter_map(|r| r.numbers.values().get(k).copied())
                            .collect(),
                    )
                })
                .collect();
            ControllerSummary {
                controller: c,
                runs: rs.len(),
                successes: ok.len(),
                success_rate: ok.len() as f64 / rs.len().max(1) as f64,
                success_ci95: wilson(ok.len(), rs.len()),
                metrics: MetricsStats(metrics),
            }
        })
        .collect()
}

/// A human-readable table of the summaries.
pub fn table(s: &[ControllerSummary]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for c in s {
        // `write!` into a `String` cannot fail (`fmt::Write for String` never errors); so
        // here and below in this file its result is discarded.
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
            "  {:<22} {:>9} {:>9} {:>9} {:>9}",
            "metric (successes)", "mean", "std", "median", "p95"
        );
        for (name, m) in c.metrics.iter().filter(|(_, m)| !m.mean.is_nan()) {
            let _ = writeln!(
                out,
                "  {:<22} {:>9.4} {:>9.4} {:>9.4} {:>9.4}",
                name, m.mean, m.std, m.median, m.p95
            );
        }
    }
    out
}
