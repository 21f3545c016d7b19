//! Trajectory fitting and the formation plan.

use skyguide::traj::{fit, FitOptions, Limits, Trajectory};

const LIM: Limits = Limits {
    v: 3.5,
    a: 1.0,
    j: 0.8,
    s: 0.8,
};

fn free_fit(nodes: &[[f64; 2]]) -> skyguide::traj::Fit {
    fit(
        nodes,
        &FitOptions {
            limits: LIM,
            start: None,
            corridor: None,
            max_rounds: 0,
        },
    )
    .unwrap()
}

fn node_error(traj: &Trajectory, nodes: &[[f64; 2]]) -> f64 {
    let mut err: f64 = 0.0;
    for (i, p) in traj.pieces.iter().enumerate() {
        for (tau, n) in [(0.0, nodes[i]), (1.0, nodes[i + 1])] {
            err = err
                .max((p.derivative(0, tau, 0) - n[0]).abs())
                .max((p.derivative(1, tau, 0) - n[1]).abs());
        }
    }
    err
}

#[test]
fn passes_through_nodes_with_c3_and_rest_at_the_ends() {
    let nodes = [
        [0.0, 0.0],
        [10.0, 2.0],
        [12.0, 15.0],
        [30.0, 18.0],
        [31.0, 19.5],
        [50.0, 0.0],
    ];
    let f = free_fit(&nodes);
    assert!(
        node_error(&f.traj, &f.nodes) < 1e-6,
        "node error {}",
        node_error(&f.traj, &f.nodes)
    );
    let jumps = f.traj.continuity_jumps();
    for (d, j) in jumps.iter().enumerate().take(4) {
        assert!(*j < 1e-6, "derivative {d} jumps by {j}");
    }
    let d = f.traj.duration();
    for k in 1..4 {
        let a = f.traj.derivative(0.0, k);
        let b = f.traj.derivative(d, k);
        assert!(
            a[0].hypot(a[1]) < 1e-9 && b[0].hypot(b[1]) < 1e-9,
            "derivative {k} at rest at the ends"
        );
    }
    println!("continuity jumps: {jumps:?}");
}

#[test]
fn limits_hold_on_a_dense_sampling() {
    let nodes: Vec<[f64; 2]> = (0..40)
        .map(|i| [i as f64 * 3.0, if i % 2 == 0 { 0.0 } else { 1.5 }])
        .collect();
    let f = free_fit(&nodes);
    let tr = &f.traj;
    for t in tr.sample_times(0.01) {
        let lim = [LIM.v, LIM.a, LIM.j, LIM.s];
        for (k, l) in lim.iter().enumerate() {
            let d = tr.derivative(t, k + 1);
            assert!(
                d[0].hypot(d[1]) <= l * (1.0 + 1e-3),
                "derivative {} = {} > {l} at t = {t}",
                k + 1,
                d[0].hypot(d[1])
            );
        }
    }
}

use proptest::prelude::*;
use skyguide::plan::{Method, Problem};
use skyguide::traj::{cell_in_corridor, fit_method, MethodTrajectory, TrajError};
use skyguide::world::World;
use std::path::Path;

/// Every 100 Hz sample is in a corridor cell, whose F_o is ≥ d_min by eq. (6).
fn assert_inside(tr: &MethodTrajectory, pb: &Problem) {
    let traj = &tr.fit.traj;
    for t in traj.sample_times(0.01) {
        let p = traj.position(t);
        assert!(
            cell_in_corridor(&tr.corridor, p),
            "T_r({t:.2}) = {p:?} leaves the corridor"
        );
        let c = pb.map.cell_of(p).unwrap();
        assert!(
            pb.f_o.get(c) as f64 >= pb.params.d_min,
            "clearance below d_min at {p:?}"
        );
    }
}

fn proposed(name: &str) -> (World, Problem, MethodTrajectory, MethodTrajectory) {
    let w = World::load(name).unwrap();
    let pb = Problem::from_world(&w);
    let p = Method::Proposed.planner().plan(&pb).unwrap();
    let a = Method::AStar.planner().plan(&pb).unwrap();
    let tp = fit_method(&pb, &w, &p).unwrap();
    let ta = fit_method(&pb, &w, &a).unwrap();
    (w, pb, tp, ta)
}

#[test]
fn forest_trajectory_is_inside_the_corridor_within_limits_and_smoother_than_astar() {
    let (w, pb, tp, ta) = proposed("forest.ron");
    assert_inside(&tp, &pb);
    assert!(node_error(&tp.fit.traj, &tp.fit.nodes) < 1e-6);
    let l = &w.spec.planner;
    let s = &tp.stats;
    assert!(
        s.max_speed <= l.v_max * 1.001
            && s.max_acc <= l.a_max * 1.001
            && s.max_jerk <= l.j_max * 1.001
            && s.max_snap <= l.s_max * 1.001
    );
    assert!(
        tp.stats.jerk_integral < ta.stats.jerk_integral,
        "jerk integral proposed {} vs A* {}",
        tp.stats.jerk_integral,
        ta.stats.jerk_integral
    );
    let f = tp.formation.as_ref().unwrap();
    assert!(
        f.min() < 1.0,
        "the formation shrinks somewhere in the forest"
    );
    assert!(f.scale.iter().all(|&x| x > 0.0 && x <= 1.0));
    assert!(
        f.scale
            .windows(2)
            .all(|w| (w[1] - w[0]).abs() <= f.rate * skyguide::traj::PLAN_DT + 1e-12),
        "|dF_r/dt| bounded"
    );
    assert!(
        f.scale.iter().zip(&f.raw).all(|(s, r)| s <= r),
        "never larger than the corridor allows"
    );
}

