//! Monte-Carlo sweeps: determinism across thread counts, shards, resume, failure rows.

use skyguide::metrics::MissionNumbers;
use skyguide::montecarlo::{
    fly_mission, read_csv, run, run_with, summarise, wilson, RunRow, Sweep,
};
use skyguide::pipeline::MissionSetup;
use skyguide::sim::MissionResult;
use skyguide::world::World;
use std::path::{Path, PathBuf};

fn setup(src: Option<&str>) -> MissionSetup {
    let w = match src {
        Some(s) => World::from_str(s, Path::new("mc.ron")).unwrap(),
        None => World::load("narrow_gap.ron").unwrap(),
    };
    super::sim::setup(&w)
}

/// `runs.csv` in a scratch folder of this test process, emptied first: a folder left by an
/// earlier process with the same id held another sweep's manifest, which a resume refuses.
/// Call it once per folder and keep the path: a second call empties the folder again.
fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skyguide-mc-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir.join("runs.csv")
}

fn sweep(
    setup: &MissionSetup,
    runs: u64,
    jobs: usize,
    shard: (u64, u64),
    csv: PathBuf,
    resume: bool,
) -> Sweep<'_> {
    Sweep {
        setup,
        runs,
        controllers: vec!["rgc".to_string()],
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
    let s = setup(None);
    let j1 = tmp("j1");
    let one = run(&sweep(&s, 4, 1, (0, 1), j1.clone(), false)).unwrap();
    let two = run(&sweep(&s, 4, 2, (0, 1), tmp("j2"), false)).unwrap();
    assert_eq!(one.len(), 4);
    assert_eq!(sorted(one.clone()), sorted(two));
    let mut shards = run(&sweep(&s, 4, 2, (0, 2), tmp("s0"), false)).unwrap();
    assert!(shards.iter().all(|r| r.run % 2 == 0));
    shards.extend(run(&sweep(&s, 4, 2, (1, 2), tmp("s1"), false)).unwrap());
    assert_eq!(sorted(shards.clone()), sorted(one.clone()));
    assert_eq!(summarise(&shards), summarise(&one));
    // Rows read back are bit-identical.
    let back = read_csv(&j1).unwrap();
    assert_eq!(sorted(back), sorted(one));
}

#[test]
fn an_interrupted_sweep_resumes_to_the_full_result() {
    let s = setup(None);
    let full = run(&sweep(&s, 3, 2, (0, 1), tmp("full"), false)).unwrap();
    // Interrupted after one row, in the middle of writing the second.
    let csv = tmp("cut");
    std::fs::create_dir_all(csv.parent().unwrap()).unwrap();
    let rows = sorted(full.clone());
    std::fs::write(
        &csv,
        format!(
            "{}\n{}\n{}",
            skyguide::montecarlo::header(),
            rows[0],
            &rows[1][..rows[1].len() / 2]
        ),
    )
    .unwrap();
    let resumed = run(&sweep(&s, 3, 2, (0, 1), csv, true)).unwrap();
    assert_eq!(sorted(resumed), rows);
}

