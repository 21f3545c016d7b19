//! Validation of the scene: the map, the mission's start and goal, the planner's limits,
//! the formation, and the obstacle list (the random forest drawn from its seed).

use super::{Checker, MAX_PLAN_S};
use crate::world::forest::random_forest;
use crate::world::spec::ShapeSpec;
use crate::world::{Obstacle, WorldError, WorldSpec};
use skyguide_controllers::graph::Formation;

pub(super) fn check_map(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let m = &spec.map;
    ck.positive("map.size", m.size.0)?;
    ck.positive("map.size", m.size.1)?;
    ck.positive("map.cell", m.cell)?;
    let cells = (m.size.0 / m.cell).ceil() * (m.size.1 / m.cell).ceil();
    if cells > 64.0e6 {
        return Err(ck.fail(
            "map.cell",
            format!("map would have {cells} cells (limit 64e6)"),
        ));
    }
    if m.size.0 < 2.0 * m.cell || m.size.1 < 2.0 * m.cell {
        return Err(ck.fail(
            "map.size",
            "the map must be at least two cells wide and high",
        ));
    }
    Ok(())
}

pub(super) fn check_mission(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let m = &spec.map;
    let mi = &spec.mission;
    ck.inside_map("mission.start", mi.start, m.size)?;
    ck.inside_map("mission.goal", mi.goal, m.size)?;
    ck.positive("mission.altitude", mi.altitude)?;
    ck.positive("mission.goal_tolerance", mi.goal_tolerance)?;
    ck.within("mission.acquisition_s", mi.acquisition_s, 0.0, 1.0e5)?;
    Ok(())
}

pub(super) fn check_planner(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let p = &spec.planner;
    ck.non_negative("planner.k", p.k)?;
    ck.positive("planner.q", p.q)?;
    ck.positive("planner.r_f", p.r_f)?;
    ck.non_negative("planner.d_min", p.d_min)?;
    if p.d_min >= p.r_f {
        return Err(ck.fail(
            "planner.d_min",
            format!("d_min ({}) must be below r_f ({})", p.d_min, p.r_f),
        ));
    }
    ck.within("planner.explored_ratio", p.explored_ratio, 0.0, 1.0)?;
    if p.window == 0 || p.window > 1000 {
        return Err(ck.fail(
            "planner.window",
            format!("expected 1..=1000 cells, got {}", p.window),
        ));
    }
    if p.corridor_layers == 0 || p.corridor_layers > 10_000 {
        return Err(ck.fail(
            "planner.corridor_layers",
            format!("expected 1..=10000, got {}", p.corridor_layers),
        ));
    }
    ck.non_negative("planner.theta_inflation", p.theta_inflation)?;
    ck.positive("planner.v_max", p.v_max)?;
    ck.positive("planner.a_max", p.a_max)?;
    ck.positive("planner.j_max", p.j_max)?;
    ck.positive("planner.s_max", p.s_max)?;
    if !(p.c.is_finite() && p.c > 0.0 && p.c <= 1.0) {
        return Err(ck.fail("planner.c", format!("expected 0 < c <= 1, got {}", p.c)));
    }
    ck.positive("planner.sampling_s", p.sampling_s)?;
    ck.positive("planner.formation_rate", p.formation_rate)?;
    ck.within("planner.replan_hz", p.replan_hz, 0.01, 100.0)?;
    ck.within("planner.replan_brake_s", p.replan_brake_s, 0.0, 600.0)?;
    if !(1..=256).contains(&p.replan_stretch_rounds) {
        return Err(ck.fail(
            "planner.replan_stretch_rounds",
            format!("expected 1..=256, got {}", p.replan_stretch_rounds),
        ));
    }
    // Bounded work: the straight line from start to goal at the limits (each term a
    // lower bound on a phase of any trajectory) must fit the planned horizon.
    let mi = &spec.mission;
    let line = (mi.goal.0 - mi.start.0).hypot(mi.goal.1 - mi.start.1);
    let terms = [
        ("planner.v_max", line / p.v_max),
        ("planner.a_max", p.v_max / p.a_max),
        ("planner.j_max", p.a_max / p.j_max),
        ("planner.s_max", p.j_max / p.s_max),
    ];
    let least: f64 = terms.iter().map(|t| t.1).sum();
    if least > MAX_PLAN_S {
        let (field, _) =
            terms
                .iter()
                .copied()
                .fold(("planner.v_max", f64::NEG_INFINITY), |a, b| {
                    if b.1 > a.1 {
                        b
                    } else {
                        a
                    }
                });
        return Err(ck.fail(
            field,
            format!(
                "these limits make any trajectory from start to goal last at least {least:.3e} s \
                 (L/v_max + v_max/a_max + a_max/j_max + j_max/s_max along the straight line); \
                 at most {MAX_PLAN_S:.0e} s are planned"
            ),
        ));
    }
    Ok(())
}

