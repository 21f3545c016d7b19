//! Sensing and replanning (Algorithm 1 closed): the incremental F_o, the C³ swap of a
//! replan, the safety monitor's stop, the late wall.

use glam::Vec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skyguide::sensing::{Ray, Scan, SensedMap};
use skyguide::sim::physics::range;
use skyguide::sim::{
    Failure, Mission, MissionOptions, MissionResult, PlanKind, PlanReference, Stop,
};
use skyguide::world::World;
use std::path::Path;
use std::sync::Arc;

#[test]
fn the_incremental_distance_field_equals_a_full_edt_after_every_scan() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (nx, ny, cell) = (120, 80, 0.5);
    // The default belief map: cells turn occupied and free again, and F_o follows both.
    let mut map = SensedMap::unknown(nx, ny, cell, 6.0);
    let (mut added, mut freed) = (0, 0);
    for scan_no in 0..60 {
        let before = map.grid.occupied.clone();
        let origin = [
            rng.random_range(0.0..nx as f64 * cell),
            rng.random_range(0.0..ny as f64 * cell),
            5.0,
        ];
        let rays = (0..90)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 90.0;
                let r = rng.random_range(0.5..25.0);
                Ray {
                    end: [origin[0] + r * a.cos(), origin[1] + r * a.sin(), 5.0],
                    hit: rng.random_bool(0.3),
                }
            })
            .collect();
        map.integrate(&Scan {
            uav: 0,
            origin,
            rays,
        });
        map.update_field();
        for (b, a) in before.iter().zip(&map.grid.occupied) {
            added += usize::from(!b && *a);
            freed += usize::from(*b && !a);
        }
        let full = map.full_field();
        assert_eq!(
            map.f_o.values, full.values,
            "incremental F_o differs from the full EDT after scan {scan_no}"
        );
    }
    assert!(
        added > 300 && freed > 100,
        "{added} cells occupied, {freed} freed"
    );
}

/// Distance along the unit ray (o, d) to the first of the circles (centre, radius), if
/// within `max`.
fn cast_circles(trunks: &[([f64; 2], f64)], o: [f64; 3], d: [f64; 3], max: f64) -> Option<f64> {
    let (dx, dy) = (d[0], d[1]);
    let dd = dx * dx + dy * dy;
    trunks
        .iter()
        .filter_map(|(c, r)| {
            let (fx, fy) = (o[0] - c[0], o[1] - c[1]);
            let b = fx * dx + fy * dy;
            let disc = b * b - dd * (fx * fx + fy * fy - r * r);
            (disc >= 0.0 && dd > 0.0).then(|| (-b - disc.sqrt()) / dd)
        })
        .filter(|t| *t >= 0.0 && *t <= max)
        .min_by(f64::total_cmp)
}

#[test]
fn the_belief_map_converges_to_the_trunks_after_repeated_scans() {
    use skyguide::sensing::{Knowledge, Lidar};
    use skyguide::world::{OccupancyModel, SensingSpec};
    let (nx, ny, cell) = (60, 60, 1.0);
    let trunks = [
        ([20.3, 20.7], 0.45),
        ([30.0, 31.2], 1.6),
        ([41.6, 22.4], 0.9),
        ([25.5, 42.1], 1.2),
        ([44.2, 44.9], 0.6),
        ([12.4, 45.3], 2.5),
        ([48.1, 11.7], 3.0),
    ];
    let inside = |p: [f64; 2]| {
        trunks
            .iter()
            .any(|(c, r)| (p[0] - c[0]).hypot(p[1] - c[1]) < *r)
    };
    let surface = |p: [f64; 2]| {
        trunks
            .iter()
            .map(|(c, r)| ((p[0] - c[0]).hypot(p[1] - c[1]) - r).abs())
            .fold(f64::INFINITY, f64::min)
    };
    // Noisier than the default lidar, so that returns land across cell boundaries.
    let spec = SensingSpec {
        range_noise: 0.1,
        dropout: 0.05,
        ..SensingSpec::default()
    };
    let mut views = Vec::new();
    for i in 0..7 {
        for j in 0..7 {
            let p = [6.0 + 8.0 * i as f64, 6.0 + 8.0 * j as f64];
            if surface(p) > 2.0 && !inside(p) {
                views.push([p[0], p[1], 5.0]);
            }
        }
    }
    let mut maps = [OccupancyModel::log_odds(), OccupancyModel::Sticky]
        .map(|m| SensedMap::with_model(nx, ny, cell, 6.0, m));
    let mut lidar = Lidar::new(&spec, 3);
    for _round in 0..4 {
        for (k, &o) in views.iter().enumerate() {
            let scan = lidar.scan(k as u32, o, |o, d, max| cast_circles(&trunks, o, d, max));
            for m in &mut maps {
                m.integrate(&scan);
                m.update_field();
            }
        }
    }
    let [belief, sticky] = &maps;
    let centre = |x: usize, y: usize| [(x as f64 + 0.5) * cell, (y as f64 + 0.5) * cell];
    let in_range = |p: [f64; 2]| {
        views
            .iter()
            .any(|v| (v[0] - p[0]).hypot(v[1] - p[1]) < spec.range - 2.0)
    };
    let (mut phantom, mut sticky_phantom, mut fat, mut rim) = (Vec::new(), 0, 0, 0);
    for y in 0..ny {
        for x in 0..nx {
            let p = centre(x, y);
            let k = belief.knowledge()[y * nx + x];
            if !inside(p) && surface(p) > cell && k == Knowledge::Occupied {
                phantom.push((x, y));
            }
            // Fattening: occupied cells whose centre lies outside every trunk.
            if !inside(p) && sticky.knowledge()[y * nx + x] == Knowledge::Occupied {
                sticky_phantom += 1;
            }
            if !inside(p) && k == Knowledge::Occupied {
                fat += 1;
            }
            // A cell a trunk covers (its centre inside) whose surface passes through it (a
            // corner outside every trunk): the cells a ray can reach.
            let on_rim = inside(p)
                && [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)]
                    .iter()
                    .any(|(dx, dy)| !inside([p[0] + dx * cell, p[1] + dy * cell]));
            if on_rim && in_range(p) {
                rim += 1;
                assert_eq!(k, Knowledge::Occupied, "cell ({x}, {y}) covered by a trunk");
            }
        }
    }
    assert!(rim > 20, "{rim} rim cells checked");
    assert!(phantom.is_empty(), "phantom obstacles at {phantom:?}");
    // The sticky map keeps every stray return beside a trunk; the belief map forgets
    // most of them once later rays cross those cells.
    let occ = |m: &SensedMap| {
        m.knowledge()
            .iter()
            .filter(|k| **k == Knowledge::Occupied)
            .count()
    };
    eprintln!(
        "cells occupied outside the trunks: belief {fat} of {}, sticky {sticky_phantom} of {}",
        occ(belief),
        occ(sticky)
    );
    assert!(
        fat < sticky_phantom && occ(belief) < occ(sticky),
        "belief {fat} vs sticky {sticky_phantom} cells occupied outside the trunks"
    );
    assert_eq!(belief.f_o.values, belief.full_field().values);
}