#[test]
fn failed_runs_are_rows_with_a_reason_and_the_sweep_goes_on() {
    let src = std::fs::read_to_string(super::world_path("narrow_gap.ron")).unwrap();
    let src = src.replace("formation: (", "sim: (time_limit: 12.0),\n    formation: (");
    let s = setup(Some(&src));
    let rows = run(&sweep(&s, 3, 2, (0, 1), tmp("fail"), false)).unwrap();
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
        numbers: MissionNumbers {
            gmae_x: f64::NAN,
            gmae_y: 0.1,
            fse_x: 0.1,
            fse_y: 0.1,
            ugv_min_clearance_m: 1.0,
            mission_time_s: 10.0,
            rotation_drift_deg: 0.0,
            distance_flown_m: 100.0,
            replans: 0.0,
            replan_latency_ms_p50: 0.0,
            replan_latency_ms_p99: 0.0,
            replan_latency_ms_max: 0.0,
            emergency_stops: 0.0,
            size_error_std_m: 0.1,
            ugv_steering_effort: 1.0,
            ugv_energy_j: 100.0,
            ugv_inside_fraction: 1.0,
            acquisition_time_s: 5.0,
            // +inf where it does not apply (one UGV): not a failure on its own.
            ugv_ugv_min_distance_m: f64::INFINITY,
            tracking_gmae_x: 0.1,
            tracking_gmae_y: 0.1,
            tracking_fse_x: 0.1,
            tracking_fse_y: 0.1,
            tracking_size_error_std_m: 0.1,
            acquisition_max_error_m: 1.0,
            brakes: 0.0,
        },
        real_time_factor: 1.0,
        controller: "rgc".into(),
        seed: 1,
        failure: None,
        faults: Vec::new(),
        ugvs: Vec::new(),
    };
    let row = RunRow::from_result(7, &nan);
    assert!(
        !row.succeeded() && row.failure == "non-finite metric",
        "{row:?}"
    );
    // And it survives the CSV round trip as a failure.
    let back = RunRow::from_csv(&row.to_csv()).unwrap();
    assert_eq!(back.failure, "non-finite metric");
    assert!(back.numbers.gmae_x.is_nan());
    let with_ok = [
        row,
        RunRow::from_result(
            8,
            &MissionResult {
                numbers: MissionNumbers {
                    gmae_x: 0.1,
                    ..nan.numbers
                },
                ..nan.clone()
            },
        ),
    ];
    let s = summarise(&with_ok);
    assert_eq!(s[0].successes, 1);
    assert!(
        (s[0].metrics.get("gmae_x").unwrap().mean - 0.1).abs() < 1e-12,
        "the NaN run is not averaged in"
    );
}

#[test]
fn a_run_that_panics_or_returns_nan_is_a_failure_row_and_the_sweep_goes_on() {
    let s = setup(None);
    let csv = tmp("inject");
    // Runs 1 and 3 are sabotaged; 0 and 2 fly the real mission.
    let rows = run_with(
        &sweep(&s, 4, 2, (0, 1), csv.clone(), false),
        |s, run, kind, seed| match run {
            1 => panic!("injected fault in run {run}"),
            3 => fly_mission(s, run, kind, seed).map(|r| MissionResult {
                numbers: MissionNumbers {
                    gmae_y: f64::NAN,
                    ..r.numbers
                },
                ..r
            }),
            _ => fly_mission(s, run, kind, seed),
        },
    )
    .unwrap();
    assert_eq!(rows.len(), 4, "every run has its row: {rows:?}");
    let by_run = |i: u64| rows.iter().find(|r| r.run == i).unwrap();
    assert!(
        by_run(1).failure.contains("panic: injected fault in run 1"),
        "{:?}",
        by_run(1)
    );
    assert_eq!(by_run(3).failure, "non-finite metric");
    for i in [0, 2] {
        assert!(by_run(i).succeeded(), "{:?}", by_run(i));
        assert!(by_run(i).numbers.gmae_x > 0.0 && by_run(i).numbers.gmae_x < 1.0);
    }
    // The file holds the same four rows.
    assert_eq!(sorted(read_csv(&csv).unwrap()), sorted(rows.clone()));
    let s = summarise(&rows);
    assert_eq!((s[0].runs, s[0].successes), (4, 2));
}

#[test]
fn disturbances_change_the_run_and_are_reproducible() {
    let base = std::fs::read_to_string(super::world_path("narrow_gap.ron")).unwrap();
    let windy = base.replace(
        "formation: (",
        "montecarlo: Some((mass_perturbation: 0.2, wind: Some((mean: (2.0, 0.0), gust_std: 1.0)))),\n    formation: (",
    );
    let s0 = setup(Some(&base));
    let s1 = setup(Some(&windy));
    let by_run = |mut v: Vec<RunRow>| {
        v.sort_by_key(|r| r.run);
        v
    };
    let calm = by_run(run(&sweep(&s0, 2, 2, (0, 1), tmp("calm"), false)).unwrap());
    let a = by_run(run(&sweep(&s1, 2, 2, (0, 1), tmp("windy-a"), false)).unwrap());
    let b = by_run(run(&sweep(&s1, 2, 1, (0, 1), tmp("windy-b"), false)).unwrap());
    assert_eq!(
        sorted(a.clone()),
        sorted(b),
        "same seeds, same disturbed rows"
    );
    for (c, d) in calm.iter().zip(&a) {
        assert_eq!(
            (c.run, c.seed),
            (d.run, d.seed),
            "the same run, calm and disturbed"
        );
        assert!(c.succeeded() && d.succeeded(), "{c:?} {d:?}");
        assert_ne!(
            c.numbers.gmae_x, d.numbers.gmae_x,
            "wind and mass change the flight"
        );
    }
    // A steady 2 m/s crosswind on top of the noise costs accuracy on average.
    let mean = |v: &[RunRow]| {
        v.iter()
            .map(|r| r.numbers.gmae_x + r.numbers.gmae_y)
            .sum::<f64>()
            / v.len() as f64
    };
    assert!(mean(&a) > mean(&calm), "{} vs {}", mean(&a), mean(&calm));
}

