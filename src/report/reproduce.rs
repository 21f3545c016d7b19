//! `skyguide reproduce`: runs the paper's experiments (`experiments/`) and writes them as
//! one Markdown report beside the paper's numbers, with a sentence on each place where
//! they differ, and the figures and data behind them.

use super::iv_b_report::{iv_b_json, iv_b_section};
use super::{io_err, min_max, mission_report, plan_report, ReportError};
use crate::experiments::iv_a::{iv_a, Claims as _, IvA};
use crate::experiments::iv_b::{iv_b, iv_b_tuning, IvBTuning};
use crate::experiments::oracle::{closed_loop_oracle, OracleOptions};
use crate::experiments::table_i::{table_i_row, PAPER_TABLE_I, TABLE_I_MAPS, TABLE_I_SIZES};
use crate::experiments::table_ii::{table_ii, TableIICell};
use crate::experiments::ExperimentError;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::PathBuf;

/// What can stop the reproduction.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// Options of a reproduction.
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    pub out: PathBuf,
    /// Repetitions per timed cell (the median is reported).
    pub repeats: usize,
    /// Paired seeds per law in the IV-B protocol settings.
    pub iv_b_runs: usize,
    /// Paired seeds per law in the further IV-B settings (paper-exact options, filter,
    /// wind, forest.ron).
    pub iv_b_further_runs: usize,
    /// Threads for the IV-B missions.
    pub jobs: usize,
    /// How each law's gains are tuned before the IV-B protocol rows.
    pub tuning: IvBTuning,
    pub progress: bool,
    /// The closed loop against the oracle (`None`: that section is left out).
    pub oracle: Option<OracleOptions>,
}

// `writeln!` into a `String` cannot fail (`fmt::Write for String` never returns an
// error), so its results below are discarded with `let _`.

