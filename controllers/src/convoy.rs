//! The UGV convoy under the formation: each UGV's slot in the formation frame (a small
//! regular polygon scaled with F_r and floored so that the UGVs keep their safety
//! distance), its footprint, and the spacing push, priority rule and arc guard that keep
//! two UGVs apart when their tracking errors bring them close.

use crate::ugv::UgvCommand;
use crate::{norm, rotate, sub, FormationRef, V2};

/// The convoy never shrinks below this multiple of the UGVs' safety distance between
/// neighbours: a margin for their tracking errors.
pub const SPACING_MARGIN: f64 = 1.5;

/// The most UGVs one formation guides.
pub const MAX_UGVS: usize = 4;

/// The convoy's layout: offsets d_j in the formation frame at full size (the direction
/// of travel along +x), UGV j's slot being T_r + s(F_r)·Rot(θ)·d_{a(j)}, θ the direction
/// of travel (or ψ) and a the slot assignment.
#[derive(Debug, Clone, PartialEq)]
pub struct Convoy {
    /// d_j of each UGV at full size (m), in UGV order.
    pub offsets: Vec<V2>,
    /// Distance between neighbouring UGVs at full size (m).
    pub spacing: f64,
    /// No two UGVs closer than this (centre to centre, m).
    pub safety_distance: f64,
    /// Smallest convoy scale: neighbours stay [`SPACING_MARGIN`]·safety apart.
    pub floor: f64,
    /// The layout slot each UGV takes (UGV j → `offsets[assignment[j]]`); the identity
    /// at the start, changed by [`Convoy::reassign`] as the layout turns.
    pub assignment: Vec<usize>,
    /// A reassignment is made when it lowers the sum of squared distances from the UGVs
    /// to their slots by this fraction (`vehicles.convoy.reassign_gain`; 0: the UGVs
    /// keep their slots; see [`Convoy::reassign`]).
    pub reassign_gain: f64,
    /// The layout turns with the direction of travel (`vehicles.convoy.follow_travel`)
    /// rather than with ψ; see [`Convoy::follow_travel`].
    pub follows_travel: bool,
    /// The direction of travel the layout last followed (`None`: not yet moving, the
    /// layout along ψ).
    pub travel_heading: Option<f64>,
}

/// The layout follows the direction of travel only above this reference speed (m/s).
pub const TRAVEL_MIN_SPEED: f64 = 0.2;

/// Default of [`Convoy::reassign_gain`]: a quarter less squared distance to the slots.
pub const DEFAULT_REASSIGN_GAIN: f64 = 0.25;

/// Call `f` with every ordering of `a[k..]` (a[..k] fixed), in a fixed order.
fn for_each_permutation(a: &mut [usize], k: usize, f: &mut dyn FnMut(&[usize])) {
    if k + 1 >= a.len() {
        f(a);
        return;
    }
    for i in k..a.len() {
        a.swap(k, i);
        for_each_permutation(a, k + 1, f);
        a.swap(k, i);
    }
}

/// Time (s) in which a UGV may close the gap to another beyond their safety distance
/// (see [`Convoy::yield_speed`]): the gap shrinks no faster than exponentially with this
/// time constant. With the drive's speed loop (gain k = 4/s) the gap obeys
/// ë + k·ė + (k/τ)·e = 0, critically damped at τ = 4/k = 1 s: at 0.5 s it overshot the
/// safety distance by 0.18 m stopping behind a UGV at rest.
pub const YIELD_TAU_S: f64 = 1.0;

/// Another UGV as a UGV hears it: its position estimate and its velocity (its own wheel
/// speed along its heading).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Neighbour {
    pub position: V2,
    pub velocity: V2,
}

