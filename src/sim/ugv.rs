//! The UGV driver component: each UGV hears the members' broadcast (measured) positions
//! and its exact ranges to them, trilaterates itself, follows the formation centre by
//! its PID guidance (`skyguide-controllers`) to its convoy slot about the formation
//! centre it sees, kept apart from the other UGVs (the convoy's spacing push, steering
//! past them and its priority rule on the speed), and turns that speed into an engine
//! force by a speed loop with the drive's acceleration limit.

use super::outcome::Stop;
use super::scheduler::{Component, Rate};
use super::state::{DriveCommand, State, UgvId};
use skyguide_controllers::convoy::Neighbour;
use skyguide_controllers::ugv::{trilaterate, Avoid, UgvGuidance};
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
/// The UGV steers so that its course passes a wreck at least this far away (m): a UAV's
/// body (0.3 m) and a chassis' half-diagonal with room to spare.
const WRECK_AVOID_M: f64 = 2.0;

/// Push (m per metre inside the convoy's spacing reach) away from another UGV too close.
const SPACING_PUSH: f64 = 2.0;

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
    others: Vec<V2>,
    neighbours: Vec<Neighbour>,
    avoid: Vec<Avoid>,
    /// Centre distance (m) at which two UGV chassis may touch: its course passes the
    /// other UGVs at least this far away.
    contact: f64,
}

impl UgvDriver {
    /// Drive UGV `ugv` starting from the estimate `start`, at `rate` (ticks of `dt`).
    pub fn new(ugv: UgvId, guidance: UgvGuidance, start: V2, rate: Rate, dt: f64) -> Self {
        Self::with_contact(ugv, guidance, start, rate, dt, 0.0)
    }

    /// [`UgvDriver::new`] for a UGV among others whose chassis may touch at centre
    /// distance `contact` (m).
    pub fn with_contact(
        ugv: UgvId,
        guidance: UgvGuidance,
        start: V2,
        rate: Rate,
        dt: f64,
        contact: f64,
    ) -> Self {
        Self {
            ugv,
            guidance,
            estimate: start,
            rate,
            period: rate.ticks() as f64 * dt,
            anchors: Vec::new(),
            ranges: Vec::new(),
            others: Vec::new(),
            neighbours: Vec::new(),
            avoid: Vec::new(),
            contact,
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
        // Its slot in the convoy about the centre the UGV sees, kept apart from the
        // other UGVs (their broadcast estimates), and shifted for the wrecks.
        let r = state.reference.now;
        let j = self.ugv.0 as usize;
        // The other UGVs as they broadcast themselves: estimate, wheel speed and heading.
        self.neighbours.clear();
        self.neighbours
            .extend(
                state
                    .ugvs
                    .iter()
                    .filter(|(id, _)| *id != self.ugv)
                    .map(|(_, g)| Neighbour {
                        position: g.estimate,
                        velocity: [g.speed * g.heading.cos(), g.speed * g.heading.sin()],
                    }),
            );
        self.others.clear();
        self.others
            .extend(self.neighbours.iter().map(|o| o.position));
        let slot = state.convoy.slot(j, centre, &r);
        let push = state
            .convoy
            .spacing_push(self.estimate, &self.others, SPACING_PUSH);
        let kept = [slot[0] + push[0], slot[1] + push[1]];
        let target = clear_of_wrecks(kept, self.estimate, r.velocity, &state.wrecks);
        // Last, the direction it steers for passes the wrecks and the other UGVs: by
        // the chassis' contact distance, and while it swerves off its slot for a wreck
        // (towards where the layout does not keep the others away) by their safety
        // distance.
        let swerving = target != kept;
        let clear = if swerving {
            self.contact.max(state.convoy.safety_distance)
        } else {
            self.contact
        };
        self.avoid.clear();
        self.avoid.extend(state.wrecks.iter().map(|&point| Avoid {
            point,
            radius: WRECK_AVOID_M,
        }));
        self.avoid.extend(self.others.iter().map(|&point| Avoid {
            point,
            radius: clear,
        }));
        let cmd = self.guidance.step_avoiding(
            self.estimate,
            heading,
            target,
            state.convoy.slot_velocity(j, &r),
            self.period,
            &self.avoid,
        );
        // The priority rule: it does not close on another UGV inside their safety
        // distance (the steering above keeps only the chassis apart).
        let speed_cmd =
            state
                .convoy
                .yield_speed(cmd.speed, heading, self.estimate, &self.neighbours);
        // Speed loop with the drive's acceleration limit: a sharper loop or a higher
        // limit lifts the chassis' nose (the drive force acts below its centre of mass).
        let force = (UGV_SPEED_GAIN * mass * (speed_cmd - speed))
            .clamp(-UGV_ACCEL_MAX * mass, UGV_ACCEL_MAX * mass);
        let brake = if speed_cmd.abs() < 0.05 && speed.abs() < 0.2 {
            5.0
        } else {
            0.0
        };
        if let Some(g) = state.ugvs.get_mut(self.ugv) {
            g.estimate = self.estimate;
            g.drive = DriveCommand {
                engine_force: force / 4.0,
                steering: cmd.steer,
                brake,
            };
        }
        Ok(())
    }
}

/// Keep clear of where lost UAVs lie: a wreck ahead along the formation's motion `v`
/// (within WRECK_AHEAD_M) and within WRECK_CLEAR_M of the UGV's line shifts the target
/// sideways, away from it, so the UGV at `estimate` passes WRECK_CLEAR_M beside it (early
/// enough for the error filter and the turning circle); a wreck closer than
/// WRECK_CLEAR_M in any direction also pushes the target straight away from it.
fn clear_of_wrecks(mut target: V2, estimate: V2, v: V2, wrecks: &[V2]) -> V2 {
    let ref_speed = v[0].hypot(v[1]);
    for w in wrecks {
        let r = [w[0] - estimate[0], w[1] - estimate[1]];
        let dist = r[0].hypot(r[1]).max(1e-6);
        if ref_speed > 0.05 {
            let t = [v[0] / ref_speed, v[1] / ref_speed];
            let n = [-t[1], t[0]];
            let along = r[0] * t[0] + r[1] * t[1];
            let lateral = r[0] * n[0] + r[1] * n[1];
            if along > -WRECK_CLEAR_M && along < WRECK_AHEAD_M && lateral.abs() < WRECK_CLEAR_M {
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
    target
}