fn late_wall() -> World {
    World::load(super::world_path("late_wall.ron").to_str().unwrap()).unwrap()
}

/// Position and its first three derivatives of a plan at time t.
fn state_at(p: &PlanReference, t: f64) -> [[f64; 2]; 4] {
    let r = p.reference(t);
    let d = p.derivatives(t);
    [
        r.leader,
        [d[0][0], d[1][0]],
        [d[0][1], d[1][1]],
        [d[0][2], d[1][2]],
    ]
}

#[test]
fn the_late_wall_is_passed_and_every_replan_joins_the_reference_c3() {
    let w = late_wall();
    let setup = super::sim::setup(&w);
    let mut m = Mission::new(&setup, &MissionOptions::new("rgc", 1)).unwrap();
    let mut committed: Option<Arc<PlanReference>> = None;
    let (mut swaps, mut worst) = (0usize, [0.0f64; 4]);
    let stop = loop {
        if let Err(s) = m.step() {
            break s;
        }
        let st = m.state();
        let Some(now) = st.planning.committed.clone() else {
            continue;
        };
        if let Some(old) = committed.as_ref().filter(|o| !Arc::ptr_eq(o, &now)) {
            // The swap is made at this tick's time, from the old plan's state there.
            let t = now.start_time();
            if t > old.start_time() {
                let (a, b) = (state_at(old, t), state_at(&now, t));
                for d in 0..4 {
                    let e = (a[d][0] - b[d][0]).hypot(a[d][1] - b[d][1]);
                    worst[d] = worst[d].max(e);
                }
                swaps += 1;
            }
        }
        committed = Some(now);
    };
    let res = m.result(&stop, 0.0);
    assert_eq!(stop, Stop::GoalReached, "{:?}", res.failure);
    assert_eq!(res.collisions, 0);
    assert!(swaps >= 5, "only {swaps} replans swapped in");
    for (d, e) in worst.iter().enumerate() {
        assert!(*e < 1e-6, "derivative {d} jumps by {e} at a swap");
    }
    // The straight line is blocked: the formation went round the wall's open end.
    assert!(
        res.numbers.distance_flown_m > 190.0,
        "{}",
        res.numbers.distance_flown_m
    );
}

/// Largest |v|, |a|, |j|, |s| of a trajectory on 1000 points per piece.
fn dense_peaks(t: &skyguide::traj::Trajectory) -> [f64; 4] {
    let mut out = [0.0f64; 4];
    for p in &t.pieces {
        for k in 0..=1000 {
            let tau = k as f64 / 1000.0;
            for (d, o) in out.iter_mut().enumerate() {
                let n = p
                    .derivative(0, tau, d + 1)
                    .hypot(p.derivative(1, tau, d + 1));
                *o = o.max(n);
            }
        }
    }
    out
}

