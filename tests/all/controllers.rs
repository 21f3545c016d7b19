//! Control laws without physics: rigidity, RGC convergence at the proven rate, the
//! Table II scenarios, APF on the same scenarios, degenerate starts, flight control
//! allocation and the UGV guidance.

use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skyguide::sim::sense::sensors::PositionSensors;
use skyguide_controllers::apf::{Apf, ApfGains};
use skyguide_controllers::flight::{
    FlightCommand, FlightController, FlightGains, QuadParams, QuadState, GRAVITY,
};
use skyguide_controllers::graph::{default_edges, rigidity_matrix, rigidity_rank, Formation};
use skyguide_controllers::kinematic::{run, Scenario};
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::ugv::{trilaterate, UgvGains, UgvGuidance};
use skyguide_controllers::FormationLaw;
use skyguide_controllers::{ControlError, FormationRef, V2};

fn perturbed_slots(f: &Formation, amp: f64, seed: u64) -> Vec<V2> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    f.slots[1..]
        .iter()
        .map(|s| {
            [
                s[0] + rng.random_range(-amp..amp),
                s[1] + rng.random_range(-amp..amp),
            ]
        })
        .collect()
}

#[test]
fn rigidity_rank_matches_theory() {
    // Triangle: 3 nodes, 3 edges, rank 2·3 − 3.
    let tri = [[0.0, 0.0], [1.0, 0.0], [0.3, 0.9]];
    assert_eq!(rigidity_rank(&tri, &[(0, 1), (1, 2), (0, 2)]), 3);
    // Pentagon + leader: default edges give 2·6 − 3 = 9.
    let f = Formation::regular_polygon(5, 8.0).unwrap();
    assert_eq!(f.edges.len(), 9);
    assert_eq!(rigidity_rank(&f.slots, &f.edges), 9);
    // Random frames with the default edge set are generically rigid.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for n in 3..12 {
        let p: Vec<V2> = (0..n)
            .map(|_| [rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)])
            .collect();
        let e = default_edges(n).unwrap();
        assert_eq!(rigidity_rank(&p, &e), 2 * n - 3, "n = {n}");
    }
    // A square with one diagonal missing its second one but carrying a repeated-rank edge.
    let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    assert_eq!(
        rigidity_rank(&sq, &[(0, 1), (1, 2), (2, 3), (3, 0)]),
        4,
        "a square flexes"
    );
}

#[test]
fn non_rigid_or_redundant_edge_lists_are_rejected() {
    let f = Formation::regular_polygon(4, 5.0).unwrap();
    // 5 nodes need 7 edges. Ring of 4 + 3 spokes, minus a spoke, plus a duplicate-rank edge.
    let too_few = vec![(0, 1), (0, 2), (1, 2), (2, 3), (3, 4), (4, 1)];
    assert!(matches!(
        Formation::new(f.slots.clone(), too_few),
        Err(ControlError::WrongEdgeCount { .. })
    ));
    // Right count, but node 4 hangs on one edge while the triangle 0-1-2 has a redundant one.
    let flexible = vec![(0, 1), (0, 2), (1, 2), (0, 3), (1, 3), (2, 3), (3, 4)];
    assert!(matches!(
        Formation::new(f.slots.clone(), flexible),
        Err(ControlError::NotRigid { .. })
    ));
    assert!(matches!(
        Formation::new(
            f.slots.clone(),
            vec![(0, 1), (1, 0), (1, 2), (2, 3), (3, 4), (4, 1), (0, 2)]
        ),
        Err(ControlError::DuplicateEdge(..))
    ));
    assert!(matches!(
        Formation::new(f.slots, vec![(0, 9)]),
        Err(ControlError::BadEdge(..))
    ));
}

