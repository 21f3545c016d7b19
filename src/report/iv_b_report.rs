//! The IV-B part of `skyguide reproduce`: each law's tuning, the protocol table (means
//! with 95 % intervals per law and setting), the paired differences, the paper's claims
//! as a verdict table against each baseline, and the wind-over-calm ratios, as Markdown
//! and as the `iv_b` section of `report.json`.

use super::iv_b_claims::{digits, mean, verdict_table, NOTES};
use crate::experiments::iv_b::{
    IvB, MeanCi, IV_B_METRICS, PAPER_IV_B_APF, PAPER_IV_B_RGC, PROTOCOL, PROTOCOL_TUNED,
};
use crate::experiments::table_ii::TableIICell;
use crate::experiments::tune::{Candidate, Tuned};
use serde_json::{json, Value};
use std::fmt::Write as _;

/// Largest wind-over-calm ratio of GMAE and FSE the issue asks for.
pub const WIND_RATIO_TARGET: f64 = 1.5;

/// From when (s) the figure missions' mean size offset is taken: after the fly-in of
/// every law from the scattered start (acquired by about 50 s at the tuned gains).
const SIZE_BIAS_FROM_S: f64 = 100.0;

fn cell(m: Option<&MeanCi>, digits: usize) -> String {
    match m {
        Some(m) if m.mean.is_finite() && !m.half().is_finite() => {
            format!("{:.*} ({} run)", digits, m.mean, m.n)
        }
        Some(m) if m.mean.is_finite() => format!("{:.*} ± {:.*}", digits, m.mean, digits, m.half()),
        _ => "–".to_string(),
    }
}

/// The column heading of a metric of [`IV_B_METRICS`].
fn label(metric: &str) -> String {
    fn base(m: &str) -> &str {
        match m {
            "gmae_x" => "GMAE x",
            "gmae_y" => "GMAE y",
            "fse_x" => "FSE x",
            "fse_y" => "FSE y",
            "size_error_std_m" => "size std (m)",
            "ugv_steering_effort" => "steering (rad)",
            "ugv_energy_j" => "UGV energy (J)",
            "acquisition_time_s" => "acquisition (s)",
            "acquisition_max_error_m" => "acquisition worst error (m)",
            "rotation_drift_deg" => "rotation drift (°)",
            other => other,
        }
    }
    match metric.strip_prefix("tracking_") {
        Some(m) => format!("tracking {}", base(m)),
        None => base(metric).to_string(),
    }
}

/// A table heading: the leading columns, then one per metric of [`IV_B_METRICS`].
fn heading(first: &[&str]) -> String {
    let cols: Vec<String> = first
        .iter()
        .map(|c| c.to_string())
        .chain(IV_B_METRICS.iter().map(|m| label(m)))
        .collect();
    let rule = vec!["---"; cols.len()].join("|");
    format!("| {} |\n|{rule}|", cols.join(" | "))
}

/// The paper's row for `law`: its four accuracy numbers under GMAE and FSE, blank
/// elsewhere.
fn paper_row(law: &str, v: [f64; 4]) -> String {
    let cells: Vec<String> = IV_B_METRICS
        .iter()
        .map(|m| match *m {
            "gmae_x" => format!("{:.3}", v[0]),
            "gmae_y" => format!("{:.3}", v[1]),
            "fse_x" => format!("{:.3}", v[2]),
            "fse_y" => format!("{:.3}", v[3]),
            _ => String::new(),
        })
        .collect();
    format!("| paper | {law} | | | | {} |", cells.join(" | "))
}

