//! The UGV driver's law, free of the physics: a UGV hears the formation members'
//! broadcast positions and its ranges to them, trilaterates itself, aims for its convoy
//! slot about the formation centre it sees (kept apart from the other UGVs and shifted
//! clear of lost UAVs' wrecks), steers by the PID guidance ([`crate::ugv`]) past what it
//! must avoid, yields to the other UGVs ([`Convoy::yield_speed`]) and turns the speed it
//! wants into an engine force by a speed loop with the drive's acceleration limit. The
//! simulator's adapter gathers the inputs and applies the output to the wheels.

use crate::convoy::{Convoy, GuardModel, Neighbour, Predicted, GUARD_STEP_S, MAX_UGVS};
use crate::ugv::{trilaterate, Avoid, UgvCommand, UgvGuidance, CREEP_SPEED};
use crate::{norm, sub, FormationRef, V2};

/// The driver's gains and distances (defaults: today's tuning; world file
/// `vehicles.ugv.drive`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveGains {
    /// Speed loop gain (1/s): force = gain · mass · (v_cmd − v).
    pub speed_gain: f64,
    /// Drive acceleration limit (m/s²): a sharper loop or a higher limit lifts the
    /// chassis' nose (the drive force acts below its centre of mass).
    pub accel_max: f64,
    /// Brake per wheel held while the UGV stands (command below 0.05 m/s, speed below
    /// 0.2 m/s).
    pub hold_brake: f64,
    /// How far beside a lost UAV's expected wreck the UGV passes (m), and how far ahead
    /// along the formation's motion it starts to shift for one (m).
    pub wreck_clear_m: f64,
    pub wreck_ahead_m: f64,
    /// Push (m per metre inside `wreck_clear_m`) straight away from a wreck that close.
    pub wreck_push: f64,
    /// Its course passes a wreck at least this far away (m): a UAV's body and a
    /// chassis' half-diagonal with room to spare.
    pub wreck_avoid_m: f64,
    /// Push (m per metre inside the convoy's spacing reach) away from another UGV too
    /// close.
    pub spacing_push: f64,
    /// Another UGV within this bearing of the heading (degrees), beyond the UGV's own
    /// target and closing at most `in_line_closing` (m/s), is one it follows in line:
    /// kept apart by the priority rule, not steered round. A convoy's triangle puts its
    /// leader 30° off its followers' heading.
    pub in_line_deg: f64,
    pub in_line_closing: f64,
    /// The arc guard (`UgvDrive::guard`, decision 078): how far ahead (s) it predicts
    /// the UGV's arc and the others' motion (0: no guard), and how long (s) a UGV that
    /// had to back out of a turn towards another (or steer round it) keeps doing so.
    pub guard_horizon_s: f64,
    pub guard_back_s: f64,
    /// The arc guard keeps the UGV this far (m) beyond the convoy's safety distance of
    /// the others' broadcast estimates: room for the errors of its own and theirs.
    pub guard_margin_m: f64,
    /// The obstacles the UGV's own short-range sensor sees within `obstacle_sense_m` of
    /// it (m): its course passes each at least `obstacle_avoid_m` from its footprint
    /// (m; the chassis' half-diagonal with room to spare; 0: it steers past none).
    /// Under a formation its slot is clear, but a UGV far from its slot (held back by
    /// the arc guard while the formation flew on) drives straight for it (decision 082).
    pub obstacle_sense_m: f64,
    pub obstacle_avoid_m: f64,
}

impl Default for DriveGains {
    fn default() -> Self {
        Self {
            speed_gain: 4.0,
            accel_max: 6.0,
            hold_brake: 5.0,
            wreck_clear_m: 3.0,
            wreck_ahead_m: 12.0,
            wreck_push: 3.0,
            wreck_avoid_m: 2.0,
            spacing_push: 2.0,
            in_line_deg: 20.0,
            in_line_closing: 0.3,
            guard_horizon_s: 1.5,
            guard_back_s: 1.0,
            guard_margin_m: 0.4,
            obstacle_sense_m: 6.0,
            obstacle_avoid_m: 1.0,
        }
    }
}

