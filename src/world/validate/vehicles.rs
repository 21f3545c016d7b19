//! Validation of the vehicles, their sensors, the simulation's rates and limits and the
//! range sensing.

use super::{Checker, MAX_CONTROL_STEPS, MAX_PHYSICS_STEPS, MAX_RAYS};
use crate::world::{StartSpec, WorldError, WorldSpec};

pub(super) fn check_vehicles(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let u = &spec.vehicles.uav;
    ck.positive("vehicles.uav.mass", u.mass)?;
    ck.positive("vehicles.uav.inertia", u.inertia.0)?;
    ck.positive("vehicles.uav.inertia", u.inertia.1)?;
    ck.positive("vehicles.uav.inertia", u.inertia.2)?;
    ck.positive("vehicles.uav.arm", u.arm)?;
    ck.positive("vehicles.uav.rotor_thrust_max", u.rotor_thrust_max)?;
    if 4.0 * u.rotor_thrust_max <= u.mass * skyguide_controllers::flight::GRAVITY {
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
pub(super) fn check_ugvs(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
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
        check_drive(ck, g, &f)?;
    }
    if ugvs.len() < 2 {
        return Ok(());
    }
    let c = &v.convoy;
    ck.positive("vehicles.convoy.spacing", c.spacing)?;
    ck.positive("vehicles.convoy.safety_distance", c.safety_distance)?;
    ck.within("vehicles.convoy.reassign_gain", c.reassign_gain, 0.0, 1.0)?;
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

pub(super) fn check_sensors(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let s = &spec.sensors;
    ck.non_negative("sensors.sigma_s", s.sigma_s)?;
    ck.non_negative("sensors.sigma_eps2", s.sigma_eps2)?;
    ck.within("sensors.beta", s.beta, 0.0, 0.999_999)?;
    ck.non_negative("sensors.filter_tau_s", s.filter_tau_s)?;
    Ok(())
}

pub(super) fn check_sim(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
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

pub(super) fn check_sensing(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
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
    if let crate::world::OccupancyModel::LogOdds {
        hit,
        miss,
        min,
        max,
    } = s.occupancy
    {
        ck.within("sensing.occupancy.hit", hit, 1e-3, 10.0)?;
        ck.within("sensing.occupancy.miss", miss, -10.0, -1e-3)?;
        ck.within("sensing.occupancy.min", min, -100.0, -1e-3)?;
        ck.within("sensing.occupancy.max", max, hit.min(100.0), 100.0)?;
    }
    ck.within("sensing.safety_horizon_s", s.safety_horizon_s, 0.1, 60.0)?;
    ck.within(
        "sensing.safety_reach_stops",
        s.safety_reach_stops,
        1.0,
        10.0,
    )?;
    ck.within("sensing.safety_margin_m", s.safety_margin_m, 0.0, 100.0)?;
    ck.within("sensing.horizon_m", s.horizon_m, 1.0, 1.0e6)?;
    Ok(())
}

/// One UGV's `drive` and `wheels` sections (`f` names a field of that UGV).
fn check_drive(
    ck: &Checker<'_>,
    g: &crate::world::UgvSpec,
    f: &dyn Fn(&str) -> String,
) -> Result<(), WorldError> {
    let d = &g.drive;
    for (name, v) in [
        ("drive.kp", d.kp),
        ("drive.k_steer", d.k_steer),
        ("drive.max_reverse", d.max_reverse),
        ("drive.park_enter_m", d.park_enter_m),
        ("drive.speed_gain", d.speed_gain),
        ("drive.accel_max", d.accel_max),
        ("wheels.suspension_stiffness", g.wheels.suspension_stiffness),
        ("wheels.friction_slip", g.wheels.friction_slip),
        (
            "wheels.side_friction_stiffness",
            g.wheels.side_friction_stiffness,
        ),
        ("wheels.rest_length", g.wheels.rest_length),
        ("wheels.radius", g.wheels.radius),
    ] {
        ck.positive(&f(name), v)?;
    }
    for (name, v) in [
        ("drive.ki", d.ki),
        ("drive.kd", d.kd),
        ("drive.i_max", d.i_max),
        ("drive.error_tau", d.error_tau),
        ("drive.lookahead_s", d.lookahead_s),
        ("drive.lookahead_m", d.lookahead_m),
        ("drive.hold_brake", d.hold_brake),
        ("drive.wreck_clear_m", d.wreck_clear_m),
        ("drive.wreck_ahead_m", d.wreck_ahead_m),
        ("drive.wreck_push", d.wreck_push),
        ("drive.wreck_avoid_m", d.wreck_avoid_m),
        ("drive.spacing_push", d.spacing_push),
        ("drive.in_line_closing", d.in_line_closing),
        ("drive.guard_horizon_s", d.guard_horizon_s),
        ("drive.guard_back_s", d.guard_back_s),
        ("drive.guard_margin_m", d.guard_margin_m),
        ("drive.obstacle_sense_m", d.obstacle_sense_m),
        ("drive.obstacle_avoid_m", d.obstacle_avoid_m),
        ("wheels.suspension_damping", g.wheels.suspension_damping),
    ] {
        ck.non_negative(&f(name), v)?;
    }
    if !(0.0..=90.0).contains(&d.in_line_deg) {
        return Err(ck.fail(
            &f("drive.in_line_deg"),
            format!("expected 0 to 90 degrees, got {}", d.in_line_deg),
        ));
    }
    if d.park_exit_m < d.park_enter_m {
        return Err(ck.fail(
            &f("drive.park_exit_m"),
            format!(
                "expected at least park_enter_m ({}), got {}",
                d.park_enter_m, d.park_exit_m
            ),
        ));
    }
    Ok(())
}
