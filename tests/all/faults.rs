//! Faults in flight: a UAV lost (silent, or falling with its radio on), a sensor out, a
//! radio link lost; detection from what is heard, the rebuilt formation, the recovery.

use skyguide::sim::{FaultKind, Mission, MissionOptions, MissionResult, UavId};
use skyguide::world::{FaultSpec, World};

fn fly(w: &World, law: &str) -> MissionResult {
    let s = super::sim::setup(w);
    Mission::new(&s, &MissionOptions::new(law, 1))
        .unwrap()
        .run()
}

/// forest.ron with these faults.
fn forest_with(faults: Vec<FaultSpec>) -> World {
    let mut w = World::load("forest.ron").unwrap();
    w.spec.faults = faults;
    w
}

#[test]
fn a_uav_lost_at_120_s_is_detected_within_1_s_and_the_formation_recovers_within_5_s() {
    // forest_uav_loss.ron: UAV 2 of 5 loses motors and radio at 120 s; it falls (never
    // onto the UGV: UAV-UGV contact is a collision) and the others notice its silence.
    for law in ["rgc", "apf"] {
        let r = fly(&World::load("forest_uav_loss.ron").unwrap(), law);
        assert!(r.reached_goal, "{law}: {:?}", r.failure);
        assert_eq!(r.collisions, 0, "{law}");
        let [f] = r.faults.as_slice() else {
            panic!("{law}: one fault, got {:?}", r.faults);
        };
        assert_eq!((f.kind, f.uav, f.at), (FaultKind::UavLost, 2, 120.0));
        let detected = f.detected_at.expect("detected");
        assert!(
            detected > f.at && detected - f.at <= 1.0,
            "{law}: detected at {detected}"
        );
        let rec = f.recovery_s.expect("recovered");
        assert!(rec <= 5.0, "{law}: recovery {rec} s");
    }
}

#[test]
fn a_two_second_sensor_dropout_is_flown_through_without_collision() {
    let mut w = World::load("forest.ron").unwrap();
    w.spec.faults = vec![skyguide::world::FaultSpec::SensorDropout {
        uav: 1,
        at: 60.0,
        duration: 2.0,
    }];
    let calm = fly(&World::load("forest.ron").unwrap(), "rgc");
    let r = fly(&w, "rgc");
    assert!(r.reached_goal && r.collisions == 0, "{:?}", r.failure);
    assert_eq!(r.faults.len(), 1);
    assert_eq!(r.faults[0].kind, FaultKind::SensorDropout);
    // The UAV dead-reckons on its IMU: the formation's accuracy barely moves.
    assert!(
        r.numbers.gmae_x < 1.2 * calm.numbers.gmae_x,
        "{:?}",
        r.numbers
    );
}

#[test]
fn a_uav_falling_with_its_radio_on_is_seen_from_its_diverging_altitude() {
    // Motors off at 120 s, radio on: it keeps broadcasting all the way down, so silence
    // never gives it away; its broadcast altitude running away does.
    let w = forest_with(vec![FaultSpec::MotorsOff { uav: 2, at: 120.0 }]);
    let s = super::sim::setup(&w);
    for law in ["rgc", "apf"] {
        let mut m = Mission::new(&s, &MissionOptions::new(law, 1)).unwrap();
        let r = m.run();
        assert!(
            r.reached_goal && r.collisions == 0,
            "{law}: {:?}",
            r.failure
        );
        let [f] = r.faults.as_slice() else {
            panic!("{law}: {:?}", r.faults);
        };
        assert_eq!(f.kind, FaultKind::MotorsOff);
        let lost = m.state().uavs.get(UavId(2)).unwrap();
        assert!(lost.broadcasting && lost.failed, "it never went silent");
        assert!(!m.state().formation.members.contains(&UavId(2)));
        let d = f.detected_at.expect("detected") - f.at;
        assert!(d > 0.0 && d <= 1.0, "{law}: detected after {d} s");
        let rec = f.recovery_s.expect("recovered");
        assert!(rec <= 5.0, "{law}: recovery {rec} s");
    }
}

