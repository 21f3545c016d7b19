//! The paper's Section IV-B claims as a verdict table: each claim against each baseline
//! by the paired 95 % interval (holds / reversed / not distinguishable), Table II's cost
//! claim by the time ratio over its cells, and the notes on what in our setting explains
//! each difference from the paper.

use crate::experiments::iv_b::{IvB, IvBPaired, IvBRow, MeanCi, IV_B_BASELINES, IV_B_PROPOSED};
use crate::experiments::table_ii::TableIICell;
use std::fmt::Write as _;

/// Decimals of a metric in the tables.
pub(super) fn digits(metric: &str) -> usize {
    match metric {
        "ugv_steering_effort" | "ugv_energy_j" => 0,
        "acquisition_time_s" => 1,
        "acquisition_max_error_m" | "rotation_drift_deg" => 2,
        m if m.starts_with("tracking_") => 4,
        _ => 3,
    }
}

fn row_of<'a>(b: &'a IvB, setting: &str, law: &str) -> Option<&'a IvBRow> {
    b.rows.iter().find(|r| r.setting == setting && r.law == law)
}

fn paired_of<'a>(b: &'a IvB, setting: &str, pair: [&str; 2]) -> Option<&'a IvBPaired> {
    b.paired
        .iter()
        .find(|p| p.setting == setting && p.proposed == pair[0] && p.baseline == pair[1])
}

/// The paired difference of `metric` for (setting, proposed, baseline), when measured
/// on every pair.
fn difference<'a>(b: &'a IvB, setting: &str, pair: [&str; 2], metric: &str) -> Option<&'a MeanCi> {
    let p = paired_of(b, setting, pair)?;
    p.differences
        .iter()
        .find(|(n, _)| n == metric)
        .map(|(_, d)| d)
        .filter(|d| d.mean.is_finite() && d.n == p.pairs)
}

/// The mean of `metric` for (setting, law).
pub(super) fn mean(b: &IvB, setting: &str, law: &str, metric: &str) -> f64 {
    row_of(b, setting, law)
        .and_then(|r| r.get(metric))
        .map_or(f64::NAN, |m| m.mean)
}

/// How a paired difference proposed − baseline reads, for a claim that the proposed
/// law's value is lower: by where its 95 % interval lies against 0.
fn verdict(d: &MeanCi) -> &'static str {
    if d.ci95[1] < 0.0 {
        "holds"
    } else if d.ci95[0] > 0.0 {
        "**reversed**"
    } else {
        "**not distinguishable**"
    }
}

/// The paper's claims of Section IV-B: (label, metric on the tracking window or `None`
/// for the whole run only, metric on the whole run, the paper's figure, the note that
/// explains a difference from the paper).
const CLAIMS: [(&str, Option<&str>, &str, &str, &str); 7] = [
    (
        "GMAE x lower",
        Some("tracking_gmae_x"),
        "gmae_x",
        "−39 %",
        "(a)",
    ),
    (
        "GMAE y lower",
        Some("tracking_gmae_y"),
        "gmae_y",
        "−40 %",
        "(a)",
    ),
    (
        "FSE x lower",
        Some("tracking_fse_x"),
        "fse_x",
        "−41 %",
        "(a)",
    ),
    (
        "FSE y lower",
        Some("tracking_fse_y"),
        "fse_y",
        "−42 %",
        "(a)",
    ),
    (
        "size fluctuates less (Fig. 9a)",
        Some("tracking_size_error_std_m"),
        "size_error_std_m",
        "qualitative",
        "(b)",
    ),
    (
        "UGV steers less (Fig. 9b)",
        None,
        "ugv_steering_effort",
        "qualitative",
        "(c)",
    ),
    (
        "UGV spends less energy",
        None,
        "ugv_energy_j",
        "qualitative",
        "(c)",
    ),
];