#[test]
fn rgc_converges_exponentially_at_the_proven_rate() {
    let f = Formation::regular_polygon(5, 8.0).unwrap();
    let k_v = 0.05;
    let gains = RgcGains {
        k_v,
        k_heading: 0.0,
        u_max: 1e3,
        k_acquire: 0.0,
        acquire_radius: 1.0,
        separation: 0.0,
        barrier: RgcGains::default().barrier,
    };
    let mut rgc = Rgc::new(f.clone(), gains, RgcForm::Pseudoinverse).unwrap();
    let init = perturbed_slots(&f, 1.0, 3);
    let reference = FormationRef {
        scale: 1.0,
        ..Default::default()
    };
    let (dt, steps) = (0.001, 8000);
    let mut p = init.clone();
    let mut u = vec![[0.0; 2]; p.len()];
    let mut v = Vec::new();
    for _ in 0..steps {
        let mut nodes = vec![reference.leader];
        nodes.extend_from_slice(&p);
        v.push(rgc.lyapunov(&nodes, 1.0));
        rgc.control(&p, &reference, &mut u).unwrap();
        for (pi, ui) in p.iter_mut().zip(&u) {
            pi[0] += ui[0] * dt;
            pi[1] += ui[1] * dt;
        }
    }
    assert!(v[0] > 1.0, "starts far from the formation: V(0) = {}", v[0]);
    assert!(
        v.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-12)),
        "V(t) never increases"
    );
    // Measured rate over t in [1, 6] s against 4·k_v.
    let (i1, i2) = (1000, 6000);
    let rate = (v[i1] / v[i2]).ln() / ((i2 - i1) as f64 * dt);
    assert!(
        (rate - 4.0 * k_v).abs() < 0.05 * 4.0 * k_v,
        "rate {rate} vs 4k_v = {}",
        4.0 * k_v
    );
}

/// R_F⁺·b by nalgebra's SVD, R_F = the follower columns of R(p) (eq. 4).
fn reference_pinv(p: &[V2], edges: &[(usize, usize)], b: &[f64]) -> Vec<V2> {
    let full = rigidity_matrix(p, edges);
    let cols = 2 * p.len();
    let nf = p.len() - 1;
    let rf = nalgebra::DMatrix::from_fn(edges.len(), 2 * nf, |e, c| full[e * cols + 2 + c]);
    let x = rf.pseudo_inverse(1e-12).unwrap() * nalgebra::DVector::from_column_slice(b);
    (0..nf).map(|i| [x[2 * i], x[2 * i + 1]]).collect()
}

#[test]
fn rgc_solves_are_the_pseudoinverse_of_eq_15() {
    // With v_0 = 0, ω = 0 and no heading term, (15) is u_F = R_F⁺(−k_v z + d_v). The
    // default graph takes the O(n) Henneberg path, the forced general solver and a
    // graph out of Henneberg node order take the banded R_F R_Fᵀ path; all must
    // equal an SVD pseudoinverse.
    let braced = Formation::new(
        Formation::regular_polygon(4, 4.0).unwrap().slots,
        vec![(0, 1), (0, 2), (1, 2), (2, 3), (1, 4), (3, 4), (0, 4)],
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    // (formation, force the general solver, relative tolerance: the banded solve adds
    // a regularisation ε = 1e-10·trace/l, visible on ill-conditioned frames).
    let mut cases: Vec<(Formation, bool, f64)> = [3usize, 4, 5, 7, 9]
        .iter()
        .flat_map(|&n| {
            let f = Formation::regular_polygon(n, 4.0).unwrap();
            [(f.clone(), false, 1e-8), (f, true, 1e-4)]
        })
        .collect();
    cases.push((braced, false, 1e-4));
    for (f, general, tol) in cases {
        let n = f.followers();
        for trial in 0..20 {
            let p = perturbed_slots(&f, 1.5, 100 * n as u64 + trial);
            let r = FormationRef {
                leader: [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)],
                velocity: [0.0, 0.0],
                omega: 0.0,
                heading: rng.random_range(-3.0..3.0),
                scale: rng.random_range(0.5..1.0),
                scale_rate: 0.05,
            };
            let gains = RgcGains {
                k_v: 0.5,
                k_heading: 0.0,
                u_max: 1e9,
                k_acquire: 0.0,
                acquire_radius: 1.0,
                separation: 0.0,
                barrier: RgcGains::default().barrier,
            };
            let mut rgc = Rgc::new(f.clone(), gains, RgcForm::Pseudoinverse).unwrap();
            if general {
                rgc = rgc.with_general_solver();
            }
            let mut got = vec![[0.0; 2]; n];
            rgc.control(&p, &r, &mut got).unwrap();
            let mut nodes = vec![r.leader];
            nodes.extend_from_slice(&p);
            let d_star = f.distances();
            let b: Vec<f64> = f
                .edges
                .iter()
                .zip(&d_star)
                .map(|(&(a, c), &ds)| {
                    let d = [nodes[a][0] - nodes[c][0], nodes[a][1] - nodes[c][1]];
                    let de = ds * r.scale;
                    -gains.k_v * (d[0] * d[0] + d[1] * d[1] - de * de) + de * ds * r.scale_rate
                })
                .collect();
            let want = reference_pinv(&nodes, &f.edges, &b);
            for (x, y) in got.iter().zip(&want) {
                assert!(
                    (x[0] - y[0]).abs() < tol * (1.0 + y[0].abs())
                        && (x[1] - y[1]).abs() < tol * (1.0 + y[1].abs()),
                    "n={n} general={general} trial={trial}: {got:?} vs {want:?}"
                );
            }
        }
    }
}

