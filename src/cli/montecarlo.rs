//! `skyguide montecarlo`: many missions per formation law with seeded disturbances, in
//! parallel or as one shard of a cluster sweep.

use super::{check_laws, emit, BadInput};
use skyguide::montecarlo as mc;
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::World;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct MonteCarloArgs {
    /// World file, or a bare name looked up in worlds/.
    pub world: String,
    /// Missions per controller.
    #[arg(long)]
    pub runs: u64,
    /// Formation laws (registry names), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "rgc,apf")]
    pub controller: Vec<String>,
    /// Sweep seed S; run i uses a seed derived from (S, i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only the K-th of M slices of the run indices (i mod M = K).
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    /// Results folder (default: out/montecarlo-<world>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Keep the rows already in the results CSV and run only the missing ones.
    #[arg(long)]
    pub resume: bool,
    /// Write a rerun recording of every failed run into the results folder.
    #[arg(long)]
    pub rrd_failures: bool,
    /// Print the summary as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// On a world with `sensing`: fly each run's forest with the map known as well (law
    /// `L@known`) and report the sensed/known time and distance ratios.
    #[arg(long)]
    pub oracle: bool,
    /// With --oracle: run the sweep once per trunk count of `obstacles.random` (e.g.
    /// 100,200,300) into DIR/density-<count>/ and write DIR/density.csv and density.png.
    #[arg(long, value_delimiter = ',')]
    pub densities: Vec<usize>,
}

pub fn run(a: MonteCarloArgs) -> anyhow::Result<ExitCode> {
    let world = World::load(&a.world)?;
    let shard =
        mc::parse_shard(&a.shard).map_err(|e| anyhow::Error::new(BadInput(e.to_string())))?;
    check_laws(a.controller.iter().map(String::as_str))?;
    if a.oracle && world.spec.sensing.is_none() {
        return Err(anyhow::Error::new(BadInput(format!(
            "--oracle: {} has no `sensing` section: its map is known already",
            world.source.display()
        ))));
    }
    let mut controllers = a.controller.clone();
    if a.oracle {
        controllers.extend(a.controller.iter().map(|l| mc::known(l)));
    }
    if !a.densities.is_empty() {
        return densities(&a, &world, controllers, shard);
    }
    let setup = MissionSetup::from_world(&world, &SetupOptions::default())?;
    let plots = a.out.is_some();
    let dir = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("montecarlo-{}", world.name())));
    let csv = if shard.1 == 1 {
        dir.join("runs.csv")
    } else {
        dir.join(format!("runs-shard{}-of-{}.csv", shard.0, shard.1))
    };
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let sweep = mc::Sweep {
        setup: &setup,
        runs: a.runs,
        controllers,
        seed: a.seed,
        jobs,
        shard,
        csv: csv.clone(),
        resume: a.resume,
        rrd_failures: a.rrd_failures.then(|| dir.clone()),
        progress: true,
    };
    let mut rows = mc::run(&sweep)?;
    // By run, then the laws in the order given: the summary does not depend on which
    // thread finished first, and equals a merge of the same sweep's shards.
    let manifest = mc::SweepManifest::of(&sweep);
    manifest.order_rows(&mut rows);
    let summary = mc::summarise(&rows);
    if shard.1 == 1 {
        let present = std::collections::BTreeSet::from([0]);
        let missing = mc::merge::missing(&manifest, &rows, &present);
        mc::merge::SweepSummary::new(&manifest, &rows, missing).write(&dir.join("summary.json"))?;
    }
    if plots {
        let png = dir.join("boxplots.png");
        skyguide::report::sweep_plot::box_plots(&png, &rows)?;
        eprintln!("box plots: {}", png.display());
    }
    let oracle = a.oracle.then(|| mc::pair(&rows));
    match (&oracle, a.json) {
        (None, true) => emit(&format!("{}\n", serde_json::to_string_pretty(&summary)?))?,
        (Some(o), true) => {
            let doc = serde_json::json!({ "controllers": summary, "oracle": o });
            emit(&format!("{}\n", serde_json::to_string_pretty(&doc)?))?
        }
        (None, false) => emit(&mc::table(&summary))?,
        (Some(o), false) => emit(&format!("{}\n{}", mc::table(&summary), mc::oracle_table(o)))?,
    }
    eprintln!("results: {}", csv.display());
    Ok(ExitCode::SUCCESS)
}

/// The density sweep: the world's random forest at each trunk count, oracle on.
fn densities(
    a: &MonteCarloArgs,
    world: &World,
    controllers: Vec<String>,
    shard: (u64, u64),
) -> anyhow::Result<ExitCode> {
    let bad = |m: String| anyhow::Error::new(BadInput(m));
    if !a.oracle {
        return Err(bad("--densities needs --oracle".into()));
    }
    if world.spec.obstacles.random.is_none() {
        return Err(bad(format!(
            "--densities: {}",
            mc::DensityError::NoForest(world.source.display().to_string())
        )));
    }
    if shard.1 != 1 {
        return Err(bad("--densities runs on one machine (no --shard)".into()));
    }
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("density-{}", world.name())));
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let sweep = mc::DensitySweep {
        world,
        counts: &a.densities,
        runs: a.runs,
        controllers,
        seed: a.seed,
        jobs,
        resume: a.resume,
        progress: true,
    };
    let mut shown = Ok(());
    let rows = mc::density_sweep(&sweep, &dir, &mut |d| {
        if shown.is_ok() {
            shown = emit(&format!(
                "{} trunks\n{}",
                d.trunks,
                mc::oracle_table(&d.oracle)
            ));
        }
    })?;
    shown?;
    let csv = dir.join("density.csv");
    skyguide::report::density_plot::density_csv(&csv, &rows)?;
    let png = dir.join("density.png");
    skyguide::report::density_plot::density_plot(&png, &rows)?;
    eprintln!("density: {} and {}", csv.display(), png.display());
    Ok(ExitCode::SUCCESS)
}
