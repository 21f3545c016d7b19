//! Validation of a [`WorldSpec`] into a [`World`]: ranges, finiteness, feasibility of the
//! start and goal, and the drawing of the seeded random forest.

use super::{FaultSpec, Obstacle, StartSpec, World, WorldError, WorldSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skyguide_controllers::graph::Formation;
use std::path::Path;

/// Longest straight-line trajectory the limits may imply (s); the fit refuses one of more
/// than `traj::MAX_DURATION_S`.
pub const MAX_PLAN_S: f64 = 1.0e5;
/// Most physics steps and control steps (metrics samples) a mission may take.
pub const MAX_PHYSICS_STEPS: f64 = 2.0e8;
pub const MAX_CONTROL_STEPS: f64 = 2.0e6;
/// Most rays the range sensors of a mission may cast (all UAVs, the whole time limit).
pub const MAX_RAYS: f64 = 5.0e9;

/// Collects the first problem found, with the line of the offending field.
struct Checker<'a> {
    path: &'a Path,
    src: &'a str,
}

impl Checker<'_> {
    fn fail(&self, field: &str, msg: impl Into<String>) -> WorldError {
        WorldError::Invalid {
            path: self.path.to_path_buf(),
            line: locate(self.src, field),
            field: field.to_string(),
            msg: msg.into(),
        }
    }

    fn positive(&self, field: &str, v: f64) -> Result<(), WorldError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.fail(field, format!("expected a finite number > 0, got {v}")))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<(), WorldError> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.fail(field, format!("expected a finite number >= 0, got {v}")))
        }
    }

    fn finite(&self, field: &str, v: f64) -> Result<(), WorldError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.fail(field, format!("expected a finite number, got {v}")))
        }
    }

    fn within(&self, field: &str, v: f64, lo: f64, hi: f64) -> Result<(), WorldError> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(self.fail(field, format!("expected a number in [{lo}, {hi}], got {v}")))
        }
    }

    fn inside_map(&self, field: &str, p: (f64, f64), size: (f64, f64)) -> Result<(), WorldError> {
        self.finite(field, p.0)?;
        self.finite(field, p.1)?;
        if p.0 < 0.0 || p.1 < 0.0 || p.0 > size.0 || p.1 > size.1 {
            return Err(self.fail(
                field,
                format!(
                    "({}, {}) is outside the map [0, {}] x [0, {}]",
                    p.0, p.1, size.0, size.1
                ),
            ));
        }
        Ok(())
    }
}

/// Line (1-based) of the field named by a dotted path such as `planner.k`: each
/// component is searched as `name:` after the previous one. Falls back to line 1.
pub(crate) fn locate(src: &str, dotted: &str) -> usize {
    let mut pos = 0usize;
    for part in dotted.split('.') {
        let name = part.split('[').next().unwrap_or(part);
        let mut found = None;
        let mut from = pos;
        while let Some(off) = src.get(from..).and_then(|s| s.find(name)) {
            let at = from + off;
            let before_ok = at == 0
                || !src[..at]
                    .chars()
                    .next_back()
                    .is_some_and(|c| c.is_alphanumeric() || c == '_');
            let after = src[at + name.len()..].trim_start();
            if before_ok && after.starts_with(':') {
                found = Some(at);
                break;
            }
            from = at + name.len();
        }
        match found {
            Some(at) => pos = at,
            None => break,
        }
    }
    src[..pos.min(src.len())].matches('\n').count() + 1
}

pub(super) fn validate(spec: WorldSpec, path: &Path, src: &str) -> Result<World, WorldError> {
    let ck = Checker { path, src };
    check_map(&ck, &spec)?;
    check_mission(&ck, &spec)?;
    check_planner(&ck, &spec)?;
    let formation = check_formation(&ck, &spec)?;
    check_vehicles(&ck, &spec)?;
    check_sensors(&ck, &spec)?;
    check_sim(&ck, &spec)?;
    check_sensing(&ck, &spec)?;
    check_control(&ck, &spec)?;
    check_montecarlo(&ck, &spec)?;
    check_faults(&ck, &spec)?;
    let obstacles = obstacles(&ck, &spec)?;
    Ok(World {
        source: path.to_path_buf(),
        spec,
        obstacles,
        formation,
    })
}