#[test]
fn regenerated_forests_give_each_run_its_own_map() {
    let base = std::fs::read_to_string(super::world_path("paper_random.ron")).unwrap();
    let src = base.replace(
        "formation: (",
        "montecarlo: Some((regenerate_forest: true)),\n    formation: (",
    );
    let s = setup(Some(&src));
    let mut sw = sweep(&s, 2, 2, (0, 1), tmp("forest"), false);
    sw.seed = 5;
    // Each run's map is drawn from its seed, so the planned trajectory, and with it the
    // mission time, differs between the two runs (without the redraw both fly the same
    // plan and end at the same tick).
    let times = std::sync::Mutex::new(Vec::new());
    run_with(&sw, |s, run, kind, seed| {
        let r = fly_mission(s, run, kind, seed);
        if let Ok(r) = &r {
            times.lock().unwrap().push(r.numbers.mission_time_s);
        }
        r
    })
    .unwrap();
    let times = times.into_inner().unwrap();
    assert_eq!(times.len(), 2);
    assert_ne!(times[0], times[1]);
}

#[test]
fn wilson_interval_is_sane() {
    let [lo, hi] = wilson(95, 100);
    assert!(lo > 0.88 && lo < 0.9 && hi > 0.97 && hi < 0.99, "{lo} {hi}");
    assert_eq!(wilson(0, 0), [0.0, 1.0]);
}

#[test]
fn the_oracle_twin_flies_the_same_run_with_the_map_known_and_is_paired() {
    use skyguide::montecarlo::{known, pair};
    let w = World::load("late_wall.ron").unwrap();
    let s = super::sim::setup(&w);
    let mut sw = sweep(&s, 2, 2, (0, 1), tmp("oracle"), false);
    sw.controllers = vec!["rgc".to_string(), known("rgc")];
    let rows = run(&sw).unwrap();
    assert_eq!(rows.len(), 4);
    // The twin is the world without its sensing section, same seed.
    let mut plain = w.clone();
    plain.spec.sensing = None;
    let ps = super::sim::setup(&plain);
    for r in rows.iter().filter(|r| r.controller == "rgc@known") {
        let alone = skyguide::sim::Mission::new(
            &ps,
            &skyguide::sim::MissionOptions {
                disturbed: true,
                ..skyguide::sim::MissionOptions::new("rgc", r.seed)
            },
        )
        .unwrap()
        .run();
        assert_eq!(r.numbers.mission_time_s, alone.numbers.mission_time_s);
        assert_eq!(r.numbers.replans, 0.0, "no replanning with the map known");
    }
    let o = pair(&rows);
    assert_eq!(o.len(), 1);
    assert_eq!((o[0].controller.as_str(), o[0].runs), ("rgc", 2));
    let t = o[0].time_ratio.expect("both flew");
    assert!(t.median > 0.5 && t.worst >= t.median, "{t:?}");
    let sensed = |run: u64, f: fn(&RunRow) -> f64| {
        let a = rows
            .iter()
            .find(|r| r.run == run && r.controller == "rgc")
            .map(f);
        let b = rows
            .iter()
            .find(|r| r.run == run && r.controller == "rgc@known")
            .map(f);
        a.zip(b).map(|(a, b)| a / b)
    };
    let ratios: Vec<f64> = (0..2)
        .filter_map(|i| sensed(i, |r| r.numbers.mission_time_s))
        .collect();
    assert_eq!(t.worst, ratios.iter().copied().fold(f64::MIN, f64::max));
}