/// The IV-B section of the report; `cells` are Table II's, for the cost claim.
pub fn iv_b_section(md: &mut String, b: &IvB, cells: &[TableIICell]) {
    let _ = writeln!(
        md,
        "## Section IV-B: formation accuracy, the paper's protocol\n\n\
         `paper_iv_b.ron`: five followers on a regular pentagon (r_max 5 m) around the \
         virtual leader, the IV-B limits (v 0.25 m/s, a 0.3 m/s², j 0.5 m/s³, s 0.5 m/s⁴), \
         the laws reading the raw measurements p_M = p + N(0, σ_s²) + R(t), and the UAVs \
         starting scattered over a disc three formation radii wide at altitudes ±2 m, at \
         least r_max from their slots, so acquisition is part of every run. Four laws fly \
         the same seeds (noise and start): RGC in the forms of eq. (15) (`rgc`) and \
         eq. (20) (`rgc_distributed`), and [30] in both of its readings, the slot-tracking \
         APF (`apf`) and the pairwise-potential APF (`apf_pairwise`), each at the gains \
         `skyguide tune` finds for it on seeds the report does not use (below), and RGC and APF also at the world file's gains. Then \
         RGC against APF with the paper-exact options \
         (`planner.paper_formation_rule`: F_r = 1 while d_min ≥ r_max, else c·d_min/r_max; \
         `planner.rotation_from_curvature`: the reference turns at eq. (19)'s ω_0 with no \
         rate limit; `planner.paper_opt_recon`: optRecon's whole run scanned, lines of \
         sight clear by d_min), with the velocity-aided filter \
         (τ = 3 s, the filtered gains), with wind (mean 2 m/s, gusts 1 m/s, mass ±15 %) and our fast forest.ron setting, \
         on fewer seeds (`--iv-b-further-runs`). Means ± 95 % interval (Student t) over \
         the successful runs.\n"
    );
    tuning_table(md, b);
    let _ = writeln!(
        md,
        "{}",
        heading(&["setting", "law", "runs", "success", "acquired"])
    );
    for r in &b.rows {
        let cells: Vec<String> = IV_B_METRICS
            .iter()
            .map(|m| cell(r.get(m), digits(m)))
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            r.setting,
            r.law,
            r.runs,
            r.successes,
            r.acquired,
            cells.join(" | ")
        );
    }
    let _ = writeln!(
        md,
        "{}\n{}",
        paper_row("rgc", PAPER_IV_B_RGC),
        paper_row("[30]", PAPER_IV_B_APF)
    );
    let failures: Vec<String> = b
        .rows
        .iter()
        .flat_map(|r| {
            r.failures
                .iter()
                .map(move |f| format!("{} {} seed {f}", r.setting, r.law))
        })
        .collect();
    if !failures.is_empty() {
        let _ = writeln!(md, "\nFailed runs: {}.", failures.join("; "));
    }
    paired_table(md, b);
    for (setting, what) in [
        (PROTOCOL_TUNED, "each law at its tuned gains"),
        (PROTOCOL, "at the world file's gains"),
    ] {
        verdict_table(md, b, cells, setting, what);
    }
    let _ = writeln!(
        md,
        "\nWhat in our setting explains the differences from the paper:\n"
    );
    for n in NOTES {
        let _ = writeln!(md, "- {n}");
    }
    further_claims(md, b);
}

fn gains_text(c: &Candidate) -> String {
    let g: Vec<String> = c.gains.iter().map(|(n, v)| format!("{n} {v}")).collect();
    g.join(", ")
}

fn objective_text(c: &Candidate) -> String {
    match &c.why {
        None => format!("{:.4}", c.objective),
        Some(_) if c.objective.is_finite() => format!("{:.4} (not acquired)", c.objective),
        Some(_) => "failed".to_string(),
    }
}

fn tuning_table(md: &mut String, b: &IvB) {
    let t = &b.tuning;
    let _ = writeln!(
        md,
        "Tuning (`skyguide tune paper_iv_b.ron --law L --seeds {}..{} --time-limit {} \
         --evaluations {}`): a compass search on a log scale from the world file's gains \
         (each gain ×s and ÷s in turn, s from 2 down by square roots), each candidate \
         flying runs {}..{} of the world's seed stream (the report's rows fly runs 0..{}) \
         to {} s. It minimises the mean over those seeds of GMAE x + y over the tracking \
         window; for `apf_pairwise`, which keeps no heading so that its slot errors \
         measure the formation's free rotation, the formation-size error's std. It moves \
         the tracking gains only; the separation terms stay at the world file's. A \
         candidate that collides is rejected, and one that acquires slower than twice the \
         start's slowest ranks below every one that does not.\n\n\
         | law | objective | start gains | start | tuned gains | tuned | candidates |\n\
         |---|---|---|---|---|---|---|",
        t.runs.start,
        t.runs.end,
        t.time_limit_s,
        t.evaluations,
        t.runs.start,
        t.runs.end,
        b.rows.iter().map(|r| r.runs).max().unwrap_or(0),
        t.time_limit_s
    );
    for x in &b.tuned {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} | {} | {} |",
            x.law,
            x.objective.name(),
            gains_text(&x.start),
            objective_text(&x.start),
            gains_text(&x.best),
            objective_text(&x.best),
            x.trace.len()
        );
    }
    let _ = writeln!(md);
}

fn paired_table(md: &mut String, b: &IvB) {
    let _ = writeln!(
        md,
        "\nPaired differences proposed − baseline (same seeds, both successful; negative: \
         the proposed law lower):\n\n{}",
        heading(&["setting", "proposed", "baseline", "pairs"])
    );
    for p in &b.paired {
        let cells: Vec<String> = IV_B_METRICS
            .iter()
            .map(|m| {
                let d = p.differences.iter().find(|(n, _)| n == m).map(|(_, d)| d);
                cell(d, digits(m))
            })
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            p.setting,
            p.proposed,
            p.baseline,
            p.pairs,
            cells.join(" | ")
        );
    }
}