/// What the driver hears and knows at one guidance step.
pub struct DriveInput<'a> {
    /// The members' broadcast positions, and the UGV's exact ranges to them.
    pub anchors: &'a [V2],
    pub ranges: &'a [f64],
    /// Its heading (rad), wheel speed along it (m/s) and mass (kg).
    pub heading: f64,
    pub speed: f64,
    pub mass: f64,
    /// Its index in the convoy and the convoy's layout.
    pub slot: usize,
    pub convoy: &'a Convoy,
    /// The reference the formation follows now.
    pub reference: &'a FormationRef,
    /// The other UGVs as they broadcast themselves.
    pub neighbours: &'a [Neighbour],
    /// Where lost UAVs are expected to lie.
    pub wrecks: &'a [V2],
    /// The obstacles its own sensor sees (within [`DriveGains::obstacle_sense_m`]):
    /// each a disc, its centre as an offset from the UGV and its radius (a trunk; the
    /// nearest point of any other footprint with radius 0).
    pub obstacles: &'a [Avoid],
}

/// The command for the UGV's drive.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveOutput {
    /// Engine force per wheel (N).
    pub engine_force: f64,
    /// Front-wheel steering angle (rad).
    pub steering: f64,
    /// Brake per wheel.
    pub brake: f64,
}

/// One UGV's driver: its guidance, its last position estimate and scratch space.
#[derive(Debug, Clone)]
pub struct UgvDrive {
    pub guidance: UgvGuidance,
    pub gains: DriveGains,
    estimate: V2,
    /// Guidance period (s).
    period: f64,
    /// Centre distance (m) at which two UGV chassis may touch.
    contact: f64,
    /// Its wheelbase (m), for the arc guard's bicycle model.
    wheelbase: f64,
    /// How long (s) the arc guard keeps backing (see [`DriveGains::guard_back_s`]).
    backing_s: f64,
    /// How long (s) the UGV keeps steering round the others by the distance the guard
    /// keeps, once it has had to (also `guard_back_s`).
    rounding_s: f64,
    others: Vec<V2>,
    avoid: Vec<Avoid>,
    /// The velocity of each point of `avoid` (a wreck's is zero), for the arc guard.
    avoid_vel: Vec<V2>,
    /// How many of `avoid` (after the wrecks) are other UGVs.
    neighbours_avoided: usize,
}

impl UgvDrive {
    /// A driver starting from the estimate `start`, stepped every `period` s, among other
    /// UGVs whose chassis touch at centre distance `contact` (m), on a chassis of
    /// wheelbase `wheelbase` (m).
    pub fn new(
        guidance: UgvGuidance,
        gains: DriveGains,
        start: V2,
        period: f64,
        contact: f64,
        wheelbase: f64,
    ) -> Self {
        Self {
            guidance,
            gains,
            estimate: start,
            period,
            contact,
            wheelbase,
            backing_s: 0.0,
            rounding_s: 0.0,
            others: Vec::new(),
            avoid: Vec::new(),
            avoid_vel: Vec::new(),
            neighbours_avoided: 0,
        }
    }

    /// Where the UGV believes it is.
    pub fn estimate(&self) -> V2 {
        self.estimate
    }

