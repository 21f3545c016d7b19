//! Faults on the scheduler (`faults` of the world file): the [`FaultInjector`] makes them
//! happen (truth the formation does not see: motors and radio off, a sensor silent), and
//! the [`FaultMonitor`] finds a lost UAV from what the others hear (its broadcasts
//! stop) and rebuilds the formation on the survivors (`skyguide_controllers::reconfigure`:
//! a regular polygon of n − 1, Hungarian slot assignment, a Henneberg graph); the
//! control component then rebuilds its law for the new graph.

use super::outcome::{Failure, Stop};
use super::scheduler::{Component, Rate};
use super::state::{FaultRecord, State, UavId};
use crate::world::FaultSpec;
use skyguide_controllers::flight::GRAVITY;
use skyguide_controllers::reconfigure::{reconfigure, SlotRule};
use skyguide_controllers::{rotate, V2};
use std::collections::VecDeque;

/// Silence (s) after which a member is declared lost.
pub const DETECT_SILENCE_S: f64 = 0.3;
/// Window (s) of the pre-fault mean slot error, and of the moving mean after detection.
const PRE_FAULT_S: f64 = 10.0;
const RECOVERY_MEAN_S: f64 = 1.0;
/// Recovered: the moving mean error within this factor of the pre-fault mean.
const RECOVERED_WITHIN: f64 = 1.1;

/// Makes the world's faults happen at their times (every physics tick, after the flight
/// controllers: a lost UAV's rotor commands are zeroed).
pub struct FaultInjector {
    faults: Vec<(FaultSpec, UavId)>,
    recorded: Vec<bool>,
}