fn further_claims(md: &mut String, b: &IvB) {
    let acquired: Vec<String> = b
        .rows
        .iter()
        .filter(|r| r.setting == PROTOCOL_TUNED)
        .map(|r| format!("{} {}/{}", r.law, r.acquired, r.runs))
        .collect();
    let _ = writeln!(
        md,
        "\n- Acquisition from the scattered start completes (every slot within 0.5 m) at \
         the tuned gains: {}.",
        acquired.join(", ")
    );
    let bias: Vec<String> = b
        .figures
        .iter()
        .map(|(law, _, samples)| {
            let e: Vec<f64> = samples
                .iter()
                .filter(|s| s.t >= SIZE_BIAS_FROM_S)
                .map(|s| s.actual_size - s.ideal_size)
                .collect();
            format!(
                "{law} {:+.3} m",
                e.iter().sum::<f64>() / e.len().max(1) as f64
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "- The formation's mean size against the ideal F_r(t)·r from {SIZE_BIAS_FROM_S} s \
         on (seed 1 at the tuned gains, after every law's fly-in; the size std above does \
         not see a steady offset): {}.",
        bias.join(", ")
    );
    for law in ["rgc", "apf"] {
        let ratio = |m: &str| mean(b, "with wind", law, m) / mean(b, PROTOCOL, law, m);
        let rs = [
            ratio("gmae_x"),
            ratio("gmae_y"),
            ratio("fse_x"),
            ratio("fse_y"),
        ];
        let worst = rs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let _ = writeln!(
            md,
            "- Wind over calm, {law}: GMAE x/y {:.2}/{:.2}×, FSE x/y {:.2}/{:.2}× (target ≤ {WIND_RATIO_TARGET}×: {}).",
            rs[0],
            rs[1],
            rs[2],
            rs[3],
            if worst <= WIND_RATIO_TARGET { "met" } else { "**not met**" }
        );
    }
    let _ = writeln!(
        md,
        "\nWhere we depart from the paper here: RGC has a slot-attraction acquisition term \
         beyond 1 m of the slot and UAV separation (both zero in the formation; without \
         them RGC stalled or settled flipped from the scattered start and UAVs collided, \
         see `controllers/src/rgc.rs`), a weak heading term, and every law has the slot \
         acceleration as flight feed-forward; APF's repulsion has priority in its \
         saturation. The paper does not define [30]; we fly both readings, the \
         slot-tracking APF (`controllers/src/apf.rs`) and the pairwise-potential APF \
         (`controllers/src/apf_pairwise.rs`).\n\nFigures: `iv_b_<law>/` (seed 1 of the \
         protocol at the tuned gains: Fig. 7-style trajectories, Fig. 8-style errors, \
         Fig. 9-style formation size, UGV clearance and steering, and `mission.csv` \
         behind them), and `iv_b_fig8_laws.png` and `iv_b_fig9_laws.png`, the same seed \
         for every law side by side."
    );
}

fn mean_ci_json(m: &MeanCi) -> Value {
    json!({ "mean": finite(m.mean), "ci95": [finite(m.ci95[0]), finite(m.ci95[1])], "n": m.n })
}

/// NaN as JSON null.
fn finite(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// The `iv_b` section of report.json.
pub fn iv_b_json(b: &IvB) -> Value {
    let rows: Vec<Value> = b
        .rows
        .iter()
        .map(|r| {
            let mut o = json!({
                "law": r.law,
                "setting": r.setting,
                "runs": r.runs,
                "successes": r.successes,
                "acquired": r.acquired,
                "failures": r.failures,
            });
            for (name, m) in &r.metrics {
                o[name.as_str()] = mean_ci_json(m);
            }
            o
        })
        .collect();
    let paired: Vec<Value> = b
        .paired
        .iter()
        .map(|p| {
            let mut o = json!({ "setting": p.setting, "proposed": p.proposed,
                                "baseline": p.baseline, "pairs": p.pairs });
            for (name, m) in &p.differences {
                o[name.as_str()] = mean_ci_json(m);
            }
            o
        })
        .collect();
    let tuned: Vec<Value> = b.tuned.iter().map(tuned_json).collect();
    json!({
        "tuning": { "runs": [b.tuning.runs.start, b.tuning.runs.end],
                    "time_limit_s": b.tuning.time_limit_s,
                    "evaluations": b.tuning.evaluations, "laws": tuned },
        "rows": rows,
        "paired": paired,
        "paper": { "rgc": PAPER_IV_B_RGC, "apf": PAPER_IV_B_APF,
                   "order": ["gmae_x", "gmae_y", "fse_x", "fse_y"] },
    })
}

fn candidate_json(c: &Candidate) -> Value {
    let gains: serde_json::Map<String, Value> =
        c.gains.iter().map(|(n, v)| (n.clone(), json!(v))).collect();
    json!({ "gains": gains, "standing": c.standing, "objective": finite(c.objective),
            "acquisition_s": finite(c.acquisition_s), "why": c.why })
}

fn tuned_json(t: &Tuned) -> Value {
    json!({ "law": t.law, "objective": t.objective, "seeds": t.seeds,
            "max_acquisition_s": finite(t.max_acquisition_s),
            "start": candidate_json(&t.start), "best": candidate_json(&t.best),
            "candidates": t.trace.len(), "world_file": t.ron() })
}