#[test]
fn every_plan_committed_in_flight_holds_the_world_limits_from_its_moving_start() {
    let w = World::load(super::world_path("forest_unknown.ron").to_str().unwrap()).unwrap();
    let pl = &w.spec.planner;
    let limits = [pl.v_max, pl.a_max, pl.j_max, pl.s_max];
    let setup = super::sim::setup(&w);
    let mut m = Mission::new(&setup, &MissionOptions::new("rgc", 1)).unwrap();
    let mut committed: Option<Arc<PlanReference>> = None;
    let (mut moving, mut worst) = (0usize, 0.0f64);
    let stop = loop {
        if let Err(s) = m.step() {
            break s;
        }
        let Some(now) = m.state().planning.committed.clone() else {
            continue;
        };
        if committed.as_ref().is_none_or(|o| !Arc::ptr_eq(o, &now)) {
            let peaks = dense_peaks(now.trajectory());
            for (p, l) in peaks.iter().zip(limits) {
                worst = worst.max(p / l);
            }
            moving += usize::from(now.moving_start());
            committed = Some(now);
        }
    };
    let res = m.result(&stop, 0.0);
    assert_eq!(stop, Stop::GoalReached, "{:?}", res.failure);
    assert!(moving >= 20, "only {moving} plans from a moving start");
    // 1e-4: the dense sampling's resolution against the fit's own (64 points per piece,
    // refined 16-fold around each peak); the 5 % once allowed from a moving start is gone.
    assert!(
        worst <= 1.0 + 1e-4,
        "a committed plan exceeds a limit {worst:.5}-fold"
    );
}

#[test]
fn a_wall_no_plan_can_pass_stops_the_formation_before_it_without_a_collision() {
    let src = std::fs::read_to_string(super::world_path("late_wall.ron")).unwrap();
    // The wall across the whole map.
    let src = src.replace(
        "(x: 100.0, y: 62.5, half_x: 2.0, half_y: 37.5, height: 20.0)",
        "(x: 100.0, y: 50.0, half_x: 2.0, half_y: 50.0, height: 20.0)",
    );
    let w = World::from_str(&src, Path::new("full_wall.ron")).unwrap();
    let setup = super::sim::setup(&w);
    let mut m = Mission::new(&setup, &MissionOptions::new("rgc", 1)).unwrap();
    let mut stopped = false;
    let mut closest = f64::INFINITY;
    let stop = loop {
        if let Err(s) = m.step() {
            break s;
        }
        let st = m.state();
        stopped |= st.planning.kind == PlanKind::Stop;
        for u in st.uavs.values() {
            closest = closest.min(98.0 - u.body.position.x);
        }
    };
    let res = m.result(&stop, 0.0);
    assert!(
        matches!(stop, Stop::Failed(Failure::NoPlan { .. })),
        "{stop:?}"
    );
    assert_eq!(res.collisions, 0);
    assert!(stopped, "the formation never stopped");
    // Every search is refused once the wall is seen: the replanner brakes along the
    // committed path before the safety monitor has to (decision 083).
    assert!(
        res.numbers.brakes >= 1.0,
        "brakes {} / emergency stops {}",
        res.numbers.brakes,
        res.numbers.emergency_stops
    );
    // Every UAV stayed in front of the wall's face (x = 98) with room to spare.
    assert!(
        closest > 1.0,
        "a UAV came within {closest:.2} m of the wall"
    );
}

#[test]
fn the_closed_form_cylinder_cast_agrees_with_parrys() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut hits = 0;
    for _ in 0..20_000 {
        let (r, h) = (
            rng.random_range(0.2..2.0f32),
            rng.random_range(0.5..10.0f32),
        );
        let shape = parry3d::shape::Cylinder::new(h, r);
        let mut v = || {
            Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
        };
        let o = v() * 4.0;
        let d = v().normalize_or_zero();
        if d == Vec3::ZERO {
            continue;
        }
        let ray = rapier3d::prelude::Ray::new(o, d);
        let theirs = parry3d::query::RayCast::cast_local_ray(&shape, &ray, 40.0, true);
        let ours = range::cylinder_toi(o, d, r, h).filter(|t| *t <= 40.0);
        // Distance of the point at t from the cylinder's surface.
        let off = |t: f32| {
            let q = o + d * t;
            ((q.x * q.x + q.z * q.z).sqrt() - r)
                .abs()
                .min((q.y.abs() - h).abs())
        };
        match (theirs, ours) {
            (Some(a), Some(b)) => {
                // GJK stops within its tolerance; near-tangent rays then differ in t
                // by centimetres while both points lie on the surface.
                assert!(
                    (a - b).abs() < 0.05 && (b == 0.0 || off(b) < 1e-3),
                    "{a} vs {b} for {ray:?} r {r} h {h}"
                );
                hits += 1;
            }
            (None, None) => {}
            // Grazing rays may fall either side of the surface.
            (a, b) => assert!(
                off(a.or(b).unwrap_or(0.0)) < 1e-2,
                "{a:?} vs {b:?} for {ray:?} r {r} h {h}"
            ),
        }
    }
    assert!(hits > 2_000, "{hits}");
}

