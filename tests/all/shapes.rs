//! Formation shapes for many UAVs (issue 27): rings, the hexagonal lattice and slot
//! lists, their Henneberg graphs, and twenty UAVs flown through the forest on them.

use skyguide::world::World;
use skyguide_controllers::graph::{rigidity_rank, Formation};
use skyguide_controllers::shapes::{lattice_slots, ring_slots, Shape};

fn norm(p: [f64; 2]) -> f64 {
    p[0].hypot(p[1])
}

#[test]
fn every_shape_has_a_minimally_rigid_graph_for_3_to_65_nodes() {
    // (A polygon of two is collinear with the leader: rings and lattice put two 120° apart.)
    for shape in [Shape::Polygon, Shape::Rings, Shape::Lattice] {
        let from = if shape == Shape::Polygon { 3 } else { 2 };
        for followers in from..=64 {
            let f = Formation::of_shape(&shape, followers, 8.0)
                .unwrap_or_else(|e| panic!("{shape:?} with {followers}: {e}"));
            let n = followers + 1;
            assert_eq!(f.slots.len(), n);
            assert_eq!(f.edges.len(), 2 * n - 3, "{shape:?} {followers}");
            assert_eq!(rigidity_rank(&f.slots, &f.edges), 2 * n - 3);
            assert_eq!(f.slots[0], [0.0, 0.0]);
            let far = f.slots.iter().map(|&p| norm(p)).fold(0.0, f64::max);
            assert!((far - 8.0).abs() < 1e-9, "{shape:?} {followers}: r {far}");
        }
    }
}

#[test]
fn rings_and_lattice_keep_every_pair_as_far_apart_as_the_nearest_slot_is_from_the_leader() {
    // Rings: Δ = r_max/K between rings and at least Δ along each; the lattice: its
    // spacing, the first shell's radius. Both beat one polygon from 13 followers on.
    for followers in 3..=64 {
        for slots in [ring_slots(followers, 8.0), lattice_slots(followers, 8.0)] {
            assert_eq!(slots.len(), followers);
            let inner = slots.iter().map(|&p| norm(p)).fold(f64::INFINITY, f64::min);
            let mut closest = f64::INFINITY;
            for (i, p) in slots.iter().enumerate() {
                for q in &slots[i + 1..] {
                    closest = closest.min(norm([p[0] - q[0], p[1] - q[1]]));
                }
            }
            assert!(closest >= inner - 1e-9, "{followers}: {closest} < {inner}");
            if followers >= 13 {
                let polygon = 2.0 * 8.0 * (std::f64::consts::PI / followers as f64).sin();
                assert!(
                    closest > polygon,
                    "{followers}: {closest} vs polygon {polygon}"
                );
            }
        }
    }
    // Twenty followers on r_max 8 m: polygon 2.51 m, rings 2.67 m, lattice 3.02 m.
    let closest = |s: &Shape| {
        Formation::of_shape(s, 20, 8.0)
            .unwrap()
            .min_follower_distance()
    };
    assert!((closest(&Shape::Rings) - 8.0 / 3.0).abs() < 1e-9);
    assert!((closest(&Shape::Lattice) - 8.0 / 7f64.sqrt()).abs() < 1e-9);
}

fn world_with(formation: &str) -> Result<World, skyguide::world::WorldError> {
    let src = std::fs::read_to_string(super::world_path("narrow_gap.ron")).unwrap();
    let old = "formation: (followers: 5, r_max: 8.0, safety_distance: 1.5),";
    assert!(src.contains(old));
    World::from_str(
        &src.replace(old, formation),
        std::path::Path::new("shapes.ron"),
    )
}

#[test]
fn a_slot_list_is_flown_as_given_and_a_bad_one_names_the_shape_field() {
    let w = world_with(
        "formation: (followers: 4, r_max: 8.0, shape: Slots([(6.0, 0.0), (0.0, 6.0), (-6.0, 0.0), (0.0, -8.0)])),",
    )
    .unwrap();
    let mut got: Vec<[f64; 2]> = w.formation.slots[1..].to_vec();
    got.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    assert_eq!(got, vec![[-6.0, 0.0], [0.0, -8.0], [0.0, 6.0], [6.0, 0.0]]);
    for (formation, says) in [
        (
            "formation: (followers: 3, r_max: 8.0, shape: Slots([(6.0, 0.0), (0.0, 6.0)])),",
            "one slot per follower (3), got 2",
        ),
        (
            "formation: (followers: 2, r_max: 8.0, shape: Slots([(6.0, 0.0), (0.0, 9.0)])),",
            "within r_max",
        ),
        (
            "formation: (followers: 3, r_max: 8.0, shape: Slots([(2.0, 0.0), (4.0, 0.0), (6.0, 0.0)])),",
            "no minimally rigid graph",
        ),
    ] {
        let e = world_with(formation).unwrap_err().to_string();
        assert!(
            e.contains("formation.shape") && e.contains(says),
            "{formation}: {e}"
        );
    }
    // Slots closer than the safety distance are refused as the polygon's are.
    let e = world_with(
        "formation: (followers: 3, r_max: 8.0, safety_distance: 1.5, shape: Slots([(6.0, 0.0), (6.0, 1.0), (0.0, 6.0)])),",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("formation.safety_distance"), "{e}");
}