#[test]
fn narrow_gap_trajectory_shrinks_the_formation_and_stays_inside() {
    let (w, pb, tp, _) = proposed("narrow_gap.ron");
    assert_inside(&tp, &pb);
    let f = tp.formation.as_ref().unwrap();
    assert!(
        f.min() < 0.6 && f.min() >= f.floor,
        "min F_r {} (floor {})",
        f.min(),
        f.floor
    );
    let _ = w;
}

#[test]
fn open_space_keeps_full_size() {
    let src = "World(name: \"open\", map: (size: (120.0, 60.0), cell: 1.0),
        mission: (start: (5.0, 30.0), goal: (115.0, 40.0), altitude: 5.0),
        planner: (k: 1.5, q: 2.5, r_f: 12.0, d_min: 3.0, explored_ratio: 0.5, window: 4, corridor_layers: 12,
                  theta_inflation: 5.0, v_max: 3.5, a_max: 1.0, j_max: 0.8, s_max: 0.8, c: 0.9, sampling_s: 0.08),
        formation: (followers: 5, r_max: 8.0))";
    let w = World::from_str(src, Path::new("open.ron")).unwrap();
    let pb = Problem::from_world(&w);
    let p = Method::Proposed.planner().plan(&pb).unwrap();
    let tp = fit_method(&pb, &w, &p).unwrap();
    let f = tp.formation.unwrap();
    assert!(
        f.scale.iter().all(|&x| x == 1.0),
        "F_r = 1 in open space (min {})",
        f.min()
    );
}

#[test]
fn too_narrow_corridor_is_a_typed_error() {
    let src = std::fs::read_to_string(super::world_path("narrow_gap.ron"))
        .unwrap()
        .replace("c: 0.9,", "c: 0.2,");
    let w = World::from_str(&src, Path::new("tight.ron")).unwrap();
    let pb = Problem::from_world(&w);
    let p = Method::Proposed.planner().plan(&pb).unwrap();
    match fit_method(&pb, &w, &p) {
        Err(TrajError::CorridorTooNarrow {
            allowed, needed, ..
        }) => assert!(allowed < needed),
        other => panic!(
            "expected CorridorTooNarrow, got {:?}",
            other.map(|t| t.stats)
        ),
    }
}

#[test]
fn node_outside_the_corridor_is_a_typed_error() {
    let w = World::load("forest.ron").unwrap();
    let pb = Problem::from_world(&w);
    let p = Method::Proposed.planner().plan(&pb).unwrap();
    let d = p.detail.as_ref().unwrap();
    // A node far off the corridor cannot be made safe.
    let nodes = [pb.start, [200.0, 199.0], pb.goal];
    let s = [0.0, 1.0, 2.0];
    let opts = FitOptions {
        limits: LIM,
        start: None,
        corridor: Some(skyguide::traj::CorridorFit {
            corridor: &d.corridor,
            path: &nodes,
            node_s: &s,
        }),
        max_rounds: 4,
    };
    assert!(matches!(
        fit(&nodes, &opts),
        Err(TrajError::NodeOutsideCorridor { index: 1, .. })
    ));
}

#[test]
fn joins_a_moving_formation_from_a_given_state() {
    let nodes = [[0.0, 0.0], [20.0, 5.0], [40.0, 0.0]];
    let start = [[1.0, 0.1, 0.0], [0.5, 0.0, 0.0]];
    let f = fit(
        &nodes,
        &FitOptions {
            limits: LIM,
            start: Some(start),
            corridor: None,
            max_rounds: 0,
        },
    )
    .unwrap();
    let v = f.traj.velocity(0.0);
    let a = f.traj.acceleration(0.0);
    assert!((v[0] - 1.0).abs() < 1e-9 && (v[1] - 0.5).abs() < 1e-9 && (a[0] - 0.1).abs() < 1e-9);
    assert!(f.peaks[0] <= LIM.v * 1.001 && f.peaks[3] <= LIM.s * 1.001);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn random_maps_give_trajectories_inside_the_corridor(seed in 0u64..1_000_000, count in 5usize..40) {
        let w = super::planning::random_world(seed, count, false);
        let pb = Problem::from_world(&w);
        if let Ok(p) = Method::Proposed.planner().plan(&pb) {
            match fit_method(&pb, &w, &p) {
                Ok(tp) => {
                    let traj = &tp.fit.traj;
                    for t in traj.sample_times(0.02) {
                        prop_assert!(cell_in_corridor(&tp.corridor, traj.position(t)));
                    }
                    prop_assert!(node_error(traj, &tp.fit.nodes) < 1e-6);
                }
                // A corridor that pinches below the formation's floor is a stated outcome.
                Err(TrajError::CorridorTooNarrow { .. }) => {}
                Err(e) => prop_assert!(false, "seed {seed}: {e}"),
            }
        }
    }
}
