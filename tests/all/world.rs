//! World files: the shipped worlds load; bad input gives errors naming file, line, field.

use skyguide::world::{World, WorldError};
use std::path::Path;

/// Shipped worlds whose set-up is meant to fail, and what must be said.
const MEANT_TO_FAIL: [(&str, &str); 1] = [("unreachable.ron", "no path")];

/// Every `worlds/*.ron`, by file name, sorted.
fn shipped() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".ron"))
        .collect();
    names.sort();
    names
}

#[test]
fn every_shipped_world_loads_validates_and_plans_or_fails_as_it_should() {
    let names = shipped();
    assert!(names.len() >= 12, "{names:?}");
    for name in &names {
        let w = World::load(&super::world_path(name).display().to_string())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!w.obstacles.is_empty(), "{name} has obstacles");
        let setup = skyguide::pipeline::MissionSetup::from_world(&w, &Default::default());
        match MEANT_TO_FAIL.iter().find(|(n, _)| n == name) {
            Some((_, says)) => {
                let e = setup.err().unwrap_or_else(|| panic!("{name} planned"));
                assert!(e.to_string().contains(says), "{name}: {e}");
            }
            None => {
                let s = setup.unwrap_or_else(|e| panic!("{name}: {e}"));
                assert!(s.traj().duration() > 0.0, "{name}");
            }
        }
    }
}

#[test]
fn bare_name_is_looked_up_in_worlds() {
    let w = World::load("forest.ron").expect("bare name resolves");
    assert_eq!(w.name(), "forest");
    assert!(World::load("forest").is_ok(), "the .ron suffix is optional");
}

#[test]
fn forest_matches_the_paper_setting() {
    let w = World::load("forest.ron").unwrap();
    let s = &w.spec;
    assert_eq!(s.map.size, (400.0, 200.0));
    assert_eq!(s.mission.start, (1.0, 50.0));
    assert_eq!(s.mission.goal, (400.0, 150.0));
    let p = &s.planner;
    assert_eq!(
        (
            p.k,
            p.q,
            p.v_max,
            p.a_max,
            p.j_max,
            p.s_max,
            p.theta_inflation
        ),
        (1.5, 2.5, 3.5, 1.0, 0.8, 0.8, 5.0)
    );
    assert!(w.obstacles.len() > 200, "a forest, not a clearing");
}

#[test]
fn random_forest_is_deterministic_and_keeps_clear() {
    let a = World::load("forest.ron").unwrap();
    let b = World::load("forest.ron").unwrap();
    assert_eq!(a.obstacles, b.obstacles);
    let r = a.spec.obstacles.random.clone().unwrap();
    for o in &a.obstacles[a.spec.obstacles.cylinders.len()..] {
        for p in [a.spec.mission.start, a.spec.mission.goal] {
            assert!(o.signed_distance([p.0, p.1]) >= r.keep_clear - 1e-9);
        }
    }
}

fn load_text(src: &str) -> Result<World, WorldError> {
    World::from_str(src, Path::new("test.ron"))
}

fn forest_text() -> String {
    std::fs::read_to_string(super::world_path("forest.ron")).unwrap()
}

#[test]
fn unknown_field_names_line_and_field() {
    let src = forest_text().replace("k: 1.5,", "k: 1.5, kk: 2.0,");
    let err = load_text(&src).unwrap_err();
    let line = src.lines().position(|l| l.contains("kk: 2.0")).unwrap() + 1;
    let msg = err.to_string();
    assert!(
        matches!(err, WorldError::Parse { line: l, .. } if l == line),
        "{msg}"
    );
    assert!(msg.contains("test.ron") && msg.contains("kk"), "{msg}");
}

#[test]
fn syntax_error_names_line_and_column() {
    let src = forest_text().replace("q: 2.5,", "q: 2.5,,");
    let err = load_text(&src).unwrap_err();
    let line = src.lines().position(|l| l.contains("q: 2.5,,")).unwrap() + 1;
    assert!(
        matches!(err, WorldError::Parse { line: l, .. } if l == line),
        "{err}"
    );
}

#[test]
fn missing_field_is_named() {
    let text = forest_text();
    let src = text.replace("d_min: 3.0,", "");
    assert_ne!(src, text);
    let msg = load_text(&src).unwrap_err().to_string();
    assert!(msg.contains("d_min"), "{msg}");
}