    /// One guidance step.
    pub fn step(&mut self, x: &DriveInput<'_>) -> DriveOutput {
        if let Some(est) = trilaterate(x.anchors, x.ranges) {
            self.estimate = est;
        }
        let n = x.anchors.len() as f64;
        let centre = [
            x.anchors.iter().map(|m| m[0]).sum::<f64>() / n,
            x.anchors.iter().map(|m| m[1]).sum::<f64>() / n,
        ];
        // Its slot in the convoy about the centre the UGV sees, kept apart from the
        // other UGVs (their broadcast estimates), and shifted for the wrecks.
        let r = x.reference;
        self.others.clear();
        self.others.extend(x.neighbours.iter().map(|o| o.position));
        let slot = x.convoy.slot(x.slot, centre, r);
        let push = x
            .convoy
            .spacing_push(self.estimate, &self.others, self.gains.spacing_push);
        let kept = [slot[0] + push[0], slot[1] + push[1]];
        let target = clear_of_wrecks(&self.gains, kept, self.estimate, r.velocity, x.wrecks);
        // Last, the direction it steers for passes the wrecks and the other UGVs: by
        // the chassis' contact distance, and while it swerves off its slot for a wreck
        // (towards where the layout does not keep the others away) by their safety
        // distance.
        let swerving = target != kept;
        // The arc guard acts except while the UGV swerves for a wreck: a UAV falling on
        // it is the nearer danger.
        let guarded = self.gains.guard_horizon_s > 0.0 && !swerving;
        let rounding = guarded && self.rounding_s > 0.0;
        let clear = if swerving {
            self.contact.max(x.convoy.safety_distance)
        } else if rounding {
            self.contact
                .max(x.convoy.safety_distance + self.gains.guard_margin_m)
        } else {
            self.contact
        };
        self.gather_avoid(x, target, clear);
        let target_vel = x.convoy.slot_velocity(x.slot, r);
        let before = self.guidance;
        let mut guidance = self.guidance;
        let yielded = self.steer_and_yield(&mut guidance, x, (target, target_vel));
        self.guidance = guidance;
        let cmd = if guarded {
            self.guard(x, yielded, (target, target_vel), before)
        } else {
            self.backing_s = 0.0;
            self.rounding_s = 0.0;
            yielded
        };
        let (force, brake) = speed_loop(&self.gains, x.mass, cmd.speed, x.speed);
        DriveOutput {
            engine_force: force / 4.0,
            steering: cmd.steer,
            brake,
        }
    }

    /// One step of `guidance` towards `target` (moving at `target_vel`) past what the
    /// UGV avoids, its speed held by the priority rule: it does not close on another UGV
    /// inside their safety distance (the steering keeps only the chassis apart).
    fn steer_and_yield(
        &self,
        guidance: &mut UgvGuidance,
        x: &DriveInput<'_>,
        (target, target_vel): (V2, V2),
    ) -> UgvCommand {
        let k = guidance.step_avoiding(
            self.estimate,
            x.heading,
            target,
            target_vel,
            self.period,
            &self.avoid,
        );
        UgvCommand {
            speed: x
                .convoy
                .yield_speed(k.speed, x.heading, self.estimate, x.neighbours),
            steer: k.steer,
        }
    }

    /// What the UGV steers past (`avoid`, with `avoid_vel`): the wrecks, the other
    /// UGVs at `clear` (m) but one it follows in line (straight ahead, beyond its own
    /// `target`, and not closing), which the priority rule keeps apart instead: steering
    /// round it swung the UGV behind from side to side under a formation flying
    /// straight; and the obstacles it sees, by `obstacle_avoid_m` beyond their discs.
    fn gather_avoid(&mut self, x: &DriveInput<'_>, target: V2, clear: f64) {
        self.avoid.clear();
        let wreck_avoid = self.gains.wreck_avoid_m;
        self.avoid.extend(x.wrecks.iter().map(|&point| Avoid {
            point,
            radius: wreck_avoid,
        }));
        let reach = norm(sub(target, self.estimate));
        let from = self.estimate;
        let dir = [x.heading.cos(), x.heading.sin()];
        let cone = self.gains.in_line_deg.to_radians().cos();
        let in_line_closing = self.gains.in_line_closing;
        let followed_in_line = |o: &Neighbour| {
            let q = sub(o.position, from);
            let d = norm(q);
            if !(d > 1e-9 && d - clear > reach) {
                return false;
            }
            let rel = [
                x.speed * dir[0] - o.velocity[0],
                x.speed * dir[1] - o.velocity[1],
            ];
            let closing = (rel[0] * q[0] + rel[1] * q[1]) / d;
            let ahead = (q[0] * dir[0] + q[1] * dir[1]) / d;
            closing <= in_line_closing && ahead >= cone
        };
        self.avoid_vel.clear();
        self.avoid_vel.resize(self.avoid.len(), [0.0, 0.0]);
        for o in x.neighbours.iter().filter(|o| !followed_in_line(o)) {
            self.avoid.push(Avoid {
                point: o.position,
                radius: clear,
            });
            self.avoid_vel.push(o.velocity);
        }
        self.neighbours_avoided = self.avoid.len() - x.wrecks.len();
        // Last, so that they have the last word: the obstacles, the farthest first.
        let keep = self.gains.obstacle_avoid_m;
        if keep > 0.0 {
            let start = self.avoid.len();
            self.avoid.extend(x.obstacles.iter().map(|o| Avoid {
                point: [from[0] + o.point[0], from[1] + o.point[1]],
                radius: o.radius + keep,
            }));
            let gap = |a: &Avoid| norm(sub(a.point, from)) - a.radius;
            if let Some(obstacles) = self.avoid.get_mut(start..) {
                obstacles.sort_by(|a, b| gap(b).total_cmp(&gap(a)));
            }
            self.avoid_vel.resize(self.avoid.len(), [0.0, 0.0]);
        }
    }

