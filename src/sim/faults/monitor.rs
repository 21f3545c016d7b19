//! The fault monitor (the ground station): it finds faults from what the UAVs broadcast,
//! never from the simulator's truth, and rebuilds the formation around them.
//! - A member silent for `fault_monitor.silence_s` is lost. So is one whose broadcast
//!   altitude runs away from its commanded altitude (`diverge_altitude_m` off and moving
//!   further off at `diverge_rate` or faster, for `diverge_s`): a UAV falling while its
//!   radio still works. The formation is rebuilt on the survivors
//!   (`skyguide_controllers::reconfigure`: a regular polygon of n − 1, Hungarian slot
//!   assignment, a Henneberg graph) and the expected wreck is predicted for the UGVs.
//! - Two members reporting for `silence_s` that they no longer hear each other
//!   have lost their link: the graph is rebuilt on the same slots without their edge
//!   (`reconfigure::without_edges`), and kept without it through later rebuilds.
//! - A member flagging its position sensor out is recorded as detected at once.
//!
//! The control component rebuilds its law whenever the formation's version changes.
//! After each detection the monitor times the recovery of the formation's error.

use crate::sim::core::{Component, Rate};
use crate::sim::core::{Failure, Stop};
use crate::sim::core::{FaultKind, State, UavId};
use crate::world::FaultMonitorSpec;
use skyguide_controllers::flight::GRAVITY;
use skyguide_controllers::reconfigure::{reconfigure, without_edges, SlotRule};
use skyguide_controllers::{rotate, V2};
use std::collections::VecDeque;

/// What the monitor has heard of one UAV (by id).
#[derive(Debug, Clone, Copy)]
struct Heard {
    /// When it was last heard.
    at: f64,
    /// Its last two broadcasts: (t, position, altitude).
    last: [(f64, V2, f64); 2],
    /// Since when its altitude has been running away (`None`: it is not).
    diverging_since: Option<f64>,
}

/// Finds lost members, lost links and flagged sensors, rebuilds the formation, and
/// times the recovery of the formation error.
pub struct FaultMonitor {
    rate: Rate,
    /// The world's `fault_monitor` section.
    spec: FaultMonitorSpec,
    heard: Vec<Heard>,
    /// Flight altitude (m): the height a lost UAV falls from.
    altitude: f64,
    /// (t, mean slot error over the members) at the control rate.
    errors: VecDeque<(f64, f64)>,
    /// Detections whose recovery is still being timed: (record index, pre-fault mean).
    pending: Vec<(usize, f64)>,
    /// Lost links (UAV ids) the graph is kept without.
    cut: Vec<(UavId, UavId)>,
    /// How the survivors' slots are chosen: a polygon again (for the polygon shape) or
    /// the old slots (any other shape, whose polygon of survivors may not fit).
    keep_slots: bool,
    /// Each lost UAV's entry in `State::wrecks`.
    wrecks: Vec<(UavId, usize)>,
}

impl FaultMonitor {
    /// The monitor at `rate` of a formation flying at `altitude` (m), tuned by `spec`.
    pub fn new(rate: Rate, altitude: f64, spec: FaultMonitorSpec) -> Self {
        Self {
            rate,
            spec,
            heard: Vec::new(),
            altitude,
            errors: VecDeque::new(),
            pending: Vec::new(),
            cut: Vec::new(),
            wrecks: Vec::new(),
            keep_slots: false,
        }
    }

    /// Rebuild from the survivors' old slots instead of a new polygon (formations of
    /// another shape than the polygon).
    pub fn keeping_slots(mut self, keep: bool) -> Self {
        self.keep_slots = keep;
        self
    }

    fn mean_error(&self, from: f64, to: f64) -> Option<f64> {
        let (sum, n) = self
            .errors
            .iter()
            .filter(|(t, _)| *t >= from && *t <= to)
            .fold((0.0, 0usize), |(s, n), (_, e)| (s + e, n + 1));
        (n > 0).then(|| sum / n as f64)
    }

