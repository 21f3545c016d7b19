//! Simulation speed: one scheduler step of the forest mission (RGC, noise, UGV, metrics,
//! no logging, physics at 500 Hz) against a bare rapier step of the same bodies and
//! colliders, measured in the same run; and the whole forest mission's real-time factor.
//! Then the swarm (issue 27): the step at 5, 10, 20 and 50 followers on a lattice among
//! forest.ron's trees with its growth exponent, and swarm_forest.ron whole, known and
//! with forest_unknown.ron's lidars.

use criterion::{criterion_group, Criterion};
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::sim::{physics, Mission, MissionOptions, Stage};
use skyguide::world::World;
use std::time::{Duration, Instant};

fn setup() -> MissionSetup {
    let w = World::load("forest.ron").expect("forest.ron");
    MissionSetup::from_world(&w, &SetupOptions::default()).expect("plan and fit")
}

fn mission(s: &MissionSetup) -> Mission {
    Mission::new(s, &MissionOptions::new("rgc", 1)).expect("mission")
}

fn bare(w: &World) -> rapier3d::prelude::PhysicsWorld {
    let starts: Vec<[f64; 3]> = (0..w.formation.followers())
        .map(|i| [10.0 + 3.0 * i as f64, 50.0, 6.0])
        .collect();
    let (pw, _) = physics::build(
        w,
        &starts,
        &[],
        &[([2.0, 50.0], 0.0)],
        1.0 / w.spec.sim.physics_hz as f64,
    );
    pw
}

/// Past acquisition, into the flight.
fn into_flight(m: &mut Mission) {
    for _ in 0..6000 {
        if m.step().is_err() {
            break;
        }
    }
}

/// Steps timed in one stretch of a mission (short of its end, so that every timed step
/// is a step of a flying mission, not of one that has stopped).
const CHUNK: u64 = 10_000;

fn bench(c: &mut Criterion) {
    let s = setup();
    let mut m = mission(&s);
    into_flight(&mut m);
    let end = s.traj().duration();
    c.bench_function("sim/mission_step_forest", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let n = left.min(CHUNK);
                if m.time() + (n as f64 + 1.0) * m.state().dt > end {
                    // Untimed: a fresh mission, back into the flight.
                    m = mission(&s);
                    into_flight(&mut m);
                }
                let t = Instant::now();
                for _ in 0..n {
                    let _flying = std::hint::black_box(m.step());
                }
                total += t.elapsed();
                left -= n;
            }
            total
        })
    });
    let mut pw = bare(&s.world);
    c.bench_function("sim/bare_rapier_step_forest", |b| b.iter(|| pw.step()));
}

fn table() {
    let s = setup();
    let mut m = mission(&s);
    let n = 20_000;
    into_flight(&mut m);
    let t = Instant::now();
    for _ in 0..n {
        let _stopped = m.step();
    }
    let step = t.elapsed().as_secs_f64() / n as f64;
    let mut pw = bare(&s.world);
    let t = Instant::now();
    for _ in 0..n {
        pw.step();
    }
    let bare_step = t.elapsed().as_secs_f64() / n as f64;
    let r = mission(&s).run();
    // The same mission with a rerun recording at the world's log rate.
    let path = std::env::temp_dir().join("skyguide-bench.rrd");
    let rec = skyguide::log::Recorder::create(&path, &s).expect("recorder");
    let opts = MissionOptions::new("rgc", 1);
    let mut logged = Mission::builder(&s, &opts)
        .add(Stage::Log, rec)
        .build()
        .expect("mission");
    let t = Instant::now();
    let rl = logged.run();
    logged.finish().expect("recording");
    let with_log = t.elapsed().as_secs_f64();
    let without = r.numbers.mission_time_s / r.real_time_factor;
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    if let Err(e) = std::fs::remove_file(&path) {
        eprintln!("{}: {e}", path.display());
    }
    println!(
        "\nsimulation speed (forest.ron, 500 Hz, {} UAVs + UGV, {} static colliders)",
        s.world.formation.followers(),
        s.world.obstacles.len()
    );
    println!("  mission step      {:.2} us", step * 1e6);
    println!(
        "  bare rapier step  {:.2} us   ratio {:.2}",
        bare_step * 1e6,
        step / bare_step
    );
    println!(
        "  whole mission: {:.1} s simulated, real-time factor {:.0}x (reached goal: {})",
        r.numbers.mission_time_s, r.real_time_factor, r.reached_goal
    );
    println!(
        "  with a rerun recording at {} Hz: {:.2} s wall vs {:.2} s without: logging costs {:.0} % of the simulation ({} MB, reached goal: {})",
        s.world.spec.sim.log_hz,
        with_log,
        without,
        100.0 * (with_log - without) / without,
        size / 1_000_000,
        rl.reached_goal
    );
}

