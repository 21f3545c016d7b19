//! Rerun recordings: a short mission is written and read back with rerun's own decoder.

use skyguide::sim::{Mission, MissionOptions, Stage};
use skyguide::world::World;

/// Record `steps` physics steps of the world's mission with RGC, check the mission with
/// `check`, and read the file back: its entity paths and rows.
fn record(
    w: &World,
    tag: &str,
    steps: usize,
    check: impl Fn(&Mission),
) -> (std::collections::BTreeSet<String>, usize) {
    let s = super::sim::setup(w);
    let path = std::env::temp_dir().join(format!("skyguide-test-{tag}-{}.rrd", std::process::id()));
    let rec = skyguide::log::Recorder::create(&path, &s).unwrap();
    let opts = MissionOptions::new("rgc", 1);
    let mut m = Mission::builder(&s, &opts)
        .add(Stage::Log, rec)
        .build()
        .unwrap();
    for _ in 0..steps {
        assert!(m.step().is_ok());
    }
    check(&m);
    m.finish().unwrap();
    let read = skyguide::log::recorded_entities(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    read
}

#[test]
fn recording_holds_the_scene_the_vehicles_and_the_scalars() {
    // A short stretch of the mission: 20 s of simulated time.
    let (entities, rows) = record(
        &World::load("narrow_gap.ron").unwrap(),
        "plain",
        10_000,
        |_| {},
    );
    for want in [
        "/world/map",
        "/world/uavs",
        "/world/ugvs/0",
        "/world/ugvs/0/body",
        "/world/formation/graph",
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

#[test]
fn recording_marks_each_ugv_and_the_graph_before_and_after_a_loss() {
    let mut w = World::load("narrow_gap.ron").unwrap();
    w.spec.vehicles.ugvs = vec![Default::default(), Default::default()];
    w.spec.faults = vec![skyguide::world::FaultSpec::UavLost { uav: 1, at: 5.0 }];
    // 10 s: the loss at 5 s and its detection 0.3 s later.
    let (entities, _) = record(&w, "fault", 5_000, |m| {
        assert_eq!(m.state().formation.version, 1, "the formation was rebuilt");
    });
    for want in [
        "/world/ugvs/0",
        "/world/ugvs/1",
        "/world/ugvs/1/body",
        "/world/faults/1/before",
        "/world/faults/1/after",
        "/faults",
    ] {
        assert!(entities.contains(want), "{want} missing from {entities:?}");
    }
}
