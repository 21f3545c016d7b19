//! The simulation: hover, whole missions, determinism.

use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::sim::{fly_single, FixedPlan, Mission, MissionOptions, MissionResult};
use skyguide::world::World;
use skyguide_controllers::flight::FlightCommand;

fn fly(name: &str, controller: &str, seed: u64) -> MissionResult {
    fly_world(&World::load(name).unwrap(), controller, seed)
}

pub fn fly_world(w: &World, controller: &str, seed: u64) -> MissionResult {
    mission(&setup(w), controller, seed).run()
}

/// The world's mission as `skyguide world` sets it up (proposed plan, fitted T_r and F_r).
pub fn setup(w: &World) -> MissionSetup {
    MissionSetup::from_world(w, &SetupOptions::default()).unwrap()
}

/// The mission `skyguide world` flies.
fn mission(s: &MissionSetup, controller: &str, seed: u64) -> Mission {
    Mission::new(s, &MissionOptions::new(controller, seed)).unwrap()
}

/// The fixed plan the mission of `s` follows (its reference source).
fn plan_of(s: &MissionSetup) -> FixedPlan {
    FixedPlan::new(
        s.traj().clone(),
        s.formation_plan().clone(),
        None,
        skyguide::sim::ACQUISITION_S,
    )
}

#[test]
fn flight_controller_holds_a_hover_under_gravity() {
    let w = World::load("narrow_gap.ron").unwrap();
    let start = [20.0, 80.0, 6.0];
    let trace = fly_single(
        &w,
        start,
        |_| FlightCommand {
            altitude: 6.0,
            ..Default::default()
        },
        10.0,
    );
    // Stated error: within 2 cm of altitude and 2 cm horizontally over 10 s.
    for (t, s) in &trace {
        assert!(
            (s.position.z - 6.0).abs() < 0.02,
            "altitude {} at t = {t}",
            s.position.z
        );
        assert!(
            (s.position.x - start[0]).hypot(s.position.y - start[1]) < 0.02,
            "drift at t = {t}"
        );
    }
    // And it comes back to hover after an aggressive, rapidly switching command.
    let trace = fly_single(
        &w,
        start,
        |t| FlightCommand {
            velocity: if t > 1.0 && t < 5.0 {
                if ((t * 10.0) as i64) % 2 == 0 {
                    [7.0, 0.0]
                } else {
                    [0.0, -7.0]
                }
            } else {
                [0.0, 0.0]
            },
            altitude: 6.0,
            ..Default::default()
        },
        12.0,
    );
    let min_z = trace
        .iter()
        .map(|(_, s)| s.position.z)
        .fold(f64::INFINITY, f64::min);
    assert!(min_z > 5.0, "stays airborne: lowest {min_z}");
    let (_, last) = trace.last().unwrap();
    assert!(last.velocity.norm() < 0.05 && (last.position.z - 6.0).abs() < 0.05);
}

#[test]
fn rgc_flies_the_narrow_gap_safely() {
    let r = fly("narrow_gap.ron", "rgc", 1);
    assert!(r.reached_goal, "{:?}", r.failure);
    assert_eq!(r.collisions, 0);
    assert!(r.numbers.ugv_min_clearance_m > 0.0);
    assert!(r.numbers.gmae_x.is_finite() && r.numbers.gmae_x > 0.0 && r.numbers.fse_y.is_finite());
}

#[test]
fn rgc_flies_the_forest_safely() {
    let r = fly("forest.ron", "rgc", 1);
    assert!(r.reached_goal, "{:?}", r.failure);
    assert_eq!(r.collisions, 0);
    assert!(r.numbers.ugv_min_clearance_m > 0.0);
}

#[test]
fn apf_runs_the_same_mission() {
    let r = fly("narrow_gap.ron", "apf", 1);
    assert!(r.numbers.gmae_x.is_finite() && r.numbers.fse_x.is_finite());
    assert_eq!(r.controller, "apf");
}

