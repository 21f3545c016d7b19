//! The simulation core on synthetic states: the scheduler's order, rates, `replace`, stops
//! and `finish`, and the fault monitor's detection from broadcasts alone.

use skyguide::metrics::Metrics;
use skyguide::sim::core::{FormationState, Uav};
use skyguide::sim::faults::FaultMonitor;
use skyguide::sim::{
    Component, ComponentError, FaultKind, FaultRecord, Rate, Scheduler, Stage, State, Stop, UavId,
};
use skyguide::world::FaultMonitorSpec;
use skyguide_controllers::convoy::Convoy;
use skyguide_controllers::graph::Formation;
use std::sync::{Arc, Mutex};

/// A state of `n` UAVs hovering at 10 m on their slots of a regular polygon of radius 8 m
/// about the origin, stepped at `dt`.
fn hovering(n: usize, dt: f64) -> State {
    let template = Formation::regular_polygon(n, 8.0).unwrap();
    let slots = template.slots.clone();
    let formation = FormationState {
        template,
        members: (0..n as u32).map(UavId).collect(),
        r_max: 8.0,
        version: 0,
    };
    let mut st = State::new(dt, formation, Convoy::new(1, 3.0, 1.5), Metrics::new(false));
    for c in slots.iter().skip(1) {
        let mut u = Uav {
            body: Default::default(),
            pose: Default::default(),
            measured: *c,
            command: Default::default(),
            rotors: [0.0; 4],
            broadcasting: true,
            sensor_dropout: false,
            measured_altitude: 10.0,
            failed: false,
        };
        u.command.altitude = 10.0;
        u.body.position.x = c[0];
        u.body.position.y = c[1];
        st.uavs.insert(u);
    }
    st.reference.now.scale = 1.0;
    st
}

type Log = Arc<Mutex<Vec<(String, u64)>>>;

/// Records (its name, the tick) each time it runs; stops the mission at `stop_at`.
struct Probe {
    name: String,
    rate: Rate,
    log: Log,
    stop_at: Option<u64>,
    fail_finish: bool,
}

impl Component for Probe {
    fn name(&self) -> &str {
        &self.name
    }
    fn rate(&self) -> Rate {
        self.rate
    }
    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        self.log
            .lock()
            .unwrap()
            .push((self.name.clone(), state.tick));
        if self.stop_at == Some(state.tick) {
            return Err(Stop::GoalReached);
        }
        Ok(())
    }
    fn finish(&mut self, _state: &State) -> Result<(), ComponentError> {
        self.log
            .lock()
            .unwrap()
            .push((format!("finish {}", self.name), 0));
        if self.fail_finish {
            return Err(ComponentError {
                component: self.name.clone(),
                message: "failed".into(),
            });
        }
        Ok(())
    }
}

fn probe(name: &str, every: u64, log: &Log) -> Box<Probe> {
    Box::new(Probe {
        name: name.to_string(),
        rate: Rate::every(every),
        log: log.clone(),
        stop_at: None,
        fail_finish: false,
    })
}

fn names_at(log: &Log, tick: u64) -> Vec<String> {
    let l = log.lock().unwrap();
    l.iter()
        .filter(|(_, t)| *t == tick)
        .map(|(n, _)| n.clone())
        .collect()
}

#[test]
fn a_tick_runs_stages_in_order_and_a_stage_in_insertion_order() {
    let log = Log::default();
    let mut s = Scheduler::new();
    s.add(Stage::Physics, probe("physics", 1, &log));
    s.add(Stage::Control, probe("law", 1, &log));
    s.add(Stage::Monitor, probe("monitor", 1, &log));
    s.add(Stage::Control, probe("law 2", 1, &log));
    s.add(Stage::Sense, probe("sensors", 1, &log));
    let mut st = hovering(3, 0.01);
    s.tick(&mut st).unwrap();
    assert_eq!(
        names_at(&log, 0),
        ["monitor", "sensors", "law", "law 2", "physics"]
    );
    assert_eq!(st.tick, 1);
    let order: Vec<Stage> = s.components().map(|(stage, _)| stage).collect();
    assert!(order.windows(2).all(|w| w[0] <= w[1]), "{order:?}");
}

