//! The "closed loop against the oracle" section of `skyguide reproduce`: each law's
//! sensed missions against the same forests known (paired ratios, success both ways),
//! and the density figure.

use super::density_plot::{density_csv, density_plot};
use super::ReportError;
use crate::experiments::oracle::OracleExperiment;
use crate::montecarlo::{OracleSummary, RatioStats};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;

fn ratio_cell(r: Option<RatioStats>) -> String {
    r.map_or("–".to_string(), |r| {
        format!("{:.3} / {:.3} / {:.3}", r.median, r.p95, r.worst)
    })
}

fn pairing_rows(md: &mut String, pairing: &[OracleSummary], lead: &str) {
    for o in pairing {
        let _ = writeln!(
            md,
            "| {lead}{} | {}/{} | {}/{} | {} | {} | {} | {} | {} |",
            o.controller,
            o.sensed_successes,
            o.runs,
            o.known_successes,
            o.runs,
            o.paired,
            ratio_cell(o.time_ratio),
            ratio_cell(o.distance_ratio),
            o.known_only.len(),
            o.sensed_only.len(),
        );
    }
}

/// Write the section into `md` and the density CSV and PNG into `dir`; returns the
/// section's JSON.
pub fn oracle_section(
    md: &mut String,
    x: &OracleExperiment,
    dir: &Path,
) -> Result<Value, ReportError> {
    let _ = writeln!(
        md,
        "## Beyond the paper: the closed loop against the oracle\n\n\
         `{}` flown over {} regenerated forests with the map sensed (Algorithm 1 replanning \
         on the belief map its lidar builds), and each forest flown again with the map \
         known from the start (the same noise and disturbances). Ratios are sensed over \
         known, over the runs both flew to the goal: median / 95th percentile / worst. \
         \"known only\" counts forests the sensed mission did not fly but the known map \
         did; \"sensed only\" the other way round (the known map's set-up refused).\n\n\
         | law | sensed success | known success | paired | time ratio | distance ratio | known only | sensed only |\n\
         |---|---|---|---|---|---|---|---|",
        x.world.name(),
        x.runs
    );
    pairing_rows(md, &x.pairing, "");
    let _ = writeln!(
        md,
        "\nCollisions over every mission: {}. Replan latency: the worst mission's 99th \
         percentile is {:.1} ms; {} sensed missions had a p99 over 10 ms (wall-clock, with \
         the sweep's missions in parallel on this machine's cores).\n",
        x.collisions, x.replan_p99_worst_ms, x.replan_p99_over_10ms
    );
    if !x.density.is_empty() {
        let _ = writeln!(
            md,
            "### Against forest density\n\n{} forests per trunk count on the same map \
             (`density.png`, `density.csv`).\n\n\
             | trunks, law | sensed success | known success | paired | time ratio | distance ratio | known only | sensed only |\n\
             |---|---|---|---|---|---|---|---|",
            x.density_runs
        );
        for d in &x.density {
            pairing_rows(md, &d.oracle, &format!("{}, ", d.trunks));
        }
        let _ = writeln!(md);
        density_csv(&dir.join("density.csv"), &x.density)?;
        density_plot(&dir.join("density.png"), &x.density)?;
    }
    Ok(json!({
        "world": x.world.name(),
        "runs": x.runs,
        "pairing": x.pairing,
        "collisions": x.collisions,
        "replan_p99_worst_ms": x.replan_p99_worst_ms,
        "replan_p99_over_10ms": x.replan_p99_over_10ms,
        "density_runs": x.density_runs,
        "density": x.density.iter().map(|d| json!({ "trunks": d.trunks, "pairing": d.oracle })).collect::<Vec<_>>(),
    }))
}