    /// Take in this tick's broadcasts and the formation error.
    fn listen(&mut self, state: &State) {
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
            .is_some_and(|(s, _)| *s < t - 2.0 * self.spec.pre_fault_s)
        {
            self.errors.pop_front();
        }
        let fresh = Heard {
            at: t,
            last: [(t, [0.0; 2], self.altitude); 2],
            diverging_since: None,
        };
        if self.heard.len() < state.uavs.len() {
            self.heard.resize(state.uavs.len(), fresh);
        }
        for ((_, u), h) in state.uavs.iter().zip(self.heard.iter_mut()) {
            if !u.broadcasting {
                continue;
            }
            h.at = t;
            h.last = [h.last[1], (t, u.measured, u.measured_altitude)];
            let [(t0, _, z0), (t1, _, z1)] = h.last;
            let off = z1 - u.command.altitude;
            let rate = if t1 > t0 { (z1 - z0) / (t1 - t0) } else { 0.0 };
            let running = off.abs() > self.spec.diverge_altitude_m
                && rate * off.signum() > self.spec.diverge_rate;
            h.diverging_since = match (running, h.diverging_since) {
                (true, None) => Some(t),
                (true, since) => since,
                (false, _) => None,
            };
        }
    }

    /// Members silent for `silence_s` or falling for `diverge_s`, with when
    /// they were last heard well.
    fn lost_members(&self, state: &State) -> Vec<(UavId, f64)> {
        let t = state.time();
        state
            .formation
            .members
            .iter()
            .filter_map(|&id| self.heard.get(id.0 as usize).map(|h| (id, h)))
            .filter_map(|(id, h)| {
                if t - h.at >= self.spec.silence_s {
                    Some((id, h.at))
                } else {
                    h.diverging_since
                        .filter(|s| t - s >= self.spec.diverge_s)
                        .map(|s| (id, s))
                }
            })
            .collect()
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
        let re = reconfigure(
            &f.template,
            node,
            &positions,
            if self.keep_slots {
                SlotRule::KeepSlots
            } else {
                SlotRule::RegularPolygon {
                    turns: self.spec.polygon_turns,
                }
            },
        )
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
        self.cut_links(state)
    }

    /// Keep the graph without the lost links between members (rebuilt on the same
    /// slots when one of them is an edge).
    fn cut_links(&self, state: &mut State) -> Result<(), Stop> {
        let fs = &mut state.formation;
        let node = |id: UavId| fs.members.iter().position(|&m| m == id).map(|i| i + 1);
        let pairs: Vec<(usize, usize)> = self
            .cut
            .iter()
            .filter_map(|&(a, b)| Some((node(a)?, node(b)?)))
            .collect();
        let is_edge = |(a, b): (usize, usize)| {
            fs.template
                .edges
                .iter()
                .any(|&e| e == (a, b) || e == (b, a))
        };
        if pairs.iter().any(|&p| is_edge(p)) {
            fs.template = without_edges(&fs.template, &pairs)
                .map_err(|e| Failure::Reconfiguration(e.to_string()))?;
            fs.version += 1;
        }
        Ok(())
    }

    /// Mark the first undetected record of `kind` for `uav` (and `other`) detected at
    /// `t`, and time its recovery against the mean error before `before`.
    fn detected(
        &mut self,
        state: &mut State,
        kind: FaultKind,
        ids: (u32, Option<u32>),
        before: f64,
    ) {
        let t = state.time();
        let Some(k) = state
            .faults
            .iter()
            .position(|f| f.kind == kind && (f.uav, f.other) == ids && f.detected_at.is_none())
        else {
            return;
        };
        if let Some(rec) = state.faults.get_mut(k) {
            rec.detected_at = Some(t);
        }
        if let Some(pre) = self.mean_error(before - self.spec.pre_fault_s, before) {
            self.pending.push((k, pre));
        }
    }

