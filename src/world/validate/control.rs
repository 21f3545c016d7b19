//! Validation of the control laws' sections, the Monte-Carlo disturbances and the faults.

use super::Checker;
use crate::world::{FaultSpec, WorldError, WorldSpec};

pub(super) fn check_control(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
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
    for (law, k, r, b) in [
        ("rgc", c.rgc.k_acquire, c.rgc.acquire_radius, c.rgc.barrier),
        (
            "rgc_distributed",
            c.rgc_distributed.k_acquire,
            c.rgc_distributed.acquire_radius,
            c.rgc_distributed.barrier,
        ),
    ] {
        ck.non_negative(&format!("control.{law}.k_acquire"), k)?;
        ck.positive(&format!("control.{law}.acquire_radius"), r)?;
        ck.non_negative(&format!("control.{law}.barrier"), b)?;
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

pub(super) fn check_montecarlo(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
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

pub(super) fn check_faults(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    check_fault_monitor(ck, spec)?;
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

/// The `fault_monitor` section.
fn check_fault_monitor(ck: &Checker<'_>, spec: &WorldSpec) -> Result<(), WorldError> {
    let m = &spec.fault_monitor;
    ck.within("fault_monitor.silence_s", m.silence_s, 1e-3, 60.0)?;
    ck.positive("fault_monitor.diverge_altitude_m", m.diverge_altitude_m)?;
    ck.positive("fault_monitor.diverge_rate", m.diverge_rate)?;
    ck.non_negative("fault_monitor.diverge_s", m.diverge_s)?;
    if !(1..=3600).contains(&m.polygon_turns) {
        return Err(ck.fail(
            "fault_monitor.polygon_turns",
            format!("expected 1 to 3600 rotations, got {}", m.polygon_turns),
        ));
    }
    ck.positive("fault_monitor.pre_fault_s", m.pre_fault_s)?;
    ck.positive("fault_monitor.recovery_mean_s", m.recovery_mean_s)?;
    ck.within(
        "fault_monitor.recovered_within",
        m.recovered_within,
        1.0,
        100.0,
    )?;
    Ok(())
}