#[test]
fn distributed_form_converges_too() {
    let f = Formation::regular_polygon(5, 4.0).unwrap();
    let mut rgc = Rgc::new(
        f.clone(),
        RgcGains {
            k_v: 0.03,
            k_heading: 0.0,
            u_max: 10.0,
            k_acquire: 0.0,
            acquire_radius: 1.0,
            separation: 0.0,
            barrier: RgcGains::default().barrier,
        },
        RgcForm::Distributed,
    )
    .unwrap();
    let init = perturbed_slots(&f, 0.8, 11);
    let tr = run(
        &mut rgc,
        &f,
        &init,
        |_| FormationRef {
            scale: 1.0,
            ..Default::default()
        },
        0.02,
        3000,
        true,
    )
    .unwrap();
    let last = *tr.max_distance_error.last().unwrap();
    assert!(tr.max_distance_error[0] > 0.3, "starts perturbed");
    assert!(last < 1e-3, "distance error after 60 s: {last}");
}

#[test]
fn table_ii_scenarios_hold_the_formation_after_acquisition() {
    for n in [3, 5, 7] {
        let f = Formation::regular_polygon(n, 2.0).unwrap();
        for sc in Scenario::ALL {
            let init = perturbed_slots(&f, 0.3, n as u64);
            let mut rgc = Rgc::new(f.clone(), RgcGains::default(), RgcForm::Pseudoinverse).unwrap();
            let tr = run(&mut rgc, &f, &init, |t| sc.reference(t), 0.02, 5000, true).unwrap();
            let after: f64 = tr.max_distance_error[500..]
                .iter()
                .copied()
                .fold(0.0, f64::max);
            assert!(
                after < 0.02,
                "RGC {} n={n}: distance error {after} after 10 s",
                sc.name()
            );
            let mut apf = Apf::new(f.clone(), ApfGains::default()).unwrap();
            let ta = run(&mut apf, &f, &init, |t| sc.reference(t), 0.02, 5000, true).unwrap();
            let after_apf: f64 = ta.max_distance_error[500..]
                .iter()
                .copied()
                .fold(0.0, f64::max);
            // APF keeps a larger error: its inter-UAV repulsion (range 2 m) pushes against
            // slots that are closer than that in the shrunk phases of DF/DFM.
            assert!(
                after_apf.is_finite() && after_apf < 0.5,
                "APF {} n={n}: {after_apf}",
                sc.name()
            );
        }
    }
}

#[test]
fn no_nan_when_two_agents_start_at_the_same_point() {
    let f = Formation::regular_polygon(5, 3.0).unwrap();
    let mut init = perturbed_slots(&f, 0.2, 5);
    init[1] = init[0];
    init[2] = init[0];
    for form in [RgcForm::Pseudoinverse, RgcForm::Distributed] {
        let mut rgc = Rgc::new(
            f.clone(),
            RgcGains {
                k_v: 0.2,
                ..Default::default()
            },
            form,
        )
        .unwrap();
        let mut u = vec![[0.0; 2]; 5];
        rgc.control(
            &init,
            &FormationRef {
                scale: 1.0,
                ..Default::default()
            },
            &mut u,
        )
        .unwrap();
        assert!(u.iter().flatten().all(|x| x.is_finite()), "{form:?}: {u:?}");
    }
    let mut rgc = Rgc::new(f.clone(), RgcGains::default(), RgcForm::Pseudoinverse).unwrap();
    let tr = run(
        &mut rgc,
        &f,
        &init,
        |_| FormationRef {
            scale: 1.0,
            ..Default::default()
        },
        0.02,
        2000,
        true,
    )
    .unwrap();
    assert!(tr.final_positions.iter().flatten().all(|x| x.is_finite()));
    assert!(
        *tr.max_distance_error.last().unwrap() < 0.05,
        "separated and converged: {}",
        tr.max_distance_error.last().unwrap()
    );
    // And non-finite input is an error, not a NaN output.
    let mut bad = init.clone();
    bad[3][0] = f64::NAN;
    let mut u = vec![[0.0; 2]; 5];
    assert_eq!(
        rgc.control(
            &bad,
            &FormationRef {
                scale: 1.0,
                ..Default::default()
            },
            &mut u
        ),
        Err(ControlError::NonFinite("RGC"))
    );
}