    /// Where a lost UAV is expected to lie: it falls ballistically from the altitude it
    /// last broadcast, with the velocity of its last two broadcasts, horizontal and
    /// vertical (one that still broadcasts is predicted again from each new broadcast):
    /// it lands after t = (v_z + √(v_z² + 2g·z)) / g. A UAV whose motors stopped has
    /// been falling since before it was found, so counting its fall from rest put the
    /// wreck 2 m too far ahead of a UGV driving under it (forest_faults' run 29).
    fn wreck(&self, id: UavId) -> Option<V2> {
        let [(t0, p0, z0), (t1, p1, z1)] = self.heard.get(id.0 as usize)?.last;
        let (v, vz) = if t1 > t0 {
            let dt = t1 - t0;
            ([(p1[0] - p0[0]) / dt, (p1[1] - p0[1]) / dt], (z1 - z0) / dt)
        } else {
            ([0.0; 2], 0.0)
        };
        let z = z1.clamp(0.0, self.altitude.max(0.0));
        let fall = (vz + (vz * vz + 2.0 * GRAVITY * z).sqrt()) / GRAVITY;
        Some([p1[0] + v[0] * fall, p1[1] + v[1] * fall])
    }

    /// Time the recoveries still pending.
    fn time_recoveries(&mut self, state: &mut State) {
        let t = state.time();
        let (mean_s, within) = (self.spec.recovery_mean_s, self.spec.recovered_within);
        let moving = self.mean_error(t - mean_s, t);
        self.pending.retain(|&(k, pre)| {
            let Some(rec) = state.faults.get_mut(k) else {
                return false;
            };
            let Some(at) = rec.detected_at else {
                return false;
            };
            let recovered = t - at >= mean_s && moving.is_some_and(|m| m <= within * pre);
            if recovered {
                rec.recovery_s = Some(t - at);
            }
            !recovered
        });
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
        self.listen(state);
        for (id, last_good) in self.lost_members(state) {
            let silent = state.uavs.get(id).is_some_and(|u| !u.broadcasting);
            self.rebuild(state, id)?;
            if let Some(w) = self.wreck(id) {
                self.wrecks.push((id, state.wrecks.len()));
                state.wrecks.push(w);
            }
            let kind = if silent {
                FaultKind::UavLost
            } else {
                FaultKind::MotorsOff
            };
            self.detected(state, kind, (id.0, None), last_good);
        }
        for &(id, k) in &self.wrecks {
            let broadcasting = state.uavs.get(id).is_some_and(|u| u.broadcasting);
            if let (true, Some(w), Some(slot)) =
                (broadcasting, self.wreck(id), state.wrecks.get_mut(k))
            {
                *slot = w;
            }
        }
        let reported: Vec<(UavId, UavId, f64)> = state
            .links_down
            .iter()
            .filter(|l| t - l.since >= self.spec.silence_s)
            .filter(|l| !self.cut.contains(&(l.a, l.b)))
            .map(|l| (l.a, l.b, l.since))
            .collect();
        for (a, b, since) in reported {
            self.cut.push((a, b));
            self.cut_links(state)?;
            self.detected(state, FaultKind::LinkLost, (a.0, Some(b.0)), since);
        }
        let flagged: Vec<u32> = state
            .faults
            .iter()
            .filter(|f| f.kind == FaultKind::SensorDropout && f.detected_at.is_none())
            .filter(|f| {
                state
                    .uavs
                    .get(UavId(f.uav))
                    .is_some_and(|u| u.sensor_dropout)
            })
            .map(|f| f.uav)
            .collect();
        for uav in flagged {
            let at = state
                .faults
                .iter()
                .find(|f| {
                    f.kind == FaultKind::SensorDropout && f.uav == uav && f.detected_at.is_none()
                })
                .map_or(t, |f| f.at);
            self.detected(state, FaultKind::SensorDropout, (uav, None), at);
        }
        self.time_recoveries(state);
        Ok(())
    }
}
