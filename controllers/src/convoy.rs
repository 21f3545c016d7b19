//! The UGV convoy under the formation: each UGV's slot in the formation frame (a small
//! regular polygon scaled with F_r and floored so that the UGVs keep their safety
//! distance), its footprint, and the spacing push that keeps two UGVs apart when their
//! tracking errors bring them close.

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
}