impl Convoy {
    /// `count` UGVs on a regular polygon whose neighbours are `spacing` apart at full
    /// size, its first vertex ahead of the centre: one UGV rides at the centre, two one
    /// behind the other, three in a triangle led by UGV 0, four in a diamond.
    pub fn new(count: usize, spacing: f64, safety_distance: f64) -> Self {
        let k = count.max(1);
        let offsets = if k == 1 {
            vec![[0.0, 0.0]]
        } else {
            let circum = spacing / (2.0 * (std::f64::consts::PI / k as f64).sin());
            (0..k)
                .map(|j| {
                    let a = 2.0 * std::f64::consts::PI * j as f64 / k as f64;
                    [circum * a.cos(), circum * a.sin()]
                })
                .collect()
        };
        let floor = if k == 1 || spacing <= 0.0 {
            0.0
        } else {
            (SPACING_MARGIN * safety_distance / spacing).min(1.0)
        };
        Self {
            assignment: (0..offsets.len()).collect(),
            offsets,
            spacing,
            safety_distance,
            floor,
            reassign_gain: DEFAULT_REASSIGN_GAIN,
            follows_travel: true,
            travel_heading: None,
        }
    }

    /// Turn the layout to the reference's direction of travel, atan2(v_0), while it
    /// moves faster than [`TRAVEL_MIN_SPEED`] (below, the last direction is kept): when
    /// the route reverses, ψ turns at its rate limit and a layout along ψ swept round
    /// under the UGVs; along the travel it turns over at once, and [`Convoy::reassign`]
    /// gives each UGV the slot beside it. Nothing when `follows_travel` is off.
    pub fn follow_travel(&mut self, r: &FormationRef) {
        let v = r.velocity;
        if self.follows_travel && norm(v) >= TRAVEL_MIN_SPEED {
            self.travel_heading = Some(v[1].atan2(v[0]));
        }
    }

    /// The heading the layout is turned to.
    fn layout_heading(&self, r: &FormationRef) -> f64 {
        match (self.follows_travel, self.travel_heading) {
            (true, Some(h)) => h,
            _ => r.heading,
        }
    }

    /// The layout offset UGV `j` is assigned.
    fn offset_of(&self, j: usize) -> Option<V2> {
        let k = self.assignment.get(j).copied().unwrap_or(j);
        self.offsets.get(k).copied()
    }

    /// Give each UGV (at `positions`, by UGV index) the slot about `centre` that makes
    /// the sum of squared distances from the UGVs to their slots least, over every
    /// assignment (at most [`MAX_UGVS`]! of them), when that lowers the current sum by
    /// the fraction `reassign_gain` and by more than the safety distance squared: when
    /// the layout turns under the convoy (a reversing route turns ψ through 180°), two
    /// UGVs whose slots swap sides take each other's slot instead of crossing. Returns
    /// whether the assignment changed.
    pub fn reassign(&mut self, positions: &[V2], centre: V2, r: &FormationRef) -> bool {
        let n = self.offsets.len();
        if !(2..=MAX_UGVS).contains(&n) || positions.len() != n || self.reassign_gain <= 0.0 {
            return false;
        }
        // Fixed-size buffers: this runs every drive period.
        let mut slots = [[0.0; 2]; MAX_UGVS];
        for (q, &d) in slots.iter_mut().zip(&self.offsets) {
            *q = self.place(d, centre, r);
        }
        let cost = |a: &[usize]| -> f64 {
            positions
                .iter()
                .zip(a)
                .map(|(p, &k)| {
                    slots.get(k).map_or(f64::INFINITY, |q| {
                        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
                    })
                })
                .sum()
        };
        let now = cost(&self.assignment);
        let (mut best_cost, mut best) = (now, [0usize; MAX_UGVS]);
        let mut perm: [usize; MAX_UGVS] = std::array::from_fn(|i| i);
        for_each_permutation(&mut perm[..n], 0, &mut |a| {
            let c = cost(a);
            if c < best_cost {
                best_cost = c;
                best[..n].copy_from_slice(a);
            }
        });
        let gain = now - best_cost;
        let enough =
            gain > self.reassign_gain * now && gain > self.safety_distance * self.safety_distance;
        if enough && best_cost.is_finite() && best[..n] != self.assignment[..] {
            self.assignment.copy_from_slice(&best[..n]);
            return true;
        }
        false
    }

    pub fn len(&self) -> usize {
        self.offsets.len()
    }

