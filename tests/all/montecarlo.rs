//! Monte-Carlo sweeps: determinism across thread counts, shards, resume, failure rows.

use skyguide::metrics::MissionResult;
use skyguide::montecarlo::{read_csv, run, summarise, wilson, RunRow, Sweep};
use skyguide::plan::{Method, Problem};
use skyguide::sim::ControllerKind;
use skyguide::traj::MethodTrajectory;
use skyguide::world::World;
use std::path::{Path, PathBuf};

fn setup(src: Option<&str>) -> (World, MethodTrajectory) {
    let w = match src {
        Some(s) => World::from_str(s, Path::new("mc.ron")).unwrap(),
        None => World::load("narrow_gap.ron").unwrap(),
    };
    let pb = Problem::from_world(&w);
    let plan = Method::Proposed.planner().plan(&pb).unwrap();
    let tr = skyguide::traj::fit_method(&pb, &w, &plan).unwrap();
    (w, tr)
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir()
        .join(format!("skyguide-mc-{}-{name}", std::process::id()))
        .join("runs.csv")
}

fn sweep<'a>(
    w: &'a World,
    tr: &'a MethodTrajectory,
    runs: u64,
    jobs: usize,
    shard: (u64, u64),
    csv: PathBuf,
    resume: bool,
) -> Sweep<'a> {
    Sweep {
        world: w,
        traj: &tr.fit.traj,
        formation: tr.formation.as_ref().unwrap(),
        runs,
        controllers: vec![ControllerKind::Rgc],
        seed: 11,
        jobs,
        shard,
        csv,
        resume,
        rrd_failures: None,
        progress: false,
    }
}

fn sorted(mut v: Vec<RunRow>) -> Vec<String> {
    v.sort_by_key(|r| (r.controller.clone(), r.run));
    v.iter().map(RunRow::to_csv).collect()
}

#[test]
fn rows_do_not_depend_on_the_thread_count_and_shards_merge_to_the_whole() {
    let (w, tr) = setup(None);
    let one = run(&sweep(&w, &tr, 4, 1, (0, 1), tmp("j1"), false)).unwrap();
    let two = run(&sweep(&w, &tr, 4, 2, (0, 1), tmp("j2"), false)).unwrap();
    assert_eq!(one.len(), 4);
    assert_eq!(sorted(one.clone()), sorted(two));
    let mut shards = run(&sweep(&w, &tr, 4, 2, (0, 2), tmp("s0"), false)).unwrap();
    assert!(shards.iter().all(|r| r.run % 2 == 0));
    shards.extend(run(&sweep(&w, &tr, 4, 2, (1, 2), tmp("s1"), false)).unwrap());
    assert_eq!(sorted(shards.clone()), sorted(one.clone()));
    assert_eq!(summarise(&shards), summarise(&one));
    // Rows read back are bit-identical.
    let back = read_csv(&tmp("j1")).unwrap();
    assert_eq!(sorted(back), sorted(one));
}

#[test]
fn an_interrupted_sweep_resumes_to_the_full_result() {
    let (w, tr) = setup(None);
    let full = run(&sweep(&w, &tr, 3, 2, (0, 1), tmp("full"), false)).unwrap();
    // Interrupted after one row, in the middle of writing the second.
    let csv = tmp("cut");
    std::fs::create_dir_all(csv.parent().unwrap()).unwrap();
    let rows = sorted(full.clone());
    std::fs::write(
        &csv,
        format!(
            "{}\n{}\n{}",
            skyguide::montecarlo::HEADER,
            rows[0],
            &rows[1][..rows[1].len() / 2]
        ),
    )
    .unwrap();
    let resumed = run(&sweep(&w, &tr, 3, 2, (0, 1), csv, true)).unwrap();
    assert_eq!(sorted(resumed), rows);
}

#[test]
fn failed_runs_are_rows_with_a_reason_and_the_sweep_goes_on() {
    let src = std::fs::read_to_string(super::world_path("narrow_gap.ron")).unwrap();
    let src = src.replace("formation: (", "sim: (time_limit: 12.0),\n    formation: (");
    let (w, tr) = setup(Some(&src));
    let rows = run(&sweep(&w, &tr, 3, 2, (0, 1), tmp("fail"), false)).unwrap();
    assert_eq!(rows.len(), 3, "every run has its row");
    assert!(
        rows.iter()
            .all(|r| !r.succeeded() && r.failure.contains("time limit")),
        "{rows:?}"
    );
    let s = summarise(&rows);
    assert_eq!(s[0].successes, 0);
    assert!(s[0].success_ci95[1] < 0.75);
    // A mission that reports NaN is a failure, not a number in the statistics.
    let nan = MissionResult {
        reached_goal: true,
        collisions: 0,
        gmae_x: f64::NAN,
        gmae_y: 0.1,
        fse_x: 0.1,
        fse_y: 0.1,
        ugv_min_clearance_m: 1.0,
        mission_time_s: 10.0,
        real_time_factor: 1.0,
        controller: "rgc".into(),
        seed: 1,
        rotation_drift_deg: 0.0,
        failure: None,
    };
    let row = RunRow::from_result(7, &nan);
    assert!(
        !row.succeeded() && row.failure == "non-finite metric",
        "{row:?}"
    );
    // And it survives the CSV round trip as a failure.
    let back = RunRow::from_csv(&row.to_csv()).unwrap();
    assert_eq!(back.failure, "non-finite metric");
    assert!(back.gmae_x.is_nan());
    let with_ok = [
        row,
        RunRow::from_result(
            8,
            &MissionResult {
                gmae_x: 0.1,
                ..nan.clone()
            },
        ),
    ];
    let s = summarise(&with_ok);
    assert_eq!(s[0].successes, 1);
    assert!(
        (s[0].gmae_x.mean - 0.1).abs() < 1e-12,
        "the NaN run is not averaged in"
    );
}

#[test]
fn wilson_interval_is_sane() {
    let [lo, hi] = wilson(95, 100);
    assert!(lo > 0.88 && lo < 0.9 && hi > 0.97 && hi < 0.99, "{lo} {hi}");
    assert_eq!(wilson(0, 0), [0.0, 1.0]);
}