#[test]
fn invalid_values_name_field_and_line() {
    let cases = [
        ("cell: 1.0", "cell: -1.0", "map.cell"),
        (
            "goal: (400.0, 150.0)",
            "goal: (500.0, 150.0)",
            "mission.goal",
        ),
        ("c: 0.9", "c: 1.5", "planner.c"),
        (
            "sampling_s: 0.08,",
            "sampling_s: 0.08, replan_stretch_rounds: 0,",
            "planner.replan_stretch_rounds",
        ),
        ("followers: 5", "followers: 1", "formation.followers"),
        ("r_max: 8.0", "r_max: 0.0", "formation.r_max"),
        (
            "safety_distance: 1.5)",
            "safety_distance: 0.5)",
            "formation.safety_distance",
        ),
        ("beta: 0.6", "beta: 1.5", "sensors.beta"),
        ("control_hz: 50", "control_hz: 7", "sim.control_hz"),
        (
            "time_limit: 600.0",
            "time_limit: 600.0, start: Scattered(spread: 0.5, altitude: 1.0)",
            "sim.start.spread",
        ),
        (
            "time_limit: 600.0",
            "time_limit: 600.0, start: Scattered(spread: 3.0, altitude: 9.0)",
            "sim.start.altitude",
        ),
        (
            "time_limit: 600.0),",
            "time_limit: 600.0), faults: [UavLost(uav: 7, at: 10.0)],",
            "faults.uav",
        ),
        (
            "time_limit: 600.0),",
            "time_limit: 600.0), faults: [SensorDropout(uav: 1, at: 10.0, duration: -1.0)],",
            "faults.duration",
        ),
        (
            "time_limit: 600.0),",
            "time_limit: 600.0), faults: [LinkLost(a: 2, b: 2, at: 10.0)],",
            "faults.b",
        ),
        (
            "time_limit: 600.0),",
            "time_limit: 600.0), faults: [LinkLost(a: 0, b: 5, at: 10.0)],",
            "faults.b",
        ),
        (
            "time_limit: 600.0),",
            "time_limit: 600.0), faults: [MotorsOff(uav: 1, at: -2.0)],",
            "faults.at",
        ),
    ];
    for (from, to, field) in cases {
        let src = forest_text().replacen(from, to, 1);
        assert_ne!(src, forest_text(), "{from} present");
        let err = load_text(&src).unwrap_err();
        let line = src.lines().position(|l| l.contains(to)).unwrap() + 1;
        match &err {
            WorldError::Invalid {
                field: f, line: l, ..
            } => {
                assert_eq!(f, field, "{err}");
                assert_eq!(*l, line, "{err}");
            }
            other => panic!("{to}: expected Invalid, got {other}"),
        }
    }
}

#[test]
fn start_inside_obstacle_is_rejected() {
    let src = forest_text().replace(
        "(x: 60.0, y: 70.0, radius: 1.5",
        "(x: 1.0, y: 50.0, radius: 1.5",
    );
    let err = load_text(&src).unwrap_err();
    assert!(
        matches!(&err, WorldError::Invalid { field, .. } if field == "mission.start"),
        "{err}"
    );
}

#[test]
fn nan_is_rejected() {
    let src = forest_text().replace("k: 1.5,", "k: NaN,");
    let err = load_text(&src).unwrap_err();
    assert!(err.to_string().contains("planner.k"), "{err}");
}

#[test]
fn missing_file_is_a_clear_error() {
    let err = World::load("no_such_world.ron").unwrap_err();
    assert!(matches!(err, WorldError::NotFound { .. }));
    assert!(err.to_string().contains("no_such_world.ron"));
}

#[test]
fn the_schema_example_in_the_worlds_readme_is_a_valid_world() {
    // The documented example names every field; it must stay a world that loads.
    let readme = super::world_path("README.md");
    let text = std::fs::read_to_string(&readme).unwrap();
    let start = text.find("```ron\n").expect("a ron block") + "```ron\n".len();
    let len = text[start..].find("```").expect("its end");
    let w = World::from_str(&text[start..start + len], &readme)
        .unwrap_or_else(|e| panic!("worlds/README.md example: {e}"));
    assert_eq!(w.spec.sensors.filter_tau_s, 3.0);
    assert!(w.spec.montecarlo.is_some());
}