#[test]
fn heading_term_removes_rotation_drift() {
    let f = Formation::regular_polygon(5, 4.0).unwrap();
    // Start rotated by 0.4 rad about the leader: distances are already right.
    let init: Vec<V2> = f.slots[1..]
        .iter()
        .map(|s| skyguide_controllers::rotate(*s, 0.4))
        .collect();
    let r = FormationRef {
        scale: 1.0,
        ..Default::default()
    };
    let mut with = Rgc::new(
        f.clone(),
        RgcGains {
            k_heading: 0.5,
            ..Default::default()
        },
        RgcForm::Pseudoinverse,
    )
    .unwrap();
    let tr = run(&mut with, &f, &init, |_| r, 0.02, 1500, true).unwrap();
    assert!(
        *tr.max_slot_error.last().unwrap() < 0.01,
        "rotated back: {}",
        tr.max_slot_error.last().unwrap()
    );
    let mut without = Rgc::new(
        f.clone(),
        RgcGains {
            k_heading: 0.0,
            ..Default::default()
        },
        RgcForm::Pseudoinverse,
    )
    .unwrap();
    let tr = run(&mut without, &f, &init, |_| r, 0.02, 1500, true).unwrap();
    assert!(
        *tr.max_slot_error.last().unwrap() > 1.0,
        "distances alone do not fix rotation"
    );
}

fn quad() -> FlightController {
    FlightController::new(
        QuadParams {
            mass: 1.5,
            inertia: [0.029, 0.029, 0.055],
            arm: 0.23,
            rotor_thrust_max: 9.0,
            drag_coefficient: 0.016,
        },
        FlightGains::default(),
    )
}

#[test]
fn mixer_allocation_inverts_the_wrench() {
    let fc = quad();
    let tau = Vector3::new(0.05, -0.03, 0.01);
    let f = fc.mixer.allocate(16.0, tau, 9.0);
    let (t, w) = fc.mixer.wrench(f);
    assert!((t - 16.0).abs() < 1e-9 && (w - tau).norm() < 1e-9);
    let sat = fc.mixer.allocate(100.0, Vector3::zeros(), 9.0);
    assert!(
        sat.iter().all(|&x| (x - 9.0).abs() < 1e-9),
        "saturated at the rotor limit: {sat:?}"
    );
    // A request that does not fit: yaw gives way first, then roll/pitch is scaled, and
    // the roll/pitch torque keeps its direction (attitude has priority).
    let want = Vector3::new(-1.0, -3.0, 0.2);
    let f = fc.mixer.allocate(17.0, want, 9.0);
    assert!(f.iter().all(|&x| (0.0..=9.0).contains(&x)));
    let (t, w) = fc.mixer.wrench(f);
    assert!((t - 17.0).abs() < 1e-6, "collective thrust kept: {t}");
    let cross = w.x * want.y - w.y * want.x;
    assert!(
        cross.abs() < 1e-6 && w.x * want.x + w.y * want.y > 0.0,
        "tilt torque direction kept: {w:?}"
    );
    assert!(w.z.abs() < 1e-6, "yaw dropped first: {w:?}");
}

#[test]
fn flight_controller_hovers_and_tilts_towards_the_command() {
    let fc = quad();
    let hover = QuadState {
        position: Vector3::new(0.0, 0.0, 5.0),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
        body_rates: Vector3::zeros(),
    };
    let f = fc.rotor_thrusts(
        &hover,
        &FlightCommand {
            altitude: 5.0,
            ..Default::default()
        },
    );
    for fi in f {
        assert!(
            (fi - 1.5 * GRAVITY / 4.0).abs() < 1e-9,
            "equal hover thrust: {f:?}"
        );
    }
    // Commanding +x velocity pitches the nose down: the rear rotors (x < 0) push harder.
    let f = fc.rotor_thrusts(
        &hover,
        &FlightCommand {
            velocity: [2.0, 0.0],
            altitude: 5.0,
            ..Default::default()
        },
    );
    let rear: f64 = fc
        .mixer
        .rotors
        .iter()
        .zip(f)
        .filter(|(r, _)| r[0] < 0.0)
        .map(|(_, t)| t)
        .sum();
    let front: f64 = fc
        .mixer
        .rotors
        .iter()
        .zip(f)
        .filter(|(r, _)| r[0] > 0.0)
        .map(|(_, t)| t)
        .sum();
    assert!(rear > front, "rear {rear} > front {front}");
}

