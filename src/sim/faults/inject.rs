//! The fault injector (`faults` of the world file) on the scheduler: it makes the faults
//! happen, as truth the formation does not see: motors and radio off (a UAV lost), motors
//! off with the radio on, a position sensor silent, a radio link between two UAVs down.
//! The [`super::fault_monitor::FaultMonitor`] finds them from what is heard.

use crate::sim::core::Stop;
use crate::sim::core::{Component, Rate};
use crate::sim::core::{FaultKind, FaultRecord, LinkDown, State, UavId};
use crate::world::{FaultSpec, WorldSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Makes the world's faults happen at their times (every physics tick, after the flight
/// controllers: a lost UAV's rotor commands are zeroed).
pub struct FaultInjector {
    /// Each fault with its UAV's id (and the other end's, for a link).
    faults: Vec<(FaultSpec, UavId, Option<UavId>)>,
    recorded: Vec<bool>,
}

impl FaultInjector {
    /// `members` the UAVs in slot order at the start (a fault's `uav` indexes them).
    pub fn new(faults: &[FaultSpec], members: &[UavId]) -> Self {
        let faults: Vec<(FaultSpec, UavId, Option<UavId>)> = faults
            .iter()
            .filter_map(|f| {
                let (uav, other) = match *f {
                    FaultSpec::UavLost { uav, .. }
                    | FaultSpec::MotorsOff { uav, .. }
                    | FaultSpec::SensorDropout { uav, .. } => (uav, None),
                    FaultSpec::LinkLost { a, b, .. } => (a, Some(b)),
                };
                let other = match other {
                    Some(b) => Some(*members.get(b)?),
                    None => None,
                };
                members.get(uav).map(|&id| (*f, id, other))
            })
            .collect();
        Self {
            recorded: vec![false; faults.len()],
            faults,
        }
    }
}

impl Component for FaultInjector {
    fn name(&self) -> &str {
        "fault injector"
    }

    fn rate(&self) -> Rate {
        Rate::EVERY_TICK
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        let t = state.time();
        for ((f, id, other), recorded) in self.faults.iter().zip(self.recorded.iter_mut()) {
            let (kind, at, active) = match *f {
                FaultSpec::UavLost { at, .. } => (FaultKind::UavLost, at, t >= at),
                FaultSpec::MotorsOff { at, .. } => (FaultKind::MotorsOff, at, t >= at),
                FaultSpec::SensorDropout { at, duration, .. } => {
                    (FaultKind::SensorDropout, at, t >= at && t < at + duration)
                }
                FaultSpec::LinkLost { at, .. } => (FaultKind::LinkLost, at, t >= at),
            };
            if let (FaultSpec::LinkLost { .. }, Some(b), true, false) =
                (f, other, active, *recorded)
            {
                link_down(state, *id, *b, t);
            }
            let Some(u) = state.uavs.get_mut(*id) else {
                continue;
            };
            match f {
                FaultSpec::UavLost { .. } if active => {
                    u.failed = true;
                    u.broadcasting = false;
                    u.rotors = [0.0; 4];
                }
                FaultSpec::MotorsOff { .. } if active => {
                    u.failed = true;
                    u.rotors = [0.0; 4];
                }
                FaultSpec::SensorDropout { .. } => u.sensor_dropout = active,
                _ => {}
            }
            if active && !*recorded {
                *recorded = true;
                state.faults.push(FaultRecord {
                    kind,
                    uav: id.0,
                    other: other.map(|b| b.0),
                    at: at.max(0.0),
                    detected_at: None,
                    recovery_s: None,
                });
            }
        }
        Ok(())
    }
}

/// Take the link between `a` and `b` down at `t`: each keeps what it last heard of the
/// other, as the other's offset from its slot.
fn link_down(state: &mut State, a: UavId, b: UavId, t: f64) {
    let heard = |id: UavId| match (state.uavs.get(id), state.slot_of(id)) {
        (Some(u), Some(s)) => [u.measured[0] - s[0], u.measured[1] - s[1]],
        _ => [0.0; 2],
    };
    let (a_heard, b_heard) = (heard(b), heard(a));
    state.links_down.push(LinkDown {
        a,
        b,
        since: t,
        a_heard,
        b_heard,
    });
}

/// The faults of a mission: the world's; with the disturbances on, `montecarlo.lose_uav` replaces its UAV
/// losses by one drawn from the mission seed (UAV and time in the window), and
/// `montecarlo.lose_link` its lost links by one (pair and time), and
/// `montecarlo.drop_sensor` its sensor dropouts by one (UAV and start).
pub fn faults_of(s: &WorldSpec, disturbed: bool, seed: u64) -> Vec<FaultSpec> {
    let Some(mc) = s.montecarlo.as_ref().filter(|_| disturbed) else {
        return s.faults.clone();
    };
    let n = s.formation.followers.max(1);
    let within = |rng: &mut ChaCha8Rng, (a, b): (f64, f64)| {
        if b > a {
            rng.random_range(a..b)
        } else {
            a
        }
    };
    let mut faults: Vec<FaultSpec> = s
        .faults
        .iter()
        .filter(|f| match f {
            FaultSpec::UavLost { .. } | FaultSpec::MotorsOff { .. } => mc.lose_uav.is_none(),
            FaultSpec::LinkLost { .. } => mc.lose_link.is_none(),
            FaultSpec::SensorDropout { .. } => mc.drop_sensor.is_none(),
        })
        .copied()
        .collect();
    if let Some(window) = mc.lose_uav {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ LOSS_SEED);
        let uav = rng.random_range(0..n);
        let at = within(&mut rng, window);
        faults.push(if mc.lose_uav_keeps_radio {
            FaultSpec::MotorsOff { uav, at }
        } else {
            FaultSpec::UavLost { uav, at }
        });
    }
    if let Some(window) = mc.lose_link.filter(|_| n >= 2) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ LINK_SEED);
        let a = rng.random_range(0..n);
        let b = (a + rng.random_range(1..n)) % n;
        let at = within(&mut rng, window);
        faults.push(FaultSpec::LinkLost { a, b, at });
    }
    if let Some((t0, t1, duration)) = mc.drop_sensor {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ DROPOUT_SEED);
        let uav = rng.random_range(0..n);
        let at = within(&mut rng, (t0, t1));
        faults.push(FaultSpec::SensorDropout { uav, at, duration });
    }
    faults
}

/// Mixed into the mission seed for a drawn sensor dropout.
const DROPOUT_SEED: u64 = 0x0d20_90a7;

/// Mixed into the mission seed for a drawn lost link.
const LINK_SEED: u64 = 0x1114_c0de;

/// Mixed into the mission seed for a drawn UAV loss.
const LOSS_SEED: u64 = 0x1055_0f0a7;
