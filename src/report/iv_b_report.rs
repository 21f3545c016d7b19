//! The IV-B part of `skyguide reproduce`: the protocol table (means with 95 % intervals
//! per law and setting), the paired differences, the wind-over-calm ratios and which of
//! the paper's claims hold, as Markdown and as the `iv_b` section of `report.json`.

use crate::experiments::iv_b::{
    IvB, IvBPaired, IvBRow, MeanCi, IV_B_METRICS, PAPER_IV_B_APF, PAPER_IV_B_RGC,
};
use serde_json::{json, Value};
use std::fmt::Write as _;

/// Largest wind-over-calm ratio of GMAE and FSE the issue asks for.
pub const WIND_RATIO_TARGET: f64 = 1.5;

fn cell(m: Option<&MeanCi>, digits: usize) -> String {
    match m {
        Some(m) if m.mean.is_finite() => format!("{:.*} ± {:.*}", digits, m.mean, digits, m.half()),
        _ => "–".to_string(),
    }
}

fn digits(metric: &str) -> usize {
    match metric {
        "ugv_steering_effort" | "ugv_energy_j" => 0,
        "acquisition_time_s" => 1,
        "acquisition_max_error_m" => 2,
        m if m.starts_with("tracking_") => 4,
        _ => 3,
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

fn row_of<'a>(b: &'a IvB, setting: &str, law: &str) -> Option<&'a IvBRow> {
    b.rows.iter().find(|r| r.setting == setting && r.law == law)
}

fn paired_of<'a>(b: &'a IvB, setting: &str) -> Option<&'a IvBPaired> {
    b.paired.iter().find(|p| p.setting == setting)
}

/// The mean of `metric` for (setting, law).
fn mean(b: &IvB, setting: &str, law: &str, metric: &str) -> f64 {
    row_of(b, setting, law)
        .and_then(|r| r.get(metric))
        .map_or(f64::NAN, |m| m.mean)
}

/// How a paired difference RGC − APF with its interval reads.
fn verdict(d: Option<&MeanCi>, rgc_should_be_lower: bool) -> &'static str {
    match d {
        Some(d) if d.ci95[1] < 0.0 => {
            if rgc_should_be_lower {
                "holds"
            } else {
                "**reversed**"
            }
        }
        Some(d) if d.ci95[0] > 0.0 => {
            if rgc_should_be_lower {
                "**reversed**"
            } else {
                "holds"
            }
        }
        Some(d) if d.mean.is_finite() => "**not distinguishable** (interval spans 0)",
        _ => "not measured",
    }
}

/// The IV-B section of the report.
pub fn iv_b_section(md: &mut String, b: &IvB) {
    let _ = writeln!(
        md,
        "## Section IV-B: formation accuracy, the paper's protocol\n\n\
         `paper_iv_b.ron`: five followers on a regular pentagon (r_max 5 m) around the \
         virtual leader, the IV-B limits (v 0.25 m/s, a 0.3 m/s², j 0.5 m/s³, s 0.5 m/s⁴), \
         the laws reading the raw measurements p_M = p + N(0, σ_s²) + R(t), and the UAVs \
         starting scattered over a disc three formation radii wide at altitudes ±2 m, at \
         least r_max from their slots, so acquisition is part of every run. Both laws fly \
         the same seeds (noise and start). Then the same with the paper-exact options \
         (`planner.paper_formation_rule`: F_r = 1 while d_min ≥ r_max, else c·d_min/r_max; \
         `planner.rotation_from_curvature`: the reference turns at eq. (19)'s ω_0 with no \
         rate limit; `planner.paper_opt_recon`: optRecon's whole run scanned, lines of \
         sight clear by d_min), with the velocity-aided filter \
         (τ = 3 s, the filtered gains), with wind (mean 2 m/s, gusts 1 m/s, mass ±15 %; \
         twice the runs) and our fast forest.ron setting. Means ± 95 % interval (Student \
         t) over the successful runs.\n"
    );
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
    claims(md, b);
}