/// What in our setting explains each difference from the paper, by note.
pub(super) const NOTES: [&str; 4] = [
    "(a) accuracy: every law reads the same raw measurements. `apf` tracks each UAV's \
     own slot of F_r(t) with the slot's velocity as feed-forward, the information \
     eq. (15) gives RGC, so the two differ in how their gains filter the noise (the \
     paper gives neither law's gains). `rgc_distributed` \
     (eq. (20)) scales its gain with the formation's size squared and filters less at \
     its best. `apf_pairwise` keeps no heading: its formation turns freely (the \
     rotation drift in the rows), it holds its slots in almost no run, so it is judged \
     on the whole run after the hold, where its errors are that rotation; the paper's \
     [30] errors (0.07–0.19 m) are not those of a formation that turns.",
    "(b) size: `apf` pins every UAV to its own slot as RGC does, so it holds the size \
     as well. `apf_pairwise` holds the shape only through springs on the graph's \
     edges; at the protocol its size is judged on the whole run after the hold, which \
     the fly-in from the scattered start dominates for every law (whole-run size std \
     0.11–0.14 m). From slot starts its size fluctuates far more (`skyguide world \
     narrow_gap.ron --controller apf_pairwise --json`: size error std 0.596 m, against \
     0.049 m for `rgc`): Fig. 9a reads like the pairwise law.",
    "(c) the UGV: it follows the formation's measured centroid. Every law that holds \
     the centroid on the leader gives it nearly the same path at 0.25 m/s, so its \
     steering and energy differ through the centroid's noise, and through the \
     rotating formation of `apf_pairwise`.",
    "(d) cost: compiled Rust; RGC's R⁺ in O(n) along the Henneberg order, the APFs' \
     repulsion in O(n²), so the ratio turns over n = 3–7 (Table II times `rgc`, `apf` \
     and `apf_pairwise`, not `rgc_distributed`).",
];

/// One verdict cell: the verdict, the paired mean difference and its interval, and the
/// difference relative to the baseline's mean.
fn verdict_cell(
    b: &IvB,
    setting: &str,
    pair: [&str; 2],
    tracking: Option<&str>,
    whole: &str,
) -> String {
    let (metric, d, note) =
        match tracking.and_then(|m| difference(b, setting, pair, m).map(|d| (m, d))) {
            Some((m, d)) => (m, Some(d), ""),
            None => (
                whole,
                difference(b, setting, pair, whole),
                if tracking.is_some() {
                    " (whole run: no tracking window)"
                } else {
                    ""
                },
            ),
        };
    let Some(d) = d else {
        return "not measured".to_string();
    };
    let base = mean(b, setting, pair[1], metric);
    let k = digits(metric);
    format!(
        "{} {:+.*} [{:+.*}, {:+.*}] ({:+.0} %){note}",
        verdict(d),
        k,
        d.mean,
        k,
        d.ci95[0],
        k,
        d.ci95[1],
        100.0 * d.mean / base
    )
}

/// Table II's cost claim for (proposed, baseline): the range of their time ratio over
/// the cells.
fn cost_cell(cells: &[TableIICell], pair: [&str; 2]) -> String {
    let time = |c: &TableIICell, law: &str| match law {
        "rgc" => Some(c.rgc_ms),
        "apf" => Some(c.apf_ms),
        "apf_pairwise" => Some(c.apf_pairwise_ms),
        _ => None,
    };
    let ratios: Option<Vec<f64>> = cells
        .iter()
        .map(|c| Some(time(c, pair[0])? / time(c, pair[1])?))
        .collect();
    match ratios {
        Some(r) if !r.is_empty() => {
            let (lo, hi) = super::min_max(r);
            let v = if hi < 1.0 {
                "holds"
            } else if lo > 1.0 {
                "**reversed**"
            } else {
                "**not distinguishable**"
            };
            format!("{v}: {lo:.2}–{hi:.2}× over the cells")
        }
        _ => "not timed".to_string(),
    }
}

pub(super) fn verdict_table(
    md: &mut String,
    b: &IvB,
    cells: &[TableIICell],
    setting: &str,
    what: &str,
) {
    let pairs: Vec<[&str; 2]> = IV_B_PROPOSED
        .iter()
        .flat_map(|p| IV_B_BASELINES.iter().map(move |q| [*p, *q]))
        .filter(|pair| paired_of(b, setting, *pair).is_some())
        .collect();
    let cols: Vec<String> = pairs.iter().map(|[p, q]| format!("{p} vs {q}")).collect();
    let _ = writeln!(
        md,
        "\nThe paper's claims, {what} (`{setting}`): holds / reversed / not \
         distinguishable by the paired 95 % interval of proposed − baseline over the seeds \
         both flew successfully, on the tracking window (after the hold, from the \
         acquisition on) where every pair has one, else on the whole run after the hold; \
         the relative difference is against the baseline's mean.\n\n| claim | paper | {} | why it differs |\n|---|---|{}---|",
        cols.join(" | "),
        "---|".repeat(cols.len())
    );
    for (label, tracking, whole, paper, why) in CLAIMS {
        let v: Vec<String> = pairs
            .iter()
            .map(|pair| verdict_cell(b, setting, *pair, tracking, whole))
            .collect();
        let _ = writeln!(md, "| {label} | {paper} | {} | {why} |", v.join(" | "));
    }
    let v: Vec<String> = pairs.iter().map(|pair| cost_cell(cells, *pair)).collect();
    let _ = writeln!(
        md,
        "| controller cost lower (Table II) | 0.95–0.98× at n = 7 | {} | (d) |",
        v.join(" | ")
    );
}