#[test]
fn a_sensing_mission_is_the_same_for_the_same_seed_but_for_its_wall_clock_numbers() {
    let w = late_wall();
    let setup = super::sim::setup(&w);
    let fly = || {
        Mission::new(&setup, &MissionOptions::new("rgc", 3))
            .unwrap()
            .run()
    };
    let (a, b) = (fly(), fly());
    let names = skyguide::metrics::MissionNumbers::NAMES;
    let wall = skyguide::metrics::MissionNumbers::WALL_CLOCK;
    for ((name, x), y) in names.iter().zip(a.numbers.values()).zip(b.numbers.values()) {
        if !wall.contains(name) {
            assert_eq!(x.to_bits(), y.to_bits(), "{name}: {x} vs {y}");
        }
    }
    assert_eq!(a.failure, b.failure);
    assert!(a.numbers.replans >= 5.0);
}

#[test]
fn the_known_obstacle_index_finds_what_a_scan_of_every_obstacle_finds() {
    use skyguide::sim::control::KnownObstacles;
    let w = World::load("forest.ron").unwrap();
    let mut index = KnownObstacles::new(w.obstacles.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut found, mut out) = (0, Vec::new());
    for _ in 0..4000 {
        let p = [rng.random_range(-5.0..405.0), rng.random_range(-5.0..205.0)];
        let range = rng.random_range(0.5..6.0);
        index.senses(p, range, &mut out);
        let all: Vec<f64> = w
            .obstacles
            .iter()
            .map(|o| o.signed_distance(p))
            .filter(|d| *d < range)
            .map(|d| d.max(1e-3))
            .collect();
        let got: Vec<f64> = out.iter().map(|s| s.distance).collect();
        assert_eq!(got, all, "at {p:?} within {range}");
        found += got.len();
    }
    assert!(found > 200, "{found} senses found");
}

#[test]
fn the_known_obstacle_index_gives_the_clearance_a_scan_of_every_obstacle_gives() {
    use skyguide::sim::control::KnownObstacles;
    // forest.ron's trunks, and a box world (late_wall's wall and trunks).
    for name in ["forest.ron", "late_wall.ron"] {
        let w = World::load(name).unwrap();
        let index = KnownObstacles::new(w.obstacles.clone());
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (nx, ny) = w.spec.map.size;
        let (mut inside, mut far) = (0, 0);
        for _ in 0..4000 {
            // Points on the map, beyond its edges, inside trunks and far from all.
            let p = [
                rng.random_range(-60.0..nx + 60.0),
                rng.random_range(-60.0..ny + 60.0),
            ];
            let all = w
                .obstacles
                .iter()
                .map(|o| o.signed_distance(p))
                .fold(f64::INFINITY, f64::min);
            let got = index.clearance(p);
            assert_eq!(
                got.to_bits(),
                all.to_bits(),
                "{name} at {p:?}: {got} vs {all}"
            );
            inside += usize::from(all < 0.0);
            far += usize::from(all > 16.0);
        }
        assert!(far > 50, "{name}: {far} points far from every obstacle");
        if name == "forest.ron" {
            assert!(inside > 0, "{name}: no point inside a trunk");
        }
    }
    let none = KnownObstacles::new(Vec::new());
    assert_eq!(none.clearance([3.0, 4.0]), f64::INFINITY);
}

#[test]
fn the_ugvs_obstacle_sensor_sees_each_obstacle_within_its_range_as_its_disc() {
    use skyguide::sim::control::KnownObstacles;
    use skyguide::world::Obstacle;
    // forest.ron's trunks, and late_wall's wall (a box), from points all over the map.
    let (mut out, mut trunks, mut boxes) = (Vec::new(), 0, 0);
    for name in ["forest.ron", "late_wall.ron"] {
        let w = World::load(name).unwrap();
        let mut index = KnownObstacles::new(w.obstacles.clone());
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..4000 {
            let p = [rng.random_range(-5.0..405.0), rng.random_range(-5.0..205.0)];
            let range = rng.random_range(0.5..8.0);
            index.discs(p, range, &mut out);
            let near: Vec<&Obstacle> = w
                .obstacles
                .iter()
                .filter(|o| o.signed_distance(p) < range)
                .collect();
            assert_eq!(out.len(), near.len(), "{name} at {p:?} within {range}");
            for (seen, o) in out.iter().zip(near) {
                let (offset, radius) = (seen.point, seen.radius);
                let point = [p[0] + offset[0], p[1] + offset[1]];
                match *o {
                    Obstacle::Cylinder {
                        center, radius: r, ..
                    } => {
                        let off = (point[0] - center[0]).hypot(point[1] - center[1]);
                        assert!(off < 1e-9 && radius == r, "{name} at {p:?}");
                        trunks += 1;
                    }
                    Obstacle::Box { .. } => {
                        // The footprint's nearest point: on its edge, as far from p as
                        // the footprint is (to 0.1 mm: the direction is a central
                        // difference).
                        assert_eq!(radius, 0.0);
                        assert!(o.signed_distance(point).abs() < 1e-4, "{name} at {p:?}");
                        let d = offset[0].hypot(offset[1]);
                        let want = o.signed_distance(p).abs();
                        assert!((d - want).abs() < 1e-4, "{name} at {p:?}");
                        boxes += 1;
                    }
                }
            }
        }
    }
    assert!(
        trunks > 100 && boxes > 10,
        "{trunks} trunks, {boxes} boxes seen"
    );
}

