//! `skyguide world`: plan, fit and fly one mission, with a recording and, on request,
//! its time series and figures.

use super::{check_laws, emit};
use anyhow::Context as _;
use skyguide::log::Recorder;
use skyguide::montecarlo;
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::sim::{Mission, MissionOptions, MissionResult, Stage};
use skyguide::World;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct WorldArgs {
    /// World file, or a bare name looked up in worlds/.
    pub world: String,
    /// Formation law by registry name: rgc, rgc_distributed, apf, apf_pairwise (default: the world's
    /// `control.law`, rgc unless it says otherwise).
    #[arg(long)]
    pub controller: Option<String>,
    /// Seed of the sensor noise and the initial positions (default: the world's sim.seed).
    #[arg(long, conflicts_with = "run")]
    pub seed: Option<u64>,
    /// Fly run K of `skyguide montecarlo` as the sweep flies it: the run's seed derived
    /// from (--sweep-seed, K), its forest redrawn when the world says
    /// `montecarlo.regenerate_forest`, and the world's Monte-Carlo disturbances on.
    #[arg(long, value_name = "K")]
    pub run: Option<u64>,
    /// With --run: the sweep's seed S (`montecarlo --seed`).
    #[arg(long, value_name = "S", default_value_t = 1, requires = "run")]
    pub sweep_seed: u64,
    /// Write the rerun recording here (default: out/<world>-<controller>-<seed>.rrd).
    #[arg(long, conflicts_with = "no_rrd")]
    pub rrd: Option<PathBuf>,
    /// Do not write a recording.
    #[arg(long)]
    pub no_rrd: bool,
    /// Open the recording in a rerun viewer found on PATH when the mission ends.
    #[arg(long, conflicts_with = "no_rrd")]
    pub spawn: bool,
    /// Write the mission's time series (CSV) and Fig. 7-9-style PNGs into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON document on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: WorldArgs) -> anyhow::Result<ExitCode> {
    let world = World::load(&a.world)?;
    let law = a
        .controller
        .clone()
        .unwrap_or_else(|| world.spec.control.law.clone());
    check_laws([law.as_str()])?;
    let run_seed = a.run.map(|k| montecarlo::run_seed(a.sweep_seed, k));
    let setup_opts = match run_seed {
        Some(seed) => montecarlo::run_setup_options(&world, seed),
        None => SetupOptions::default(),
    };
    let setup = MissionSetup::from_world(&world, &setup_opts)?;
    let seed = run_seed.or(a.seed).unwrap_or(world.spec.sim.seed);
    if let (Some(k), false) = (a.run, a.json) {
        eprintln!(
            "run {k} of the sweep with seed {}: mission seed {seed}{}",
            a.sweep_seed,
            if setup_opts.forest_seed.is_some() {
                ", its forest redrawn"
            } else {
                ""
            }
        );
    }
    if !a.json && world.spec.sensing.is_some() {
        eprintln!(
            "map unknown: first plan straight through it ({:.0} m); sensing and replanning at {} Hz; flying with {law} (seed {seed})...",
            skyguide::plan::path_stats(&setup.output().waypoints, &setup.problem.f_o).length_m,
            world.spec.planner.replan_hz,
        );
    } else if !a.json {
        eprintln!(
            "planned {:.0} m, trajectory {:.1} s, F_r min {:.2}; flying with {law} (seed {seed})...",
            skyguide::plan::path_stats(&setup.output().waypoints, &setup.problem.f_o).length_m,
            setup.trajectory.stats.traj_duration_s,
            setup.formation_plan().min(),
        );
    }
    let base = match a.run {
        Some(_) => montecarlo::sweep_options(&law, seed),
        None => MissionOptions::new(&law, seed),
    };
    let opts = MissionOptions {
        keep_samples: a.out.is_some(),
        ..base
    };
    let rrd = (!a.no_rrd).then(|| {
        a.rrd.clone().unwrap_or_else(|| {
            PathBuf::from("out").join(format!("{}-{law}-{seed}.rrd", world.name()))
        })
    });
    let mut builder = Mission::builder(&setup, &opts);
    if let Some(path) = &rrd {
        builder = builder.add(Stage::Log, Recorder::create(path, &setup)?);
    }
    let mut mission = builder.build()?;
    let result = mission.run();
    let recorded = mission.finish();
    if let Some(dir) = &a.out {
        let files = skyguide::report::mission_report::write_mission(
            dir,
            &setup,
            &mission.state().metrics.samples,
            &law,
        )
        .with_context(|| format!("writing results to {}", dir.display()))?;
        eprintln!("wrote {} files to {}", files.len(), dir.display());
    }
    recorded.context("the recording is incomplete")?;
    if let Some(path) = &rrd {
        announce_recording(path, a.spawn)?;
    }
    if a.json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&result)?))?;
    } else {
        emit(&summary(world.name(), &result))?;
    }
    Ok(if result.reached_goal {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn announce_recording(path: &Path, spawn: bool) -> anyhow::Result<()> {
    eprintln!(
        "recording: {} (view it: pip install rerun-sdk==0.36.3, then rerun {})",
        path.display(),
        path.display()
    );
    if spawn {
        std::process::Command::new("rerun")
            .arg(path)
            .spawn()
            .context("--spawn: no `rerun` viewer on PATH (pip install rerun-sdk==0.36.3)")?;
    }
    Ok(())
}

fn summary(world: &str, r: &MissionResult) -> String {
    format!(
        "world {world}: {} with {}, seed {}\n  reached goal: {}\n  collisions: {}\n  GMAE x/y: {:.3} / {:.3} m\n  FSE  x/y: {:.3} / {:.3} m\n  UGV min clearance: {:.2} m\n  mission time: {:.1} s (simulated/wall {:.0}x)\n  rotation drift: {:.2} deg\n  distance flown: {:.0} m\n{}{}{}",
        if r.reached_goal { "mission complete" } else { "mission FAILED" },
        r.controller,
        r.seed,
        r.reached_goal,
        r.collisions,
        r.numbers.gmae_x,
        r.numbers.gmae_y,
        r.numbers.fse_x,
        r.numbers.fse_y,
        r.numbers.ugv_min_clearance_m,
        r.numbers.mission_time_s,
        r.real_time_factor,
        r.numbers.rotation_drift_deg,
        r.numbers.distance_flown_m,
        replanning(r),
        faults(r),
        r.failure.as_ref().map(|f| format!("  failure: {f}\n")).unwrap_or_default(),
    )
}

/// One line per injected fault (nothing without faults), then one per UGV when there
/// are several.
fn faults(r: &MissionResult) -> String {
    let mut out: String = r
        .faults
        .iter()
        .map(|f| {
            let who = match f.other {
                Some(b) => format!("UAVs {} and {b}", f.uav),
                None => format!("UAV {}", f.uav),
            };
            let detected = f.detected_at.map_or("never detected".to_string(), |d| {
                format!("detected at {d:.2} s")
            });
            let recovered = match (f.detected_at, f.recovery_s) {
                (None, _) => String::new(),
                (Some(_), Some(x)) => format!("; formation error recovered {x:.2} s later"),
                (Some(_), None) => "; formation error never recovered".to_string(),
            };
            format!(
                "  fault: {} of {who} at {:.2} s; {detected}{recovered}\n",
                f.kind, f.at
            )
        })
        .collect();
    if r.ugvs.len() > 1 {
        out.push_str(&format!(
            "  UGVs: closest pair {:.2} m apart\n",
            r.numbers.ugv_ugv_min_distance_m
        ));
        for g in &r.ugvs {
            out.push_str(&format!(
                "  UGV {}: clearance {:.2} m, inside {:.0} %, energy {:.0} J, {:.2} m from its slot at the end\n",
                g.ugv,
                g.min_clearance_m,
                100.0 * g.inside_fraction,
                g.energy_j,
                g.final_slot_distance_m
            ));
        }
    }
    out
}

/// The replanning lines of a sensing mission (nothing on a known map).
fn replanning(r: &MissionResult) -> String {
    let n = &r.numbers;
    if n.replans == 0.0 && n.emergency_stops == 0.0 {
        return String::new();
    }
    format!(
        "  replans: {:.0} (latency p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms)\n  emergency stops: {:.0}\n  brakes: {:.0}\n",
        n.replans,
        n.replan_latency_ms_p50,
        n.replan_latency_ms_p99,
        n.replan_latency_ms_max,
        n.emergency_stops,
        n.brakes
    )
}