#[test]
fn trilateration_is_exact_without_noise_and_rejects_collinear_anchors() {
    let anchors: [[f64; 2]; 4] = [[0.0, 0.0], [10.0, 0.0], [3.0, 8.0], [-4.0, 5.0]];
    let p: [f64; 2] = [2.5, 3.5];
    let ranges: Vec<f64> = anchors
        .iter()
        .map(|a| (a[0] - p[0]).hypot(a[1] - p[1]))
        .collect();
    let est = trilaterate(&anchors, &ranges).unwrap();
    assert!((est[0] - p[0]).abs() < 1e-9 && (est[1] - p[1]).abs() < 1e-9);
    assert!(trilaterate(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], &[1.0, 1.0, 1.0]).is_none());
}

#[test]
fn ugv_pid_drives_a_unicycle_onto_a_moving_target() {
    let mut g = UgvGuidance::new(UgvGains::default());
    let (mut x, mut y, mut th) = (0.0f64, -3.0f64, 0.0f64);
    let wheelbase = 0.8;
    let dt = 0.02;
    let mut err = 0.0;
    for k in 0..3000 {
        let t = k as f64 * dt;
        let target = [1.0 * t, 0.0];
        let cmd = g.step([x, y], th, target, [1.0, 0.0], dt);
        x += cmd.speed * th.cos() * dt;
        y += cmd.speed * th.sin() * dt;
        th += cmd.speed / wheelbase * cmd.steer.tan() * dt;
        err = (target[0] - x).hypot(target[1] - y);
    }
    assert!(
        err < 0.5,
        "UGV within 0.5 m of the target after 60 s: {err}"
    );
}

#[test]
fn ugv_backs_up_to_reach_a_target_beside_it() {
    // A car cannot drive forward onto a point beside it inside its turning circle (here
    // 2 m to the left, the circle's radius is 2.9 m); the guidance backs up with
    // opposite lock until the point is ahead. The same for a point behind it.
    let wheelbase = 2.0;
    for target in [[0.0, 2.0], [0.0, -2.0], [-3.0, 0.5]] {
        let mut g = UgvGuidance::new(UgvGains::default());
        let (mut x, mut y, mut th) = (0.0f64, 0.0f64, 0.0f64);
        let dt = 0.02;
        let mut reversed = false;
        for _ in 0..1500 {
            let cmd = g.step([x, y], th, target, [0.0, 0.0], dt);
            reversed |= cmd.speed < 0.0;
            x += cmd.speed * th.cos() * dt;
            y += cmd.speed * th.sin() * dt;
            th += cmd.speed / wheelbase * cmd.steer.tan() * dt;
        }
        let err = (target[0] - x).hypot(target[1] - y);
        assert!(reversed, "target {target:?}: never backed up");
        // Without backing up it stays where it started (2-3 m off); it parks once within
        // PARK_ENTER_M of a target at rest.
        assert!(
            err < skyguide_controllers::ugv::PARK_ENTER_M + 0.05,
            "target {target:?}: {err:.2} m off after 30 s"
        );
    }
}

