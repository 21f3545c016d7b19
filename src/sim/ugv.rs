//! The UGV driver component: each UGV hears the members' broadcast (measured) positions
//! and its exact ranges to them, trilaterates itself, follows the formation centre by
//! its PID guidance (`skyguide-controllers`), and turns the guidance's speed into an
//! engine force by a speed loop with the drive's acceleration limit.

use super::outcome::Stop;
use super::scheduler::{Component, Rate};
use super::state::{DriveCommand, State, UgvId};
use skyguide_controllers::ugv::{trilaterate, UgvGuidance};
use skyguide_controllers::V2;

/// UGV speed loop gain (1/s).
const UGV_SPEED_GAIN: f64 = 4.0;
/// UGV drive acceleration limit (m/s²).
const UGV_ACCEL_MAX: f64 = 6.0;

/// How far beside a lost UAV's expected wreck the UGV passes (m), and how far ahead
/// along the formation's motion it starts to shift for one (m).
const WRECK_CLEAR_M: f64 = 3.0;
const WRECK_AHEAD_M: f64 = 12.0;
/// Push (m per metre inside WRECK_CLEAR_M) straight away from a wreck that close.
const WRECK_PUSH: f64 = 3.0;

/// One UGV's guidance and its last position estimate.
pub struct UgvDriver {
    ugv: UgvId,
    guidance: UgvGuidance,
    estimate: V2,
    rate: Rate,
    /// Guidance period (s).
    period: f64,
    anchors: Vec<V2>,
    ranges: Vec<f64>,
}

impl UgvDriver {
    /// Drive UGV `ugv` starting from the estimate `start`, at `rate` (ticks of `dt`).
    pub fn new(ugv: UgvId, guidance: UgvGuidance, start: V2, rate: Rate, dt: f64) -> Self {
        Self {
            ugv,
            guidance,
            estimate: start,
            rate,
            period: rate.ticks() as f64 * dt,
            anchors: Vec::new(),
            ranges: Vec::new(),
        }
    }
}

impl Component for UgvDriver {
    fn name(&self) -> &str {
        "UGV driver"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        let Some(g) = state.ugvs.get(self.ugv) else {
            return Ok(());
        };
        let (p, heading, speed, mass) = (g.position, g.heading, g.speed, g.mass);
        self.anchors.clear();
        self.ranges.clear();
        for (_, u) in state.members() {
            let q = u.position();
            self.anchors.push(u.measured);
            self.ranges.push((q[0] - p[0]).hypot(q[1] - p[1]));
        }
        if let Some(est) = trilaterate(&self.anchors, &self.ranges) {
            self.estimate = est;
        }
        let n = self.anchors.len() as f64;
        let centre = [
            self.anchors.iter().map(|m| m[0]).sum::<f64>() / n,
            self.anchors.iter().map(|m| m[1]).sum::<f64>() / n,
        ];
        // Keep clear of where lost UAVs lie: a wreck ahead along the formation's motion
        // (within WRECK_AHEAD_M) and within WRECK_CLEAR_M of the UGV's line shifts the
        // target sideways, away from it, so the UGV passes WRECK_CLEAR_M beside it (early
        // enough for the error filter and the turning circle); a wreck closer than
        // WRECK_CLEAR_M in any direction also pushes the target straight away from it.
        let v = state.reference.now.velocity;
        let ref_speed = v[0].hypot(v[1]);
        let mut target = centre;
        for w in &state.wrecks {
            let r = [w[0] - self.estimate[0], w[1] - self.estimate[1]];
            let dist = r[0].hypot(r[1]).max(1e-6);
            if ref_speed > 0.05 {
                let t = [v[0] / ref_speed, v[1] / ref_speed];
                let n = [-t[1], t[0]];
                let along = r[0] * t[0] + r[1] * t[1];
                let lateral = r[0] * n[0] + r[1] * n[1];
                if along > -WRECK_CLEAR_M && along < WRECK_AHEAD_M && lateral.abs() < WRECK_CLEAR_M
                {
                    let side = if lateral >= 0.0 { -1.0 } else { 1.0 };
                    let shift = side * (WRECK_CLEAR_M - lateral.abs());
                    target = [target[0] + shift * n[0], target[1] + shift * n[1]];
                }
            }
            if dist < WRECK_CLEAR_M {
                let push = WRECK_PUSH * (WRECK_CLEAR_M - dist) / dist;
                target = [target[0] - push * r[0], target[1] - push * r[1]];
            }
        }
        let cmd = self.guidance.step(
            self.estimate,
            heading,
            target,
            state.reference.now.velocity,
            self.period,
        );
        // Speed loop with the drive's acceleration limit: a sharper loop or a higher
        // limit lifts the chassis' nose (the drive force acts below its centre of mass).
        let force = (UGV_SPEED_GAIN * mass * (cmd.speed - speed))
            .clamp(-UGV_ACCEL_MAX * mass, UGV_ACCEL_MAX * mass);
        let brake = if cmd.speed.abs() < 0.05 && speed.abs() < 0.2 {
            5.0
        } else {
            0.0
        };
        if let Some(g) = state.ugvs.get_mut(self.ugv) {
            g.drive = DriveCommand {
                engine_force: force / 4.0,
                steering: cmd.steer,
                brake,
            };
        }
        Ok(())
    }
}
