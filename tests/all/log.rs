//! Rerun recordings: a short mission is written and read back with rerun's own decoder.

use skyguide::sim::{Mission, MissionOptions, Stage};
use skyguide::world::World;

#[test]
fn recording_holds_the_scene_the_vehicles_and_the_scalars() {
    let w = World::load("narrow_gap.ron").unwrap();
    let s = super::sim::setup(&w);
    let path = std::env::temp_dir().join(format!("skyguide-test-{}.rrd", std::process::id()));
    let rec = skyguide::log::Recorder::create(&path, &s).unwrap();
    let opts = MissionOptions::new("rgc", 1);
    let mut m = Mission::builder(&s, &opts)
        .add(Stage::Log, rec)
        .build()
        .unwrap();
    // A short stretch of the mission: 20 s of simulated time.
    for _ in 0..10_000 {
        assert!(m.step().is_ok());
    }
    m.finish().unwrap();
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