#[test]
fn the_density_figure_and_table_hold_every_density_and_law() {
    use skyguide::montecarlo::{OracleSummary, RatioStats};
    use skyguide::report::density_plot::{density_csv, density_plot, DensityRow};
    let summary = |law: &str, t: f64| OracleSummary {
        controller: law.to_string(),
        runs: 20,
        sensed_successes: 19,
        known_successes: 20,
        paired: 19,
        time_ratio: Some(RatioStats {
            median: t,
            p95: t + 0.2,
            worst: t + 0.3,
        }),
        distance_ratio: None,
        known_only: vec![3],
        sensed_only: Vec::new(),
    };
    let rows: Vec<DensityRow> = [100, 300]
        .iter()
        .map(|&n| DensityRow {
            trunks: n,
            oracle: vec![
                summary("rgc", 1.0 + n as f64 / 1000.0),
                summary("apf", 1.05),
            ],
        })
        .collect();
    let dir = tmp("density");
    let dir = dir.parent().unwrap();
    std::fs::create_dir_all(dir).unwrap();
    density_csv(&dir.join("density.csv"), &rows).unwrap();
    let text = std::fs::read_to_string(dir.join("density.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 5, "{text}");
    assert!(lines[0].starts_with("trunks,controller,runs,sensed_successes"));
    assert_eq!(lines[3], "300,rgc,20,19,20,19,1.3,1.5,1.6,,,");
    density_plot(&dir.join("density.png"), &rows).unwrap();
    let png = std::fs::read(dir.join("density.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn a_resumed_shard_refuses_rows_of_another_sweep() {
    use skyguide::montecarlo::SweepError;
    let s = setup(None);
    let csv = tmp("other-seed");
    run(&sweep(&s, 2, 1, (0, 2), csv.clone(), false)).unwrap();
    let mut other = sweep(&s, 2, 1, (0, 2), csv.clone(), true);
    other.seed = 12;
    match run(&other) {
        Err(SweepError::OtherSweep { field, .. }) => assert_eq!(field, "seed"),
        r => panic!("resumed over another seed's rows: {r:?}"),
    }
    // The rows are kept as they were.
    assert_eq!(read_csv(&csv).unwrap().len(), 1);
    // A CSV without a manifest (older versions) is checked row by row: run 1 is not
    // in shard 0/2.
    let bare = tmp("bare");
    std::fs::create_dir_all(bare.parent().unwrap()).unwrap();
    let mut row = read_csv(&csv).unwrap().remove(0);
    row.run = 1;
    let text = format!("{}\n{}\n", skyguide::montecarlo::header(), row.to_csv());
    std::fs::write(&bare, text).unwrap();
    match run(&sweep(&s, 2, 1, (0, 2), bare, true)) {
        Err(SweepError::ForeignRow { msg, .. }) => assert!(msg.contains("shard 0/2"), "{msg}"),
        r => panic!("resumed a row of another shard: {r:?}"),
    }
}

#[test]
fn merge_checks_the_shards_are_one_sweep_and_names_what_is_missing() {
    use skyguide::montecarlo::merge::{merge, MergeError};
    let s = setup(None);
    let one = run(&sweep(&s, 4, 2, (0, 1), tmp("m-one"), false)).unwrap();
    let (a, b) = (tmp("m-s0"), tmp("m-s1"));
    run(&sweep(&s, 4, 1, (0, 2), a.clone(), false)).unwrap();
    run(&sweep(&s, 4, 1, (1, 2), b.clone(), false)).unwrap();
    let m = merge(&[b.clone(), a.clone()]).unwrap();
    assert!(m.missing.is_empty(), "{:?}", m.missing);
    assert_eq!(
        m.rows.iter().map(|r| r.run).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );
    assert_eq!(sorted(m.rows.clone()), sorted(one.clone()));
    assert_eq!(summarise(&m.rows), summarise(&one));
    // Shard 1 absent: named, with its runs.
    let half = merge(std::slice::from_ref(&a)).unwrap();
    assert_eq!(half.missing.shards, [1]);
    assert_eq!(half.missing.runs[0].runs, [1, 3]);
    assert!(half.missing.describe(2).contains("runs missing: 1, 3"));
    // The same shard twice, and a shard of another seed.
    assert!(matches!(
        merge(&[a.clone(), a.clone()]),
        Err(MergeError::DuplicateShard { k: 0, .. })
    ));
    let c = tmp("m-s1-seed12");
    let mut other = sweep(&s, 4, 1, (1, 2), c.clone(), false);
    other.seed = 12;
    run(&other).unwrap();
    match merge(&[a, c]) {
        Err(MergeError::Mismatch { field, .. }) => assert_eq!(field, "seed"),
        r => panic!("merged shards of two seeds: {r:?}"),
    }
}