fn check_map(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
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

fn check_mission(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let m = &spec.map;
    let mi = &spec.mission;
    ck.inside_map("mission.start", mi.start, m.size)?;
    ck.inside_map("mission.goal", mi.goal, m.size)?;
    ck.positive("mission.altitude", mi.altitude)?;
    ck.positive("mission.goal_tolerance", mi.goal_tolerance)?;
    Ok(())
}

fn check_planner(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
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

fn check_formation(ck: &Checker<'_>, spec: &WorldSpec) -> Result<Formation, WorldError> {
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

    let formation = match &f.edges {
        None => Formation::regular_polygon(f.followers, f.r_max),
        Some(edges) => Formation::regular_polygon(f.followers, f.r_max)
            .and_then(|t| Formation::new(t.slots, edges.clone())),
    }
    .map_err(|e| {
        ck.fail(
            if f.edges.is_some() {
                "formation.edges"
            } else {
                "formation"
            },
            e.to_string(),
        )
    })?;
    if formation.min_follower_distance() < f.safety_distance {
        return Err(ck.fail(
            "formation.safety_distance",
            "UAVs are closer than the safety distance even at full size",
        ));
    }
    Ok(formation)
}

fn check_vehicles(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let u = &spec.vehicles.uav;
    ck.positive("vehicles.uav.mass", u.mass)?;
    ck.positive("vehicles.uav.inertia", u.inertia.0)?;
    ck.positive("vehicles.uav.inertia", u.inertia.1)?;
    ck.positive("vehicles.uav.inertia", u.inertia.2)?;
    ck.positive("vehicles.uav.arm", u.arm)?;
    ck.positive("vehicles.uav.rotor_thrust_max", u.rotor_thrust_max)?;
    if 4.0 * u.rotor_thrust_max <= u.mass * 9.81 {
        return Err(ck.fail(
            "vehicles.uav.rotor_thrust_max",
            "four rotors cannot lift the UAV's weight",
        ));
    }
    ck.non_negative("vehicles.uav.drag_coefficient", u.drag_coefficient)?;
    ck.positive("vehicles.uav.motor_tau", u.motor_tau)?;
    ck.non_negative("vehicles.uav.rotor_inertia", u.rotor_inertia)?;
    ck.positive("vehicles.uav.radius", u.radius)?;
    check_ugvs(ck, spec)
}

/// The UGVs (`vehicles.ugv`, or 1 to 4 in `vehicles.ugvs`) and their convoy: the
/// convoy's neighbours keep the safety distance with room for two chassis, it fits inside
/// the formation at full size, and at its smallest it leaves the UGVs clearance within
/// the planner's d_min of the formation centre's path.
fn check_ugvs(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    use skyguide_controllers::convoy::{Convoy, MAX_UGVS, SPACING_MARGIN};
    let v = &spec.vehicles;
    let ugvs = v.ugv_specs();
    if ugvs.len() > MAX_UGVS {
        return Err(ck.fail(
            "vehicles.ugvs",
            format!("expected 1 to {MAX_UGVS} UGVs, got {}", ugvs.len()),
        ));
    }
    for (i, g) in ugvs.iter().enumerate() {
        let f = |name: &str| match v.ugvs.is_empty() {
            false => format!("vehicles.ugvs[{i}].{name}"),
            true => format!("vehicles.ugv.{name}"),
        };
        ck.positive(&f("mass"), g.mass)?;
        ck.positive(&f("length"), g.length)?;
        ck.positive(&f("width"), g.width)?;
        ck.positive(&f("max_speed"), g.max_speed)?;
        ck.positive(&f("max_steer"), g.max_steer)?;
    }
    if ugvs.len() < 2 {
        return Ok(());
    }
    let c = &v.convoy;
    ck.positive("vehicles.convoy.spacing", c.spacing)?;
    ck.positive("vehicles.convoy.safety_distance", c.safety_distance)?;
    let body = ugvs.iter().map(|g| g.body_radius()).fold(0.0, f64::max);
    if c.safety_distance < 2.0 * body {
        return Err(ck.fail(
            "vehicles.convoy.safety_distance",
            format!(
                "two UGV chassis (radius {body:.2} m) overlap closer than {:.2} m: expected a safety distance of at least that",
                2.0 * body
            ),
        ));
    }
    let convoy = Convoy::new(ugvs.len(), c.spacing, c.safety_distance);
    if c.spacing <= SPACING_MARGIN * c.safety_distance {
        return Err(ck.fail(
            "vehicles.convoy.spacing",
            format!(
                "expected a spacing above {SPACING_MARGIN} x the safety distance ({:.2} m), got {}",
                SPACING_MARGIN * c.safety_distance,
                c.spacing
            ),
        ));
    }
    let r_max = spec.formation.r_max;
    if convoy.radius_full() + body >= r_max {
        return Err(ck.fail(
            "vehicles.convoy.spacing",
            format!(
                "the convoy ({:.2} m from the centre plus the chassis) does not fit inside the formation (r_max {r_max}): expected a smaller spacing",
                convoy.radius_full() + body
            ),
        ));
    }
    let footprint = convoy.footprint_min(body) + CONVOY_CLEARANCE_M;
    if spec.planner.d_min < footprint {
        return Err(ck.fail(
            "planner.d_min",
            format!(
                "the convoy at its smallest covers {:.2} m about the formation centre, and its UGVs keep {CONVOY_CLEARANCE_M} m from obstacles: expected d_min >= {footprint:.2}, got {} (or a smaller vehicles.convoy.safety_distance, or fewer UGVs)",
                convoy.footprint_min(body),
                spec.planner.d_min
            ),
        ));
    }
    Ok(())
}

/// Clearance the convoy's UGVs keep from obstacles at its smallest (m).
const CONVOY_CLEARANCE_M: f64 = 0.5;

fn check_sensors(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let s = &spec.sensors;
    ck.non_negative("sensors.sigma_s", s.sigma_s)?;
    ck.non_negative("sensors.sigma_eps2", s.sigma_eps2)?;
    ck.within("sensors.beta", s.beta, 0.0, 0.999_999)?;
    ck.non_negative("sensors.filter_tau_s", s.filter_tau_s)?;
    Ok(())
}

fn check_sim(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let sim = &spec.sim;
    if sim.physics_hz < 100 || sim.physics_hz > 20_000 {
        return Err(ck.fail(
            "sim.physics_hz",
            format!("expected 100..=20000 Hz, got {}", sim.physics_hz),
        ));
    }
    for (field, hz) in [
        ("sim.control_hz", sim.control_hz),
        ("sim.sensor_hz", sim.sensor_hz),
        ("sim.log_hz", sim.log_hz),
    ] {
        if hz == 0 || !sim.physics_hz.is_multiple_of(hz) {
            return Err(ck.fail(
                field,
                format!(
                    "expected a divisor of physics_hz ({}), got {hz}",
                    sim.physics_hz
                ),
            ));
        }
    }
    ck.positive("sim.time_limit", sim.time_limit)?;
    match sim.start {
        StartSpec::Slots { jitter } => ck.within("sim.start.jitter", jitter, 0.0, 1.0)?,
        StartSpec::Scattered { spread, altitude } => {
            ck.within("sim.start.spread", spread, 1.5, 50.0)?;
            ck.within(
                "sim.start.altitude",
                altitude,
                0.0,
                (spec.mission.altitude - 1.0).max(0.0),
            )?;
        }
    }
    let steps = sim.time_limit * f64::from(sim.physics_hz);
    let samples = sim.time_limit * f64::from(sim.control_hz);
    if steps > MAX_PHYSICS_STEPS || samples > MAX_CONTROL_STEPS {
        return Err(ck.fail(
            "sim.time_limit",
            format!(
                "{} s would allow {steps:.3e} physics steps and {samples:.3e} control steps; \
                 at most {MAX_PHYSICS_STEPS:.0e} and {MAX_CONTROL_STEPS:.0e} are simulated",
                sim.time_limit
            ),
        ));
    }
    Ok(())
}

fn check_sensing(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let Some(s) = &spec.sensing else {
        return Ok(());
    };
    ck.within("sensing.range", s.range, 0.5, 1000.0)?;
    if s.rays < 4 || s.rays > 100_000 {
        return Err(ck.fail(
            "sensing.rays",
            format!("expected 4..=100000 rays per ring, got {}", s.rays),
        ));
    }
    let physics = spec.sim.physics_hz;
    for (field, hz) in [
        ("sensing.rate_hz", s.rate_hz),
        ("sensing.safety_hz", s.safety_hz),
    ] {
        if hz == 0 || !physics.is_multiple_of(hz) {
            return Err(ck.fail(
                field,
                format!("expected a divisor of sim.physics_hz ({physics}), got {hz}"),
            ));
        }
    }
    if s.elevations_deg.is_empty() || s.elevations_deg.len() > 64 {
        return Err(ck.fail(
            "sensing.elevations_deg",
            format!("expected 1 to 64 rings, got {}", s.elevations_deg.len()),
        ));
    }
    for &e in &s.elevations_deg {
        ck.within("sensing.elevations_deg", e, -80.0, 80.0)?;
    }
    let scans = spec.sim.time_limit * f64::from(s.rate_hz);
    let rays = scans * (s.rays * s.elevations_deg.len()) as f64 * spec.formation.followers as f64;
    if rays > MAX_RAYS {
        return Err(ck.fail(
            "sensing.rays",
            format!(
                "{} rays per ring in {} rings at {} Hz for {} s would cast {rays:.3e} rays; \
                 at most {MAX_RAYS:.0e} are cast in a mission",
                s.rays,
                s.elevations_deg.len(),
                s.rate_hz,
                spec.sim.time_limit
            ),
        ));
    }
    ck.within("sensing.range_noise", s.range_noise, 0.0, 0.5 * s.range)?;
    ck.within("sensing.dropout", s.dropout, 0.0, 0.99)?;
    ck.within("sensing.safety_horizon_s", s.safety_horizon_s, 0.1, 60.0)?;
    ck.within("sensing.horizon_m", s.horizon_m, 1.0, 1.0e6)?;
    Ok(())
}

fn check_control(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let c = &spec.control;
    if c.law.trim().is_empty() {
        return Err(ck.fail("control.law", "expected the name of a formation law"));
    }
    ck.positive("control.rgc.k_v", c.rgc.k_v)?;
    ck.non_negative("control.rgc.k_heading", c.rgc.k_heading)?;
    ck.positive("control.rgc_distributed.k_v", c.rgc_distributed.k_v)?;
    ck.non_negative(
        "control.rgc_distributed.k_heading",
        c.rgc_distributed.k_heading,
    )?;
    for (law, k, r) in [
        ("rgc", c.rgc.k_acquire, c.rgc.acquire_radius),
        (
            "rgc_distributed",
            c.rgc_distributed.k_acquire,
            c.rgc_distributed.acquire_radius,
        ),
    ] {
        ck.non_negative(&format!("control.{law}.k_acquire"), k)?;
        ck.positive(&format!("control.{law}.acquire_radius"), r)?;
    }
    let a = &c.apf;
    ck.positive("control.apf.k_att", a.k_att)?;
    ck.positive("control.apf.e_max", a.e_max)?;
    ck.non_negative("control.apf.k_rep", a.k_rep)?;
    ck.positive("control.apf.rho", a.rho)?;
    ck.non_negative("control.apf.k_obs", a.k_obs)?;
    ck.positive("control.apf.rho_obs", a.rho_obs)?;
    let q = &c.apf_pairwise;
    ck.positive("control.apf_pairwise.k_d", q.k_d)?;
    ck.non_negative("control.apf_pairwise.k_c", q.k_c)?;
    ck.non_negative("control.apf_pairwise.k_rep", q.k_rep)?;
    ck.positive("control.apf_pairwise.rho", q.rho)?;
    ck.non_negative("control.apf_pairwise.k_obs", q.k_obs)?;
    ck.positive("control.apf_pairwise.rho_obs", q.rho_obs)?;
    Ok(())
}

fn check_montecarlo(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    if let Some(mc) = &spec.montecarlo {
        ck.within(
            "montecarlo.mass_perturbation",
            mc.mass_perturbation,
            0.0,
            0.9,
        )?;
        if mc.regenerate_forest && spec.obstacles.random.is_none() {
            return Err(ck.fail(
                "montecarlo.regenerate_forest",
                "needs an `obstacles.random` forest to redraw",
            ));
        }
        if let Some(w) = &mc.wind {
            ck.finite("montecarlo.wind.mean", w.mean.0)?;
            ck.finite("montecarlo.wind.mean", w.mean.1)?;
            ck.non_negative("montecarlo.wind.gust_std", w.gust_std)?;
            ck.positive("montecarlo.wind.gust_tau", w.gust_tau)?;
            ck.non_negative("montecarlo.wind.drag", w.drag)?;
        }
    }
    Ok(())
}

/// The obstacles: the explicit ones in file order, then the random forest; the start
/// and goal must lie outside all of them.
fn obstacles(ck: &Checker<'_>, spec: &WorldSpec) -> Result<Vec<Obstacle>, WorldError> {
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

/// Draw the seeded random forest: uniform positions and sizes, rejection around
/// start and goal. Deterministic for a given spec.
pub fn random_forest(
    r: &super::RandomForestSpec,
    size: (f64, f64),
    keep: [(f64, f64); 2],
) -> Vec<Obstacle> {
    let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
    let mut out = Vec::with_capacity(r.count);
    let mut attempts = 0usize;
    while out.len() < r.count && attempts < r.count.saturating_mul(100).max(100) {
        attempts += 1;
        let x = rng.random_range(0.0..=size.0);
        let y = rng.random_range(0.0..=size.1);
        let radius = rng.random_range(r.radius.0..=r.radius.1);
        let height = rng.random_range(r.height.0..=r.height.1);
        let clear = keep
            .iter()
            .all(|k| (x - k.0).hypot(y - k.1) - radius >= r.keep_clear);
        if clear {
            out.push(Obstacle::Cylinder {
                center: [x, y],
                radius,
                height,
            });
        }
    }
    out
}

fn check_faults(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let n = spec.formation.followers;
    if let Some((a, b)) = spec.montecarlo.as_ref().and_then(|m| m.lose_uav) {
        ck.within("montecarlo.lose_uav", a, 0.0, spec.sim.time_limit)?;
        ck.within("montecarlo.lose_uav", b, a, spec.sim.time_limit)?;
    }
    if let Some((a, b, d)) = spec.montecarlo.as_ref().and_then(|m| m.drop_sensor) {
        ck.within("montecarlo.drop_sensor", a, 0.0, spec.sim.time_limit)?;
        ck.within("montecarlo.drop_sensor", b, a, spec.sim.time_limit)?;
        ck.within("montecarlo.drop_sensor", d, 1e-3, spec.sim.time_limit)?;
    }
    if let Some((a, b)) = spec.montecarlo.as_ref().and_then(|m| m.lose_link) {
        ck.within("montecarlo.lose_link", a, 0.0, spec.sim.time_limit)?;
        ck.within("montecarlo.lose_link", b, a, spec.sim.time_limit)?;
        if n < 3 {
            return Err(ck.fail(
                "montecarlo.lose_link",
                "a lost link leaves two UAVs no rigid graph: expected 3 followers or more",
            ));
        }
    }
    let mut lost = std::collections::BTreeSet::new();
    let index = |field: &str, uav: usize| {
        if uav >= n {
            Err(ck.fail(
                field,
                format!("expected a UAV index below the {n} followers, got {uav}"),
            ))
        } else {
            Ok(())
        }
    };
    for f in &spec.faults {
        let at = match *f {
            FaultSpec::UavLost { uav, at } | FaultSpec::MotorsOff { uav, at } => {
                index("faults.uav", uav)?;
                if !lost.insert(uav) {
                    return Err(ck.fail("faults.uav", format!("UAV {uav} is lost twice")));
                }
                at
            }
            FaultSpec::SensorDropout { uav, at, duration } => {
                index("faults.uav", uav)?;
                ck.within("faults.duration", duration, 1e-3, spec.sim.time_limit)?;
                at
            }
            FaultSpec::LinkLost { a, b, at } => {
                index("faults.a", a)?;
                index("faults.b", b)?;
                if a == b {
                    return Err(ck.fail(
                        "faults.b",
                        format!("a link joins two UAVs: expected b other than a ({a})"),
                    ));
                }
                if n < 3 {
                    return Err(ck.fail(
                        "faults",
                        "a lost link leaves two UAVs no rigid graph: expected 3 followers or more",
                    ));
                }
                at
            }
        };
        ck.within("faults.at", at, 0.0, spec.sim.time_limit)?;
    }
    let drawn = usize::from(
        spec.montecarlo
            .as_ref()
            .is_some_and(|m| m.lose_uav.is_some()),
    );
    if n.saturating_sub(lost.len().max(drawn)) < 2 {
        return Err(ck.fail(
            "faults",
            format!(
                "{} of {n} UAVs lost: a formation needs two survivors",
                lost.len()
            ),
        ));
    }
    Ok(())
}
