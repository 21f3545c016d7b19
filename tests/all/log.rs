//! Rerun recordings: a short mission is written and read back with rerun's own decoder.

use skyguide::plan::{Method, Problem};
use skyguide::sim::{ControllerKind, Mission, MissionOptions};
use skyguide::world::World;

#[test]
fn recording_holds_the_scene_the_vehicles_and_the_scalars() {
    let w = World::load("narrow_gap.ron").unwrap();
    let pb = Problem::from_world(&w);
    let plan = Method::Proposed.planner().plan(&pb).unwrap();
    let tr = skyguide::traj::fit_method(&pb, &w, &plan).unwrap();
    let path = std::env::temp_dir().join(format!("skyguide-test-{}.rrd", std::process::id()));
    let mut m = Mission::new(
        &w,
        tr.fit.traj.clone(),
        tr.formation.clone().unwrap(),
        MissionOptions {
            controller: ControllerKind::Rgc,
            seed: 1,
            keep_samples: false,
            disturbed: false,
        },
    )
    .unwrap();
    let rec = skyguide::log::Recorder::create(&path, &w, &pb, &plan, &tr.fit.traj, &tr.fit.nodes)
        .unwrap();
    m.set_log(Box::new(rec));
    // A short stretch of the mission: 20 s of simulated time.
    for _ in 0..10_000 {
        assert!(m.step().is_none());
    }
    drop(m.take_log());
    let (entities, rows) = skyguide::log::recorded_entities(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    for want in [
        "/world/map",
        "/world/uavs",
        "/world/ugv",
        "/world/obstacles/boxes",
        "/world/obstacles/trees",
        "/world/corridor/region",
        "/world/corridor/boundary",
        "/world/trajectory",
        "/world/plan/w_fin",
        "/world/formation/polygon",
        "/metrics/error_x",
        "/metrics/size",
        "/metrics/ugv_clearance",
    ] {
        assert!(entities.contains(want), "{want} missing from {entities:?}");
    }
    // 25 Hz for 20 s: about 500 rows of each per-step entity.
    assert!(rows > 500 * 10, "{rows} rows");
}