    pub fn is_empty(&self) -> bool {
        self.offsets.is_empty()
    }

    /// Largest |d_j| at full size (m).
    pub fn radius_full(&self) -> f64 {
        self.offsets.iter().map(|&d| norm(d)).fold(0.0, f64::max)
    }

    /// Radius of the ground the convoy covers at its smallest, for UGV bodies of
    /// `body_radius` (m): what the planner's d_min must leave room for.
    pub fn footprint_min(&self, body_radius: f64) -> f64 {
        self.radius_full() * self.floor + body_radius
    }

    /// The convoy's scale s(F_r) = max(F_r, floor).
    pub fn scale(&self, f_r: f64) -> f64 {
        f_r.max(self.floor)
    }

    /// The formation reference with the convoy's scale: its size does not change while
    /// the floor holds it.
    pub fn reference(&self, r: &FormationRef) -> FormationRef {
        let floored = r.scale < self.floor;
        FormationRef {
            heading: self.layout_heading(r),
            scale: self.scale(r.scale),
            scale_rate: if floored { 0.0 } else { r.scale_rate },
            ..*r
        }
    }

    /// UGV `j`'s slot about a formation centre `centre` (the reference's heading and
    /// scale); the centre itself for a UGV the layout does not have.
    pub fn slot(&self, j: usize, centre: V2, r: &FormationRef) -> V2 {
        match self.offset_of(j) {
            Some(d) => self.place(d, centre, r),
            None => centre,
        }
    }

    /// Where layout offset `d` lies about `centre`: turned to the layout's heading and
    /// scaled to the convoy's scale.
    fn place(&self, d: V2, centre: V2, r: &FormationRef) -> V2 {
        let o = rotate(d, self.layout_heading(r));
        let s = self.scale(r.scale);
        [centre[0] + s * o[0], centre[1] + s * o[1]]
    }

    /// Velocity of UGV `j`'s slot: v_0 + ω × (s Rot d_j) + ṡ Rot d_j.
    pub fn slot_velocity(&self, j: usize, r: &FormationRef) -> V2 {
        match self.offset_of(j) {
            Some(d) => self.reference(r).slot_velocity(d),
            None => r.velocity,
        }
    }

    /// How far to move UGV `me`'s target away from the others (their estimates):
    /// for each one closer than [`SPACING_MARGIN`]·safety, `gain` metres per metre
    /// inside that distance, straight away from it.
    pub fn spacing_push(&self, me: V2, others: &[V2], gain: f64) -> V2 {
        let reach = SPACING_MARGIN * self.safety_distance;
        let mut push = [0.0, 0.0];
        for o in others {
            let r = [me[0] - o[0], me[1] - o[1]];
            let d = norm(r);
            if d < reach && d > 1e-6 {
                let k = gain * (reach - d) / d;
                push = [push[0] + k * r[0], push[1] + k * r[1]];
            }
        }
        push
    }

    /// The convoy's priority rule, on the speed a UGV at `me` is commanded (`speed`,
    /// negative reversing) with heading `heading`: the speed at which it closes on each
    /// other UGV, v·c − u·q̂ with c the cosine of that UGV's bearing q̂ off the direction
    /// of travel and u its velocity, is held to (d − safety)/[`YIELD_TAU_S`] (none inside
    /// the safety distance); mostly across (c < 1) it may still creep at
    /// [`crate::ugv::CREEP_SPEED`]·(1 − c) to turn away. A UGV moving across or away
    /// from the other (c ≤ 0) is not slowed, so of two in line the one behind yields,
    /// keeping pace with the one ahead, and the one ahead drives on.
    pub fn yield_speed(&self, speed: f64, heading: f64, me: V2, others: &[Neighbour]) -> f64 {
        if !speed.is_finite() || !heading.is_finite() || speed == 0.0 {
            return if speed.is_finite() { speed } else { 0.0 };
        }
        let dir = speed.signum();
        let travel = [dir * heading.cos(), dir * heading.sin()];
        let mut v = speed.abs();
        for o in others {
            let q = [o.position[0] - me[0], o.position[1] - me[1]];
            let d = norm(q);
            if d.is_nan() || d <= 1e-9 {
                continue;
            }
            let c = (q[0] * travel[0] + q[1] * travel[1]) / d;
            let receding = (o.velocity[0] * q[0] + o.velocity[1] * q[1]) / d;
            if c <= 0.0 || !receding.is_finite() {
                continue;
            }

            let closing_max = (d - self.safety_distance).max(0.0) / YIELD_TAU_S + receding;
            let creep = crate::ugv::CREEP_SPEED * (1.0 - c);
            v = v.min((closing_max.max(0.0) / c).max(creep));
        }
        dir * v
    }