/// forest.ron's trees with `n` followers on a hexagonal lattice 3 m apart (r_max grows
/// with n; safety distance 0.8 m, so that the smallest formation fits its passages).
fn lattice_forest(n: usize) -> MissionSetup {
    let src = std::fs::read_to_string(skyguide::world::resolve("forest.ron").expect("forest.ron"))
        .expect("forest.ron");
    let unit = skyguide_controllers::shapes::lattice_slots(n, 1.0);
    let mut spacing = f64::INFINITY;
    for (i, p) in unit.iter().enumerate() {
        for q in &unit[i + 1..] {
            spacing = spacing.min((p[0] - q[0]).hypot(p[1] - q[1]));
        }
    }
    let r_max = 3.0 / spacing;
    let src = src.replace(
        "formation: (followers: 5, r_max: 8.0, safety_distance: 1.5)",
        &format!(
            "formation: (shape: Lattice, followers: {n}, r_max: {r_max}, safety_distance: 0.8)"
        ),
    );
    let w = World::from_str(&src, std::path::Path::new("lattice_forest.ron")).expect("world");
    MissionSetup::from_world(&w, &SetupOptions::default()).expect("plan and fit")
}

/// swarm_forest.ron, with forest_unknown.ron's sensing section when `sensed`.
fn swarm_forest(sensed: bool) -> MissionSetup {
    let mut src = std::fs::read_to_string(
        skyguide::world::resolve("swarm_forest.ron").expect("swarm_forest.ron"),
    )
    .expect("swarm_forest.ron");
    if sensed {
        let unknown = std::fs::read_to_string(
            skyguide::world::resolve("forest_unknown.ron").expect("forest_unknown.ron"),
        )
        .expect("forest_unknown.ron");
        let start = unknown
            .find("    sensing: Some((")
            .expect("a sensing section");
        let len = unknown[start..].find("    )),\n").expect("its end") + "    )),\n".len();
        let at = src.find("    sim: (").expect("a sim section");
        src.insert_str(at, &unknown[start..start + len]);
    }
    let w = World::from_str(&src, std::path::Path::new("swarm_forest.ron")).expect("world");
    MissionSetup::from_world(&w, &SetupOptions::default()).expect("plan and fit")
}

fn swarm_table() {
    println!("\nswarm: one mission step among forest.ron's trees, followers on a lattice 3 m apart (apf, 500 Hz; the median of five stretches of 4000 steps, from 12 s into the flight)");
    let mut rows = Vec::new();
    for n in [5usize, 10, 20, 50] {
        let s = lattice_forest(n);
        // apf: rgc draws two of fifty together within the first seconds (issue 27).
        let mut m = Mission::new(&s, &MissionOptions::new("apf", 1)).expect("mission");
        into_flight(&mut m);
        // Five stretches of 4000 steps each; the median stretch's step.
        let mut stopped = None;
        let mut stretches: Vec<f64> = (0..5)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..4_000 {
                    if let Err(stop) = m.step() {
                        stopped = Some(stop);
                    }
                }
                t.elapsed().as_secs_f64() / 4_000.0
            })
            .collect();
        stretches.sort_by(f64::total_cmp);
        let step = stretches[2];
        let rtf = m.state().dt / step;
        if let Some(stop) = stopped {
            println!("  n = {n:>2}: the mission stopped ({stop:?}): no row");
            continue;
        }
        println!(
            "  n = {n:>2}: {:8.2} us per step, {rtf:6.0}x real time",
            step * 1e6
        );
        rows.push(((n as f64).ln(), step.ln()));
    }
    // Least-squares slope of log(step) on log(n): the growth exponent.
    let k = rows.len() as f64;
    let (mx, my) = rows
        .iter()
        .fold((0.0, 0.0), |a, r| (a.0 + r.0 / k, a.1 + r.1 / k));
    let (sxy, sxx) = rows.iter().fold((0.0, 0.0), |a, r| {
        (a.0 + (r.0 - mx) * (r.1 - my), a.1 + (r.0 - mx) * (r.0 - mx))
    });
    println!(
        "  growth exponent (step ~ n^e, 5..50): e = {:.2}",
        sxy / sxx
    );
    for sensed in [false, true] {
        let s = swarm_forest(sensed);
        for law in ["rgc", "apf"] {
            // The median of three flights (the same mission each time).
            let mut flights: Vec<_> = (0..3)
                .map(|_| {
                    Mission::new(&s, &MissionOptions::new(law, 1))
                        .expect("mission")
                        .run()
                })
                .collect();
            flights.sort_by(|a, b| a.real_time_factor.total_cmp(&b.real_time_factor));
            let r = &flights[1];
            println!(
                "  swarm_forest{} {law}: {:.0}x real time over {:.1} s, median of 3 (reached goal: {}, collisions: {})",
                if sensed { " with forest_unknown's lidars" } else { "" },
                r.real_time_factor,
                r.numbers.mission_time_s,
                r.reached_goal,
                r.collisions
            );
        }
    }
}

criterion_group!(benches, bench);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    table();
    swarm_table();
}