/// Mean |slot error| per axis, and mean radial offset from the slot (positive outward),
/// of the followers holding a formation of size `scale` around a fixed virtual leader
/// (single integrators at 50 Hz, 200 s, the first 10 s left out), the law fed the sensor
/// model's noisy positions (σ_s, σ_ε², β = 0.6), averaged over four seeds.
fn noisy_hold_error(
    make: &dyn Fn() -> Box<dyn FormationLaw>,
    f: &Formation,
    scale: f64,
    sigma_s: f64,
    sigma_eps2: f64,
) -> (f64, f64) {
    let nf = f.followers();
    let r = FormationRef {
        leader: [0.0, 0.0],
        velocity: [0.0, 0.0],
        omega: 0.0,
        heading: 0.0,
        scale,
        scale_rate: 0.0,
    };
    let slots: Vec<V2> = (1..=nf).map(|i| r.slot(f.slots[i])).collect();
    let dt = 0.02;
    let (mut sum, mut count, mut radial) = (0.0, 0usize, 0.0);
    for seed in 0..4 {
        let mut law = make();
        let mut sensors = PositionSensors::new(nf, sigma_s, sigma_eps2, 0.6, seed);
        let mut p = slots.clone();
        let (mut m, mut u) = (vec![[0.0; 2]; nf], vec![[0.0; 2]; nf]);
        for k in 0..10_000 {
            sensors.measure(&p, &mut m);
            law.step(&m, &r, &mut u).unwrap();
            for (pi, ui) in p.iter_mut().zip(&u) {
                pi[0] += ui[0] * dt;
                pi[1] += ui[1] * dt;
            }
            if k >= 500 {
                for (pi, s) in p.iter().zip(&slots) {
                    sum += (pi[0] - s[0]).abs() + (pi[1] - s[1]).abs();
                    count += 2;
                    radial += ((pi[0] - s[0]) * s[0] + (pi[1] - s[1]) * s[1]) / s[0].hypot(s[1]);
                }
            }
        }
    }
    (sum / count as f64, 2.0 * radial / count as f64)
}

#[test]
fn rgc_matches_apf_to_first_order_and_raw_noise_pushes_it_outward() {
    // The mechanism ARCHITECTURE.md gives for RGC vs APF under noise, isolated from the
    // physics. Linearised, RGC is −2k_v·Π(e + n) on the shape and k_heading on the
    // rotation about the leader; APF is −k_att·(e + n) on every mode. Gains: the best
    // for raw measurements in missions, k_v 0.2 and APF k_att 0.4 = 2k_v; five
    // followers, r_max 8 m.
    let f = Formation::regular_polygon(5, 8.0).unwrap();
    let rgc = |k_heading: f64| {
        let f = f.clone();
        move || -> Box<dyn FormationLaw> {
            let gains = RgcGains {
                k_v: 0.2,
                k_heading,
                u_max: 8.0,
                k_acquire: 0.0,
                acquire_radius: 1.0,
                separation: 0.0,
                barrier: RgcGains::default().barrier,
            };
            Box::new(Rgc::new(f.clone(), gains, RgcForm::Pseudoinverse).unwrap())
        }
    };
    let apf = || -> Box<dyn FormationLaw> {
        let gains = ApfGains {
            k_att: 0.4,
            ..ApfGains::default()
        };
        Box::new(Apf::new(f.clone(), gains).unwrap())
    };
    // Small noise (σ_s 5 cm, σ_ε 2.5 cm): the linear regime. With k_heading = 2k_v the two
    // laws are the same filter; with a weak heading term RGC leaves the rotation mode's
    // noise alone and is better.
    let small = |make: &dyn Fn() -> Box<dyn FormationLaw>, scale| {
        noisy_hold_error(make, &f, scale, 0.05, 0.025f64.powi(2)).0
    };
    for scale in [0.3, 1.0] {
        let a = small(&apf, scale);
        let same = small(&rgc(0.4), scale) / a;
        let weak = small(&rgc(0.05), scale) / a;
        assert!(
            (0.97..1.03).contains(&same),
            "scale {scale}: RGC/APF {same}"
        );
        assert!(weak < 0.98, "scale {scale}: weak-heading RGC/APF {weak}");
    }
    // The paper's noise (σ_s 0.2 m, σ_ε² 0.1, β 0.6: 0.44 m per axis): APF's error does not
    // depend on the formation's size, RGC's grows as it shrinks, at the mission's raw-noise
    // heading gain (1.2) and a weak one: the noise pushes RGC's followers outward (the net
    // of squared noisy distances in z and the noisy edges in R⁺), more the smaller the
    // formation, while APF's stay on their slots.
    let paper = |make: &dyn Fn() -> Box<dyn FormationLaw>, scale| {
        noisy_hold_error(make, &f, scale, 0.2, 0.1)
    };
    let (a_big, a_small) = (paper(&apf, 1.0), paper(&apf, 0.3));
    assert!(
        (a_small.0 / a_big.0 - 1.0).abs() < 0.1,
        "APF {a_big:?} at scale 1, {a_small:?} at 0.3"
    );
    assert!(a_big.1.abs() < 0.015 && a_small.1.abs() < 0.015);
    for k_heading in [0.05, 1.2] {
        let (big, shrunk) = (paper(&rgc(k_heading), 1.0), paper(&rgc(k_heading), 0.3));
        let (rb, rs) = (big.0 / a_big.0, shrunk.0 / a_small.0);
        assert!(rb < 1.2, "k_heading {k_heading}: RGC/APF {rb} at scale 1");
        assert!(
            rs > rb + 0.4,
            "k_heading {k_heading}: RGC/APF {rb} at scale 1, {rs} at 0.3"
        );
        assert!(
            shrunk.1 > 0.04 && shrunk.1 > 2.5 * big.1 && big.1 > 0.0,
            "k_heading {k_heading}: RGC's radial offset {:.3} m at scale 1, {:.3} m at 0.3",
            big.1,
            shrunk.1
        );
    }
}

