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
            stretch_rounds: skyguide::traj::MAX_STRETCH_ROUNDS,
        },
    )
    .unwrap()
}

/// A fit without a corridor from a moving start, stretching at most `stretch_rounds`.
fn moving_fit(
    nodes: &[[f64; 2]],
    start: skyguide::traj::NodeDerivs,
    stretch_rounds: usize,
) -> Result<skyguide::traj::Fit, skyguide::traj::TrajError> {
    fit(
        nodes,
        &FitOptions {
            limits: LIM,
            start: Some(start),
            corridor: None,
            max_rounds: 0,
            stretch_rounds,
        },
    )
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
        assert!(*j < 1e-12, "derivative {d} jumps by {j}");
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

/// What the proposed trajectory guarantees, checked on a dense sampling: every point in
/// a corridor cell, with F_o ≥ d_min and F_u leaving room for the smallest formation; the
/// limits; C³ at the nodes; every node passed.
fn assert_inside(tr: &MethodTrajectory, pb: &Problem) {
    let traj = &tr.fit.traj;
    for t in traj.sample_times(0.01) {
        let p = traj.position(t);
        assert!(
            cell_in_corridor(&tr.corridor, p),
            "T_r({t:.2}) = {p:?} leaves the corridor"
        );
        assert!(
            pb.f_o.sample(p) >= pb.params.d_min - 0.5 * pb.map.cell,
            "clearance below d_min at {p:?}"
        );
        assert!(
            tr.corridor.f_u.sample(p) >= pb.formation_width,
            "F_u {:.3} at {p:?} leaves no room for the smallest formation ({:.3})",
            tr.corridor.f_u.sample(p),
            pb.formation_width
        );
    }
    assert_within_limits(traj, &Limits::of(&pb.params));
    // C³ by construction (both sides of a node share its derivatives); what is left is
    // rounding, relative to the numbers that evaluate each side (a 12 ms piece after
    // node 6 of seed 938786 put 1.2e-5 of absolute rounding into its jerk).
    let jumps = traj.continuity_jumps();
    for (d, j) in jumps.iter().enumerate().take(4) {
        assert!(
            *j < 1e-12,
            "derivative {d} jumps by {j} (relative) at a node"
        );
    }
    assert!(node_error(traj, &tr.fit.nodes) < 1e-6);
}

/// |v|, |a|, |j|, |s| at 256 points per piece (the fit checks 65).
fn assert_within_limits(traj: &Trajectory, lim: &Limits) {
    let l = [lim.v, lim.a, lim.j, lim.s];
    for (i, p) in traj.pieces.iter().enumerate() {
        for k in 0..=256 {
            let tau = k as f64 / 256.0;
            for (d, max) in l.iter().enumerate() {
                let n = p
                    .derivative(0, tau, d + 1)
                    .hypot(p.derivative(1, tau, d + 1));
                assert!(
                    n <= max * 1.005,
                    "piece {i} at {tau:.3}: derivative {} = {n:.4} > {max}",
                    d + 1
                );
            }
        }
    }
}

/// The arclength along `path` of the point nearest `p`, searched among the segments
/// from `from` on (and a few before): returns (arclength, segment).
fn project(path: &[[f64; 2]], p: [f64; 2], from: usize) -> (f64, usize) {
    let mut acc: Vec<f64> = vec![0.0];
    for w in path.windows(2) {
        let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        acc.push(acc.last().copied().unwrap_or(0.0) + l);
    }
    let mut best = (f64::INFINITY, 0.0, from);
    for k in from.saturating_sub(2)..(from + 12).min(path.len() - 1) {
        let (a, b) = (path[k], path[k + 1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l2 = dx * dx + dy * dy;
        let t = if l2 > 0.0 {
            (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = [a[0] + t * dx, a[1] + t * dy];
        let d = (p[0] - q[0]).hypot(p[1] - q[1]);
        if d < best.0 {
            best = (d, acc[k] + t * l2.sqrt(), k);
        }
    }
    (best.1, best.2)
}

/// Progress along W_fin never goes back (by more than a centimetre of projection
/// jitter), and no piece slows below half what the speed profile allows at its slower
/// node (the profile itself is slow only where the limits are: the start, the goal, the
/// turns).
fn assert_no_back_up_no_stall(tr: &MethodTrajectory, w_fin: &[[f64; 2]]) {
    let traj = &tr.fit.traj;
    let (mut last, mut seg) = (0.0f64, 0usize);
    for t in traj.sample_times(0.05) {
        let (s, k) = project(w_fin, traj.position(t), seg);
        assert!(
            s >= last - 0.01,
            "T_r backs up along W_fin at t = {t:.2}: {s:.3} after {last:.3}"
        );
        (last, seg) = (last.max(s), k);
    }
    let f = &tr.fit;
    for (i, p) in traj.pieces.iter().enumerate() {
        let floor = 0.5 * f.profile[i].min(f.profile[i + 1]);
        for k in 0..=64 {
            let tau = k as f64 / 64.0;
            let v = p.derivative(0, tau, 1).hypot(p.derivative(1, tau, 1));
            assert!(
                v >= floor,
                "piece {i} stalls at {tau:.2}: {v:.3} m/s below the floor {floor:.3}"
            );
        }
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
    let plan = Method::Proposed.planner().plan(&pb).unwrap();
    assert_no_back_up_no_stall(&tp, &plan.waypoints);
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
    let _ = w;
}

/// The trajectory's duration against L/v_max + v_max/a_max of its W_fin.
fn duration_ratio(name: &str) -> f64 {
    let w = World::load(name).unwrap();
    let pb = Problem::from_world(&w);
    let p = Method::Proposed.planner().plan(&pb).unwrap();
    let tp = fit_method(&pb, &w, &p).unwrap();
    assert_inside(&tp, &pb);
    assert_no_back_up_no_stall(&tp, &p.waypoints);
    let l = skyguide::plan::path_stats(&p.waypoints, &pb.f_o).length_m;
    tp.stats.traj_duration_s / skyguide::traj::time_bound(l, &Limits::of(&pb.params))
}

#[test]
fn trajectories_take_close_to_what_the_limits_allow() {
    // forest.ron took 2.74 times the bound with rest-to-rest pieces and one time scale.
    let r = duration_ratio("forest.ron");
    assert!(r <= 1.3, "forest.ron: {r:.3} x the bound");
    // Section IV-B's limits: it took 2.9 times.
    let r = duration_ratio("paper_iv_b.ron");
    assert!(r <= 1.15, "paper_iv_b.ron: {r:.3} x the bound");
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
fn a_world_whose_every_route_is_too_narrow_is_refused_where_it_narrows() {
    // narrow_gap.ron with a 9 m gap (it is 14 m): at its centre F_o = 4.5 m, d_min 4 m, so
    // plain A* still passes it, but no formation fits it even at its smallest scale.
    let src = super::tight_gap_source();
    let w = World::from_str(&src, Path::new("tight.ron")).unwrap();
    let pb = Problem::from_world(&w);
    assert!(
        Method::AStar.planner().plan(&pb).is_ok(),
        "A* at d_min passes the gap"
    );
    match Method::Proposed.planner().plan(&pb) {
        Err(skyguide::plan::PlanError::TooNarrow {
            room,
            needed,
            width,
            x,
            y,
        }) => {
            assert!(
                room < needed && width == pb.formation_width,
                "{room} {needed} {width}"
            );
            assert!((room - 0.5).abs() < 0.3, "room {room} at the gap's centre");
            assert!(
                (x - 100.0).abs() <= 3.0 && (y - 50.0).abs() <= 3.0,
                "narrowest at ({x}, {y})"
            );
        }
        other => panic!("expected TooNarrow, got {:?}", other.map(|o| o.waypoints)),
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
            floor: pb.fit_floor(),
            path: &nodes,
            node_s: &s,
        }),
        max_rounds: 4,
        stretch_rounds: skyguide::traj::MAX_STRETCH_ROUNDS,
    };
    assert!(matches!(
        fit(&nodes, &opts),
        Err(TrajError::NodeOutsideCorridor { x, y, .. }) if x == 200.0 && y == 199.0
    ));
}

#[test]
fn joins_a_moving_formation_from_a_given_state() {
    let nodes = [[0.0, 0.0], [20.0, 5.0], [40.0, 0.0]];
    let start = [[1.0, 0.1, 0.0], [0.5, 0.0, 0.0]];
    let f = moving_fit(&nodes, start, skyguide::traj::MAX_STRETCH_ROUNDS).unwrap();
    let v = f.traj.velocity(0.0);
    let a = f.traj.acceleration(0.0);
    assert!((v[0] - 1.0).abs() < 1e-9 && (v[1] - 0.5).abs() < 1e-9 && (a[0] - 0.1).abs() < 1e-9);
    assert!(f.peaks[0] <= LIM.v * 1.001 && f.peaks[3] <= LIM.s * 1.001);
}

/// Random maps whose route dips a few centimetres below the fit's floor between its
/// vertices (bilinear F_u): split nodes put on the path there were outside the corridor,
/// every later split converged on the crossing, and the fit doubled its pieces each round
/// to the cap (seed 521969: 5463 pieces outside after 64 rounds). Nodes are lifted into
/// the corridor now, and the fit is inside within a few rounds.
#[test]
fn a_route_dipping_out_of_the_corridor_between_vertices_still_fits_inside() {
    for (seed, count) in [
        (521969, 18),
        (7974, 24),
        (11307, 22),
        (34808, 18),
        (39389, 19),
    ] {
        let w = super::planning::random_world(seed, count, false);
        let pb = Problem::from_world(&w);
        let p = Method::Proposed.planner().plan(&pb).unwrap();
        match fit_method(&pb, &w, &p) {
            Ok(tp) => {
                assert!(tp.fit.rounds <= 8, "seed {seed}: {} rounds", tp.fit.rounds);
                assert_inside(&tp, &pb);
            }
            Err(TrajError::CorridorTooNarrow { .. }) => {}
            Err(e) => panic!("seed {seed}: {e}"),
        }
    }
}

proptest! {
    #![proptest_config(crate::seeded_cases(24))]
    #[test]
    fn random_maps_give_trajectories_inside_the_corridor(seed in 0u64..1_000_000, count in 5usize..40) {
        let w = super::planning::random_world(seed, count, false);
        let pb = Problem::from_world(&w);
        if let Ok(p) = Method::Proposed.planner().plan(&pb) {
            match fit_method(&pb, &w, &p) {
                Ok(tp) => assert_inside(&tp, &pb),
                // A corridor that pinches below the formation's floor is a stated outcome.
                Err(TrajError::CorridorTooNarrow { .. }) => {}
                Err(e) => prop_assert!(false, "seed {seed}: {e}"),
            }
        }
    }
}

proptest! {
    #![proptest_config(crate::seeded_cases(12))]
    /// Extreme but valid limits (each over five decades) plan and fit in bounded work or
    /// are refused by the world's validation with the field to blame; what fits holds
    /// its limits.
    #[test]
    fn extreme_limits_fit_within_bounds_or_are_refused(
        v in -2.0f64..3.0, a in -3.0f64..2.0, j in -4.0f64..2.0, s in -4.0f64..2.0,
    ) {
        let (v, a, j, s) = (10f64.powf(v), 10f64.powf(a), 10f64.powf(j), 10f64.powf(s));
        let src = std::fs::read_to_string(super::world_path("narrow_gap.ron"))
            .unwrap()
            .replace(
                "v_max: 3.5, a_max: 1.0, j_max: 0.8, s_max: 0.8",
                &format!("v_max: {v:e}, a_max: {a:e}, j_max: {j:e}, s_max: {s:e}"),
            );
        match World::from_str(&src, Path::new("extreme.ron")) {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("field `planner.") && msg.contains("at most"), "{msg}");
            }
            Ok(w) => {
                let pb = Problem::from_world(&w);
                let p = Method::Proposed.planner().plan(&pb).unwrap();
                let t0 = std::time::Instant::now();
                match fit_method(&pb, &w, &p) {
                    Ok(tp) => {
                        assert_within_limits(&tp.fit.traj, &Limits::of(&pb.params));
                        prop_assert!(tp.stats.traj_duration_s <= skyguide::traj::MAX_DURATION_S);
                        prop_assert!(tp.stats.pieces <= 4000, "{} pieces", tp.stats.pieces);
                    }
                    Err(TrajError::TooLong { .. }) => {}
                    Err(e) => prop_assert!(false, "v {v} a {a} j {j} s {s}: {e}"),
                }
                prop_assert!(t0.elapsed().as_secs_f64() < 20.0, "fit took {:?}", t0.elapsed());
            }
        }
    }
}

/// The limit checks' peaks as they were first written: `hypot` of both axes' derivative
/// on every coarse sample, the largest refined between its neighbours.
fn peaks_by_hypot_everywhere(p: &skyguide::traj::Piece) -> [f64; 4] {
    const COARSE: usize = 64;
    const FINE: usize = 16;
    let norm = |tau: f64, d: usize| {
        p.derivative(0, tau, d + 1)
            .hypot(p.derivative(1, tau, d + 1))
    };
    let mut out = [0.0f64; 4];
    let mut at = [0usize; 4];
    for k in 0..=COARSE {
        for (d, o) in out.iter_mut().enumerate() {
            let n = norm(k as f64 / COARSE as f64, d);
            if n > *o {
                *o = n;
                at[d] = k;
            }
        }
    }
    for (d, o) in out.iter_mut().enumerate() {
        let lo = at[d].saturating_sub(1) as f64 / COARSE as f64;
        let hi = (at[d] + 1).min(COARSE) as f64 / COARSE as f64;
        for k in 0..=FINE {
            *o = o.max(norm(lo + (hi - lo) * k as f64 / FINE as f64, d));
        }
    }
    out
}

proptest::proptest! {
    /// The screened peaks (squares first, `hypot` near the top only) are bit for bit
    /// those of `hypot` on every sample, for pieces of any scale, and for a piece that
    /// is constant (all derivatives zero).
    #[test]
    fn piece_peaks_equal_hypot_on_every_sample(
        coef in proptest::array::uniform2(proptest::array::uniform8(-1e3f64..1e3)),
        duration in 0.05f64..40.0,
        flat in proptest::bool::weighted(0.1),
    ) {
        let mut coef = coef;
        if flat {
            for c in coef.iter_mut() {
                c[1..].fill(0.0);
            }
        }
        let p = skyguide::traj::Piece { t0: 0.0, duration, coef };
        let ours = skyguide::traj::piece_peaks(&p).map(f64::to_bits);
        proptest::prop_assert_eq!(ours, peaks_by_hypot_everywhere(&p).map(f64::to_bits));
    }
}

/// The pieces of `traj` with a point the corridor does not admit, by the definition:
/// `Piece::derivative`'s position at τ = k/n for every k, n as `CorridorFit::violations`
/// chooses it.
fn violations_by_definition(cf: &skyguide::traj::CorridorFit<'_>, traj: &Trajectory) -> Vec<usize> {
    let step = 0.25 * cf.corridor.f_u.cell;
    let mut bad = Vec::new();
    for (i, p) in traj.pieces.iter().enumerate() {
        let chord = (p.derivative(0, 1.0, 0) - p.derivative(0, 0.0, 0))
            .hypot(p.derivative(1, 1.0, 0) - p.derivative(1, 0.0, 0));
        let n = ((2.0 * chord / step).ceil() as usize).clamp(48, 20_000);
        if (0..=n).any(|k| {
            let tau = k as f64 / n as f64;
            !cf.admits([p.derivative(0, tau, 0), p.derivative(1, tau, 0)])
        }) {
            bad.push(i);
        }
    }
    bad
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// The corridor check, which evaluates a piece's points a batch at a time, finds the
    /// pieces the point-by-point definition finds: random pieces over forest.ron's
    /// corridor, some within it, some leaving it, some not finite.
    #[test]
    fn corridor_violations_are_those_of_every_point(
        ends in proptest::collection::vec((5.0f64..235.0, 5.0f64..115.0), 2..7),
        bulge in proptest::collection::vec(-8.0f64..8.0, 6),
        nan in proptest::bool::weighted(0.05),
        along in proptest::bool::ANY,
        first in 0usize..64,
    ) {
        use std::sync::OnceLock;
        type Plan = (skyguide::plan::Problem, skyguide::plan::Corridor, Vec<[f64; 2]>);
        static PLAN: OnceLock<Plan> = OnceLock::new();
        let (pb, corridor, route) = PLAN.get_or_init(|| {
            let w = skyguide::world::World::load("forest.ron").unwrap();
            let pb = skyguide::plan::Problem::from_world(&w);
            let p = skyguide::plan::Method::Proposed.planner().plan(&pb).unwrap();
            let waypoints = p.waypoints.clone();
            (pb, p.detail.unwrap().corridor, waypoints)
        });
        // Half the cases follow the planned route (inside the corridor, or nearly).
        let path: Vec<[f64; 2]> = match along {
            true => route.iter().skip(first % route.len().max(1)).take(ends.len()).copied().collect(),
            false => ends.iter().map(|e| [e.0, e.1]).collect(),
        };
        proptest::prop_assume!(path.len() >= 2);
        let bulge: Vec<f64> = bulge.iter().map(|b| if along { 0.05 * b } else { *b }).collect();
        let s: Vec<f64> = (0..path.len()).map(|i| i as f64).collect();
        let cf = skyguide::traj::CorridorFit { corridor, floor: pb.fit_floor(), path: &path, node_s: &s };
        let pieces = path
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let b = bulge[i % bulge.len()];
                let mut coef = [[0.0; 8]; 2];
                for axis in 0..2 {
                    coef[axis][0] = w[0][axis];
                    coef[axis][1] = w[1][axis] - w[0][axis] - b;
                    coef[axis][2] = b;
                }
                if nan && i == 0 {
                    coef[0][3] = f64::NAN;
                }
                skyguide::traj::Piece { t0: i as f64, duration: 1.0, coef }
            })
            .collect();
        let traj = Trajectory { pieces, rest_heading: 0.0, end_heading: 0.0, heading_speed: 0.3 };
        proptest::prop_assert_eq!(cf.violations(&traj), violations_by_definition(&cf, &traj));
    }
}

/// A fit from a moving start takes at most `stretch_rounds` rounds of stretching: within
/// that budget it meets the limits, or it is refused as over them; the budget binds (this
/// join needs 12 rounds with the default budget of 24), and a fit it returns holds every
/// limit on the dense sampling.
#[test]
fn a_moving_start_stretches_within_its_budget() {
    let nodes = [[0.0, 0.0], [6.0, 4.0], [12.0, -2.0], [30.0, 0.0]];
    let start = [[1.5, 0.5, 0.0], [1.5, 0.0, 0.0]];
    let run = |stretch_rounds: usize| moving_fit(&nodes, start, stretch_rounds);
    let full = run(skyguide::traj::MAX_STRETCH_ROUNDS).unwrap();
    assert_eq!(full.stretch_rounds, 12);
    for cap in 1..=16 {
        match run(cap) {
            Ok(f) => {
                assert!(
                    f.stretch_rounds <= cap,
                    "{cap}: {} rounds",
                    f.stretch_rounds
                );
                assert!(LIM.excess(skyguide::traj::peaks(&f.traj)) <= 1.0, "{cap}");
            }
            Err(TrajError::OverLimits { excess }) => {
                assert!(cap < 12 && excess > 1.0, "{cap}: refused at {excess}")
            }
            Err(e) => panic!("{cap}: {e}"),
        }
    }
    assert!(run(4).is_err(), "4 rounds do not meet the limits");
}