fn paired_table(md: &mut String, b: &IvB) {
    let _ = writeln!(
        md,
        "\nPaired differences RGC − APF (same seeds, both successful; negative: RGC lower):\n\n{}",
        heading(&["setting", "pairs"])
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
            "| {} | {} | {} |",
            p.setting,
            p.pairs,
            cells.join(" | ")
        );
    }
}

fn claims(md: &mut String, b: &IvB) {
    let proto = "paper protocol";
    let d = |m: &str| {
        paired_of(b, proto).and_then(|p| p.differences.iter().find(|(n, _)| n == m).map(|(_, d)| d))
    };
    let rel = |m: &str| {
        let (r, a) = (mean(b, proto, "rgc", m), mean(b, proto, "apf", m));
        100.0 * (r - a) / a
    };
    let _ = writeln!(
        md,
        "\nThe paper's claims at its protocol, checked; the tracking numbers on the \
         tracking window (after the hold, from the acquisition on), the whole run after \
         the hold in brackets:\n"
    );
    for (m, what) in [
        ("gmae_x", "GMAE x"),
        ("gmae_y", "GMAE y"),
        ("fse_x", "FSE x"),
        ("fse_y", "FSE y"),
    ] {
        let t = format!("tracking_{m}");
        let _ = writeln!(
            md,
            "- RGC's {what} below [30]'s (paper: 36–42 % below): ours {:+.0} % — {} \
             (whole run {:+.0} % — {}).",
            rel(&t),
            verdict(d(&t), true),
            rel(m),
            verdict(d(m), true)
        );
    }
    let size = "tracking_size_error_std_m";
    let _ = writeln!(
        md,
        "- formation size fluctuates more under [30] (Fig. 9a): RGC {:+.0} % against APF — \
         {} (whole run {:+.0} % — {}).",
        rel(size),
        verdict(d(size), true),
        rel("size_error_std_m"),
        verdict(d("size_error_std_m"), true)
    );
    for (m, what) in [
        (
            "ugv_steering_effort",
            "the UGV steers more under [30] (Fig. 9b)",
        ),
        ("ugv_energy_j", "the UGV spends more energy under [30]"),
    ] {
        let _ = writeln!(
            md,
            "- {what}: RGC {:+.0} % against APF — {}.",
            rel(m),
            verdict(d(m), true)
        );
    }
    let acquired: Vec<String> = b
        .rows
        .iter()
        .filter(|r| r.setting == proto)
        .map(|r| format!("{} {}/{}", r.law, r.acquired, r.runs))
        .collect();
    let _ = writeln!(
        md,
        "- Acquisition from the scattered start completes (every slot within 0.5 m): {}.",
        acquired.join(", ")
    );
    for law in ["rgc", "apf"] {
        let ratio = |m: &str| mean(b, "with wind", law, m) / mean(b, proto, law, m);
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
         see `controllers/src/rgc.rs`), a weak heading term, and both laws have the slot \
         acceleration as flight feed-forward; APF's repulsion has priority in its \
         saturation. The paper does not define [30]; ours is the slot-tracking APF \
         (`controllers/src/apf.rs`).\n\nFigures: `iv_b_rgc/` and `iv_b_apf/` (seed 1 of the \
         protocol: Fig. 7-style trajectories, Fig. 8-style errors, Fig. 9-style formation \
         size, UGV clearance and steering, and `mission.csv` behind them)."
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
            let mut o = json!({ "setting": p.setting, "pairs": p.pairs });
            for (name, m) in &p.differences {
                o[name.as_str()] = mean_ci_json(m);
            }
            o
        })
        .collect();
    json!({
        "rows": rows,
        "paired_rgc_minus_apf": paired,
        "paper": { "rgc": PAPER_IV_B_RGC, "apf": PAPER_IV_B_APF,
                   "order": ["gmae_x", "gmae_y", "fse_x", "fse_y"] },
    })
}
