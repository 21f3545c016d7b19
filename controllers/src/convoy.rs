//! The UGV convoy under the formation: each UGV's slot in the formation frame (a small
//! regular polygon scaled with F_r and floored so that the UGVs keep their safety
//! distance), its footprint, and the spacing push and priority rule that keep two UGVs
//! apart when their tracking errors bring them close.

use crate::{norm, rotate, FormationRef, V2};

/// The convoy never shrinks below this multiple of the UGVs' safety distance between
/// neighbours: a margin for their tracking errors.
pub const SPACING_MARGIN: f64 = 1.5;

/// The most UGVs one formation guides.
pub const MAX_UGVS: usize = 4;

/// The convoy's layout: offsets d_j in the formation frame at full size (the leader's
/// heading along +x), UGV j's slot being T_r + s(F_r)·Rot(ψ)·d_j.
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
            offsets,
            spacing,
            safety_distance,
            floor,
        }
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
            scale: self.scale(r.scale),
            scale_rate: if floored { 0.0 } else { r.scale_rate },
            ..*r
        }
    }

    /// UGV `j`'s slot about a formation centre `centre` (the reference's heading and
    /// scale); the centre itself for a UGV the layout does not have.
    pub fn slot(&self, j: usize, centre: V2, r: &FormationRef) -> V2 {
        let Some(&d) = self.offsets.get(j) else {
            return centre;
        };
        let o = rotate(d, r.heading);
        let s = self.scale(r.scale);
        [centre[0] + s * o[0], centre[1] + s * o[1]]
    }

    /// Velocity of UGV `j`'s slot: v_0 + ω × (s Rot d_j) + ṡ Rot d_j.
    pub fn slot_velocity(&self, j: usize, r: &FormationRef) -> V2 {
        match self.offsets.get(j) {
            Some(&d) => self.reference(r).slot_velocity(d),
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
}