#[test]
fn rgc_and_apf_track_the_fast_trajectories_under_the_papers_noise_through_the_filter() {
    // The paper's interference (σ_s 0.2 m, σ_ε² 0.1, β 0.6) read through the default
    // position filter, each law at its default gains, the same world and seed for both.
    // With trajectories at the limits (issue 16) the two laws are level within 1 % over
    // 10-run sweeps of the shipped worlds (ARCHITECTURE.md, "RGC vs APF under noise"), so
    // this asserts what both must do, not an order between them: reach the goal without a
    // collision, with errors of a few centimetres.
    for (name, seed) in [("narrow_gap.ron", 1), ("forest.ron", 1)] {
        let w = World::load(name).unwrap();
        assert_eq!(
            (w.spec.sensors.sigma_s, w.spec.sensors.sigma_eps2),
            (0.2, 0.1)
        );
        let s = setup(&w);
        for law in ["rgc", "apf"] {
            let m = mission(&s, law, seed).run();
            assert!(m.reached_goal && m.collisions == 0, "{name} {law}: {m:?}");
            for (k, v) in m.numbers.accuracy().into_iter().enumerate() {
                assert!(v < 0.07, "{name} {law}: GMAE x/y, FSE x/y [{k}] = {v:.4} m");
            }
        }
    }
}

#[test]
fn one_seed_gives_the_same_mission_bit_for_bit() {
    let a = fly("narrow_gap.ron", "rgc", 7);
    let b = fly("narrow_gap.ron", "rgc", 7);
    let strip = |r: &MissionResult| MissionResult {
        real_time_factor: 0.0,
        ..r.clone()
    };
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(a.numbers.gmae_x.to_bits(), b.numbers.gmae_x.to_bits());
    let c = fly("narrow_gap.ron", "rgc", 8);
    assert_ne!(
        a.numbers.gmae_x.to_bits(),
        c.numbers.gmae_x.to_bits(),
        "another seed gives other noise"
    );
}

#[test]
fn acceleration_feedforward_removes_most_of_the_tracking_lag() {
    // Without sensor noise the error left is tracking: the velocity loop lags the slot's
    // acceleration unless it is fed forward.
    let mut w = World::load("narrow_gap.ron").unwrap();
    w.spec.sensors.sigma_s = 0.0;
    w.spec.sensors.sigma_eps2 = 0.0;
    let mut err = [0.0; 2];
    for (k, on) in [false, true].into_iter().enumerate() {
        w.spec.control.acceleration_feedforward = on;
        let r = fly_world(&w, "rgc", 1);
        assert!(
            r.reached_goal && r.collisions == 0,
            "feed-forward {on}: {r:?}"
        );
        err[k] = 0.5 * (r.numbers.gmae_x + r.numbers.gmae_y);
    }
    assert!(
        err[1] < 0.6 * err[0],
        "GMAE with feed-forward {:.4} m vs without {:.4} m",
        err[1],
        err[0]
    );
}

#[test]
fn the_ugv_stays_on_its_wheels_under_the_formation() {
    // This seed once flipped the UGV 20 s in (too hard a drive force lifted its nose)
    // and dropped it through the ground (the chassis did not collide with it).
    let w = World::load("forest.ron").unwrap();
    let mut m = mission(&setup(&w), "rgc", 11982725943593893689);
    while m.time() < 40.0 {
        assert!(m.step().is_ok(), "mission stopped at {:.1} s", m.time());
        let g = m.state().ugvs.values().next().unwrap();
        let [_, _, z] = g.pose.position;
        let [qx, qy, _, _] = g.pose.rotation;
        // Body z axis in the world: its vertical component is 1 − 2(qx² + qy²).
        let up = 1.0 - 2.0 * (qx * qx + qy * qy);
        assert!(
            (0.3..0.8).contains(&z) && up > 0.9,
            "at {:.2} s the UGV is at z = {z:.2} m, up = {up:.2}",
            m.time()
        );
    }
    let st = m.state();
    let p = st.ugvs.values().next().unwrap().position;
    let c = st.reference.now.leader;
    let off = (p[0] - c[0]).hypot(p[1] - c[1]);
    assert!(
        off < st.formation.r_max,
        "UGV {off:.1} m from the formation centre"
    );
}

#[test]
fn the_reference_rests_at_the_end_of_the_trajectory() {
    // After T_r ends the slots are held; a turn rate left over from the heading table's
    // last step once kept the formation turning away from its held slots.
    let w = World::load("narrow_gap.ron").unwrap();
    let plan = plan_of(&setup(&w));
    let end = skyguide::sim::ACQUISITION_S + plan.trajectory_duration();
    let moving = plan.reference(end - 5.0);
    assert!(moving.velocity[0].hypot(moving.velocity[1]) > 0.0);
    for dt in [0.0, 0.5, 30.0] {
        let r = plan.reference(end + dt);
        assert_eq!(
            (r.velocity, r.omega, r.scale_rate),
            ([0.0; 2], 0.0, 0.0),
            "{dt} s after the end"
        );
        let at_end = plan.reference(end);
        assert_eq!(r.leader, at_end.leader);
        assert!((r.heading - at_end.heading).abs() < 1e-4);
    }
}

