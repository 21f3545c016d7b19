//! The `skyguide` command line: plan, fly and report missions from world files.

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use skyguide::plan::{Method, PlanError, Problem};
use skyguide::report::plan_report;
use skyguide::sim::{ControllerKind, Mission, MissionOptions};
use skyguide::{World, WorldError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "skyguide",
    version,
    about = "UAV formations guiding UGVs through obstacle-laden terrain"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan with the proposed method, A* and Theta*, and compare them.
    Plan {
        /// World file, or a bare name looked up in worlds/ (e.g. forest.ron).
        world: String,
        /// Print one JSON document on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Write the figure and the data behind it (npy, csv) into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Fly many missions per controller with seeded disturbances and summarise them.
    Montecarlo {
        /// World file, or a bare name looked up in worlds/.
        world: String,
        /// Missions per controller.
        #[arg(long)]
        runs: u64,
        /// Controllers, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "rgc,apf")]
        controller: Vec<ControllerKind>,
        /// Sweep seed S; run i uses a seed derived from (S, i).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only the K-th of M slices of the run indices (i mod M = K).
        #[arg(long, default_value = "0/1")]
        shard: String,
        /// Results folder (default: out/montecarlo-<world>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Keep the rows already in the results CSV and run only the missing ones.
        #[arg(long)]
        resume: bool,
        /// Write a rerun recording of every failed run into the results folder.
        #[arg(long)]
        rrd_failures: bool,
        /// Print the summary as one JSON document on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Merge the results CSVs of several shards (folders) into one summary.
    Merge {
        /// Folders holding `runs*.csv` files.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Run the paper's experiments (Tables I and II, Sections IV-A and IV-B) and write a
    /// Markdown report with our numbers beside the paper's, and the figures.
    Reproduce {
        /// Output folder (report.md and the figures).
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
        /// Repetitions per timed cell (medians are reported).
        #[arg(long, default_value_t = 7)]
        repeats: usize,
    },
    /// Plan and fly a whole mission in the rapier simulation.
    World {
        /// World file, or a bare name looked up in worlds/.
        world: String,
        /// Formation controller.
        #[arg(long, default_value = "rgc")]
        controller: ControllerKind,
        /// Seed of the sensor noise and the initial positions (default: the world's sim.seed).
        #[arg(long)]
        seed: Option<u64>,
        /// Write the rerun recording here (default: out/<world>-<controller>-<seed>.rrd).
        #[arg(long, conflicts_with = "no_rrd")]
        rrd: Option<PathBuf>,
        /// Do not write a recording.
        #[arg(long)]
        no_rrd: bool,
        /// Open the recording in a rerun viewer found on PATH when the mission ends.
        #[arg(long, conflicts_with = "no_rrd")]
        spawn: bool,
        /// Write the mission's time series (CSV) and Fig. 7-9-style PNGs into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one JSON document on stdout instead of the summary.
        #[arg(long)]
        json: bool,
    },
}

/// How a failure maps to an exit status: 2 for bad input, 1 for a mission that failed.
fn exit_code(err: &anyhow::Error) -> u8 {
    if err.downcast_ref::<WorldError>().is_some() || err.downcast_ref::<BadInput>().is_some() {
        return 2;
    }
    if let Some(skyguide::report::reproduce::ReproduceError::World(_)) = err.downcast_ref() {
        return 2;
    }
    match err.downcast_ref::<PlanError>() {
        Some(PlanError::OutsideMap { .. } | PlanError::TooClose { .. }) => 2,
        Some(PlanError::NoPath { .. }) => 1,
        None => 1,
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(exit_code(&err))
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Plan { world, json, out } => plan(&world, json, out),
        Command::Montecarlo {
            world,
            runs,
            controller,
            seed,
            jobs,
            shard,
            out,
            resume,
            rrd_failures,
            json,
        } => montecarlo(
            &world,
            runs,
            controller,
            seed,
            jobs,
            &shard,
            out,
            resume,
            rrd_failures,
            json,
        ),
        Command::Merge { dirs, json } => merge(&dirs, json),
        Command::Reproduce { out, repeats } => {
            let md = skyguide::report::reproduce::reproduce(
                &skyguide::report::reproduce::ReproduceOptions {
                    out: out.clone(),
                    repeats,
                    progress: true,
                },
            )?;
            emit(&md)?;
            eprintln!("report: {}", out.join("report.md").display());
            Ok(ExitCode::SUCCESS)
        }
        Command::World {
            world,
            controller,
            seed,
            rrd,
            no_rrd,
            spawn,
            out,
            json,
        } => {
            let recording = if no_rrd {
                Recording::Off
            } else {
                Recording::To(rrd, spawn)
            };
            fly(&world, controller, seed, json, recording, out)
        }
    }
}

fn plan(name: &str, json: bool, out: Option<PathBuf>) -> anyhow::Result<ExitCode> {
    let world = World::load(name)?;
    let problem = Problem::from_world(&world);
    let plans = plan_report::run_all(&problem)?;
    let trajs = plans
        .iter()
        .map(|out| {
            skyguide::traj::fit_method(&problem, &world, out)
                .with_context(|| format!("fitting the {} trajectory", out.method.name()))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let report = plan_report::evaluate(
        world.name(),
        world.obstacles.len(),
        &problem,
        &plans,
        &trajs,
    );
    if json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&report)?))?;
    } else {
        emit(&report.table())?;
    }
    if let Some(dir) = out {
        let files = plan_report::write_files(&dir, &problem, &plans, &trajs)
            .with_context(|| format!("writing results to {}", dir.display()))?;
        eprintln!("wrote {} files to {}", files.len(), dir.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Write to stdout; a closed pipe (`skyguide plan ... | head`) is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

/// Whether and where to record.
enum Recording {
    Off,
    /// Path (default when `None`) and whether to spawn a viewer.
    To(Option<PathBuf>, bool),
}

/// Plan with the proposed method, fit T_r(t) and F_r(t), and fly the mission.
fn fly(
    name: &str,
    controller: ControllerKind,
    seed: Option<u64>,
    json: bool,
    recording: Recording,
    out: Option<PathBuf>,
) -> anyhow::Result<ExitCode> {
    let world = World::load(name)?;
    let problem = Problem::from_world(&world);
    let plan = Method::Proposed.planner().plan(&problem)?;
    let traj =
        skyguide::traj::fit_method(&problem, &world, &plan).context("fitting the trajectory")?;
    let formation = traj
        .formation
        .clone()
        .context("the proposed method always has a formation plan")?;
    let seed = seed.unwrap_or(world.spec.sim.seed);
    if !json {
        eprintln!(
            "planned {:.0} m, trajectory {:.1} s, F_r min {:.2}; flying with {} (seed {seed})...",
            skyguide::plan::path_stats(&plan.waypoints, &problem.f_o).length_m,
            traj.stats.traj_duration_s,
            formation.min(),
            controller.name()
        );
    }
    let mut mission = Mission::new(
        &world,
        traj.fit.traj.clone(),
        formation,
        MissionOptions {
            controller,
            seed,
            keep_samples: out.is_some(),
            disturbed: false,
        },
    )?;
    let rrd = match &recording {
        Recording::Off => None,
        Recording::To(path, spawn) => {
            let path = path.clone().unwrap_or_else(|| {
                PathBuf::from("out").join(format!(
                    "{}-{}-{seed}.rrd",
                    world.name(),
                    controller.name()
                ))
            });
            let rec = skyguide::log::Recorder::create(
                &path,
                &world,
                &problem,
                &plan,
                &traj.fit.traj,
                &traj.fit.nodes,
            )?;
            mission.set_log(Box::new(rec));
            Some((path, *spawn))
        }
    };
    let result = mission.run();
    // Dropping the recorder completes the file.
    drop(mission.take_log());
    if let Some(dir) = &out {
        let files = skyguide::report::mission_report::write_mission(
            dir,
            &world,
            &traj.fit.traj,
            &mission.metrics.samples,
            controller.name(),
        )
        .with_context(|| format!("writing results to {}", dir.display()))?;
        eprintln!("wrote {} files to {}", files.len(), dir.display());
    }
    if let Some((path, spawn)) = &rrd {
        eprintln!(
            "recording: {} (view it: pip install rerun-sdk==0.36.3, then rerun {})",
            path.display(),
            path.display()
        );
        if *spawn {
            std::process::Command::new("rerun")
                .arg(path)
                .spawn()
                .context("--spawn: no `rerun` viewer on PATH (pip install rerun-sdk==0.36.3)")?;
        }
    }
    if json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&result)?))?;
    } else {
        emit(&format!(
            "world {}: {} with {}, seed {}\n  reached goal: {}\n  collisions: {}\n  GMAE x/y: {:.3} / {:.3} m\n  FSE  x/y: {:.3} / {:.3} m\n  UGV min clearance: {:.2} m\n  mission time: {:.1} s (simulated/wall {:.0}x)\n  rotation drift: {:.2} deg\n{}",
            world.name(),
            if result.reached_goal { "mission complete" } else { "mission FAILED" },
            result.controller,
            result.seed,
            result.reached_goal,
            result.collisions,
            result.gmae_x,
            result.gmae_y,
            result.fse_x,
            result.fse_y,
            result.ugv_min_clearance_m,
            result.mission_time_s,
            result.real_time_factor,
            result.rotation_drift_deg,
            result.failure.as_deref().map(|f| format!("  failure: {f}\n")).unwrap_or_default(),
        ))?;
    }
    Ok(if result.reached_goal {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `skyguide montecarlo`.
#[allow(clippy::too_many_arguments)]
fn montecarlo(
    name: &str,
    runs: u64,
    controllers: Vec<ControllerKind>,
    seed: u64,
    jobs: Option<usize>,
    shard: &str,
    out: Option<PathBuf>,
    resume: bool,
    rrd_failures: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    use skyguide::montecarlo as mc;
    let world = World::load(name)?;
    let shard = mc::parse_shard(shard).map_err(|e| anyhow::Error::new(BadInput(e.to_string())))?;
    let problem = Problem::from_world(&world);
    let plan = Method::Proposed.planner().plan(&problem)?;
    let traj =
        skyguide::traj::fit_method(&problem, &world, &plan).context("fitting the trajectory")?;
    let formation = traj
        .formation
        .clone()
        .context("the proposed method always has a formation plan")?;
    let plots = out.is_some();
    let dir =
        out.unwrap_or_else(|| PathBuf::from("out").join(format!("montecarlo-{}", world.name())));
    let csv = if shard.1 == 1 {
        dir.join("runs.csv")
    } else {
        dir.join(format!("runs-shard{}-of-{}.csv", shard.0, shard.1))
    };
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let sweep = mc::Sweep {
        world: &world,
        traj: &traj.fit.traj,
        formation: &formation,
        runs,
        controllers,
        seed,
        jobs,
        shard,
        csv: csv.clone(),
        resume,
        rrd_failures: rrd_failures.then(|| dir.clone()),
        progress: true,
    };
    let rows = mc::run(&sweep)?;
    let summary = mc::summarise(&rows);
    if plots {
        let png = dir.join("boxplots.png");
        skyguide::report::sweep_plot::box_plots(&png, &rows)?;
        eprintln!("box plots: {}", png.display());
    }
    if json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&summary)?))?;
    } else {
        emit(&mc::table(&summary))?;
    }
    eprintln!("results: {}", csv.display());
    Ok(ExitCode::SUCCESS)
}

/// `skyguide merge`.
fn merge(dirs: &[PathBuf], json: bool) -> anyhow::Result<ExitCode> {
    use skyguide::montecarlo as mc;
    let mut rows = Vec::new();
    for d in dirs {
        let entries = std::fs::read_dir(d)
            .with_context(|| format!("{}: cannot read the folder", d.display()))
            .map_err(|e| anyhow::Error::new(BadInput(format!("{e:#}"))))?;
        let mut files: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("runs") && n.ends_with(".csv"))
            })
            .collect();
        files.sort();
        for f in files {
            rows.extend(mc::read_csv(&f)?);
        }
    }
    let summary = mc::summarise(&rows);
    if json {
        emit(&format!("{}\n", serde_json::to_string_pretty(&summary)?))?;
    } else {
        emit(&mc::table(&summary))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A bad-input error raised by the binary itself (exit status 2).
#[derive(Debug)]
struct BadInput(String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}