#[test]
fn the_obstacle_tree_meets_a_ray_where_a_scan_of_every_obstacle_does() {
    use rapier3d::prelude::Ray;
    let w = World::load("late_wall.ron").unwrap();
    let (pw, _) =
        skyguide::sim::physics::build(&w, &[[10.0, 60.0, 6.0]], &[], &[([5.0, 60.0], 0.0)], 0.002);
    let tree = range::ObstacleTree::new(&pw);
    let forest = World::load("forest.ron").unwrap();
    let (pf, _) = skyguide::sim::physics::build(
        &forest,
        &[[10.0, 50.0, 6.0]],
        &[],
        &[([5.0, 50.0], 0.0)],
        0.002,
    );
    let trees = range::ObstacleTree::new(&pf);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut hits = 0;
    for (pw, tree, w) in [(&pw, &tree, &w), (&pf, &trees, &forest)] {
        for _ in 0..3000 {
            let (sx, sy) = w.spec.map.size;
            let o = Vec3::new(
                rng.random_range(0.0..sx as f32),
                rng.random_range(0.0..sy as f32),
                rng.random_range(1.0..8.0f32),
            );
            let a = rng.random_range(0.0..std::f32::consts::TAU);
            let d = Vec3::new(a.cos(), a.sin(), rng.random_range(-0.1..0.1f32)).normalize();
            let ray = Ray::new(o, d);
            let got = tree.cast(&pw.colliders, &ray, 40.0).filter(|t| *t <= 40.0);
            // Every obstacle collider, each by the same closed form or parry cast.
            let mut want: Option<f32> = None;
            for (_, c) in pw.colliders.iter() {
                if c.collision_groups().memberships
                    != skyguide::sim::physics::groups::GROUP_OBSTACLE
                {
                    continue; // the ground slab and the bodies
                }
                let t = match c.shape().as_cylinder() {
                    Some(cy) => {
                        let l = ray.inverse_transform_by(c.position());
                        range::cylinder_toi(l.origin, l.dir, cy.radius, cy.half_height)
                    }
                    None => c.shape().cast_ray(c.position(), &ray, 40.0, true),
                };
                if let Some(t) = t.filter(|t| *t <= 40.0) {
                    want = Some(want.map_or(t, |b: f32| b.min(t)));
                }
            }
            assert_eq!(got, want, "ray {ray:?}");
            hits += usize::from(got.is_some());
        }
    }
    assert!(hits > 500, "{hits} rays met an obstacle");

    // A whole scan finds its rays' obstacles among those binned by azimuth about its
    // origin: ray for ray what the tree gives, with three rings (one tilted 30° down,
    // to the ground), from random origins among forest.ron's trunks and about the wall.
    let spec = skyguide::world::SensingSpec {
        rays: 360,
        elevations_deg: vec![-30.0, 0.0, 12.0],
        ..skyguide::world::SensingSpec::default()
    };
    let mut lidar = skyguide::sensing::Lidar::new(&spec, 3);
    let (mut tree, mut trees) = (tree, trees);
    let mut returns = 0;
    for (pw, tree, w) in [(&pw, &mut tree, &w), (&pf, &mut trees, &forest)] {
        for _ in 0..60 {
            let (sx, sy) = w.spec.map.size;
            let origin = [
                rng.random_range(0.0..sx),
                rng.random_range(0.0..sy),
                rng.random_range(1.0..8.0),
            ];
            let mut by_tree = lidar.clone();
            let want = by_tree.scan(0, origin, |o, d, max| {
                let ray = Ray::new(
                    Vec3::new(o[0] as f32, o[1] as f32, o[2] as f32),
                    Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32),
                );
                tree.cast(&pw.colliders, &ray, max as f32)
                    .filter(|&t| t <= max as f32)
                    .map(f64::from)
            });
            let got = range::cast_scan(pw, tree, &mut lidar, 0, origin);
            assert_eq!(got, want, "scan from {origin:?}");
            returns += got.rays.iter().filter(|r| r.hit).count();
        }
    }
    assert!(returns > 2000, "{returns} returns");
}