#[test]
fn a_component_runs_on_the_ticks_its_rate_divides() {
    let log = Log::default();
    let mut s = Scheduler::new();
    s.add(Stage::Control, probe("every 3", 3, &log));
    s.add(Stage::Physics, probe("every tick", 1, &log));
    s.add(Stage::Sense, probe("hz", Rate::hz(50, 200).ticks(), &log));
    let mut st = hovering(3, 0.005);
    for _ in 0..12 {
        s.tick(&mut st).unwrap();
    }
    let l = log.lock().unwrap();
    let ticks =
        |n: &str| -> Vec<u64> { l.iter().filter(|(m, _)| m == n).map(|(_, t)| *t).collect() };
    assert_eq!(ticks("every 3"), [0, 3, 6, 9]);
    assert_eq!(ticks("hz"), [0, 4, 8]);
    assert_eq!(ticks("every tick"), (0..12).collect::<Vec<_>>());
    assert_eq!(Rate::every(0), Rate::EVERY_TICK);
}

#[test]
fn replace_swaps_every_component_of_a_stage_and_keeps_the_others() {
    let log = Log::default();
    let mut s = Scheduler::new();
    s.add(Stage::Control, probe("rgc", 1, &log));
    s.add(Stage::Control, probe("monitor of faults", 1, &log));
    s.add(Stage::Flight, probe("flight", 1, &log));
    s.replace(Stage::Control, probe("python law", 1, &log));
    let mut st = hovering(3, 0.01);
    s.tick(&mut st).unwrap();
    assert_eq!(names_at(&log, 0), ["python law", "flight"]);
}

#[test]
fn a_stop_ends_the_tick_where_it_is_raised_and_finish_runs_every_hook() {
    let log = Log::default();
    let mut s = Scheduler::new();
    s.add(Stage::Monitor, probe("monitor", 1, &log));
    let mut stopper = probe("stopper", 1, &log);
    stopper.stop_at = Some(2);
    stopper.fail_finish = true;
    s.add(Stage::Control, stopper);
    let mut last = probe("physics", 1, &log);
    last.fail_finish = true;
    s.add(Stage::Physics, last);
    let mut st = hovering(3, 0.01);
    s.tick(&mut st).unwrap();
    s.tick(&mut st).unwrap();
    assert_eq!(s.tick(&mut st), Err(Stop::GoalReached));
    // Raised at tick 2: the physics after it did not run, the clock did not advance.
    assert_eq!(names_at(&log, 2), ["monitor", "stopper"]);
    assert_eq!(st.tick, 2);
    let err = s.finish(&st).unwrap_err();
    assert_eq!(err.component, "stopper", "the first error is returned");
    let l = log.lock().unwrap();
    let finished: Vec<&str> = l
        .iter()
        .filter_map(|(n, _)| n.strip_prefix("finish "))
        .collect();
    assert_eq!(finished, ["monitor", "stopper", "physics"]);
}

/// Step the monitor (every tick) until time `until`, calling `each` before each step.
fn run(
    m: &mut FaultMonitor,
    st: &mut State,
    until: f64,
    mut each: impl FnMut(&mut State),
) -> Result<(), Stop> {
    while st.time() < until - 1e-9 {
        each(st);
        m.step(st)?;
        st.tick += 1;
    }
    Ok(())
}

fn record(kind: FaultKind, uav: u32, at: f64) -> FaultRecord {
    FaultRecord {
        kind,
        uav,
        other: None,
        at,
        detected_at: None,
        recovery_s: None,
    }
}

#[test]
fn a_silent_member_is_declared_lost_after_the_silence_and_not_before() {
    let spec = FaultMonitorSpec::default();
    let mut st = hovering(5, 0.01);
    let mut m = FaultMonitor::new(Rate::EVERY_TICK, 10.0, spec.clone());
    run(&mut m, &mut st, 1.0, |_| {}).unwrap();
    // UAV 2's radio stops at t = 1 s.
    if let Some(u) = st.uavs.get_mut(UavId(2)) {
        u.broadcasting = false;
    }
    st.faults.push(record(FaultKind::UavLost, 2, 1.0));
    run(&mut m, &mut st, 1.0 + spec.silence_s - 0.05, |_| {}).unwrap();
    assert_eq!(
        st.formation.version, 0,
        "declared before the silence ran out"
    );
    assert_eq!(st.formation.members.len(), 5);
    run(&mut m, &mut st, 1.0 + spec.silence_s + 0.05, |_| {}).unwrap();
    assert_eq!(st.formation.version, 1);
    assert_eq!(st.formation.members.len(), 4);
    assert!(!st.formation.members.contains(&UavId(2)));
    let at = st.faults[0].detected_at.expect("detected");
    assert!((at - (1.0 + spec.silence_s)).abs() <= 0.011, "{at}");
    // The rebuilt graph is minimally rigid on its slots: 2n - 3 edges over n nodes.
    let t = &st.formation.template;
    assert_eq!(t.edges.len(), 2 * t.slots.len() - 3);
    assert_eq!(st.wrecks.len(), 1, "the wreck is expected somewhere");
}