#[test]
fn the_velocity_aided_filter_takes_out_most_of_the_sensor_noise() {
    use skyguide::sim::sense::sensors::{PositionFilter, PositionSensors};
    // The paper's interference on a UAV flying a curve at 3.5 m/s, read at 50 Hz.
    let dt = 0.02;
    let rms = |tau: f64| {
        let mut sensors = PositionSensors::new(1, 0.2, 0.1, 0.6, 7);
        let mut filter = PositionFilter::new(1, tau);
        let (mut sum, mut n) = (0.0, 0.0);
        for k in 0..15_000 {
            let t = k as f64 * dt;
            let (p, v) = (
                [3.5 * t, 20.0 * (0.1 * t).sin()],
                [3.5, 2.0 * (0.1 * t).cos()],
            );
            let mut m = [[0.0; 2]];
            sensors.measure(&[p], &mut m);
            filter.update(&mut m, &[v], dt);
            if t > 10.0 {
                sum += (m[0][0] - p[0]).powi(2) + (m[0][1] - p[1]).powi(2);
                n += 2.0;
            }
        }
        (sum / n).sqrt()
    };
    let (raw, filtered) = (rms(0.0), rms(3.0));
    // Stationary per-axis deviation of the raw reading: sqrt(0.04 + 0.1 / 0.64) = 0.44 m;
    // the filter passes about dt/(2τ) of the noise power (≈ 0.05 m here).
    assert!((raw - 0.443).abs() < 0.02, "raw per-axis RMS {raw:.3} m");
    assert!(
        filtered < 0.2 * raw,
        "filtered {filtered:.3} m vs raw {raw:.3} m"
    );
}

#[test]
fn the_mission_gives_the_formation_law_the_filtered_positions() {
    // `sensors.filter_tau_s` reaches the positions the law sees: over 30 s of flight
    // their error to the truth falls to a fraction of the raw sensor's.
    let mut w = World::load("narrow_gap.ron").unwrap();
    let mut err = [0.0; 2];
    for (k, tau) in [0.0, 3.0].into_iter().enumerate() {
        w.spec.sensors.filter_tau_s = tau;
        let mut m = mission(&setup(&w), "rgc", 1);
        let (mut sum, mut n) = (0.0, 0.0);
        while m.time() < 30.0 {
            assert!(m.step().is_ok(), "mission stopped at {:.1} s", m.time());
            if m.time() > 10.0 {
                for u in m.state().uavs.values() {
                    let (p, q) = (u.measured, u.position());
                    sum += (p[0] - q[0]).hypot(p[1] - q[1]);
                    n += 1.0;
                }
            }
        }
        err[k] = sum / n;
    }
    assert!(
        err[1] < 0.3 * err[0],
        "mean position error the law sees: {:.3} m filtered vs {:.3} m raw",
        err[1],
        err[0]
    );
}

#[test]
fn at_the_papers_slow_limits_the_reference_heading_follows_t_r_within_its_turn_rate() {
    // v_max 0.25 m/s is below the controllers' 0.3 m/s heading speed: T_r once had no
    // heading at all, the formation held its start heading for half the mission and then
    // turned 127° at 0.25 rad/s (slots at 1.25 m/s), and RGC lost the formation.
    let w = World::load("paper_iv_b.ron").unwrap();
    let s = setup(&w);
    let plan = plan_of(&s);
    let turn = skyguide::traj::turn_rate_max(w.spec.planner.v_max, w.spec.formation.r_max);
    assert!(turn * w.spec.formation.r_max <= w.spec.planner.v_max + 1e-12);
    let (mut worst, mut checked) = (0.0f64, 0);
    let start = skyguide::sim::ACQUISITION_S;
    let mut t = start;
    while t < start + plan.trajectory_duration() {
        let r = plan.reference(t);
        assert!(r.omega.abs() <= turn + 1e-9, "ω {} at {t}", r.omega);
        let v = r.velocity;
        if v[0].hypot(v[1]) > 0.9 * w.spec.planner.v_max {
            let mut d = v[1].atan2(v[0]) - r.heading;
            d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
            worst = worst.max(d.abs());
            checked += 1;
        }
        t += 1.0;
    }
    assert!(checked > 500, "{checked} samples at cruise speed");
    assert!(
        worst < 0.6,
        "heading {:.1}° off T_r's direction",
        worst.to_degrees()
    );
}