#[test]
fn on_a_sensing_world_the_potential_field_senses_only_what_the_map_holds() {
    use skyguide::sim::control::obstacles::sensed_obstacle;
    // Nothing sensed: nothing felt, even beside a trunk.
    let (nx, ny, cell) = (40, 40, 1.0);
    let mut map = SensedMap::unknown(nx, ny, cell, 6.0);
    let trunk = ([20.0, 20.0], 1.0);
    let p = [17.5, 20.2];
    assert_eq!(sensed_obstacle(&map, p, 3.0), None);
    let spec = skyguide::world::SensingSpec::default();
    let mut lidar = skyguide::sensing::Lidar::new(&spec, 1);
    let scan = lidar.scan(0, [10.0, 20.0, 5.0], |o, d, max| {
        cast_circles(&[trunk], o, d, max)
    });
    map.integrate(&scan);
    map.update_field();
    let s = sensed_obstacle(&map, p, 3.0).expect("the trunk is in the map now");
    assert!(s.away[0] < -0.9, "away from the trunk: {:?}", s.away);
    assert!((s.distance - map.f_o.sample(p)).abs() < 1e-9);
    assert!(s.distance > 0.5 && s.distance < 2.5, "{}", s.distance);

    // A whole mission: every sense APF gets lies where the sensed map has an obstacle
    // that close, and the law does get some (obstacle range widened to 8 m).
    use skyguide::sim::control::obstacles::{PotentialField, PotentialLaw};
    use skyguide::sim::{Component, LawRegistry, Rate, Stage, State};
    use skyguide_controllers::apf::Apf;
    use skyguide_controllers::{FormationLaw, FormationRef, ObstacleSense, V2};
    use std::sync::Mutex;
    type Felt = Arc<Mutex<Vec<(u64, usize, f64)>>>;
    struct Spy {
        inner: PotentialField,
        felt: Felt,
        tick: u64,
    }
    impl FormationLaw for Spy {
        fn name(&self) -> &str {
            "spy"
        }
        fn obstacle_range(&self) -> Option<f64> {
            self.inner.obstacle_range()
        }
        fn sense_obstacles(&mut self, senses: &[Vec<ObstacleSense>]) {
            self.tick += 1;
            let mut f = self.felt.lock().unwrap();
            for (i, s) in senses.iter().enumerate() {
                for o in s {
                    f.push((self.tick, i, o.distance));
                }
            }
            self.inner.sense_obstacles(senses);
        }
        fn step(
            &mut self,
            p: &[V2],
            r: &FormationRef,
            out: &mut [V2],
        ) -> Result<(), skyguide_controllers::ControlError> {
            self.inner.step(p, r, out)
        }
    }
    /// After the law each control tick: the map holds an obstacle cell within each
    /// felt distance (plus a cell) of the follower's measured position.
    struct Check {
        felt: Felt,
        seen: Arc<Mutex<usize>>,
        bad: Arc<Mutex<Vec<String>>>,
    }
    impl Component for Check {
        fn name(&self) -> &str {
            "check"
        }
        fn rate(&self) -> Rate {
            Rate::every(10)
        }
        fn step(&mut self, st: &mut State) -> Result<(), skyguide::sim::Stop> {
            let felt = std::mem::take(&mut *self.felt.lock().unwrap());
            let Some(map) = st.sensed.as_ref() else {
                return Ok(());
            };
            let members: Vec<V2> = st.members().map(|(_, u)| u.measured).collect();
            for (_, i, d) in felt {
                *self.seen.lock().unwrap() += 1;
                let p = members[i];
                let near = map.f_o.sample(p);
                if (near - d.max(1e-3)).abs() > 1e-6 {
                    self.bad
                        .lock()
                        .unwrap()
                        .push(format!("felt {d} m, the map says {near} m"));
                }
            }
            Ok(())
        }
    }
    let mut w = World::load("forest_unknown.ron").unwrap();
    w.spec.control.apf.rho_obs = 8.0;
    let setup = super::sim::setup(&w);
    let felt = Felt::default();
    let bad = Arc::new(Mutex::new(Vec::new()));
    let mut laws = LawRegistry::default();
    let f2 = felt.clone();
    laws.register("spy", move |cx| {
        let apf = Apf::new(cx.formation.clone(), skyguide::sim::control::apf_gains(cx)).unwrap();
        Ok(Box::new(Spy {
            inner: PotentialField::new(PotentialLaw::Slots(apf)),
            felt: f2.clone(),
            tick: 0,
        }))
    });
    let seen = Arc::new(Mutex::new(0usize));
    let check = Check {
        felt: felt.clone(),
        seen: seen.clone(),
        bad: bad.clone(),
    };
    let opts = MissionOptions::new("spy", 1);
    let mut m = Mission::builder(&setup, &opts)
        .laws(&laws)
        .add(Stage::Control, check)
        .build()
        .unwrap();
    for _ in 0..(60.0 * w.spec.sim.physics_hz as f64) as usize {
        if m.step().is_err() {
            break;
        }
    }
    let bad = bad.lock().unwrap();
    assert!(bad.is_empty(), "{:?}", &bad[..bad.len().min(5)]);
    let seen = *seen.lock().unwrap();
    assert!(seen > 10, "the law felt {seen} obstacles in 60 s");
}