#[test]
fn swarm_forest_flies_twenty_uavs_and_four_ugvs_to_the_goal() {
    let w = World::load("swarm_forest.ron").unwrap();
    assert_eq!(w.formation.followers(), 20);
    let r = super::sim::fly_world(&w, "rgc", 1);
    let n = &r.numbers;
    assert!(r.reached_goal, "{:?}", r.failure);
    assert_eq!(r.collisions, 0);
    assert!(
        n.ugv_ugv_min_distance_m >= 1.5,
        "{}",
        n.ugv_ugv_min_distance_m
    );
    assert!(
        n.gmae_x < 0.1 && n.gmae_y < 0.1,
        "{} {}",
        n.gmae_x,
        n.gmae_y
    );
    // The size error is taken against the lattice's mean slot radius, not r_max (which
    // put a 0.6 m standard deviation into a formation that kept its shape).
    assert!(n.size_error_std_m < 0.1, "{}", n.size_error_std_m);
}

#[test]
fn fifty_uavs_guide_two_ugvs_across_swarm_open_and_the_one_behind_drives_straight() {
    let w = World::load("swarm_open.ron").unwrap();
    assert_eq!(w.formation.followers(), 50);
    let r = super::sim::fly_world(&w, "rgc", 1);
    assert!(r.reached_goal, "{:?}", r.failure);
    assert_eq!(r.collisions, 0);
    assert!(
        r.numbers.size_error_std_m < 0.1,
        "{}",
        r.numbers.size_error_std_m
    );
    // Two UGVs one behind the other under a formation flying almost straight: the one
    // behind used to steer round the one ahead, side to side (69.7 rad of steering
    // against the leader's 0.7); it follows in line now.
    let [front, behind] = [&r.ugvs[0], &r.ugvs[1]];
    assert!(front.steering_effort < 5.0, "{}", front.steering_effort);
    assert!(behind.steering_effort < 5.0, "{}", behind.steering_effort);
    assert!(r.numbers.ugv_ugv_min_distance_m >= 1.5);
}

/// The closest pair of UAVs (true positions) now.
fn closest_uav_pair(m: &skyguide::sim::Mission) -> f64 {
    let p: Vec<[f64; 2]> = m.state().uavs.values().map(|u| u.position()).collect();
    let mut best = f64::INFINITY;
    for (i, a) in p.iter().enumerate() {
        for b in &p[i + 1..] {
            best = best.min(norm([a[0] - b[0], a[1] - b[1]]));
        }
    }
    best
}

/// The closest UAV pair over the first `seconds` of run `run` of swarm_open's sweep
/// (its wind and mass perturbation) with RGC, or the failure.
fn swarm_open_take_off(w: &World, run: u64, seconds: f64) -> Result<f64, String> {
    let seed = skyguide::montecarlo::run_seed(w.spec.sim.seed, run);
    let set = super::sim::setup(w);
    let opts = skyguide::sim::MissionOptions {
        disturbed: true,
        ..skyguide::sim::MissionOptions::new("rgc", seed)
    };
    let mut m = skyguide::sim::Mission::new(&set, &opts).map_err(|e| e.to_string())?;
    let mut closest = f64::INFINITY;
    while m.time() < seconds {
        m.step()
            .map_err(|s| format!("run {run}: {s:?} at {:.2} s", m.time()))?;
        closest = closest.min(closest_uav_pair(&m));
    }
    Ok(closest)
}

#[test]
fn fifty_uavs_under_rgc_never_close_below_the_safety_distance_as_they_take_off() {
    // Run 1 of `montecarlo swarm_open.ron` collided 0.99 s in before the barrier: R_F⁺
    // of a 50-node minimally rigid graph turns the start's jitter and the sensor noise
    // into saturated commands (6 m/s), two of them head-on ("UAV 28 hit UAV 29").
    let w = World::load("swarm_open.ron").unwrap();
    let d_s = w.spec.formation.safety_distance;
    for run in 0..4 {
        let closest = swarm_open_take_off(&w, run, 2.0).unwrap();
        // The barrier holds the measured pairs at d_s or farther (2.31 m at the
        // closest over these runs); the truth differs by the filtered sensor noise.
        assert!(closest >= d_s, "run {run}: {closest:.3} m");
    }
    let mut off = w.spec.clone();
    off.control.rgc.barrier = 0.0;
    let off = World::from_spec(off, std::path::Path::new("swarm_open.ron"), "").unwrap();
    let e = swarm_open_take_off(&off, 1, 2.0).unwrap_err();
    assert!(e.contains("Collision(UavUav"), "without the barrier: {e}");
}