#[test]
fn the_silence_is_the_world_files_number() {
    let spec = FaultMonitorSpec {
        silence_s: 1.0,
        ..FaultMonitorSpec::default()
    };
    let mut st = hovering(5, 0.01);
    let mut m = FaultMonitor::new(Rate::EVERY_TICK, 10.0, spec);
    run(&mut m, &mut st, 0.5, |_| {}).unwrap();
    if let Some(u) = st.uavs.get_mut(UavId(0)) {
        u.broadcasting = false;
    }
    run(&mut m, &mut st, 1.4, |_| {}).unwrap();
    assert_eq!(st.formation.version, 0, "0.9 s of silence is not 1 s");
    run(&mut m, &mut st, 1.6, |_| {}).unwrap();
    assert_eq!(st.formation.version, 1);
}

#[test]
fn a_broadcast_altitude_running_away_is_a_fall_and_a_slow_drift_is_not() {
    for (rate, lost) in [(-3.0, true), (-1.0, false)] {
        let mut st = hovering(5, 0.01);
        let spec = FaultMonitorSpec::default();
        let mut m = FaultMonitor::new(Rate::EVERY_TICK, 10.0, spec);
        run(&mut m, &mut st, 0.5, |_| {}).unwrap();
        st.faults.push(record(FaultKind::MotorsOff, 1, 0.5));
        // UAV 1 still broadcasts, its altitude falling at `rate` m/s from t = 0.5 s.
        run(&mut m, &mut st, 3.0, |s| {
            let t = s.time();
            if let Some(u) = s.uavs.get_mut(UavId(1)) {
                u.measured_altitude = 10.0 + rate * (t - 0.5);
            }
        })
        .unwrap();
        assert_eq!(st.formation.version == 1, lost, "falling at {rate} m/s");
        if lost {
            // 1 m off after 1/3 s, then 0.1 s of running away.
            let at = st.faults[0].detected_at.expect("detected");
            assert!((at - (0.5 + 1.0 / 3.0 + 0.1)).abs() < 0.03, "{at}");
        }
    }
}

#[test]
fn a_flagged_sensor_dropout_is_recorded_at_once_without_a_rebuild() {
    let mut st = hovering(5, 0.01);
    let mut m = FaultMonitor::new(Rate::EVERY_TICK, 10.0, FaultMonitorSpec::default());
    run(&mut m, &mut st, 0.5, |_| {}).unwrap();
    st.faults.push(record(FaultKind::SensorDropout, 3, 0.5));
    if let Some(u) = st.uavs.get_mut(UavId(3)) {
        u.sensor_dropout = true;
    }
    run(&mut m, &mut st, 0.52, |_| {}).unwrap();
    let at = st.faults[0].detected_at.expect("detected");
    assert!((at - 0.5).abs() < 1e-9, "{at}");
    assert_eq!(st.formation.version, 0);
}

/// Raises a UAV–UAV collision after the physics step of each tick in `at`.
struct Bump {
    at: Vec<u64>,
}

impl Component for Bump {
    fn name(&self) -> &str {
        "bump"
    }
    fn rate(&self) -> Rate {
        Rate::EVERY_TICK
    }
    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        if self.at.contains(&state.tick) {
            state.events.push(skyguide::sim::Event::Collision(
                skyguide::sim::Collision::UavUav(UavId(0), UavId(1)),
            ));
        }
        Ok(())
    }
}

#[test]
fn collisions_are_counted_and_end_the_mission_unless_it_flies_through() {
    use skyguide::sim::{Failure, Mission, MissionOptions};
    let mut w = skyguide::World::load("narrow_gap.ron").unwrap();
    let ticks = |s: f64| (s * w.spec.sim.physics_hz as f64) as u64;
    let at = vec![ticks(5.0), ticks(6.0), ticks(7.0)];
    for through in [false, true] {
        w.spec.sim.stop_on_collision = !through;
        let setup = super::sim::setup(&w);
        let opts = MissionOptions::new("rgc", 1);
        let mut m = Mission::builder(&setup, &opts)
            .add(Stage::Physics, Bump { at: at.clone() })
            .build()
            .unwrap();
        let r = m.run();
        assert!(
            matches!(r.failure, Some(Failure::Collision(_))),
            "{through}: {:?}",
            r.failure
        );
        if through {
            assert_eq!(r.collisions, 3);
            assert!(r.reached_goal, "it flew on to the goal");
        } else {
            assert_eq!(r.collisions, 1);
            assert!(!r.reached_goal);
            assert!((r.numbers.mission_time_s - 5.0).abs() < 0.01, "{r:?}");
        }
    }
}
