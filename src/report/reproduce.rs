//! `skyguide reproduce`: the paper's experiments end to end — Table I (planning time of
//! the three methods on five map sizes), Table II (controller time), the Section IV-A
//! comparison of the plans and trajectories, and the Section IV-B GMAE/FSE comparison of
//! RGC and APF — written as a Markdown report beside the paper's numbers, with figures.

use super::{io_err, min_max, mission_report, plan_report, ReportError};
use crate::plan::{Method, PlanError, Problem};
use crate::sim::{ControllerKind, Mission, MissionOptions, SimError};
use crate::traj::TrajError;
use crate::world::{World, WorldError};
use skyguide_controllers::apf::{Apf, ApfGains};
use skyguide_controllers::graph::Formation;
use skyguide_controllers::kinematic::{FormationLaw, Scenario};
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::{ControlError, V2};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What can stop the reproduction.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    #[error(transparent)]
    World(#[from] WorldError),
    #[error("planning: {0}")]
    Plan(#[from] PlanError),
    #[error("trajectory: {0}")]
    Traj(#[from] TrajError),
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
    #[error("controller: {0}")]
    Control(#[from] ControlError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error("the proposed method gave no formation plan")]
    NoFormationPlan,
}

/// Map sizes of Table I (m).
pub const TABLE_I_SIZES: [(f64, f64); 5] = [
    (400.0, 200.0),
    (500.0, 250.0),
    (600.0, 300.0),
    (700.0, 350.0),
    (800.0, 400.0),
];
/// Table I of the paper (s): proposed, A*, Theta*.
pub const PAPER_TABLE_I: [[f64; 3]; 5] = [
    [1.009, 0.987, 1.256],
    [1.071, 1.043, 1.468],
    [1.136, 1.097, 1.715],
    [1.305, 1.112, 1.935],
    [1.428, 1.235, 2.172],
];
/// Table II of the paper (ms) per scenario (FM, DF, DFM) and n = 3, 5, 7.
pub const PAPER_TABLE_II_RGC: [[f64; 3]; 3] = [
    [213.0, 322.0, 458.0],
    [210.0, 330.0, 494.0],
    [214.0, 343.0, 499.0],
];
pub const PAPER_TABLE_II_APF: [[f64; 3]; 3] = [
    [211.0, 326.0, 469.0],
    [210.0, 348.0, 522.0],
    [211.0, 357.0, 524.0],
];
/// Section IV-B of the paper: GMAE x/y and FSE x/y of the proposed scheme and of \[30\].
pub const PAPER_IV_B_RGC: [f64; 4] = [0.043, 0.089, 0.054, 0.109];
pub const PAPER_IV_B_APF: [f64; 4] = [0.070, 0.148, 0.091, 0.188];

/// The shipped paper_random setting, for Table I's maps.
const PAPER_RANDOM: &str = include_str!("../../worlds/paper_random.ron");

/// Random maps per size in Table I: the paper ran five simulations per map size and
/// averaged their times.
pub const TABLE_I_MAPS: u64 = 5;

/// The paper_random setting scaled to a `w` × `h` m map with the same obstacle density,
/// start and goal at a quarter and three quarters of the height (Table I's maps). `map`
/// (0 … [`TABLE_I_MAPS`] − 1) picks the obstacle seed: the shipped world's seed plus
/// `map`, so map 0 of 400×200 is paper_random.ron itself.
pub fn table_i_world(w: f64, h: f64, map: u64) -> Result<World, WorldError> {
    let count = (140.0 * w * h / 80_000.0).round() as usize;
    let src = PAPER_RANDOM
        .replace("size: (400.0, 200.0)", &format!("size: ({w:.1}, {h:.1})"))
        .replace("count: 140", &format!("count: {count}"))
        .replace("seed: 2025", &format!("seed: {}", 2025 + map))
        .replace(
            "start: (1.0, 50.0)",
            &format!("start: (1.0, {:.1})", h / 4.0),
        )
        .replace(
            "goal: (400.0, 150.0)",
            &format!("goal: ({w:.1}, {:.1})", 3.0 * h / 4.0),
        );
    World::from_str(&src, Path::new("table_i.ron"))
}

/// Options of a reproduction.
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    pub out: PathBuf,
    /// Repetitions per timed cell (the median is reported).
    pub repeats: usize,
    pub progress: bool,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// One map size of Table I, measured as the paper did: each method's median plan time on
/// each of [`TABLE_I_MAPS`] maps, averaged over the maps.
#[derive(Debug, Clone, Copy)]
pub struct TableIRow {
    /// Mean over the maps of each method's median time (ms), in [`Method::ALL`] order.
    pub mean_ms: [f64; 3],
    /// Smallest and largest proposed/A* over the maps.
    pub ratio_range: (f64, f64),
    /// Mean over the maps of the cells each method explored.
    pub explored: [f64; 3],
    /// Mean time to rasterize a map and compute F_o (ms).
    pub build_ms: f64,
}

/// Measure one Table I size with `reps` timed repetitions per map: the methods
/// interleaved within each repetition after one untimed warm-up round, so that none of
/// them pays for cold caches and fresh pages alone.
pub fn table_i_row(w: f64, h: f64, reps: usize) -> Result<TableIRow, ReproduceError> {
    let maps = TABLE_I_MAPS as f64;
    let mut row = TableIRow {
        mean_ms: [0.0; 3],
        ratio_range: (f64::INFINITY, f64::NEG_INFINITY),
        explored: [0.0; 3],
        build_ms: 0.0,
    };
    for map in 0..TABLE_I_MAPS {
        let world = table_i_world(w, h, map)?;
        let t0 = Instant::now();
        let pb = Problem::from_world(&world);
        row.build_ms += t0.elapsed().as_secs_f64() * 1e3 / maps;
        let mut times: [Vec<f64>; 3] = Default::default();
        for rep in 0..=reps.max(1) {
            for (k, m) in Method::ALL.iter().enumerate() {
                let out = m.planner().plan(&pb)?;
                if rep == 0 {
                    // The untimed warm-up round; the explored cells are the same in every round.
                    if let Some(e) = row.explored.get_mut(k) {
                        *e += out.explored_count as f64 / maps;
                    }
                } else if let Some(v) = times.get_mut(k) {
                    v.push(out.total_time().as_secs_f64() * 1e3);
                }
            }
        }
        let ms = times.map(median);
        for (m, t) in row.mean_ms.iter_mut().zip(ms) {
            *m += t / maps;
        }
        let (lo, hi) = row.ratio_range;
        row.ratio_range = (lo.min(ms[0] / ms[1]), hi.max(ms[0] / ms[1]));
    }
    Ok(row)
}

/// Steps and step of a Table II scenario: D = 100 s at Δt = 0.02 s.
pub const TABLE_II_STEPS: usize = 5000;
pub const TABLE_II_DT: f64 = 0.02;

/// Table II's chaotic start: each follower slot pushed by a fixed pseudo-random offset.
pub fn table_ii_start(f: &Formation) -> Vec<V2> {
    f.slots
        .iter()
        .skip(1)
        .enumerate()
        .map(|(i, s)| {
            [
                s[0] + 0.3 * (i as f64 * 1.7).sin(),
                s[1] + 0.3 * (i as f64 * 2.3).cos(),
            ]
        })
        .collect()
}

/// Total time (ms) of the law's calls alone over a Table II scenario, the followers
/// moved as single integrators by the commands.
pub fn table_ii_controller_ms<L: FormationLaw>(
    law: &mut L,
    f: &Formation,
    sc: Scenario,
) -> Result<f64, ControlError> {
    const STEPS: usize = TABLE_II_STEPS;
    const DT: f64 = TABLE_II_DT;
    let mut p = table_ii_start(f);
    let mut u = vec![[0.0; 2]; p.len()];
    let mut total = 0.0;
    for k in 0..STEPS {
        let r = sc.reference(k as f64 * DT);
        let t = Instant::now();
        law.step(&p, &r, &mut u)?;
        total += t.elapsed().as_secs_f64();
        for (pi, ui) in p.iter_mut().zip(&u) {
            pi[0] += ui[0] * DT;
            pi[1] += ui[1] * DT;
        }
    }
    Ok(total * 1e3)
}

/// Run everything, write the figures and `report.md` into `opts.out`, and return the
/// report's text.
pub fn reproduce(opts: &ReproduceOptions) -> Result<String, ReproduceError> {
    let dir = &opts.out;
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let reps = opts.repeats.max(1);
    let bar = if opts.progress {
        indicatif::ProgressBar::new(10)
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

    // Table I.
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

    // Table II.
    bar.set_message("Table II: controller time");
    let _ = writeln!(
        md,
        "## Table II: controller time over a 100 s scenario (Δt = 0.02 s)\n\n| scenario | n | RGC (ms) | APF (ms) | paper RGC (ms) | paper [30] (ms) |\n|---|---|---|---|---|---|"
    );
    let mut rgc7_vs_apf7 = Vec::new();
    let mut paper_over_ours = Vec::new();
    for (si, sc) in Scenario::ALL.iter().enumerate() {
        for (ni, n) in [3usize, 5, 7].iter().enumerate() {
            let f = Formation::regular_polygon(*n, 2.0)?;
            let mut rv = Vec::with_capacity(reps);
            let mut av = Vec::with_capacity(reps);
            for _ in 0..reps {
                let mut rgc = Rgc::new(f.clone(), RgcGains::default(), RgcForm::Pseudoinverse)?;
                rv.push(table_ii_controller_ms(&mut rgc, &f, *sc)?);
                let mut apf = Apf::new(f.clone(), ApfGains::default())?;
                av.push(table_ii_controller_ms(&mut apf, &f, *sc)?);
            }
            let (r, a) = (median(rv), median(av));
            paper_over_ours.push(
                PAPER_TABLE_II_RGC
                    .get(si)
                    .and_then(|v| v.get(ni))
                    .copied()
                    .unwrap_or(f64::NAN)
                    / r,
            );
            if *n == 7 {
                rgc7_vs_apf7.push(r / a);
            }
            let paper_r = PAPER_TABLE_II_RGC
                .get(si)
                .and_then(|v| v.get(ni))
                .copied()
                .unwrap_or(f64::NAN);
            let paper_a = PAPER_TABLE_II_APF
                .get(si)
                .and_then(|v| v.get(ni))
                .copied()
                .unwrap_or(f64::NAN);
            let _ = writeln!(
                md,
                "| {} | {n} | {r:.3} | {a:.3} | {paper_r:.0} | {paper_a:.0} |",
                sc.name()
            );
        }
    }
    bar.inc(1);
    let (lo7, hi7) = min_max(rgc7_vs_apf7.iter().copied());
    let (plo, phi) = min_max(paper_over_ours.iter().copied());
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

    // Section IV-A.
    let _ = writeln!(
        md,
        "## Section IV-A: plans and trajectories\n\n| world | method | path (m) | min clearance (m) | max jerk (m/s³) | ∫j² dt | mean corridor half-width (m) |\n|---|---|---|---|---|---|---|"
    );
    let mut claims = Vec::new();
    for name in ["forest.ron", "paper_random.ron"] {
        bar.set_message(format!("Section IV-A: {name}"));
        let world = World::load(name)?;
        let pb = Problem::from_world(&world);
        let plans = plan_report::run_all(&pb)?;
        let trajs = plans
            .iter()
            .map(|o| crate::traj::fit_method(&pb, &world, o))
            .collect::<Result<Vec<_>, _>>()?;
        let rep = plan_report::evaluate(world.name(), world.obstacles.len(), &pb, &plans, &trajs);
        for m in &rep.methods {
            let (j, ji) = m
                .traj
                .map_or((f64::NAN, f64::NAN), |t| (t.max_jerk, t.jerk_integral));
            let _ = writeln!(
                md,
                "| {} | {} | {:.1} | {:.2} | {:.3} | {:.2} | {:.2} |",
                world.name(),
                m.name,
                m.path_length_m,
                m.min_clearance_m,
                j,
                ji,
                m.corridor_half_width_mean_m
            );
        }
        let get = |n: &str| rep.methods.iter().find(|m| m.name == n);
        if let (Some(p), Some(a), Some(t)) = (get("proposed"), get("astar"), get("theta_star")) {
            let jerk = |m: &plan_report::MethodReport| m.traj.map_or(f64::NAN, |t| t.jerk_integral);
            claims.push(format!(
                "{}: smoother than A* (∫j² {:.2} vs {:.2}): {}; safer than Theta* (min clearance {:.2} vs {:.2} m): {}; larger corridor than both ({:.2} vs {:.2} / {:.2} m): {}.",
                world.name(),
                jerk(p),
                jerk(a),
                yes(jerk(p) < jerk(a)),
                p.min_clearance_m,
                t.min_clearance_m,
                yes(p.min_clearance_m > t.min_clearance_m),
                p.corridor_half_width_mean_m,
                a.corridor_half_width_mean_m,
                t.corridor_half_width_mean_m,
                yes(p.corridor_half_width_mean_m > a.corridor_half_width_mean_m
                    && p.corridor_half_width_mean_m > t.corridor_half_width_mean_m)
            ));
        }
        let fig_dir = dir.join(format!("iv_a_{}", world.name()));
        plan_report::write_files(&fig_dir, &pb, &plans, &trajs)?;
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

    // Section IV-B.
    let world = World::load("forest.ron")?;
    let pb = Problem::from_world(&world);
    let plan = Method::Proposed.planner().plan(&pb)?;
    let fitted = crate::traj::fit_method(&pb, &world, &plan)?;
    let formation = fitted
        .formation
        .clone()
        .ok_or(ReproduceError::NoFormationPlan)?;
    let _ = writeln!(
        md,
        "## Section IV-B: formation accuracy with sensor noise (forest.ron, seed {})\n\n| controller | reached goal | collisions | GMAE x | GMAE y | FSE x | FSE y | paper GMAE x | paper GMAE y | paper FSE x | paper FSE y |\n|---|---|---|---|---|---|---|---|---|---|---|",
        world.spec.sim.seed
    );
    let mut metrics = Vec::new();
    for (kind, paper) in [
        (ControllerKind::Rgc, PAPER_IV_B_RGC),
        (ControllerKind::Apf, PAPER_IV_B_APF),
    ] {
        bar.set_message(format!("Section IV-B: flying {}", kind.name()));
        let mut m = Mission::new(
            &world,
            fitted.fit.traj.clone(),
            formation.clone(),
            MissionOptions {
                controller: kind,
                seed: world.spec.sim.seed,
                keep_samples: true,
                disturbed: false,
            },
        )?;
        let r = m.run();
        mission_report::write_mission(
            &dir.join(format!("iv_b_{}", kind.name())),
            &world,
            &fitted.fit.traj,
            &m.metrics.samples,
            kind.name(),
        )?;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            kind.name(),
            r.reached_goal,
            r.collisions,
            r.gmae_x,
            r.gmae_y,
            r.fse_x,
            r.fse_y,
            paper[0],
            paper[1],
            paper[2],
            paper[3]
        );
        metrics.push([r.gmae_x, r.gmae_y, r.fse_x, r.fse_y]);
        bar.inc(1);
    }
    if let [rgc, apf] = metrics.as_slice() {
        let better = rgc.iter().zip(apf).filter(|(r, a)| r < a).count();
        let below = |ours: &[f64; 4], paper: &[f64; 4]| {
            ours.iter().zip(paper).filter(|(o, p)| o < p).count()
        };
        let (rgc_low, apf_low) = (below(rgc, &PAPER_IV_B_RGC), below(apf, &PAPER_IV_B_APF));
        let lower = rgc_low + apf_low;
        let rel = |k: usize| 100.0 * (rgc[k] - apf[k]) / apf[k];
        let tau = world.spec.sensors.filter_tau_s;
        let margin = if better == 4 {
            ", by a smaller margin"
        } else {
            ""
        };
        let (reading, raw) = if tau > 0.0 {
            (
                format!("read their positions through the velocity-aided filter (τ = {tau} s)"),
                "With raw measurements (`sensors.filter_tau_s: 0`) APF is ahead",
            )
        } else {
            (
                "read the raw measurements p_M".to_string(),
                "With raw measurements, as here, APF is ahead",
            )
        };
        let _ = writeln!(
            md,
            "\nWhere we differ: the paper finds RGC 36–42 % below [30] on all four; here RGC is \
             below APF on {better} of 4{margin} (GMAE x {:+.0} %, y {:+.0} %, FSE x {:+.0} %, \
             y {:+.0} %). The paper does not define [30]. Our APF attracts each UAV to its \
             slot around the exact virtual leader using only its own measurement (a virtual \
             structure): linearised, the same filter of each UAV's noise as RGC's (15) except \
             on the rotation about the leader, which RGC's heading term holds at its own gain. \
             Both laws {reading} and run at their best gains from a grid search on other \
             seeds, with the slot's reference acceleration as feed-forward to the flight \
             controllers. {raw}: RGC's law turns the noise into an outward offset of the \
             formation that grows as the formation shrinks (ARCHITECTURE.md, \"RGC vs APF \
             under noise\"). Of the paper's eight numbers, ours are lower in {lower} (RGC \
             {rgc_low} of 4, APF against [30] {apf_low} of 4).\n",
            rel(0),
            rel(1),
            rel(2),
            rel(3)
        );
    }
    let _ = writeln!(
        md,
        "Figures: `iv_b_rgc/` and `iv_b_apf/` (Fig. 7-style trajectories, Fig. 8-style errors, \
         Fig. 9-style formation size and UGV clearance, and `mission.csv` behind them)."
    );
    bar.finish_and_clear();
    let p = dir.join("report.md");
    std::fs::write(&p, &md).map_err(io_err(&p))?;
    Ok(md)
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "**no**"
    }
}