impl FaultInjector {
    /// `members` the UAVs in slot order at the start (a fault's `uav` indexes them).
    pub fn new(faults: &[FaultSpec], members: &[UavId]) -> Self {
        let faults: Vec<(FaultSpec, UavId)> = faults
            .iter()
            .filter_map(|f| {
                let uav = match *f {
                    FaultSpec::UavLost { uav, .. } | FaultSpec::SensorDropout { uav, .. } => uav,
                };
                members.get(uav).map(|&id| (*f, id))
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
        for ((f, id), recorded) in self.faults.iter().zip(self.recorded.iter_mut()) {
            let (kind, at, active) = match *f {
                FaultSpec::UavLost { at, .. } => ("uav_lost", at, t >= at),
                FaultSpec::SensorDropout { at, duration, .. } => {
                    ("sensor_dropout", at, t >= at && t < at + duration)
                }
            };
            let Some(u) = state.uavs.get_mut(*id) else {
                continue;
            };
            match f {
                FaultSpec::UavLost { .. } if active => {
                    u.failed = true;
                    u.broadcasting = false;
                    u.rotors = [0.0; 4];
                }
                FaultSpec::SensorDropout { .. } => u.sensor_dropout = active,
                FaultSpec::UavLost { .. } => {}
            }
            if active && !*recorded {
                *recorded = true;
                state.faults.push(FaultRecord {
                    kind,
                    uav: id.0,
                    at: at.max(0.0),
                    detected_at: None,
                    recovery_s: None,
                });
            }
        }
        Ok(())
    }
}

/// Finds members that stopped broadcasting and rebuilds the formation without them; then
/// times the recovery of the formation error.
pub struct FaultMonitor {
    rate: Rate,
    /// Per UAV id: when it was last heard, and its last two broadcasts (t, position).
    heard: Vec<f64>,
    broadcasts: Vec<[(f64, V2); 2]>,
    /// Flight altitude (m): the height a lost UAV falls from.
    altitude: f64,
    /// (t, mean slot error over the members) at the control rate.
    errors: VecDeque<(f64, f64)>,
    /// Detections whose recovery is still being timed: (record index, pre-fault mean).
    pending: Vec<(usize, f64)>,
}

impl FaultMonitor {
    pub fn new(rate: Rate, altitude: f64) -> Self {
        Self {
            rate,
            heard: Vec::new(),
            broadcasts: Vec::new(),
            altitude,
            errors: VecDeque::new(),
            pending: Vec::new(),
        }
    }

    fn mean_error(&self, from: f64, to: f64) -> Option<f64> {
        let (sum, n) = self
            .errors
            .iter()
            .filter(|(t, _)| *t >= from && *t <= to)
            .fold((0.0, 0usize), |(s, n), (_, e)| (s + e, n + 1));
        (n > 0).then(|| sum / n as f64)
    }

    /// Rebuild the formation without `lost` from the survivors' broadcast positions.
    fn rebuild(&mut self, state: &mut State, lost: UavId) -> Result<(), Stop> {
        let f = &state.formation;
        let Some(node) = f.members.iter().position(|&m| m == lost).map(|i| i + 1) else {
            return Ok(());
        };
        let r = state.reference.now;
        let scale = r.scale.max(1e-6);
        let survivors: Vec<UavId> = f.members.iter().copied().filter(|&m| m != lost).collect();
        let positions: Vec<V2> = survivors
            .iter()
            .filter_map(|&id| state.uavs.get(id))
            .map(|u| {
                // In the template frame: Rot(−ψ)(p − p_L)/F_r.
                let q = rotate(
                    [u.measured[0] - r.leader[0], u.measured[1] - r.leader[1]],
                    -r.heading,
                );
                [q[0] / scale, q[1] / scale]
            })
            .collect();
        let re = reconfigure(&f.template, node, &positions, SlotRule::RegularPolygon)
            .map_err(|e| Failure::Reconfiguration(e.to_string()))?;
        let mut members = vec![lost; survivors.len()];
        for (k, &n) in re.node_of.iter().enumerate() {
            if let (Some(m), Some(&id)) = (members.get_mut(n - 1), survivors.get(k)) {
                *m = id;
            }
        }
        let fs = &mut state.formation;
        fs.template = re.formation;
        fs.members = members;
        fs.version += 1;
        Ok(())
    }
}

impl Component for FaultMonitor {
    fn name(&self) -> &str {
        "fault monitor"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        let t = state.time();
        let d = &state.derived;
        if !d.errors.is_empty() {
            let mean =
                d.errors.iter().map(|e| e[0].hypot(e[1])).sum::<f64>() / d.errors.len() as f64;
            self.errors.push_back((t, mean));
        }
        while self
            .errors
            .front()
            .is_some_and(|(s, _)| *s < t - 2.0 * PRE_FAULT_S)
        {
            self.errors.pop_front();
        }
        if self.heard.len() < state.uavs.len() {
            self.heard.resize(state.uavs.len(), t);
        }
        if self.broadcasts.len() < state.uavs.len() {
            self.broadcasts.resize(state.uavs.len(), [(t, [0.0; 2]); 2]);
        }
        for (id, u) in state.uavs.iter() {
            if u.broadcasting {
                if let Some(h) = self.heard.get_mut(id.0 as usize) {
                    *h = t;
                }
                if let Some(b) = self.broadcasts.get_mut(id.0 as usize) {
                    *b = [b[1], (t, u.measured)];
                }
            }
        }
        let silent: Vec<(UavId, f64)> = state
            .formation
            .members
            .iter()
            .filter_map(|&id| self.heard.get(id.0 as usize).map(|&h| (id, h)))
            .filter(|(_, h)| t - h >= DETECT_SILENCE_S)
            .collect();
        for (id, last_heard) in silent {
            self.rebuild(state, id)?;
            // It fell from the flight altitude when it went silent, carrying its velocity.
            if let Some([(t0, p0), (t1, p1)]) = self.broadcasts.get(id.0 as usize).copied() {
                let v = if t1 > t0 {
                    [(p1[0] - p0[0]) / (t1 - t0), (p1[1] - p0[1]) / (t1 - t0)]
                } else {
                    [0.0; 2]
                };
                let fall = (2.0 * self.altitude.max(0.0) / GRAVITY).sqrt();
                state
                    .wrecks
                    .push([p1[0] + v[0] * fall, p1[1] + v[1] * fall]);
            }
            let pre = self.mean_error(last_heard - PRE_FAULT_S, last_heard);
            if let Some(k) = state
                .faults
                .iter()
                .position(|f| f.uav == id.0 && f.kind == "uav_lost" && f.detected_at.is_none())
            {
                if let Some(rec) = state.faults.get_mut(k) {
                    rec.detected_at = Some(t);
                }
                if let Some(pre) = pre {
                    self.pending.push((k, pre));
                }
            }
        }
        let moving = self.mean_error(t - RECOVERY_MEAN_S, t);
        self.pending.retain(|&(k, pre)| {
            let Some(rec) = state.faults.get_mut(k) else {
                return false;
            };
            let Some(at) = rec.detected_at else {
                return false;
            };
            let recovered =
                t - at >= RECOVERY_MEAN_S && moving.is_some_and(|m| m <= RECOVERED_WITHIN * pre);
            if recovered {
                rec.recovery_s = Some(t - at);
            }
            !recovered
        });
        Ok(())
    }
}
