//! The closed loop against the oracle: a sweep of a sensing world with `--oracle` flies
//! every run twice per law, once on the sensed map and once with the same forest, noise
//! and disturbances but the map given (law `L@known`). This module names the twins and
//! pairs their rows: time and distance ratios (sensed over known) over the runs both
//! flew to the goal, and the runs only one of them flew.

use super::stats::quantile;
use super::RunRow;
use serde::Serialize;

/// The suffix of a law flown with the map known.
pub const KNOWN: &str = "@known";

/// The oracle twin's name of law `law`.
pub fn known(law: &str) -> String {
    format!("{law}{KNOWN}")
}

/// The law a sweep entry flies, and whether it flies with the map known.
pub fn split(entry: &str) -> (&str, bool) {
    match entry.strip_suffix(KNOWN) {
        Some(law) => (law, true),
        None => (entry, false),
    }
}

/// Median, 95th percentile and worst of a ratio over the paired runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RatioStats {
    pub median: f64,
    pub p95: f64,
    pub worst: f64,
}

impl RatioStats {
    fn of(mut v: Vec<f64>) -> Option<Self> {
        v.retain(|x| x.is_finite());
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(Self {
            median: quantile(&v, 0.5),
            p95: quantile(&v, 0.95),
            worst: v.last().copied().unwrap_or(f64::NAN),
        })
    }
}

/// One law, sensed against known, over the runs of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OracleSummary {
    pub controller: String,
    /// Runs with both rows present.
    pub runs: usize,
    pub sensed_successes: usize,
    pub known_successes: usize,
    /// Runs both flew to the goal (the ratios are over these).
    pub paired: usize,
    /// Sensed mission time and distance flown over the known map's, per paired run.
    pub time_ratio: Option<RatioStats>,
    pub distance_ratio: Option<RatioStats>,
    /// Runs whose known map was flown to the goal but the sensed mission was not, and
    /// the other way round (a forest the sensed mission flies but the known map refuses).
    pub known_only: Vec<u64>,
    pub sensed_only: Vec<u64>,
}

/// Pair each law's rows with its `@known` twin's, run by run (laws in first-seen order).
pub fn pair(rows: &[RunRow]) -> Vec<OracleSummary> {
    let mut laws: Vec<&str> = Vec::new();
    for r in rows {
        let (law, is_known) = split(&r.controller);
        if !is_known && !laws.contains(&law) {
            laws.push(law);
        }
    }
    laws.into_iter()
        .filter_map(|law| {
            let twin = known(law);
            let mut sensed: Vec<&RunRow> = rows.iter().filter(|r| r.controller == law).collect();
            sensed.sort_by_key(|r| r.run);
            let pairs: Vec<(&RunRow, &RunRow)> = sensed
                .iter()
                .filter_map(|s| {
                    let k = rows
                        .iter()
                        .find(|r| r.run == s.run && r.controller == twin)?;
                    Some((*s, k))
                })
                .collect();
            if pairs.is_empty() {
                return None;
            }
            let both: Vec<_> = pairs
                .iter()
                .filter(|(s, k)| s.succeeded() && k.succeeded())
                .collect();
            let ratio = |f: fn(&RunRow) -> f64| {
                RatioStats::of(both.iter().map(|(s, k)| f(s) / f(k)).collect())
            };
            Some(OracleSummary {
                controller: law.to_string(),
                runs: pairs.len(),
                sensed_successes: pairs.iter().filter(|(s, _)| s.succeeded()).count(),
                known_successes: pairs.iter().filter(|(_, k)| k.succeeded()).count(),
                paired: both.len(),
                time_ratio: ratio(|r| r.numbers.mission_time_s),
                distance_ratio: ratio(|r| r.numbers.distance_flown_m),
                known_only: pairs
                    .iter()
                    .filter(|(s, k)| k.succeeded() && !s.succeeded())
                    .map(|(s, _)| s.run)
                    .collect(),
                sensed_only: pairs
                    .iter()
                    .filter(|(s, k)| s.succeeded() && !k.succeeded())
                    .map(|(s, _)| s.run)
                    .collect(),
            })
        })
        .collect()
}

/// The pairing as a table for people.
pub fn oracle_table(s: &[OracleSummary]) -> String {
    let cell = |r: Option<RatioStats>| {
        r.map_or("-".to_string(), |r| {
            format!("{:.3} / {:.3} / {:.3}", r.median, r.p95, r.worst)
        })
    };
    let mut out = String::from(
        "closed loop against the oracle (sensed / known; ratios median / p95 / worst)\n",
    );
    out.push_str(&format!(
        "{:<16} {:>5} {:>7} {:>7} {:>7} {:>26} {:>26}\n",
        "controller", "runs", "sensed", "known", "paired", "time ratio", "distance ratio"
    ));
    for o in s {
        out.push_str(&format!(
            "{:<16} {:>5} {:>7} {:>7} {:>7} {:>26} {:>26}\n",
            o.controller,
            o.runs,
            o.sensed_successes,
            o.known_successes,
            o.paired,
            cell(o.time_ratio),
            cell(o.distance_ratio)
        ));
        if !o.known_only.is_empty() {
            out.push_str(&format!(
                "  flown only with the map known: runs {:?}\n",
                o.known_only
            ));
        }
        if !o.sensed_only.is_empty() {
            out.push_str(&format!(
                "  flown only on the sensed map (refused or failed known): runs {:?}\n",
                o.sensed_only
            ));
        }
    }
    out
}
