//! Sensing and replanning speed: a lidar scan of five UAVs × 360 rays against forest.ron's
//! colliders; one replan (reroute: genAStar → optRecon → genCorridor → W_fin → fit →
//! genFormation, and refit of the committed route) on the map sensed 120 s into the
//! forest_unknown mission (400 × 200 cells); the replan latencies of the whole mission;
//! and that mission's real-time factor on one core.

use criterion::{criterion_group, Criterion};
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::replan::{Replanner, StartState};
use skyguide::sensing::{Lidar, SensedMap};
use skyguide::sim::physics::{self, range};
use skyguide::sim::{Mission, MissionOptions, PlanReference};
use skyguide::world::{SensingSpec, World};
use std::hint::black_box;
use std::sync::Arc;

fn world(name: &str) -> World {
    World::load(name).expect("world")
}

/// forest.ron's colliders with five UAVs spread round the start, and their lidars
/// (360 rays, 40 m).
fn scan_scene() -> (rapier3d::prelude::PhysicsWorld, Vec<Lidar>, Vec<[f64; 3]>) {
    let w = world("forest.ron");
    let starts: Vec<[f64; 3]> = (0..5)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 5.0;
            [120.0 + 6.0 * a.cos(), 60.0 + 6.0 * a.sin(), 6.0]
        })
        .collect();
    let (mut pw, _) = physics::build(&w, &starts, &[], &[([2.0, 50.0], 0.0)], 0.002);
    // One step puts the colliders into the broad phase the rays are cast through.
    pw.step();
    let spec = SensingSpec {
        range: 40.0,
        rays: 360,
        ..SensingSpec::default()
    };
    let lidars = (0..5).map(|i| Lidar::new(&spec, i)).collect();
    (pw, lidars, starts)
}

/// The forest_unknown mission flown to t = 120 s: its sensed map, committed plan and time.
fn mid_mission() -> (MissionSetup, SensedMap, Arc<PlanReference>, f64) {
    let w = world("forest_unknown.ron");
    let s = MissionSetup::from_world(&w, &SetupOptions::default()).expect("setup");
    let mut m = Mission::new(&s, &MissionOptions::new("rgc", 1)).expect("mission");
    while m.time() < 120.0 {
        if m.step().is_err() {
            break;
        }
    }
    let st = m.state();
    let map = st.sensed.clone().expect("sensing mission");
    let plan = st.planning.committed.clone().expect("a plan");
    let t = m.time();
    drop(m);
    (s, map, plan, t)
}

fn bench(c: &mut Criterion) {
    let (pw, mut lidars, starts) = scan_scene();
    let mut tree = range::ObstacleTree::new(&pw);
    let hits: usize = lidars
        .iter_mut()
        .zip(&starts)
        .map(|(l, o)| {
            range::cast_scan(&pw, &mut tree, l, 0, *o)
                .rays
                .iter()
                .filter(|r| r.hit)
                .count()
        })
        .sum();
    println!("scan of 5 x 360 rays: {hits} returns");
    assert!(hits > 100, "the rays meet the trunks");
    c.bench_function("sensing/scan_5x360_forest", |b| {
        b.iter(|| {
            for (i, (l, o)) in lidars.iter_mut().zip(&starts).enumerate() {
                black_box(range::cast_scan(&pw, &mut tree, l, i as u32, *o));
            }
        })
    });
    let (s, map, plan, t) = mid_mission();
    let horizon = s.world.spec.sensing.as_ref().map_or(60.0, |x| x.horizon_m);
    let replanner = Replanner::new(&s.world, horizon);
    let now = plan.reference(t);
    let from = StartState {
        position: now.leader,
        derivs: plan.derivatives(t),
        scale: now.scale,
        urgent: false,
    };
    c.bench_function("replan/reroute_forest_unknown_t120", |b| {
        b.iter(|| black_box(replanner.reroute(&map, &from).is_ok()))
    });
    if let Ok(p) = replanner.reroute(&map, &from) {
        c.bench_function("replan/refit_forest_unknown_t120", |b| {
            b.iter(|| black_box(replanner.refit(&map, &from, &p.route, p.exact_room).is_ok()))
        });
    }
}

fn table() {
    let w = world("forest_unknown.ron");
    let s = MissionSetup::from_world(&w, &SetupOptions::default()).expect("setup");
    let r = Mission::new(&s, &MissionOptions::new("rgc", 1))
        .expect("mission")
        .run();
    let n = &r.numbers;
    println!("\nforest_unknown.ron (rgc, seed 1), the whole mission on one core:");
    println!(
        "  reached goal {}, {} collisions, {:.1} s, {:.0} m flown, {} replans, {} emergency stops",
        r.reached_goal,
        r.collisions,
        n.mission_time_s,
        n.distance_flown_m,
        n.replans,
        n.emergency_stops
    );
    println!(
        "  replan latency (every attempt): p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
        n.replan_latency_ms_p50, n.replan_latency_ms_p99, n.replan_latency_ms_max
    );
    println!("  real-time factor {:.0}x", r.real_time_factor);
}

criterion_group!(benches, bench);

fn main() {
    benches();
    table();
    Criterion::default().configure_from_args().final_summary();
}
