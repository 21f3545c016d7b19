//! Several UGVs under one formation: the convoy layout, its validation, and whole
//! missions with three UGVs.

use skyguide::sim::{Mission, MissionOptions, MissionResult};
use skyguide::world::{World, WorldError};
use skyguide_controllers::convoy::{Convoy, Neighbour, SPACING_MARGIN};
use skyguide_controllers::drive::DriveGains;
use skyguide_controllers::FormationRef;
use std::path::Path;

#[test]
fn the_layout_keeps_neighbours_at_the_spacing_and_the_floor_keeps_them_apart() {
    for k in 1..=4 {
        let c = Convoy::new(k, 3.0, 1.5);
        assert_eq!(c.len(), k);
        if k == 1 {
            assert_eq!(c.offsets, vec![[0.0, 0.0]]);
            continue;
        }
        // Neighbours on the polygon are `spacing` apart; no pair is closer.
        let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        let closest = (0..k)
            .flat_map(|i| (i + 1..k).map(move |j| (i, j)))
            .map(|(i, j)| d(c.offsets[i], c.offsets[j]))
            .fold(f64::INFINITY, f64::min);
        assert!((closest - 3.0).abs() < 1e-9, "k {k}: {closest}");
        // UGV 0 leads: straight ahead of the centre.
        assert!(c.offsets[0][0] > 0.0 && c.offsets[0][1].abs() < 1e-12);
        // At any F_r the slots stay SPACING_MARGIN x safety apart at least.
        for f_r in [1.0, 0.6, 0.3, 0.05] {
            let r = FormationRef {
                leader: [10.0, 5.0],
                heading: 0.7,
                scale: f_r,
                ..FormationRef::default()
            };
            let slots: Vec<[f64; 2]> = (0..k).map(|j| c.slot(j, r.leader, &r)).collect();
            for i in 0..k {
                for j in i + 1..k {
                    let dist = d(slots[i], slots[j]);
                    assert!(
                        dist >= SPACING_MARGIN * 1.5 - 1e-9,
                        "k {k} F_r {f_r}: {dist}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_slot_moves_at_its_slot_velocity() {
    let c = Convoy::new(3, 3.0, 1.5);
    // A formation turning and growing: compare the slot velocity with a finite difference.
    let at = |t: f64| FormationRef {
        leader: [2.0 * t, 0.5 * t],
        velocity: [2.0, 0.5],
        omega: 0.2,
        heading: 0.3 + 0.2 * t,
        scale: 0.8 + 0.05 * t,
        scale_rate: 0.05,
    };
    let h = 1e-6;
    for j in 0..3 {
        let (a, b) = (at(1.0 - h), at(1.0 + h));
        let (pa, pb) = (c.slot(j, a.leader, &a), c.slot(j, b.leader, &b));
        let fd = [(pb[0] - pa[0]) / (2.0 * h), (pb[1] - pa[1]) / (2.0 * h)];
        let v = c.slot_velocity(j, &at(1.0));
        assert!(
            (fd[0] - v[0]).abs() < 1e-5 && (fd[1] - v[1]).abs() < 1e-5,
            "UGV {j}: {fd:?} vs {v:?}"
        );
    }
}

#[test]
fn the_spacing_push_acts_only_inside_its_reach_and_away_from_the_other() {
    let c = Convoy::new(2, 3.0, 1.5);
    let reach = SPACING_MARGIN * 1.5;
    assert_eq!(
        c.spacing_push([0.0, 0.0], &[[reach + 0.1, 0.0]], 2.0),
        [0.0, 0.0]
    );
    let p = c.spacing_push([0.0, 0.0], &[[1.0, 0.0]], 2.0);
    assert!(p[0] < 0.0 && p[1].abs() < 1e-12, "{p:?}");
    assert!((p[0] + 2.0 * (reach - 1.0)).abs() < 1e-9, "{p:?}");
}

#[test]
fn when_the_layout_turns_half_round_the_ugvs_take_the_slots_beside_them() {
    let mut c = Convoy::new(3, 3.0, 1.5);
    let r = |heading: f64| FormationRef {
        heading,
        scale: 1.0,
        ..FormationRef::default()
    };
    let at_slots = |c: &Convoy, heading: f64| -> Vec<[f64; 2]> {
        (0..3).map(|j| c.slot(j, [0.0, 0.0], &r(heading))).collect()
    };
    // On their slots nothing changes; a small turn (within the hysteresis) neither.
    let here = at_slots(&c, 0.0);
    assert!(!c.reassign(&here, [0.0, 0.0], &r(0.0)));
    assert!(!c.reassign(&here, [0.0, 0.0], &r(0.3)));
    assert_eq!(c.assignment, vec![0, 1, 2]);
    // The layout turned through 180°: each UGV takes the slot nearest it, so none
    // crosses the convoy, and each slot still has one UGV.
    assert!(c.reassign(&here, [0.0, 0.0], &r(std::f64::consts::PI)));
    let mut taken = c.assignment.clone();
    taken.sort_unstable();
    assert_eq!(taken, vec![0, 1, 2]);
    let turned = r(std::f64::consts::PI);
    let worst = (0..3)
        .map(|j| {
            let q = c.slot(j, [0.0, 0.0], &turned);
            (q[0] - here[j][0]).hypot(q[1] - here[j][1])
        })
        .fold(0.0, f64::max);
    // The triangle's circumradius is √3 m: a vertex turned half round is 2√3 m away,
    // the nearest slot of the turned one √3 m.
    assert!(worst < 1.8, "a UGV's slot is {worst:.2} m away");
    // Off (gain 0) the UGVs keep their slots.
    let mut fixed = Convoy::new(3, 3.0, 1.5);
    fixed.reassign_gain = 0.0;
    assert!(!fixed.reassign(&here, [0.0, 0.0], &turned));
}

#[test]
fn the_layout_turns_over_with_the_travel_and_no_ugv_crosses_the_convoy() {
    let mut c = Convoy::new(3, 3.0, 1.5);
    let moving = |vx: f64| FormationRef {
        velocity: [vx, 0.0],
        heading: 0.0,
        scale: 1.0,
        ..FormationRef::default()
    };
    c.follow_travel(&moving(2.0));
    let here: Vec<[f64; 2]> = (0..3)
        .map(|j| c.slot(j, [0.0, 0.0], &moving(2.0)))
        .collect();
    // Too slow to tell a direction: the layout keeps the last one.
    c.follow_travel(&moving(-0.1));
    assert_eq!(c.travel_heading, Some(0.0));
    // The route reversed (ψ still 0, turning at its rate limit): the layout turns over
    // at once, and each UGV takes the slot nearest it.
    let back = moving(-2.0);
    c.follow_travel(&back);
    assert!((c.travel_heading.unwrap() - std::f64::consts::PI).abs() < 1e-12);
    assert!(c.reassign(&here, [0.0, 0.0], &back));
    for (j, p) in here.iter().enumerate() {
        let q = c.slot(j, [0.0, 0.0], &back);
        assert!(
            (q[0] - p[0]).hypot(q[1] - p[1]) < 1.8,
            "UGV {j}: {q:?} from {p:?}"
        );
    }
    // Along ψ (follow_travel off) the layout stays with the heading.
    let mut along_psi = Convoy::new(3, 3.0, 1.5);
    along_psi.follows_travel = false;
    along_psi.follow_travel(&back);
    assert_eq!(along_psi.slot(0, [0.0, 0.0], &back), here[0]);
}

/// A UGV at `position` at rest, as another hears it.
fn at_rest(position: [f64; 2]) -> Neighbour {
    Neighbour {
        position,
        ..Default::default()
    }
}

#[test]
fn the_ugv_behind_yields_and_stops_at_the_safety_distance() {
    let c = Convoy::new(2, 3.0, 1.5);
    // The one ahead, moving away from the other, is not slowed; nor is one crossing.
    assert_eq!(
        c.yield_speed(4.0, 0.0, [0.0, 0.0], &[at_rest([-2.0, 0.0])]),
        4.0
    );
    assert_eq!(
        c.yield_speed(4.0, 0.0, [0.0, 0.0], &[at_rest([0.0, 1.6])]),
        4.0
    );
    // Reversing away from one ahead of the nose is not slowed; reversing into it is.
    assert_eq!(
        c.yield_speed(-1.0, 0.0, [0.0, 0.0], &[at_rest([1.6, 0.0])]),
        -1.0
    );
    assert_eq!(
        c.yield_speed(-1.0, 0.0, [0.0, 0.0], &[at_rest([-1.5, 0.0])]),
        0.0
    );
    // Driving at 4 m/s straight at a UGV at rest 8 m ahead, with the drive's speed loop
    // (gain 4/s, 6 m/s² at most): it stops within 0.1 m of the safety distance and never
    // inside it.
    let (mut x, mut v, dt) = (0.0_f64, 4.0_f64, 0.02);
    let other = at_rest([8.0, 0.0]);
    let mut closest = f64::INFINITY;
    for _ in 0..1500 {
        let cmd = c.yield_speed(4.0, 0.0, [x, 0.0], &[other]);
        let a = (4.0 * (cmd - v)).clamp(-6.0, 6.0);
        v += a * dt;
        x += v * dt;
        closest = closest.min(other.position[0] - x);
    }
    assert!(closest >= 1.5 - 0.02, "closest {closest}");
    assert!(closest < 1.5 + 0.1, "stopped {closest} m short");
    // Behind one driving on at 3.5 m/s, 1.6 m ahead, it keeps pace rather than stopping.
    let ahead = Neighbour {
        position: [1.6, 0.0],
        velocity: [3.5, 0.0],
    };
    let pace = c.yield_speed(4.0, 0.0, [0.0, 0.0], &[ahead]);
    assert!((pace - (3.5 + 0.1 / 1.0)).abs() < 1e-9, "{pace}");
    // Mostly across, inside the safety distance, it may creep away but not close in.
    let s = c.yield_speed(4.0, 0.0, [0.0, 0.0], &[at_rest([0.5, 1.0])]);
    assert!(s > 0.0 && s < skyguide_controllers::ugv::CREEP_SPEED, "{s}");
    assert_eq!(
        c.yield_speed(f64::NAN, 0.0, [0.0, 0.0], &[at_rest([1.0, 0.0])]),
        0.0
    );
}

fn forest_text() -> String {
    std::fs::read_to_string(super::world_path("forest.ron")).unwrap()
}

fn invalid_field(src: &str) -> String {
    match World::from_str(src, Path::new("test.ron")) {
        Err(WorldError::Invalid { field, .. }) => field,
        other => panic!("expected an invalid field, got {other:?}"),
    }
}

#[test]
fn a_convoy_that_cannot_fly_names_its_field() {
    let with = |vehicles: &str| {
        forest_text().replacen(
            "safety_distance: 1.5),",
            &format!("safety_distance: 1.5), vehicles: ({vehicles}),"),
            1,
        )
    };
    let cases = [
        ("ugvs: [(), (), (), (), ()]", "vehicles.ugvs"),
        (
            "ugvs: [(), ()], convoy: (spacing: 2.0)",
            "vehicles.convoy.spacing",
        ),
        (
            "ugvs: [(), ()], convoy: (spacing: 20.0)",
            "vehicles.convoy.spacing",
        ),
        (
            "ugvs: [(), ()], convoy: (safety_distance: 0.8, spacing: 3.0)",
            "vehicles.convoy.safety_distance",
        ),
        ("ugvs: [(), (mass: -1.0)]", "vehicles.ugvs[1].mass"),
        (
            "ugvs: [(), (drive: (in_line_deg: 120.0))]",
            "vehicles.ugvs[1].drive.in_line_deg",
        ),
        (
            "ugvs: [(drive: (in_line_closing: -0.1)), ()]",
            "vehicles.ugvs[0].drive.in_line_closing",
        ),
        (
            "ugvs: [(), (drive: (guard_margin_m: -0.1))]",
            "vehicles.ugvs[1].drive.guard_margin_m",
        ),
        (
            "ugvs: [(), ()], convoy: (reassign_gain: 1.5)",
            "vehicles.convoy.reassign_gain",
        ),
        (
            "ugvs: [(), ()], convoy: (spacing: 6.0, safety_distance: 3.5)",
            "planner.d_min",
        ),
    ];
    for (vehicles, field) in cases {
        assert_eq!(invalid_field(&with(vehicles)), field, "{vehicles}");
    }
    // One UGV needs no convoy: its spacing is not checked.
    let one = with("ugvs: [()], convoy: (spacing: 0.1)");
    assert!(World::from_str(&one, Path::new("test.ron")).is_ok());
}

/// `w` flown as `skyguide world` flies it, by RGC and by APF, each run checked to have
/// reached the goal without a collision.
fn fly_both_laws_to_the_goal(w: &World) -> Vec<(&'static str, MissionResult)> {
    let s = super::sim::setup(w);
    ["rgc", "apf"]
        .into_iter()
        .map(|law| {
            let r = Mission::new(&s, &MissionOptions::new(law, 1))
                .unwrap()
                .run();
            assert!(
                r.reached_goal && r.collisions == 0,
                "{law}: {:?}",
                r.failure
            );
            (law, r)
        })
        .collect()
}

#[test]
fn three_ugvs_on_forest_reach_their_slots_apart_and_without_collision() {
    let w = World::load("forest_convoy.ron").unwrap();
    assert_eq!(w.spec.vehicles.ugv_specs().len(), 3);
    for (law, r) in fly_both_laws_to_the_goal(&w) {
        let n = &r.numbers;
        // Never closer than their 1.5 m safety distance (the floor holds them 2.25 m apart).
        assert!(
            n.ugv_ugv_min_distance_m > 1.5,
            "{law}: {}",
            n.ugv_ugv_min_distance_m
        );
        assert_eq!(r.ugvs.len(), 3);
        for g in &r.ugvs {
            assert!(g.final_slot_distance_m < 2.0, "{law}: {g:?}");
            assert!(g.min_clearance_m > 1.0, "{law}: {g:?}");
            assert!(g.inside_fraction > 0.9, "{law}: {g:?}");
            assert!(g.energy_j > 0.0 && g.steering_effort > 0.0, "{law}: {g:?}");
        }
        // The totals are the UGVs' sums and smallest values.
        let energy: f64 = r.ugvs.iter().map(|g| g.energy_j).sum();
        assert!((n.ugv_energy_j - energy).abs() < 1e-9);
        let clearance = r
            .ugvs
            .iter()
            .map(|g| g.min_clearance_m)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(n.ugv_min_clearance_m, clearance);
    }
}

#[test]
fn the_ugv_steers_past_a_point_on_its_course_on_the_side_it_already_passes() {
    use skyguide_controllers::ugv::{deflect, Avoid, AVOID_AHEAD_M};
    let from = [10.0, 20.0];
    let aim = [2.0, 0.0];
    let at = |dx: f64, dy: f64, radius: f64| Avoid {
        point: [from[0] + dx, from[1] + dy],
        radius,
    };
    // Distance of the point from the ray along `a`.
    let miss = |a: [f64; 2], o: &Avoid| {
        let q = [o.point[0] - from[0], o.point[1] - from[1]];
        let n = a[0].hypot(a[1]);
        (a[0] * q[1] - a[1] * q[0]).abs() / n
    };
    // A point just left of the course, 3 m ahead: the aim turns right, onto its tangent.
    let o = at(3.0, 0.5, 1.0);
    let a = deflect(aim, from, &[o]);
    assert!(a[1] < 0.0, "{a:?}");
    assert!((miss(a, &o) - 1.0).abs() < 1e-9, "{}", miss(a, &o));
    assert!((a[0].hypot(a[1]) - 2.0).abs() < 1e-12, "the length is kept");
    // Right of the course: it turns left.
    assert!(deflect(aim, from, &[at(3.0, -0.5, 1.0)])[1] > 0.0);
    // Behind, beside beyond the radius, or farther ahead than it looks: unchanged.
    for o in [
        at(-3.0, 0.0, 1.0),
        at(3.0, 1.5, 1.0),
        at(AVOID_AHEAD_M + 1.5, 0.0, 1.0),
    ] {
        assert_eq!(deflect(aim, from, &[o]), aim, "{o:?}");
    }
    // Inside the circle: straight out of it.
    let a = deflect(aim, from, &[at(0.5, 0.0, 1.0)]);
    assert!(a[0] < 0.0 && a[1].abs() < 1e-12, "{a:?}");
}

#[test]
fn three_ugvs_do_not_collide_while_the_formation_replans_in_an_unknown_forest() {
    // forest_unknown.ron with three UGVs: the formation senses the forest and replans in
    // flight, turning sharply. Before the priority rule UGV 1 drove into UGV 2 at 86 s
    // (both laws); with the rule alone, side by side at a small angle, they still came to
    // about 1.1 m. The arc guard keeps them at their safety distance.
    let src = std::fs::read_to_string(super::world_path("forest_unknown.ron")).unwrap();
    let src = src.replace(
        "    formation: (",
        "    vehicles: (ugvs: [(), (), ()]),\n    formation: (",
    );
    let w = World::from_str(&src, Path::new("forest_unknown_3_ugvs.ron")).unwrap();
    assert_eq!(w.spec.vehicles.ugv_specs().len(), 3);
    for (law, r) in fly_both_laws_to_the_goal(&w) {
        assert!(r.numbers.replans > 0.0, "{law}: it never replanned");
        let closest = r.numbers.ugv_ugv_min_distance_m;
        let safety = w.spec.vehicles.convoy.safety_distance;
        assert!(closest >= safety, "{law}: {closest} m, under {safety} m");
    }
}

/// Five UAVs on a circle of 4 m about `leader`, as the UGVs' drivers hear them.
fn pentagon(leader: [f64; 2]) -> Vec<[f64; 2]> {
    (0..5)
        .map(|i| {
            let a = i as f64 * 1.2566;
            [leader[0] + 4.0 * a.cos(), leader[1] + 4.0 * a.sin()]
        })
        .collect()
}

/// A UGV's exact ranges from `p` to the `anchors`.
fn ranges_to(anchors: &[[f64; 2]], p: [f64; 2]) -> Vec<f64> {
    anchors
        .iter()
        .map(|q| (q[0] - p[0]).hypot(q[1] - p[1]))
        .collect()
}

/// Three UGVs in their triangle, heading east under a formation that stops and flies
/// back west (run 12 of `montecarlo` on forest_unknown with three UGVs): each driven by
/// its driver law on a kinematic bicycle (wheelbase 0.8 m, the drive's speed loop),
/// the convoy's layout following the travel, for 45 s. Returns the closest the UGVs
/// came and how far from its slot the farthest ended.
fn turn_round(guard_horizon_s: f64) -> (f64, f64) {
    use skyguide_controllers::drive::{DriveGains, DriveInput, UgvDrive};
    use skyguide_controllers::ugv::{UgvGains, UgvGuidance};
    let mut convoy = Convoy::new(3, 3.0, 1.5);
    let gains = DriveGains {
        guard_horizon_s,
        ..DriveGains::default()
    };
    let (dt, mass, wheelbase) = (0.05, 20.0, 0.8);
    let reference = |t: f64| {
        // East at 3 m/s, braking to rest at t = 3 s, at rest for 1 s, then west at
        // 0.5 m/s² up to 2 m/s; the formation at three quarters of its size.
        let (x, v) = if t < 3.0 {
            (3.0 * t - 0.5 * t * t, 3.0 - t)
        } else {
            let s = (t - 4.0).clamp(0.0, 4.0);
            (4.5 - 0.25 * s * s - 2.0 * (t - 8.0).max(0.0), -0.5 * s)
        };
        FormationRef {
            leader: [x, 0.0],
            velocity: [v, 0.0],
            heading: 0.0,
            scale: 0.75,
            ..FormationRef::default()
        }
    };
    let r0 = reference(0.0);
    convoy.follow_travel(&r0);
    let mut pose: Vec<([f64; 2], f64, f64)> = (0..3)
        .map(|j| (convoy.slot(j, r0.leader, &r0), 0.0, 3.0))
        .collect();
    let mut drivers: Vec<UgvDrive> = pose
        .iter()
        .map(|p| {
            UgvDrive::new(
                UgvGuidance::new(UgvGains::default()),
                gains,
                p.0,
                dt,
                1.17,
                wheelbase,
            )
        })
        .collect();
    let mut closest = f64::INFINITY;
    let mut t = 0.0;
    while t < 45.0 {
        let r = reference(t);
        let anchors = pentagon(r.leader);
        convoy.follow_travel(&r);
        let here: Vec<[f64; 2]> = pose.iter().map(|p| p.0).collect();
        convoy.reassign(&here, r.leader, &r);
        let mut next = pose.clone();
        for (j, d) in drivers.iter_mut().enumerate() {
            let (p, heading, speed) = pose[j];
            let ranges = ranges_to(&anchors, p);
            let neighbours: Vec<Neighbour> = (0..3)
                .filter(|&k| k != j)
                .map(|k| Neighbour {
                    position: pose[k].0,
                    velocity: [pose[k].2 * pose[k].1.cos(), pose[k].2 * pose[k].1.sin()],
                })
                .collect();
            let out = d.step(&DriveInput {
                anchors: &anchors,
                ranges: &ranges,
                heading,
                speed,
                mass,
                slot: j,
                convoy: &convoy,
                reference: &r,
                neighbours: &neighbours,
                wrecks: &[],
                obstacles: &[],
            });
            let v = speed + 4.0 * out.engine_force / mass * dt;
            let h = heading + v * out.steering.tan() / wheelbase * dt;
            next[j] = ([p[0] + v * h.cos() * dt, p[1] + v * h.sin() * dt], h, v);
        }
        pose = next;
        for i in 0..3 {
            for k in i + 1..3 {
                let (a, b) = (pose[i].0, pose[k].0);
                closest = closest.min((a[0] - b[0]).hypot(a[1] - b[1]));
            }
        }
        t += dt;
    }
    let r = reference(t);
    let farthest = (0..3)
        .map(|j| {
            let q = convoy.slot(j, r.leader, &r);
            (q[0] - pose[j].0[0]).hypot(q[1] - pose[j].0[1])
        })
        .fold(0.0, f64::max);
    (closest, farthest)
}

#[test]
fn the_arc_guard_keeps_ugvs_turning_round_together_apart() {
    // With the guard: never under the safety distance (1.5 m), each back in its slot
    // once the formation flies on (within the error a 2 m/s reference leaves).
    let (closest, farthest) = turn_round(DriveGains::default().guard_horizon_s);
    assert!(closest >= 1.5, "closest {closest}");
    assert!(farthest < 1.0, "a UGV ended {farthest} m from its slot");
    // Without it (guard_horizon_s 0) two UGVs turning round share a turning circle, and
    // their chassis (1.17 m) would touch.
    let (unguarded, _) = turn_round(0.0);
    assert!(unguarded < 1.17, "unguarded {unguarded}");
}

/// One UGV on a kinematic bicycle (wheelbase 0.8 m) starting 20 m west of its slot and
/// 6 m off the formation's track, the formation flying east at 1 m/s, with a trunk of
/// radius 1 m at `trunk` (none: `None`) that its sensor sees within the law's range.
/// Returns its path and the least gap between its centre and the trunk's surface.
fn catch_up(trunk: Option<[f64; 2]>, obstacle_avoid_m: f64) -> (Vec<[f64; 2]>, f64) {
    use skyguide_controllers::drive::{DriveInput, UgvDrive};
    use skyguide_controllers::ugv::{Avoid, UgvGains, UgvGuidance};
    let convoy = Convoy::new(1, 3.0, 1.5);
    let gains = DriveGains {
        obstacle_avoid_m,
        ..DriveGains::default()
    };
    let (dt, mass, wheelbase, radius) = (0.05, 20.0, 0.8, 1.0);
    let reference = |t: f64| FormationRef {
        leader: [20.0 + t, 0.0],
        velocity: [1.0, 0.0],
        heading: 0.0,
        ..FormationRef::default()
    };
    let (mut p, mut heading, mut speed) = ([0.0, 6.0], 0.0, 0.0);
    let mut d = UgvDrive::new(
        UgvGuidance::new(UgvGains::default()),
        gains,
        p,
        dt,
        1.17,
        wheelbase,
    );
    let (mut path, mut gap) = (Vec::new(), f64::INFINITY);
    let mut t = 0.0;
    while t < 40.0 {
        let r = reference(t);
        let anchors = pentagon(r.leader);
        let ranges = ranges_to(&anchors, p);
        let seen: Vec<Avoid> = trunk
            .filter(|c| (c[0] - p[0]).hypot(c[1] - p[1]) - radius < gains.obstacle_sense_m)
            .map(|c| Avoid {
                point: [c[0] - p[0], c[1] - p[1]],
                radius,
            })
            .into_iter()
            .collect();
        let out = d.step(&DriveInput {
            anchors: &anchors,
            ranges: &ranges,
            heading,
            speed,
            mass,
            slot: 0,
            convoy: &convoy,
            reference: &r,
            neighbours: &[],
            wrecks: &[],
            obstacles: &seen,
        });
        speed += 4.0 * out.engine_force / mass * dt;
        heading += speed * out.steering.tan() / wheelbase * dt;
        p = [
            p[0] + speed * heading.cos() * dt,
            p[1] + speed * heading.sin() * dt,
        ];
        path.push(p);
        if let Some(c) = trunk {
            gap = gap.min((c[0] - p[0]).hypot(c[1] - p[1]) - radius);
        }
        t += dt;
    }
    (path, gap)
}

#[test]
fn a_ugv_catching_up_with_its_slot_steers_past_the_trunk_its_sensor_sees() {
    // The trunk stands on the course the UGV takes with no trunk, 5 s in (on the track,
    // as it catches up).
    let (free, _) = catch_up(None, DriveGains::default().obstacle_avoid_m);
    let on_course = free[free.len() / 8];
    assert!(on_course[0] > 3.0, "the UGV had not moved: {on_course:?}");
    // Blind to it (obstacle_avoid_m 0) it drives into it: the chassis' half-diagonal
    // (0.58 m) would touch.
    let (_, blind) = catch_up(Some(on_course), 0.0);
    assert!(blind < 0.58, "blind gap {blind}");
    // Seeing it, its course passes it by about obstacle_avoid_m (1 m; the aim is turned
    // onto the tangent each step), and it still reaches its slot.
    let (path, gap) = catch_up(Some(on_course), DriveGains::default().obstacle_avoid_m);
    assert!(gap > 0.9, "gap {gap}");
    let end = path.last().copied().unwrap_or_default();
    assert!(
        (end[0] - 60.0).hypot(end[1]) < 1.5,
        "ended at {end:?}, its slot at (60, 0)"
    );
}