    /// The arc guard, last before the wheels: the command's arc over the next
    /// `guard_horizon_s` ([`Convoy::arc_clear`]) may not bring the UGV within
    /// `guard_margin_m` of the convoy's safety distance of another UGV ahead of its
    /// motion (nor, already that close, any closer). When it would, the UGV drives the
    /// other way with the wheels turned the other way (the same turn, as in a
    /// three-point turn: backing out of a U-turn towards a neighbour), and keeps doing
    /// so for `guard_back_s` while that arc is clear; else it stops, the wheels where
    /// they were. The priority rule slows a UGV closing on another along its heading;
    /// turning round at full lock, two UGVs beside each other can share one turning
    /// circle, which that rule does not see (run 12 of the 3-UGV forest_unknown sweep:
    /// UGV 1 hit UGV 2 at 36.2 s).
    fn guard(
        &mut self,
        x: &DriveInput<'_>,
        cmd: UgvCommand,
        (target, target_vel): (V2, V2),
        before: UgvGuidance,
    ) -> UgvCommand {
        self.rounding_s = (self.rounding_s - self.period).max(0.0);
        let g = &self.gains;
        if g.guard_horizon_s <= 0.0 || x.neighbours.is_empty() || cmd.speed == 0.0 {
            return cmd;
        }
        let c = x.convoy;
        let keep = c.safety_distance + g.guard_margin_m;
        let model = GuardModel {
            speed_gain: g.speed_gain,
            accel_max: g.accel_max,
            wheelbase: self.wheelbase,
            horizon: g.guard_horizon_s,
        };
        let now = Predicted {
            position: self.estimate,
            heading: x.heading,
            speed: x.speed,
            t: 0.0,
        };
        let gains = self.guidance.gains;
        let other_way = UgvCommand {
            speed: -cmd.speed.signum()
                * cmd
                    .speed
                    .abs()
                    .clamp(CREEP_SPEED, gains.max_reverse.max(CREEP_SPEED)),
            steer: -cmd.steer,
        };
        // The other way: that speed held, the wheels turned for what is left of the
        // heading error (the other way while backing: the same turn).
        let err = self.guidance.heading_error();
        let other_way_clear = || {
            let mut drive = |s: &Predicted| UgvCommand {
                speed: other_way.speed,
                steer: other_way.speed.signum()
                    * (gains.k_steer * (err - (s.heading - x.heading)))
                        .clamp(-gains.max_steer, gains.max_steer),
            };
            c.arc_clear(&now, &model, keep, x.neighbours, &mut drive)
        };
        if self.backing_s > 0.0 {
            self.backing_s -= self.period;
            if other_way_clear() {
                return other_way;
            }
        }
        let slot = (target, target_vel);
        if self.nominal_clear(x, cmd, slot, self.guidance, (&now, &model, keep)) {
            return cmd;
        }
        // Steering round the others by the distance the guard keeps (the guidance's own
        // course passes them by the chassis' contact distance): overtaking a neighbour
        // for a slot beyond it, or turning round beside one.
        for a in self
            .avoid
            .iter_mut()
            .skip(x.wrecks.len())
            .take(self.neighbours_avoided)
        {
            a.radius = a.radius.max(keep);
        }
        let mut wide = before;
        let round = self.steer_and_yield(&mut wide, x, slot);
        if round.speed != 0.0 && self.nominal_clear(x, round, slot, wide, (&now, &model, keep)) {
            self.guidance = wide;
            self.rounding_s = g.guard_back_s;
            return round;
        }
        if other_way_clear() {
            self.backing_s = g.guard_back_s;
            return other_way;
        }
        UgvCommand {
            speed: 0.0,
            steer: cmd.steer,
        }
    }