pub(super) fn check_formation(ck: &Checker<'_>, spec: &WorldSpec) -> Result<Formation, WorldError> {
    let f = &spec.formation;
    if f.followers < 2 {
        return Err(ck.fail(
            "formation.followers",
            format!(
                "expected at least 2 followers (3 UAV nodes with the virtual leader), got {}",
                f.followers
            ),
        ));
    }
    if f.followers > 64 {
        return Err(ck.fail(
            "formation.followers",
            format!("at most 64 followers, got {}", f.followers),
        ));
    }
    ck.positive("formation.r_max", f.r_max)?;
    ck.positive("formation.safety_distance", f.safety_distance)?;
    // Two UAV bodies touch at twice their radius: a pair kept at a smaller safety distance
    // may collide (40 followers scattered with 0.5 m collided 2.2 s in).
    let body = spec.vehicles.uav.radius;
    if body.is_finite() && f.safety_distance < 2.0 * body {
        return Err(ck.fail(
            "formation.safety_distance",
            format!(
                "two UAV bodies (radius {body:.2} m, vehicles.uav.radius) touch closer than {:.2} m: expected a safety distance of at least that",
                2.0 * body
            ),
        ));
    }
    if let Some(edges) = &f.edges {
        for &(a, b) in edges {
            if a > f.followers || b > f.followers || a == b {
                return Err(ck.fail(
                    "formation.edges",
                    format!(
                        "edge ({a}, {b}) must join two different nodes in 0..={}",
                        f.followers
                    ),
                ));
            }
        }
    }

    if let ShapeSpec::Slots(slots) = &f.shape {
        if slots.len() != f.followers {
            return Err(ck.fail(
                "formation.shape",
                format!(
                    "expected one slot per follower ({}), got {}",
                    f.followers,
                    slots.len()
                ),
            ));
        }
        for (i, &(x, y)) in slots.iter().enumerate() {
            let r = x.hypot(y);
            if !(r.is_finite() && r > 0.0 && r <= f.r_max * (1.0 + 1e-9)) {
                return Err(ck.fail(
                    "formation.shape",
                    format!(
                        "slot {} at ({x}, {y}) must lie off the leader and within r_max = {} of it",
                        i + 1,
                        f.r_max
                    ),
                ));
            }
        }
    }
    let shaped =
        Formation::of_shape(&f.shape.shape(), f.followers, f.r_max).map_err(|e| match f.shape {
            ShapeSpec::Polygon => ck.fail("formation", e.to_string()),
            _ => ck.fail(
                "formation.shape",
                format!("{e}: no minimally rigid graph over these slots"),
            ),
        })?;
    let formation = match &f.edges {
        None => Ok(shaped),
        Some(edges) => Formation::new(shaped.slots, edges.clone()),
    }
    .map_err(|e| ck.fail("formation.edges", e.to_string()))?;
    if formation.min_follower_distance() < f.safety_distance {
        return Err(ck.fail(
            "formation.safety_distance",
            "UAVs are closer than the safety distance even at full size",
        ));
    }
    Ok(formation)
}

/// The obstacles: the explicit ones in file order, then the random forest; the start
/// and goal must lie outside all of them.
pub(super) fn obstacles(ck: &Checker<'_>, spec: &WorldSpec) -> Result<Vec<Obstacle>, WorldError> {
    let (m, mi) = (&spec.map, &spec.mission);
    let mut obstacles = Vec::new();
    for (i, c) in spec.obstacles.cylinders.iter().enumerate() {
        let field = format!("obstacles.cylinders[{i}]");
        ck.finite(&field, c.x)?;
        ck.finite(&field, c.y)?;
        ck.positive(&field, c.radius)?;
        ck.positive(&field, c.height)?;
        obstacles.push(Obstacle::Cylinder {
            center: [c.x, c.y],
            radius: c.radius,
            height: c.height,
        });
    }
    for (i, b) in spec.obstacles.boxes.iter().enumerate() {
        let field = format!("obstacles.boxes[{i}]");
        ck.finite(&field, b.x)?;
        ck.finite(&field, b.y)?;
        ck.positive(&field, b.half_x)?;
        ck.positive(&field, b.half_y)?;
        ck.finite(&field, b.yaw)?;
        ck.positive(&field, b.height)?;
        obstacles.push(Obstacle::Box {
            center: [b.x, b.y],
            half: [b.half_x, b.half_y],
            yaw: b.yaw,
            height: b.height,
        });
    }
    if let Some(r) = &spec.obstacles.random {
        ck.positive("obstacles.random.radius", r.radius.0)?;
        ck.positive("obstacles.random.radius", r.radius.1)?;
        ck.positive("obstacles.random.height", r.height.0)?;
        ck.positive("obstacles.random.height", r.height.1)?;
        ck.non_negative("obstacles.random.keep_clear", r.keep_clear)?;
        if r.radius.0 > r.radius.1 || r.height.0 > r.height.1 {
            return Err(ck.fail(
                "obstacles.random",
                "ranges must be written (min, max) with min <= max",
            ));
        }
        if r.count > 1_000_000 {
            return Err(ck.fail(
                "obstacles.random.count",
                format!("at most 1e6 obstacles, got {}", r.count),
            ));
        }
        obstacles.extend(random_forest(r, m.size, [mi.start, mi.goal]));
    }
    for (field, pt) in [("mission.start", mi.start), ("mission.goal", mi.goal)] {
        if let Some(o) = obstacles
            .iter()
            .find(|o| o.signed_distance([pt.0, pt.1]) <= 0.0)
        {
            let c = o.center();
            return Err(ck.fail(
                field,
                format!(
                    "({}, {}) lies inside the obstacle at ({:.2}, {:.2})",
                    pt.0, pt.1, c[0], c[1]
                ),
            ));
        }
    }
    Ok(obstacles)
}
