//! Simulation speed: one scheduler step of the forest mission (RGC, noise, UGV, metrics,
//! no logging, physics at 500 Hz) against a bare rapier step of the same bodies and
//! colliders, measured in the same run; and the whole forest mission's real-time factor.

use criterion::{criterion_group, Criterion};
use skyguide::plan::{Method, Problem};
use skyguide::sim::{physics, ControllerKind, Mission, MissionOptions};
use skyguide::world::World;
use std::time::Instant;

fn setup() -> (World, Mission) {
    let w = World::load("forest.ron").expect("forest.ron");
    let pb = Problem::from_world(&w);
    let plan = Method::Proposed.planner().plan(&pb).expect("plan");
    let tr = skyguide::traj::fit_method(&pb, &w, &plan).expect("fit");
    let m = Mission::new(
        &w,
        tr.fit.traj.clone(),
        tr.formation.clone().expect("F_r"),
        MissionOptions {
            controller: ControllerKind::Rgc,
            seed: 1,
            keep_samples: false,
            disturbed: false,
        },
    )
    .expect("mission");
    (w, m)
}

fn bare(w: &World) -> rapier3d::prelude::PhysicsWorld {
    let starts: Vec<[f64; 3]> = (0..w.formation.followers())
        .map(|i| [10.0 + 3.0 * i as f64, 50.0, 6.0])
        .collect();
    let (pw, _) = physics::build(
        w,
        &starts,
        &[],
        [2.0, 50.0],
        0.0,
        1.0 / w.spec.sim.physics_hz as f64,
    );
    pw
}

fn bench(c: &mut Criterion) {
    let (w, mut m) = setup();
    // Past acquisition, into the flight.
    for _ in 0..6000 {
        let _ = m.step();
    }
    c.bench_function("sim/mission_step_forest", |b| b.iter(|| m.step()));
    let mut pw = bare(&w);
    c.bench_function("sim/bare_rapier_step_forest", |b| b.iter(|| pw.step()));
}

fn table() {
    let (w, mut m) = setup();
    let n = 20_000;
    for _ in 0..6000 {
        let _ = m.step();
    }
    let t = Instant::now();
    for _ in 0..n {
        let _ = m.step();
    }
    let step = t.elapsed().as_secs_f64() / n as f64;
    let mut pw = bare(&w);
    let t = Instant::now();
    for _ in 0..n {
        pw.step();
    }
    let bare_step = t.elapsed().as_secs_f64() / n as f64;
    let (_, mut whole) = setup();
    let r = whole.run();
    // The same mission with a rerun recording at the world's log rate.
    let (w2, mut logged) = setup();
    let pb = Problem::from_world(&w2);
    let plan = Method::Proposed.planner().plan(&pb).expect("plan");
    let tr = skyguide::traj::fit_method(&pb, &w2, &plan).expect("fit");
    let path = std::env::temp_dir().join("skyguide-bench.rrd");
    let rec = skyguide::log::Recorder::create(&path, &w2, &pb, &plan, &tr.fit.traj, &tr.fit.nodes)
        .expect("recorder");
    logged.set_log(Box::new(rec));
    let t = Instant::now();
    let rl = logged.run();
    drop(logged.take_log());
    let with_log = t.elapsed().as_secs_f64();
    let without = r.mission_time_s / r.real_time_factor;
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let _ = std::fs::remove_file(&path);
    println!(
        "\nsimulation speed (forest.ron, 500 Hz, {} UAVs + UGV, {} static colliders)",
        w.formation.followers(),
        w.obstacles.len()
    );
    println!("  mission step      {:.2} us", step * 1e6);
    println!(
        "  bare rapier step  {:.2} us   ratio {:.2}",
        bare_step * 1e6,
        step / bare_step
    );
    println!(
        "  whole mission: {:.1} s simulated, real-time factor {:.0}x (reached goal: {})",
        r.mission_time_s, r.real_time_factor, r.reached_goal
    );
    println!(
        "  with a rerun recording at {} Hz: {:.2} s wall vs {:.2} s without: logging costs {:.0} % of the simulation ({} MB, reached goal: {})",
        w.spec.sim.log_hz,
        with_log,
        without,
        100.0 * (with_log - without) / without,
        size / 1_000_000,
        rl.reached_goal
    );
}

criterion_group!(benches, bench);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    table();
}