/// Run everything, write the figures, `report.md` and `report.json` (every number of
/// the report, in sections `table_i`, `table_ii`, `iv_a`, `iv_b`, `oracle`) into `opts.out`, and
/// return the report's text.
pub fn reproduce(opts: &ReproduceOptions) -> Result<String, ReproduceError> {
    let dir = &opts.out;
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let reps = opts.repeats.max(1);
    let bar = if opts.progress {
        indicatif::ProgressBar::new(11)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# skyguide: the paper's experiments reproduced\n\nProduced by `skyguide reproduce` \
         (timings: medians of {reps} runs on this machine; the paper's figures beside ours).\n"
    );
    let mut doc = json!({});
    doc["table_i"] = table_i_section(&mut md, reps, &bar)?;
    bar.set_message("Table II: controller time");
    let cells = table_ii(reps)?;
    table_ii_section(&mut md, &cells);
    doc["table_ii"] = Value::Array(
        cells
            .iter()
            .map(|c| {
                json!({ "scenario": c.scenario.name(), "n": c.n, "rgc_ms": c.rgc_ms,
                        "apf_ms": c.apf_ms, "apf_pairwise_ms": c.apf_pairwise_ms,
                        "paper_rgc_ms": c.paper_rgc_ms,
                        "paper_apf_ms": c.paper_apf_ms })
            })
            .collect(),
    );
    bar.inc(1);
    let _ = writeln!(
        md,
        "## Section IV-A: plans and trajectories\n\n| world | method | path (m) | min clearance (m) | max jerk (m/s³) | ∫j² dt | mean corridor half-width (m) |\n|---|---|---|---|---|---|---|"
    );
    let mut claims = Vec::new();
    let mut iv_a_doc = Vec::new();
    for name in ["forest.ron", "paper_random.ron"] {
        bar.set_message(format!("Section IV-A: {name}"));
        let a = iv_a(name)?;
        iv_a_rows(&mut md, &a, &mut claims);
        iv_a_doc.extend(iv_a_json(&a));
        let fig_dir = dir.join(format!("iv_a_{}", a.world.name()));
        plan_report::write_files(&fig_dir, &a.problem, &a.plans, &a.trajs)?;
        bar.inc(1);
    }
    let _ = writeln!(
        md,
        "\nThe paper gives no numbers here, only three claims (Fig. 5, 6); ours, checked:\n"
    );
    for c in &claims {
        let _ = writeln!(md, "- {c}");
    }
    let _ = writeln!(
        md,
        "\nFigures: `iv_a_forest/` and `iv_a_paper_random/` (Fig. 5-style map with corridor \
         and trajectories, Fig. 6-style profiles, and the data behind them).\n"
    );
    doc["iv_a"] = Value::Array(iv_a_doc);
    doc["iv_b"] = iv_b_part(&mut md, opts, &cells, &bar)?;
    if let Some(o) = &opts.oracle {
        let odir = dir.join("oracle");
        let x = closed_loop_oracle(o, &odir, &|m: &str| bar.set_message(m.to_string()))?;
        doc["oracle"] = super::oracle_report::oracle_section(&mut md, &x, &odir)?;
    }
    bar.inc(1);
    bar.finish_and_clear();
    let p = dir.join("report.md");
    std::fs::write(&p, &md).map_err(io_err(&p))?;
    let p = dir.join("report.json");
    let text = serde_json::to_string_pretty(&doc).unwrap_or_else(|_| "{}".to_string());
    std::fs::write(&p, text).map_err(io_err(&p))?;
    Ok(md)
}

/// Section IV-B: each law tuned, the paired missions, their figures and the section of
/// the report; returns its `report.json` part.
fn iv_b_part(
    md: &mut String,
    opts: &ReproduceOptions,
    cells: &[TableIICell],
    bar: &indicatif::ProgressBar,
) -> Result<Value, ReproduceError> {
    let dir = &opts.out;
    bar.set_message("Section IV-B: tuning each law's gains");
    let tuned = iv_b_tuning(&opts.tuning, opts.jobs, &|law, _| {
        bar.set_message(format!("Section IV-B: tuning {law}"));
    })?;
    let progress = |done: usize, total: usize| {
        bar.set_message(format!("Section IV-B: mission {done}/{total}"));
    };
    let b = iv_b(
        [opts.iv_b_runs, opts.iv_b_further_runs],
        opts.jobs,
        tuned,
        opts.tuning.clone(),
        &progress,
    )?;
    bar.inc(2);
    let side_by_side: Vec<(&str, &[crate::metrics::Sample])> = b
        .figures
        .iter()
        .map(|(law, _, samples)| (law.as_str(), samples.as_slice()))
        .collect();
    super::laws_figure::write_laws_figures(dir, "iv_b_", &side_by_side)?;
    for (law, setup, samples) in &b.figures {
        mission_report::write_mission(&dir.join(format!("iv_b_{law}")), setup, samples, law)?;
    }
    iv_b_section(md, &b, cells);
    Ok(iv_b_json(&b))
}

fn table_i_section(
    md: &mut String,
    reps: usize,
    bar: &indicatif::ProgressBar,
) -> Result<Value, ReproduceError> {
    let mut doc = Vec::new();
    let _ = writeln!(
        md,
        "## Table I: planning time\n\nEach time is the mean over {TABLE_I_MAPS} random maps of the size (the paper averaged five \
         simulations per size) of the median of the repetitions on that map; the ratio's range \
         over the maps is in brackets.\n\n| map (m) | proposed (ms) | A* (ms) | Theta* (ms) | proposed / A* | paper proposed (s) | paper A* (s) | paper Theta* (s) |\n|---|---|---|---|---|---|---|---|"
    );
    let mut ratios = Vec::new();
    let mut theta_ratios = Vec::new();
    let mut theta_explored = Vec::new();
    let mut per_cell = Vec::new();
    for ((w, h), paper) in TABLE_I_SIZES.iter().zip(PAPER_TABLE_I) {
        bar.set_message(format!("Table I: {w}x{h} m"));
        let row = table_i_row(*w, *h, reps)?;
        let [p, a, t] = row.mean_ms;
        let (lo, hi) = row.ratio_range;
        ratios.push(p / a);
        theta_ratios.push(t / a);
        theta_explored.push(row.explored[2] / row.explored[1]);
        per_cell.push(p / (w * h));
        doc.push(json!({ "map_m": [w, h], "proposed_ms": p, "astar_ms": a, "theta_star_ms": t,
                         "proposed_over_astar": p / a, "ratio_range": [lo, hi],
                         "paper_s": { "proposed": paper[0], "astar": paper[1], "theta_star": paper[2] } }));
        let _ = writeln!(
            md,
            "| {w:.0}×{h:.0} | {p:.2} | {a:.2} | {t:.2} | {:.2} ({lo:.2}–{hi:.2}) | {:.3} | {:.3} | {:.3} |",
            p / a,
            paper[0],
            paper[1],
            paper[2]
        );
        bar.inc(1);
    }
    let growth = per_cell.last().copied().unwrap_or(f64::NAN)
        / per_cell.first().copied().unwrap_or(f64::NAN);
    let (rmin, rmax) = min_max(ratios.iter().copied());
    let (tmin, tmax) = min_max(theta_ratios.iter().copied());
    let (emin, emax) = min_max(theta_explored.iter().copied());
    let _ = writeln!(
        md,
        "\nWhere we differ: our times are milliseconds where the paper's are seconds — compiled \
         Rust, an exact O(n) distance transform and array-backed searches on the same 1 m grid; \
         the paper does not say how its planner was implemented. The proposed pipeline costs \
         {rmin:.2}–{rmax:.2}× plain A* (paper: 1.02–1.17×): our A* is the paper's A* with the \
         F_o heuristic, and the proposed method runs genAStar, optRecon, genCorridor and a \
         second search for W_fin on top of it. Theta* costs {tmin:.2}–{tmax:.2}× A* (paper: \
         1.27–1.76×): on the map with obstacles inflated by 5 m and with the plain distance \
         heuristic it explores {emin:.2}–{emax:.2}× the cells A* explores, each with an \
         integer Bresenham line-of-sight check. Time per cell at 800×400 is {growth:.2}× that at \
         400×200, so the cost grows about linearly with the map.\n"
    );
    Ok(Value::Array(doc))
}

/// The IV-A rows of one world for report.json.
fn iv_a_json(a: &IvA) -> Vec<Value> {
    a.report
        .methods
        .iter()
        .map(|m| {
            let (j, ji) = m
                .traj
                .map_or((f64::NAN, f64::NAN), |t| (t.max_jerk, t.jerk_integral));
            let num = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
            json!({ "world": a.world.name(), "method": m.name, "path_m": num(m.path_length_m),
                    "min_clearance_m": num(m.min_clearance_m), "max_jerk": num(j),
                    "jerk_integral": num(ji),
                    "corridor_half_width_mean_m": num(m.corridor_half_width_mean_m) })
        })
        .collect()
}

fn table_ii_section(md: &mut String, cells: &[TableIICell]) {
    let _ = writeln!(
        md,
        "## Table II: controller time over a 100 s scenario (Δt = 0.02 s)\n\n| scenario | n | RGC (ms) | APF (ms) | APF pairwise (ms) | paper RGC (ms) | paper [30] (ms) |\n|---|---|---|---|---|---|---|"
    );
    for c in cells {
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.0} | {:.0} |",
            c.scenario.name(),
            c.n,
            c.rgc_ms,
            c.apf_ms,
            c.apf_pairwise_ms,
            c.paper_rgc_ms,
            c.paper_apf_ms
        );
    }
    let (lo7, hi7) = min_max(
        cells
            .iter()
            .filter(|c| c.n == 7)
            .map(|c| c.rgc_ms / c.apf_ms),
    );
    let (plo, phi) = min_max(cells.iter().map(|c| c.paper_rgc_ms / c.rgc_ms));
    let _ = writeln!(
        md,
        "\nWhere we differ: the paper's RGC times are {plo:.0}–{phi:.0}× ours; its \
         implementation and what its timer includes are not stated (we time only the law's \
         calls). At n = 7, RGC costs {lo7:.2}–{hi7:.2}× APF here (the paper: 0.95–0.98×). \
         RGC's R⁺ is computed in O(n) by forward substitution along the Henneberg order of \
         the default graph, with the rotation about the leader (R's null space) removed; \
         APF's pairwise repulsion is O(n²), so APF is cheaper for small n and the two meet \
         near n = 7.\n"
    );
}

fn iv_a_rows(md: &mut String, a: &IvA, claims: &mut Vec<String>) {
    for m in &a.report.methods {
        let (j, ji) = m
            .traj
            .map_or((f64::NAN, f64::NAN), |t| (t.max_jerk, t.jerk_integral));
        let _ = writeln!(
            md,
            "| {} | {} | {:.1} | {:.2} | {:.3} | {:.2} | {:.2} |",
            a.world.name(),
            m.name,
            m.path_length_m,
            m.min_clearance_m,
            j,
            ji,
            m.corridor_half_width_mean_m
        );
    }
    if let Some(c) = a.claims() {
        claims.push(format!(
            "{}: smoother than A* (∫j² {:.2} vs {:.2}): {}; safer than Theta* (min clearance {:.2} vs {:.2} m): {}; larger corridor than both ({:.2} vs {:.2} / {:.2} m): {}.",
            a.world.name(),
            c.jerk[0],
            c.jerk[1],
            yes(c.smoother_than_astar()),
            c.clearance[0],
            c.clearance[1],
            yes(c.safer_than_theta()),
            c.corridor[0],
            c.corridor[1],
            c.corridor[2],
            yes(c.widest_corridor())
        ));
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "**no**"
    }
}