#[test]
fn both_laws_acquire_from_the_scattered_start_and_reach_the_goal_at_the_iv_b_protocol() {
    // paper_iv_b.ron: raw measurements, UAVs scattered over a disc three radii wide.
    for law in ["rgc", "apf"] {
        let r = fly("paper_iv_b.ron", law, 1);
        assert!(r.reached_goal, "{law}: {:?}", r.failure);
        assert_eq!(r.collisions, 0, "{law}");
        let n = &r.numbers;
        assert!(
            n.acquisition_time_s > 5.0 && n.acquisition_time_s < 120.0,
            "{law}: acquired at {} s",
            n.acquisition_time_s
        );
        assert!(n.gmae_x < 0.2 && n.gmae_y < 0.2, "{law}: {n:?}");
        // The tracking window starts at the acquisition (well after the 10 s hold), so
        // the fly-in from the scattered start is not in it: its errors and its size
        // fluctuation are smaller than the whole run's after the hold, and the
        // acquisition's own worst slot error is the scattered start's metres.
        let [tx, ty] = [n.tracking_gmae_x, n.tracking_gmae_y];
        assert!(tx < n.gmae_x && ty < n.gmae_y, "{law}: {tx} {ty} vs {n:?}");
        assert!(
            n.tracking_fse_x < n.fse_x && n.tracking_fse_y < n.fse_y,
            "{law}"
        );
        assert!(n.tracking_size_error_std_m < n.size_error_std_m, "{law}");
        assert!(
            n.acquisition_max_error_m > 2.0,
            "{law}: {}",
            n.acquisition_max_error_m
        );
        // The UGV no longer bangs its steering on the broadcast noise at 0.25 m/s
        // (15 600 rad over the mission with APF before its error filter and look-ahead).
        assert!(
            n.ugv_steering_effort < 400.0,
            "{law}: {}",
            n.ugv_steering_effort
        );
    }
}

#[test]
fn a_scattered_start_keeps_its_stated_distances() {
    let w = World::load("paper_iv_b.ron").unwrap();
    let s = setup(&w);
    let r0 = plan_of(&s).reference(0.0);
    let f = &w.spec.formation;
    let skyguide::world::StartSpec::Scattered { spread, altitude } = w.spec.sim.start else {
        panic!("paper_iv_b.ron starts scattered");
    };
    for seed in 0..100 {
        let p = skyguide::sim::mission::start::start_positions(&s, &r0, seed).unwrap();
        assert_eq!(
            p,
            skyguide::sim::mission::start::start_positions(&s, &r0, seed).unwrap()
        );
        for (i, q) in p.iter().enumerate() {
            let slot = r0.slot(w.formation.slots[i + 1]);
            assert!(
                (q[0] - slot[0]).hypot(q[1] - slot[1]) >= f.r_max,
                "{seed} {i}"
            );
            assert!((q[0] - r0.leader[0]).hypot(q[1] - r0.leader[1]) <= spread * f.r_max);
            assert!((q[2] - w.spec.mission.altitude).abs() <= altitude);
            for o in &w.obstacles {
                assert!(o.signed_distance([q[0], q[1]]) >= w.spec.planner.d_min);
            }
            for q2 in &p[..i] {
                assert!((q[0] - q2[0]).hypot(q[1] - q2[1]) >= 2.0 * f.safety_distance);
            }
        }
    }
}

#[test]
fn the_disturbance_observer_keeps_the_formation_in_a_steady_wind() {
    // A 2 m/s wind with 1 m/s gusts (no mass perturbation): GMAE and FSE within 1.5× of
    // calm for both laws. Without the observer GMAE x was about 4× calm at IV-B.
    let calm = World::load("narrow_gap.ron").unwrap();
    let mut windy = calm.clone();
    windy.spec.montecarlo = Some(skyguide::world::MonteCarloSpec {
        mass_perturbation: 0.0,
        ..skyguide::experiments::iv_b::iv_b_wind()
    });
    let s_calm = setup(&calm);
    let s_windy = setup(&windy);
    for law in ["rgc", "apf"] {
        let opts = MissionOptions {
            disturbed: true,
            ..MissionOptions::new(law, 3)
        };
        let c = Mission::new(&s_calm, &opts).unwrap().run();
        let w = Mission::new(&s_windy, &opts).unwrap().run();
        assert!(
            w.reached_goal && w.collisions == 0,
            "{law}: {:?}",
            w.failure
        );
        let (cn, wn) = (c.numbers.accuracy(), w.numbers.accuracy());
        for k in 0..4 {
            assert!(
                wn[k] <= 1.5 * cn[k],
                "{law}: metric {k}: wind {} vs calm {}",
                wn[k],
                cn[k]
            );
        }
    }
}