    /// Whether the arc guard lets command `cmd` be: this command now, then `guidance`'s
    /// (a copy, steering for the slot `target` as it moves on at `target_vel`, past
    /// what it avoids as that moves on) with the priority rule on the others' course,
    /// keeping `keep` (m) from the UGVs ahead ([`Convoy::arc_clear`]).
    fn nominal_clear(
        &self,
        x: &DriveInput<'_>,
        cmd: UgvCommand,
        (target, target_vel): (V2, V2),
        mut guidance: UgvGuidance,
        (now, model, keep): (&Predicted, &GuardModel, f64),
    ) -> bool {
        let c = x.convoy;
        let mut moved = [Neighbour::default(); MAX_UGVS];
        let n = x.neighbours.len().min(MAX_UGVS);
        let mut avoid = self.avoid.clone();
        let mut drive = |s: &Predicted| {
            if s.t == 0.0 {
                return cmd;
            }
            let aim = [
                target[0] + target_vel[0] * s.t,
                target[1] + target_vel[1] * s.t,
            ];
            for ((a, o), v) in avoid.iter_mut().zip(&self.avoid).zip(&self.avoid_vel) {
                a.point = [o.point[0] + v[0] * s.t, o.point[1] + v[1] * s.t];
            }
            let k = guidance.step_avoiding(
                s.position,
                s.heading,
                aim,
                target_vel,
                GUARD_STEP_S,
                &avoid,
            );
            for (m, o) in moved.iter_mut().zip(x.neighbours) {
                *m = Neighbour {
                    position: o.at(s.t),
                    velocity: o.velocity,
                };
            }
            UgvCommand {
                speed: c.yield_speed(k.speed, s.heading, s.position, &moved[..n]),
                steer: k.steer,
            }
        };
        c.arc_clear(now, model, keep, x.neighbours, &mut drive)
    }
}

/// The speed loop: the total drive force (N) for `speed_cmd` at `speed`, within the
/// acceleration limit, and the brake held while the UGV stands.
pub fn speed_loop(g: &DriveGains, mass: f64, speed_cmd: f64, speed: f64) -> (f64, f64) {
    let force =
        (g.speed_gain * mass * (speed_cmd - speed)).clamp(-g.accel_max * mass, g.accel_max * mass);
    let brake = if speed_cmd.abs() < 0.05 && speed.abs() < 0.2 {
        g.hold_brake
    } else {
        0.0
    };
    (force, brake)
}

/// Keep clear of where lost UAVs lie: a wreck ahead along the formation's motion `v`
/// (within `wreck_ahead_m`) and within `wreck_clear_m` of the UGV's line shifts the
/// target sideways, away from it, so the UGV at `estimate` passes `wreck_clear_m` beside
/// it (early enough for the error filter and the turning circle); a wreck closer than
/// `wreck_clear_m` in any direction also pushes the target straight away from it.
pub fn clear_of_wrecks(g: &DriveGains, mut target: V2, estimate: V2, v: V2, wrecks: &[V2]) -> V2 {
    let (clear_m, ahead_m) = (g.wreck_clear_m, g.wreck_ahead_m);
    let ref_speed = v[0].hypot(v[1]);
    for w in wrecks {
        let r = [w[0] - estimate[0], w[1] - estimate[1]];
        let dist = r[0].hypot(r[1]).max(1e-6);
        if ref_speed > 0.05 {
            let t = [v[0] / ref_speed, v[1] / ref_speed];
            let n = [-t[1], t[0]];
            let along = r[0] * t[0] + r[1] * t[1];
            let lateral = r[0] * n[0] + r[1] * n[1];
            if along > -clear_m && along < ahead_m && lateral.abs() < clear_m {
                let side = if lateral >= 0.0 { -1.0 } else { 1.0 };
                let shift = side * (clear_m - lateral.abs());
                target = [target[0] + shift * n[0], target[1] + shift * n[1]];
            }
        }
        if dist < clear_m {
            let push = g.wreck_push * (clear_m - dist) / dist;
            target = [target[0] - push * r[0], target[1] - push * r[1]];
        }
    }
    target
}