#[test]
fn unseen_ground_costs_what_seen_ground_of_the_forest_costs() {
    let (nx, ny, cell) = (40, 40, 1.0);
    let mut map = SensedMap::unknown(nx, ny, cell, 6.0);
    assert!(
        map.expected_field().is_none(),
        "nothing seen: nothing to expect"
    );
    let spec = skyguide::world::SensingSpec::default();
    let mut lidar = skyguide::sensing::Lidar::new(&spec, 2);
    let trunks = [([14.0, 20.0], 1.0), ([20.0, 25.0], 0.8)];
    let scan = lidar.scan(0, [10.0, 20.0, 5.0], |o, d, max| {
        cast_circles(&trunks, o, d, max)
    });
    map.integrate(&scan);
    map.update_field();
    let f = map.expected_field().expect("free cells seen");
    let free: Vec<f32> = map
        .knowledge()
        .iter()
        .zip(&map.f_o.values)
        .filter(|(k, _)| **k == skyguide::sensing::Knowledge::Free)
        .map(|(_, v)| *v)
        .collect();
    let typical = (free.iter().map(|v| f64::from(*v)).sum::<f64>() / free.len() as f64) as f32;
    assert!(
        typical < 6.0,
        "the trunks lower the clearance seen: {typical}"
    );
    for ((k, v), e) in map.knowledge().iter().zip(&map.f_o.values).zip(&f.values) {
        match k {
            skyguide::sensing::Knowledge::Unknown => assert_eq!(*e, v.min(typical)),
            _ => assert_eq!(e, v, "seen cells keep their clearance"),
        }
    }
}

/// Only the refusals that speak of the route bring on a search of it: a refit that could
/// not meet the limits from its moving start, or came out slower, leaves the route clear.
#[test]
fn a_refit_refused_over_the_limits_keeps_the_committed_route() {
    use skyguide::plan::PlanError;
    use skyguide::replan::ReplanError;
    use skyguide::traj::TrajError;
    let over = ReplanError::Traj(TrajError::OverLimits { excess: 1.04 });
    assert!(!over.faults_route());
    assert!(!ReplanError::Slower.faults_route());
    let unsafe_fit = ReplanError::Traj(TrajError::Unsafe {
        rounds: 6,
        pieces: 1,
    });
    assert!(unsafe_fit.faults_route());
    assert!(ReplanError::Traj(TrajError::Infeasible).faults_route());
    let no_path = PlanError::NoPath {
        method: "proposed",
        clearance: 3.0,
        explored: 10,
    };
    assert!(ReplanError::Plan(no_path).faults_route());
}

/// The sensed mission's time over the known one's, both flown to the goal without a
/// collision.
fn sensed_over_known_time(s: &MissionResult, k: &MissionResult) -> f64 {
    assert!(
        s.reached_goal && k.reached_goal,
        "{:?} / {:?}",
        s.failure,
        k.failure
    );
    assert_eq!((s.collisions, k.collisions), (0, 0));
    s.numbers.mission_time_s / k.numbers.mission_time_s
}

/// The shipped sensed forest flown against the same forest known: the closed loop's gap
/// on the forest a user meets first (1.39× the time at 1 Hz refits before decision 083,
/// 1.21× now).
#[test]
fn forest_unknown_is_flown_within_a_quarter_of_its_known_map_time() {
    let sensed = World::load(super::world_path("forest_unknown.ron").to_str().unwrap()).unwrap();
    let mut known = sensed.clone();
    known.spec.sensing = None;
    let fly = |w: &World| {
        let setup = super::sim::setup(w);
        let mut m = Mission::new(&setup, &MissionOptions::new("rgc", 1)).unwrap();
        m.run()
    };
    let (s, k) = (fly(&sensed), fly(&known));
    let time = sensed_over_known_time(&s, &k);
    let dist = s.numbers.distance_flown_m / k.numbers.distance_flown_m;
    assert!(time <= 1.25, "sensed/known time {time:.3}");
    assert!(dist <= 1.15, "sensed/known distance {dist:.3}");
}

/// A refit from a moving start onto a route that leaves at an angle to the velocity turns
/// onto the route and goes on along it: it never flies back towards where it came from
/// (decision 083). Before the fit left the turn's arc free of nodes, this refit (the
/// state and route of forest_unknown at 10 Hz, 30.9 s in) overshot its first node by 4 m,
/// stopped and came back to it.
#[test]
fn a_refit_turning_onto_its_route_from_a_moving_start_does_not_turn_back() {
    use skyguide::replan::{Replanner, StartState};
    use skyguide::traj::Rounded;
    let w = World::load(super::world_path("forest_unknown.ron").to_str().unwrap()).unwrap();
    let (sx, sy) = w.spec.map.size;
    let cell = w.spec.map.cell;
    let map = SensedMap::unknown(
        (sx / cell) as usize,
        (sy / cell) as usize,
        cell,
        w.spec.planner.r_f,
    );
    let replanner = Replanner::new(&w, 60.0);
    let start = [51.6, 70.4];
    // 2.98 m/s, 31° east of north; the route leaves 17° west of north.
    let v = [1.53, 2.55];
    let from = StartState {
        position: start,
        derivs: [[v[0], 0.0, 0.0], [v[1], 0.0, 0.0]],
        scale: 0.6,
        urgent: false,
    };
    let route = Rounded {
        path: vec![
            start,
            [50.0, 75.6],
            [50.9, 79.4],
            [52.6, 82.8],
            [58.6, 92.1],
            [61.8, 99.3],
            [120.0, 140.0],
        ],
        arcs: vec![],
    };
    let plan = replanner.refit(&map, &from, &route, false).unwrap();
    let traj = &plan.traj;
    let n = 400;
    for k in 0..=n {
        let t = traj.duration() * k as f64 / n as f64;
        let u = traj.velocity(t);
        assert!(
            u[0] * v[0] + u[1] * v[1] > 0.0 && u[1] > 0.0,
            "at {t:.2} s the refit flies back: velocity ({:.2}, {:.2})",
            u[0],
            u[1]
        );
    }
}