#[test]
fn a_lost_link_rebuilds_the_graph_without_its_edge_and_the_mission_flies_on() {
    // UAVs 0 and 1 (nodes 1 and 2: an edge of the default graph) stop hearing each other.
    let w = forest_with(vec![FaultSpec::LinkLost {
        a: 0,
        b: 1,
        at: 60.0,
    }]);
    let s = super::sim::setup(&w);
    let calm = fly(&World::load("forest.ron").unwrap(), "rgc");
    for law in ["rgc", "apf"] {
        let mut m = Mission::new(&s, &MissionOptions::new(law, 1)).unwrap();
        let r = m.run();
        assert!(
            r.reached_goal && r.collisions == 0,
            "{law}: {:?}",
            r.failure
        );
        let f = &r.faults[0];
        assert_eq!((f.kind, f.uav, f.other), (FaultKind::LinkLost, 0, Some(1)));
        let d = f.detected_at.expect("detected") - f.at;
        assert!(d <= 1.0, "{law}: detected after {d} s");
        let st = m.state();
        assert_eq!(st.formation.version, 1, "{law}: one rebuild");
        assert_eq!(st.formation.members.len(), 5, "{law}: nobody was lost");
        let t = &st.formation.template;
        assert!(
            !t.edges.iter().any(|&e| e == (1, 2) || e == (2, 1)),
            "{law}: {:?}",
            t.edges
        );
        // Minimally rigid on the same slots (the constructor checks 2n - 3 and the rank).
        skyguide_controllers::graph::Formation::new(t.slots.clone(), t.edges.clone()).unwrap();
        assert!(
            r.numbers.gmae_x < 1.2 * calm.numbers.gmae_x,
            "{law}: {} vs {}",
            r.numbers.gmae_x,
            calm.numbers.gmae_x
        );
    }
}

#[test]
fn every_fault_at_once_with_three_ugvs_is_detected_and_flown_through() {
    let w = World::load("forest_faults.ron").unwrap();
    for law in ["rgc", "apf"] {
        let r = fly(&w, law);
        assert!(
            r.reached_goal && r.collisions == 0,
            "{law}: {:?}",
            r.failure
        );
        let kinds: Vec<FaultKind> = r.faults.iter().map(|f| f.kind).collect();
        assert_eq!(
            kinds,
            [
                FaultKind::LinkLost,
                FaultKind::SensorDropout,
                FaultKind::MotorsOff
            ],
            "{law}"
        );
        for f in &r.faults {
            let d = f.detected_at.expect("detected") - f.at;
            assert!(d <= 1.0, "{law}: {f:?}");
            assert!(f.recovery_s.is_some_and(|x| x <= 5.0), "{law}: {f:?}");
        }
        // The dropout is flagged by the UAV itself: detected within a control period.
        assert!(r.faults[1].detected_at.unwrap() - r.faults[1].at <= 0.021);
        assert!(r.numbers.ugv_ugv_min_distance_m > 1.5, "{law}");
        assert_eq!(r.ugvs.len(), 3);
    }
}

#[test]
fn a_scattered_start_climbing_to_altitude_is_not_taken_for_a_fall() {
    // paper_iv_b.ron starts the UAVs up to 2 m off the flight altitude; with a fault in
    // the file the monitor runs, and must not declare the climbing UAVs lost.
    let mut w = World::load("paper_iv_b.ron").unwrap();
    w.spec.faults = vec![FaultSpec::SensorDropout {
        uav: 0,
        at: 500.0,
        duration: 1.0,
    }];
    let s = super::sim::setup(&w);
    for seed in 0..3 {
        let mut m = Mission::new(&s, &MissionOptions::new("rgc", seed)).unwrap();
        // The first 60 s: acquisition from the scattered start.
        for _ in 0..(60 * w.spec.sim.physics_hz) {
            assert!(m.step().is_ok());
        }
        assert_eq!(m.state().formation.version, 0, "seed {seed}: a false loss");
    }
}

#[test]
fn a_uav_falling_onto_a_ugv_is_predicted_where_it_lands_and_the_ugv_gets_clear() {
    // Run 29 of `montecarlo forest_faults.ron --runs 1000 --controller rgc`: UAV 2's
    // motors stop 1.5 m behind UGV 1, both moving at about 3.5 m/s. Its fall was counted
    // from rest from where it was found (already falling at 5.7 m/s), which put the
    // wreck 2 m ahead of where it landed: the UGV braked short of the wrong point and
    // the UAV fell on it ("UAV 2 hit UGV 1" at 88.8 s).
    let w = World::load("forest_faults.ron").unwrap();
    let s = super::sim::setup(&w);
    let seed = skyguide::montecarlo::run_seed(w.spec.sim.seed, 29);
    let opts = MissionOptions {
        disturbed: true,
        ..MissionOptions::new("rgc", seed)
    };
    let mut m = Mission::new(&s, &opts).unwrap();
    // The wreck as first predicted, when the fall is found.
    let first = loop {
        m.step().unwrap();
        if let Some(&w) = m.state().wrecks.first() {
            break w;
        }
    };
    let r = m.run();
    assert!(r.reached_goal && r.collisions == 0, "{:?}", r.failure);
    let lost = m.state().uavs.get(UavId(2)).unwrap();
    assert!(lost.failed);
    let lies = lost.position();
    let off = (first[0] - lies[0]).hypot(first[1] - lies[1]);
    assert!(
        off < 0.5,
        "the wreck was predicted {off:.2} m from where it lies"
    );
}