#[test]
fn the_disturbance_observer_learns_a_steady_external_acceleration() {
    use skyguide_controllers::flight::DisturbanceObserver;
    let p = QuadParams {
        mass: 1.5,
        inertia: [0.03, 0.03, 0.05],
        arm: 0.25,
        rotor_thrust_max: 10.0,
        drag_coefficient: 0.016,
    };
    let g = FlightGains::default();
    let mut o = DisturbanceObserver::default();
    let mut s = QuadState::default();
    let (d, dt) = ([0.4, -0.2], 0.002);
    let mut est = [0.0; 2];
    // Level and at hover thrust the model's horizontal acceleration is zero: the body's
    // whole velocity change is the disturbance.
    for _ in 0..(10.0 * g.dob_tau / dt) as usize {
        est = o.update(&g, &s, dt);
        o.record(&p, &s, [p.mass * GRAVITY / 4.0; 4]);
        s.velocity.x += d[0] * dt;
        s.velocity.y += d[1] * dt;
    }
    assert!(
        (est[0] - d[0]).abs() < 1e-3 && (est[1] - d[1]).abs() < 1e-3,
        "{est:?}"
    );
    // Bounded by dob_max.
    let mut o = DisturbanceObserver::default();
    let mut s = QuadState::default();
    for _ in 0..10_000 {
        est = o.update(&g, &s, dt);
        o.record(&p, &s, [p.mass * GRAVITY / 4.0; 4]);
        s.velocity.x += 50.0 * dt;
    }
    assert!(est[0].hypot(est[1]) <= g.dob_max + 1e-9);
}

#[test]
fn the_ugv_follows_a_slow_target_through_noisy_broadcasts_without_banging_its_steering() {
    // The IV-B setting: target at 0.25 m/s, the UGV's estimate and the target both from
    // noisy broadcasts (σ 0.3 m and 0.1 m per step at 50 Hz). A kinematic bicycle.
    let mut guid = UgvGuidance::new(UgvGains::default());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (dt, wheelbase) = (0.02, 2.5);
    let (mut x, mut y, mut th) = (0.0f64, 0.0f64, 0.0f64);
    let (mut effort, mut last, mut dist_sum) = (0.0, 0.0, 0.0);
    let steps = 10_000;
    for k in 0..steps {
        let t = k as f64 * dt;
        let target = [0.25 * t, 2.0 * (0.01 * t).sin()];
        let tv = [0.25, 0.02 * (0.01 * t).cos()];
        let noisy = |rng: &mut ChaCha8Rng, p: [f64; 2], s: f64| {
            [
                p[0] + s * rng.random_range(-1.7..1.7),
                p[1] + s * rng.random_range(-1.7..1.7),
            ]
        };
        let est = noisy(&mut rng, [x, y], 0.3);
        let seen = noisy(&mut rng, target, 0.1);
        let c = guid.step(est, th, seen, tv, dt);
        x += c.speed * th.cos() * dt;
        y += c.speed * th.sin() * dt;
        th += c.speed / wheelbase * c.steer.tan() * dt;
        if k > 0 {
            effort += (c.steer - last).abs();
        }
        last = c.steer;
        dist_sum += (target[0] - x).hypot(target[1] - y);
    }
    let mean_dist = dist_sum / steps as f64;
    let per_s = effort / (steps as f64 * dt);
    assert!(
        mean_dist < 1.0,
        "mean distance to the target {mean_dist:.2} m"
    );
    assert!(per_s < 1.5, "steering effort {per_s:.2} rad/s");
}