/// Run `run` of `skyguide montecarlo W --seed SWEEP` with `law`, flown as the sweep flies
/// it (`world W --run RUN --sweep-seed SWEEP`): its seed, its redrawn forest and the
/// world's disturbances.
fn fly_sweep_run(w: &World, sweep: u64, run: u64, law: &str) -> MissionResult {
    let seed = skyguide::montecarlo::run_seed(sweep, run);
    let opts = skyguide::montecarlo::run_setup_options(w, seed);
    let setup = skyguide::pipeline::MissionSetup::from_world(w, &opts).unwrap();
    let options = skyguide::montecarlo::sweep_options(law, seed);
    Mission::new(&setup, &options).unwrap().run()
}

/// forest_unknown's run `run` of the sweep with seed `sweep`, flown with `law` on the sensed
/// map and with the map known: the sensed result and its sensed/known time ratio.
fn forest_unknown_run_against_known(sweep: u64, run: u64, law: &str) -> (MissionResult, f64) {
    let sensed = World::load(super::world_path("forest_unknown.ron").to_str().unwrap()).unwrap();
    let mut known = sensed.clone();
    known.spec.sensing = None;
    let s = fly_sweep_run(&sensed, sweep, run, law);
    let time = sensed_over_known_time(&s, &fly_sweep_run(&known, sweep, run, law));
    (s, time)
}

/// A formation that braked to rest in a dense forest, where the fits from rest kept
/// leaving the corridor within a replan's 6 rounds, finds its way on: the last attempt
/// before the mission would end takes the pre-flight budget (dense_forest_unknown's run 4
/// at 1 Hz refits ended with "no plan on the sensed map" without it; decision 083).
#[test]
fn a_formation_braked_to_rest_in_a_dense_forest_finds_its_way_on() {
    let src = std::fs::read_to_string(super::world_path("dense_forest_unknown.ron")).unwrap();
    let src = src.replace("replan_hz: 10.0,", "replan_hz: 1.0,");
    let w = World::from_str(&src, Path::new("dense_forest_1hz.ron")).unwrap();
    assert_eq!(w.spec.planner.replan_hz, 1.0);
    let res = fly_sweep_run(&w, 1, 4, "rgc");
    assert!(res.reached_goal, "{:?}", res.failure);
    assert_eq!(res.collisions, 0);
    assert!(res.numbers.brakes >= 1.0, "it never braked");
}

/// A passage the known-map planner grants only by counting the corridor's true room
/// (decision 075) is granted in flight too (decision 084): forest_unknown's run 70 of
/// the sweep with seed 2, whose known plan comes from that last attempt. Before, every
/// search in flight near the goal was refused ("narrows to 3.00 m beyond d_min … needs
/// 3.53 m"); the formation braked six times and flew 1.65× the known map's time.
#[test]
fn a_passage_the_known_map_flies_is_not_refused_in_flight() {
    let (s, time) = forest_unknown_run_against_known(2, 70, "rgc");
    assert_eq!(s.numbers.brakes, 0.0, "searches refused in flight");
    assert!(time <= 1.4, "sensed/known time {time:.3}");
}

/// A route committed narrower than the fit's usual clearance (found by the search's last
/// attempt, or leaving a stop at the smallest scale) is held to the room it was granted,
/// not given up at the next attempt: dense_forest_unknown's run 4 with apf stood braked at
/// (95.3, 129.2) until the 900 s limit (169 brakes), its route given up as soon as it was
/// committed each time (decision 084).
#[test]
fn a_route_committed_in_a_squeeze_is_not_given_up_for_the_room_it_was_granted() {
    let w = World::load(
        super::world_path("dense_forest_unknown.ron")
            .to_str()
            .unwrap(),
    )
    .unwrap();
    let res = fly_sweep_run(&w, 1, 4, "apf");
    assert!(res.reached_goal, "{:?}", res.failure);
    assert_eq!(res.collisions, 0);
    assert!(res.numbers.brakes <= 10.0, "{} brakes", res.numbers.brakes);
    assert!(
        res.numbers.mission_time_s < 400.0,
        "{} s",
        res.numbers.mission_time_s
    );
}

/// The brake's clock counts only searches refused in a row: a refit kept because it was
/// slower (the committed route still clear and flyable) starts it again (decision 085).
/// forest_unknown's run 52 with rgc braked once, 262.5 s against 208.3 s known, on a
/// clock that had run on through such refits since an earlier refused search.
#[test]
fn a_refit_kept_as_slower_restarts_the_brakes_clock() {
    let (s, time) = forest_unknown_run_against_known(1, 52, "rgc");
    assert_eq!(s.numbers.brakes, 0.0, "it braked on a route still clear");
    assert!(time <= 1.1, "sensed/known time {time:.3}");
}