#[test]
fn apf_pairwise_lets_the_formation_size_fluctuate_more_than_rgc_on_the_same_run() {
    let rgc = fly("narrow_gap.ron", "rgc", 1);
    let pairwise = fly("narrow_gap.ron", "apf_pairwise", 1);
    assert!(
        pairwise.reached_goal && pairwise.collisions == 0,
        "{:?}",
        pairwise.failure
    );
    let (r, p) = (
        rgc.numbers.size_error_std_m,
        pairwise.numbers.size_error_std_m,
    );
    assert!(p > 2.0 * r, "size error std: apf_pairwise {p} vs rgc {r}");
}

/// forest.ron with twenty followers on its r_max of 8 m (neighbours 2.5 m apart at full
/// size) and the safety distance lowered to 0.8 m so that the formation fits.
fn twenty_in_the_forest() -> World {
    let src = std::fs::read_to_string(super::world_path("forest.ron")).unwrap();
    let src = src
        .replace("followers: 5,", "followers: 20,")
        .replace("safety_distance: 1.5", "safety_distance: 0.8");
    assert!(src.contains("followers: 20,") && src.contains("safety_distance: 0.8"));
    World::from_str(&src, std::path::Path::new("forest20.ron")).unwrap()
}

#[test]
fn a_slot_start_keeps_every_pair_the_safety_distance_apart_and_flies_its_first_second() {
    let w = twenty_in_the_forest();
    let s = setup(&w);
    let safety = w.spec.formation.safety_distance;
    let plan = plan_of(&s);
    let r0 = plan.reference(0.0);
    let mut closest = f64::INFINITY;
    for seed in 1..=100 {
        let start = skyguide::sim::mission::start::start_positions(&s, &r0, seed).unwrap();
        assert_eq!(start.len(), 20);
        for (i, p) in start.iter().enumerate() {
            for q in &start[i + 1..] {
                closest = closest.min((p[0] - q[0]).hypot(p[1] - q[1]));
            }
            let clear = w
                .obstacles
                .iter()
                .map(|o| o.signed_distance([p[0], p[1]]))
                .fold(f64::INFINITY, f64::min);
            assert!(
                clear >= w.spec.planner.d_min,
                "seed {seed}: UAV {i} {clear:.2} m from a trunk"
            );
        }
    }
    assert!(closest >= safety, "two UAVs start {closest:.3} m apart");
    // The potential-field law, which keeps the safety distance itself, flies its first
    // second without contact from such a start. (RGC on this polygon does not: the
    // fan graph has no edge between UAV 0 and UAV 19, which it draws together, 0.6 m
    // apart at 0.95 s from 2.9 m at the start. Twenty on a lattice, whose Henneberg
    // graph ties each UAV to its nearest, fly the whole forest: shapes.rs.)
    for law in ["apf"] {
        let mut m = mission(&s, law, 1);
        while m.time() < 1.0 {
            m.step()
                .unwrap_or_else(|e| panic!("{law}: {e:?} at {:.2} s", m.time()));
        }
        assert!(m.state().collisions.is_empty(), "{law}");
    }
}

#[test]
fn a_formation_acquired_during_the_hold_tracks_over_the_whole_run() {
    // forest.ron starts the UAVs at their slots: acquired within the 10 s hold, so the
    // tracking window is the whole run after the hold, bit for bit.
    let r = fly("forest.ron", "rgc", 1);
    let n = &r.numbers;
    assert!(n.acquisition_time_s < 10.0, "{}", n.acquisition_time_s);
    assert!(n.acquisition_max_error_m > 0.0 && n.acquisition_max_error_m < 3.0);
    let whole = [n.gmae_x, n.gmae_y, n.fse_x, n.fse_y, n.size_error_std_m];
    let tracking = [
        n.tracking_gmae_x,
        n.tracking_gmae_y,
        n.tracking_fse_x,
        n.tracking_fse_y,
        n.tracking_size_error_std_m,
    ];
    assert_eq!(whole.map(f64::to_bits), tracking.map(f64::to_bits));
}