    /// Whether a UGV at `now`, driven by `command` (asked at each predicted state,
    /// every [`GUARD_STEP_S`]) over the next `model.horizon` s, keeps `keep` (m) from
    /// every one of `others` (at their broadcast velocities) that lies ahead of its
    /// motion, or, closer than that already, comes no closer: its speed loop takes the
    /// wheel speed towards the commanded speed, and the kinematic bicycle
    /// ẋ = v·(cos θ, sin θ), θ̇ = v·tan δ / L moves it. Only what lies ahead of its
    /// motion counts: one closing from behind, or beside it, is that one's to keep
    /// clear of.
    pub fn arc_clear(
        &self,
        now: &Predicted,
        model: &GuardModel,
        keep: f64,
        others: &[Neighbour],
        command: &mut dyn FnMut(&Predicted) -> UgvCommand,
    ) -> bool {
        let gap_ahead = |s: &Predicted, v: f64| {
            let dir = [v.signum() * s.heading.cos(), v.signum() * s.heading.sin()];
            others
                .iter()
                .map(|o| sub(o.at(s.t), s.position))
                .filter(|q| q[0] * dir[0] + q[1] * dir[1] > 0.0)
                .map(norm)
                .fold(f64::INFINITY, f64::min)
        };
        let dt = GUARD_STEP_S;
        let dv_max = model.accel_max * dt;
        let mut s = *now;
        let steps = (model.horizon / dt).ceil().max(0.0) as usize;
        let mut need = None;
        for _ in 0..steps {
            let c = command(&s);
            let v = s.speed + (model.speed_gain * dt * (c.speed - s.speed)).clamp(-dv_max, dv_max);
            let need =
                *need.get_or_insert_with(|| keep.min(gap_ahead(&s, c.speed) - GUARD_SLACK_M));
            if model.wheelbase > 0.0 {
                s.heading += v * c.steer.tan() / model.wheelbase * dt;
            }
            s.position = [
                s.position[0] + v * s.heading.cos() * dt,
                s.position[1] + v * s.heading.sin() * dt,
            ];
            s.speed = v;
            s.t += dt;
            if gap_ahead(&s, v) < need {
                return false;
            }
        }
        true
    }
}

/// Inside the distance it keeps, the arc guard lets an arc end this much (m) closer than
/// the UGV is: the estimates it predicts from are noisy.
pub const GUARD_SLACK_M: f64 = 0.02;

impl Neighbour {
    /// Where it will be in `t` s at its broadcast velocity.
    pub fn at(&self, t: f64) -> V2 {
        [
            self.position[0] + self.velocity[0] * t,
            self.position[1] + self.velocity[1] * t,
        ]
    }
}

/// A UGV's chassis as the arc guard predicts it ([`Convoy::arc_clear`]): its speed
/// loop (gain `speed_gain` 1/s, limit `accel_max` m/s²), its wheelbase (m) and how far
/// ahead it is predicted (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardModel {
    pub speed_gain: f64,
    pub accel_max: f64,
    pub wheelbase: f64,
    pub horizon: f64,
}

/// A UGV's predicted state `t` s ahead: position, heading and wheel speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Predicted {
    pub position: V2,
    pub heading: f64,
    pub speed: f64,
    pub t: f64,
}

/// The sampling step (s) of [`Convoy::arc_clear`].
pub const GUARD_STEP_S: f64 = 0.1;
