//! The command line as a user runs it: exit statuses, JSON on stdout, written files.

use std::process::Command;

fn skyguide(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_skyguide"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run skyguide")
}

/// [`skyguide`], which must succeed.
fn skyguide_ok(args: &[&str]) -> std::process::Output {
    let out = skyguide(args);
    assert!(
        out.status.success(),
        "skyguide {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn plan_json_is_one_document_with_three_methods() {
    let out = skyguide(&["plan", "forest.ron", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    let methods = v["methods"].as_array().unwrap();
    let names: Vec<&str> = methods
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["proposed", "astar", "theta_star"]);
    for m in methods {
        for key in [
            "path_length_m",
            "min_clearance_m",
            "mean_clearance_m",
            "turning_deg",
            "plan_time_ms",
            "waypoints",
        ] {
            assert!(m[key].is_number(), "{key} in {m}");
        }
    }
    assert!(methods[0]["corridor_half_width_min_m"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_world_exits_2_naming_file_line_and_field() {
    let dir = std::env::temp_dir().join(format!("skyguide-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::fs::read_to_string(super::world_path("forest.ron"))
        .unwrap()
        .replace("c: 0.9,", "c: 2.0,");
    let path = dir.join("bad.ron");
    std::fs::write(&path, &src).unwrap();
    let line = src.lines().position(|l| l.contains("c: 2.0,")).unwrap() + 1;
    let out = skyguide(&["plan", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("bad.ron:{line}")) && err.contains("planner.c"),
        "{err}"
    );
    let out = skyguide(&["plan", "does_not_exist.ron"]);
    assert_eq!(out.status.code(), Some(2));
    let out = skyguide(&["plan", "forest.ron", "--bogus-flag"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_scattered_start_with_no_room_exits_2_naming_its_field_and_line() {
    // paper_iv_b.ron with 40 followers on a lattice, 2 m apart, scattered over 1.5 r_max:
    // the world validates, but its start cannot be drawn, and nothing has flown.
    let dir = std::env::temp_dir().join(format!("skyguide-cli-start-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::fs::read_to_string(super::world_path("paper_iv_b.ron"))
        .unwrap()
        .replace(
            "formation: (followers: 5, r_max: 5.0, safety_distance: 1.5)",
            "formation: (shape: Lattice, followers: 40, r_max: 5.0, safety_distance: 1.0)",
        )
        .replace(
            "start: Scattered(spread: 3.0,",
            "start: Scattered(spread: 1.5,",
        );
    let path = dir.join("crowded.ron");
    std::fs::write(&path, &src).unwrap();
    let line = src.lines().position(|l| l.contains("spread: 1.5")).unwrap() + 1;
    let out = skyguide(&["world", path.to_str().unwrap(), "--no-rrd"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("crowded.ron:{line}")) && err.contains("sim.start.spread"),
        "{err}"
    );
    assert!(
        out.stdout.is_empty(),
        "nothing flown: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn unreachable_goal_exits_1_with_no_path() {
    let out = skyguide(&["plan", "unreachable.ron"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no path"));
}

#[test]
fn plan_out_writes_figure_and_data() {
    let dir = std::env::temp_dir().join(format!("skyguide-out-{}", std::process::id()));
    let out = skyguide(&["plan", "narrow_gap.ron", "--out", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = std::fs::read(dir.join("plan.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let npy = std::fs::read(dir.join("f_o.npy")).unwrap();
    assert_eq!(&npy[..6], b"\x93NUMPY");
    let header = String::from_utf8_lossy(&npy[10..128]);
    assert!(header.contains("'shape': (200, 400)"), "{header}");
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("map.json")).unwrap()).unwrap();
    assert_eq!(meta["cell_m"], 0.5);
    let csv = std::fs::read_to_string(dir.join("waypoints_proposed.csv")).unwrap();
    assert!(csv.starts_with("x,y\n10,30\n"), "{csv}");
    assert!(csv.trim_end().ends_with("190,70"), "{csv}");
}

#[test]
fn plan_out_keeps_what_came_before_a_failure_and_exits_1() {
    // A gap no formation fits: the proposed method refuses, the baselines still plan.
    let src = super::tight_gap_source();
    let dir = std::env::temp_dir().join(format!("skyguide-tight-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let world = dir.join("tight.ron");
    std::fs::write(&world, src).unwrap();
    let out_dir = dir.join("out");
    let out = skyguide(&[
        "plan",
        world.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no route leaves room for the formation"),
        "{err}"
    );
    for f in [
        "map.json",
        "occupancy.npy",
        "f_o.npy",
        "plan.png",
        "waypoints_astar.csv",
    ] {
        assert!(out_dir.join(f).is_file(), "{f} missing after the failure");
    }
}

#[test]
fn trajectory_csv_holds_the_trajectory_exactly() {
    let dir = std::env::temp_dir().join(format!("skyguide-csv-{}", std::process::id()));
    let out = skyguide(&["plan", "narrow_gap.ron", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success());
    let csv = std::fs::read_to_string(dir.join("trajectory_proposed.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(
        rows.windows(2).all(|w| w[1][0] > w[0][0]),
        "time stamps strictly increase"
    );
    // Central differences of the positions give the velocities to well below 1e-6 of the
    // speed (they are written in full, not to four decimals).
    let mut worst: f64 = 0.0;
    for w in rows.windows(3) {
        let dt = w[2][0] - w[0][0];
        if (w[1][0] - w[0][0] - (w[2][0] - w[1][0])).abs() > 1e-9 {
            continue;
        }
        let fd = [(w[2][1] - w[0][1]) / dt, (w[2][2] - w[0][2]) / dt];
        let speed = w[1][3].hypot(w[1][4]).max(0.1);
        let err = (fd[0] - w[1][3]).hypot(fd[1] - w[1][4]) / speed;
        // Central differences are O(dt²): the written values must not add to that.
        let truncation = dt * dt * (w[1][7].hypot(w[1][8])) / speed;
        worst = worst.max(err - truncation);
    }
    assert!(
        worst < 1e-6,
        "finite-difference velocity off by {worst:e} of the speed"
    );
}

#[test]
fn world_json_reports_the_mission() {
    let dir = std::env::temp_dir().join(format!("skyguide-world-{}", std::process::id()));
    let rrd = dir.join("m.rrd");
    let out = skyguide(&[
        "world",
        "narrow_gap.ron",
        "--json",
        "--seed",
        "3",
        "--out",
        dir.to_str().unwrap(),
        "--rrd",
        rrd.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    for key in [
        "gmae_x",
        "gmae_y",
        "fse_x",
        "fse_y",
        "ugv_min_clearance_m",
        "mission_time_s",
        "real_time_factor",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
    assert_eq!(v["reached_goal"], true);
    assert_eq!(v["collisions"], 0);
    assert_eq!(v["controller"], "rgc");
    assert_eq!(v["seed"], 3);
    // The time series recomputes the reported GMAE_x.
    let csv = std::fs::read_to_string(dir.join("mission.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (mut sum, mut n) = (0.0, 0usize);
    for line in lines {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        if f[col("after_acquisition")] == 1.0 {
            for i in 0..5 {
                sum += (f[col(&format!("uav{i}_x"))] - f[col(&format!("slot{i}_x"))]).abs();
                n += 1;
            }
        }
    }
    let gmae_x = sum / n as f64;
    assert!(
        (gmae_x - v["gmae_x"].as_f64().unwrap()).abs() < 1e-4,
        "{gmae_x} vs {}",
        v["gmae_x"]
    );
    for png in [
        "fig7_trajectories.png",
        "fig8_errors.png",
        "fig9_size_clearance.png",
    ] {
        assert_eq!(&std::fs::read(dir.join(png)).unwrap()[..4], b"\x89PNG");
    }
    assert!(
        std::fs::metadata(&rrd).unwrap().len() > 100_000,
        "recording written"
    );
    let out = skyguide(&["world", "unreachable.ron"]);
    assert_eq!(out.status.code(), Some(1));
    let out = skyguide(&["world", "forest.ron", "--controller", "pid"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn reproduce_writes_the_report_with_every_table_and_the_figures() {
    let dir = std::env::temp_dir().join(format!("skyguide-repro-{}", std::process::id()));
    let out = skyguide(&[
        "reproduce",
        "--out",
        dir.to_str().unwrap(),
        "--repeats",
        "1",
        "--iv-b-runs",
        "2",
        "--iv-b-further-runs",
        "2",
        "--oracle-runs",
        "2",
        "--oracle-densities",
        "100",
        "--density-runs",
        "1",
        "--tune-seeds",
        "100..101",
        "--tune-time-limit",
        "80",
        "--tune-evaluations",
        "2",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert_eq!(
        md,
        String::from_utf8_lossy(&out.stdout),
        "stdout is the report"
    );
    for heading in [
        "## Table I",
        "## Table II",
        "## Section IV-A",
        "## Section IV-B",
        "## Beyond the paper: the closed loop against the oracle",
        "### Against forest density",
    ] {
        assert!(md.contains(heading), "{heading} missing");
    }
    // Five map sizes, nine controller cells, six plan rows, two missions: each a table
    // row holding measured numbers beside the paper's.
    let rows = |prefix: &str| md.lines().filter(|l| l.starts_with(prefix)).count();
    assert_eq!(rows("| 400×200 |") + rows("| 800×400 |"), 2);
    assert_eq!(rows("| FM |") + rows("| DF |") + rows("| DFM |"), 9);
    assert_eq!(rows("| forest |") + rows("| paper_random |"), 6);
    // IV-B: the protocol at the world's and at the tuned gains for four laws, four
    // further settings for RGC and APF; every RGC and APF run of the protocol
    // successful and acquired.
    for setting in [
        "paper protocol",
        "paper protocol, tuned gains",
        "paper-exact options",
        "with filter",
        "with wind",
        "ours: forest.ron",
    ] {
        assert_eq!(
            rows(&format!("| {setting} | rgc | 2 |")),
            1,
            "{setting}\n{md}"
        );
        assert_eq!(rows(&format!("| {setting} | apf | 2 |")), 1, "{setting}");
    }
    for law in ["rgc_distributed", "apf_pairwise"] {
        assert_eq!(
            rows(&format!("| paper protocol, tuned gains | {law} | 2 |")),
            1,
            "{law}"
        );
    }
    for setting in ["paper protocol", "paper protocol, tuned gains"] {
        for law in ["rgc", "apf"] {
            assert!(
                md.contains(&format!("| {setting} | {law} | 2 | 2 | 2 |")),
                "{md}"
            );
        }
    }
    // Each law's tuning is a row; the claims tables hold a verdict for every claim and
    // pair of laws.
    for law in ["rgc", "rgc_distributed", "apf", "apf_pairwise"] {
        assert_eq!(rows(&format!("| `{law}` | ")), 1, "tuning of {law}");
    }
    assert_eq!(rows("| GMAE x lower | "), 2, "{md}");
    assert_eq!(rows("| controller cost lower (Table II) | "), 2, "{md}");
    let verdicts = md
        .lines()
        .filter(|l| l.starts_with("| GMAE x lower | "))
        .flat_map(|l| {
            let cells: Vec<&str> = l.split(" | ").collect();
            // claim, paper, the verdicts, the note
            cells[2..cells.len() - 1]
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
        })
        .collect::<Vec<_>>();
    // Four pairs at the tuned gains, rgc against apf at the world's.
    assert_eq!(verdicts.len(), 5, "{verdicts:?}");
    assert!(
        verdicts
            .iter()
            .all(|v| ["holds", "**reversed**", "**not distinguishable**"]
                .iter()
                .any(|w| v.starts_with(w))),
        "{verdicts:?}"
    );
    assert!(!md.contains("NaN"), "{md}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(doc["table_i"].as_array().map(Vec::len), Some(5));
    assert_eq!(doc["table_ii"].as_array().map(Vec::len), Some(9));
    assert_eq!(doc["iv_a"].as_array().map(Vec::len), Some(6));
    let iv_b = doc["iv_b"]["rows"].as_array().unwrap();
    assert_eq!(iv_b.len(), 14);
    for r in iv_b {
        for m in [
            "gmae_x",
            "gmae_y",
            "fse_x",
            "fse_y",
            "size_error_std_m",
            "ugv_steering_effort",
            "ugv_energy_j",
            "acquisition_time_s",
        ] {
            assert!(
                r[m]["mean"].as_f64().is_some_and(f64::is_finite),
                "{m} of {r}"
            );
            assert_eq!(r[m]["ci95"].as_array().map(Vec::len), Some(2));
        }
    }
    // Four pairs at the tuned protocol, RGC − APF in the five others.
    assert_eq!(doc["iv_b"]["paired"].as_array().map(Vec::len), Some(9));
    let tuning = doc["iv_b"]["tuning"]["laws"].as_array().unwrap();
    assert_eq!(tuning.len(), 4);
    for t in tuning {
        assert_eq!(t["candidates"].as_u64(), Some(2), "{t}");
        assert!(t["world_file"]
            .as_str()
            .is_some_and(|s| s.starts_with("control: (")));
    }
    // The oracle section: each law sensed against known over 2 forests, and 1 forest at
    // 100 trunks, every law both ways.
    for lead in ["| rgc | ", "| apf | ", "| 100, rgc | ", "| 100, apf | "] {
        assert_eq!(rows(lead), 1, "{lead}\n{md}");
    }
    let o = &doc["oracle"];
    assert_eq!(o["runs"].as_u64(), Some(2));
    assert_eq!(o["pairing"].as_array().map(Vec::len), Some(2));
    assert_eq!(o["density"].as_array().map(Vec::len), Some(1));
    for p in o["pairing"].as_array().unwrap() {
        assert_eq!(p["runs"].as_u64(), Some(2), "{p}");
    }
    for f in [
        "iv_a_forest/plan.png",
        "iv_b_rgc/fig7_trajectories.png",
        "iv_b_apf/mission.csv",
        "iv_b_apf_pairwise/fig8_errors.png",
        "iv_b_fig8_laws.png",
        "iv_b_fig9_laws.png",
        "oracle/runs.csv",
        "oracle/density.png",
        "oracle/density.csv",
        "oracle/density-100/runs.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_oracle_options_refuse_what_they_cannot_do() {
    // A known map has no oracle twin; a density sweep needs the oracle and a forest.
    let out = skyguide(&["montecarlo", "forest.ron", "--runs", "1", "--oracle"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no `sensing` section"));
    let out = skyguide(&[
        "montecarlo",
        "late_wall.ron",
        "--runs",
        "1",
        "--densities",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--densities needs --oracle"));
    let out = skyguide(&[
        "montecarlo",
        "late_wall.ron",
        "--runs",
        "1",
        "--oracle",
        "--densities",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no `obstacles.random`"));
}

#[test]
fn merge_refuses_an_incomplete_sweep_and_summarises_a_complete_one() {
    let dir = std::env::temp_dir().join(format!("skyguide-cli-merge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for k in 0..2 {
        let shard_dir = dir.join(format!("shard-{k}"));
        let shard = format!("{k}/2");
        let out = skyguide(&[
            "montecarlo",
            "narrow_gap.ron",
            "--runs",
            "2",
            "--controller",
            "rgc",
            "--jobs",
            "1",
            "--shard",
            &shard,
            "--out",
            shard_dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let s0 = dir.join("shard-0");
    let merged = dir.join("merged");
    let out = skyguide(&[
        "merge",
        s0.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("shards missing (of 2): 1") && err.contains("rgc: runs missing: 1"),
        "{err}"
    );
    let s1 = dir.join("shard-1");
    let out = skyguide(&[
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["complete"], true);
    assert_eq!(v["controllers"][0]["runs"], 2);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(merged.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(file, v);
    assert!(merged.join("boxplots.png").is_file() && merged.join("merged.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tune_prints_its_search_and_refuses_bad_flags() {
    let out = skyguide(&[
        "tune",
        "narrow_gap.ron",
        "--law",
        "apf",
        "--seeds",
        "0..1",
        "--evaluations",
        "3",
        "--time-limit",
        "30",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["law"], "apf");
    assert_eq!(doc["trace"].as_array().map(Vec::len), Some(3));
    assert_eq!(doc["time_limit_s"].as_f64(), Some(30.0));
    let best = doc["best"]["objective"].as_f64().unwrap();
    assert!(doc["trace"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["objective"].as_f64().is_none_or(|o| o >= best)));
    for bad in [
        &["--law", "pid"][..],
        &["--law", "apf", "--seeds", "5..3"],
        &["--law", "apf", "--seeds", "x"],
        &["--law", "apf", "--time-limit", "-1"],
    ] {
        let mut args = vec!["tune", "narrow_gap.ron"];
        args.extend_from_slice(bad);
        let out = skyguide(&args);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
    let out = skyguide(&["reproduce", "--tune-seeds", "10..13"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("overlap"));
}

/// `world --run K` flies run K of `montecarlo` as the sweep flies it: the same forest,
/// seed and disturbances give the same mission, number for number.
#[test]
fn world_run_k_flies_the_sweeps_run_k() {
    let dir = std::env::temp_dir().join(format!("skyguide-run-k-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    skyguide_ok(&[
        "montecarlo",
        "forest_windy.ron",
        "--runs",
        "2",
        "--controller",
        "rgc",
        "--seed",
        "5",
        "--jobs",
        "1",
        "--out",
        d,
    ]);
    let rows = skyguide::montecarlo::read_csv(&dir.join("runs.csv")).unwrap();
    let row = rows.iter().find(|r| r.run == 1).expect("run 1's row");
    let out = skyguide_ok(&[
        "world",
        "forest_windy.ron",
        "--run",
        "1",
        "--sweep-seed",
        "5",
        "--no-rrd",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["seed"].as_u64(), Some(row.seed));
    assert_eq!(
        v["mission_time_s"].as_f64(),
        Some(row.numbers.mission_time_s)
    );
    assert_eq!(v["gmae_x"].as_f64(), Some(row.numbers.gmae_x));
    assert_eq!(
        v["distance_flown_m"].as_f64(),
        Some(row.numbers.distance_flown_m)
    );
    // Run 0 is another forest and another wind: another mission.
    let other = rows.iter().find(|r| r.run == 0).expect("run 0's row");
    assert_ne!(other.numbers.mission_time_s, row.numbers.mission_time_s);
}
