//! Safety barrier certificates between UAVs (Wang, Ames & Egerstedt, "Safety barrier
//! certificates for collisions-free multirobot systems", IEEE T-RO 2017): the least
//! change to the commanded velocities that keeps every pair's barrier
//! h_ab = |p_a − p_b|² − d_s² from falling faster than ḣ_ab ≥ −γ·h_ab.
//!
//! For single integrators ṗ = u the condition of a pair is linear in the commands,
//! 2(p_a − p_b)ᵀ(u_a − u_b) + γ·h_ab ≥ 0, and is met with the pair sharing the
//! correction equally (the least change to both). The constraints of all pairs are
//! met together by a few Gauss–Seidel sweeps of these projections, in pair order (a
//! deterministic stand-in for the joint quadratic programme). A pair that moves rigidly
//! (common translation, rotation about any point) has ḣ = 0 and is never touched, so
//! the certificate is zero in the formation; it only binds when two UAVs close on each
//! other faster than γ(d² − d_s²)/(2d), which goes to zero at d = d_s.

use crate::{dot, sub, V2};

/// Sweeps over the pairs per step: the projections of one sweep may undo each other
/// where three UAVs close on one point; a few sweeps settle them.
const SWEEPS: usize = 4;

/// The barrier's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Barrier {
    /// γ (1/s): how fast a pair's barrier may fall; 0 = off.
    pub gamma: f64,
    /// d_s (m): the distance no two UAVs may close below.
    pub distance: f64,
}

impl Barrier {
    /// Whether it acts at all.
    pub fn is_on(&self) -> bool {
        self.gamma > 0.0 && self.distance > 0.0
    }

    /// The farthest pair distance at which commands bounded by `u_max` can break the
    /// condition: γ(d² − d_s²) = 4·u_max·d (the largest closing rate is 2·u_max·2d).
    pub fn range(&self, u_max: f64) -> f64 {
        let b = 4.0 * u_max / self.gamma;
        0.5 * (b + (b * b + 4.0 * self.distance * self.distance).sqrt())
    }

    /// Change `u` (the commands of the UAVs at `pos`) as little as the pairs' conditions
    /// allow; `pairs` is scratch space reused across calls (no allocation once warm).
    /// Pairs beyond [`Barrier::range`] are skipped.
    pub fn certify(&self, pos: &[V2], u: &mut [V2], u_max: f64, pairs: &mut Vec<(usize, usize)>) {
        pairs.clear();
        if !self.is_on() || pos.len() != u.len() {
            return;
        }
        let range2 = self.range(u_max).powi(2);
        for a in 0..pos.len() {
            for b in a + 1..pos.len() {
                let d = sub(pos[a], pos[b]);
                if dot(d, d) < range2 {
                    pairs.push((a, b));
                }
            }
        }
        let ds2 = self.distance * self.distance;
        for _ in 0..SWEEPS {
            let mut moved = false;
            for &(a, b) in pairs.iter() {
                let d = sub(pos[a], pos[b]);
                let dd = dot(d, d);
                if dd < 1e-12 {
                    continue;
                }
                let g = 2.0 * dot(d, sub(u[a], u[b])) + self.gamma * (dd - ds2);
                if g < 0.0 {
                    // Least-norm change of (u_a, u_b) onto g = 0: the gradient is
                    // (2d, −2d), of squared norm 8|d|².
                    let l = -g / (8.0 * dd);
                    for k in 0..2 {
                        u[a][k] += 2.0 * l * d[k];
                        u[b][k] -= 2.0 * l * d[k];
                    }
                    moved = true;
                }
            }
            if !moved {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(b: &Barrier, pos: &[V2], u: &[V2], i: usize, j: usize) -> f64 {
        let d = sub(pos[i], pos[j]);
        2.0 * dot(d, sub(u[i], u[j])) + b.gamma * (dot(d, d) - b.distance * b.distance)
    }

    #[test]
    fn a_head_on_pair_slows_to_the_allowed_closing_rate_and_rigid_motion_is_untouched() {
        let b = Barrier {
            gamma: 1.0,
            distance: 1.5,
        };
        let pos = [[0.0, 0.0], [3.0, 0.0]];
        let mut u = [[6.0, 0.0], [-6.0, 0.0]];
        let mut pairs = Vec::new();
        b.certify(&pos, &mut u, 6.0, &mut pairs);
        assert!(g(&b, &pos, &u, 0, 1).abs() < 1e-12);
        // Shared equally: both slowed by the same amount.
        assert!((u[0][0] + u[1][0]).abs() < 1e-12 && u[0][1] == 0.0);
        // The same pair translating together and turning about a point: untouched.
        let mut rigid = [[2.0, 1.0 + 0.3 * 0.0], [2.0, 1.0 + 0.3 * 3.0]];
        let before = rigid;
        b.certify(&pos, &mut rigid, 6.0, &mut pairs);
        assert_eq!(rigid, before);
    }

    #[test]
    fn three_closing_on_one_point_all_meet_their_conditions() {
        let b = Barrier {
            gamma: 1.0,
            distance: 1.5,
        };
        let pos = [[0.0, 0.0], [2.0, 0.0], [1.0, 1.8]];
        let c = [1.0, 0.6];
        let mut u: Vec<V2> = pos
            .iter()
            .map(|p| [3.0 * (c[0] - p[0]), 3.0 * (c[1] - p[1])])
            .collect();
        let mut pairs = Vec::new();
        b.certify(&pos, &mut u, 6.0, &mut pairs);
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            assert!(g(&b, &pos, &u, i, j) > -1e-3, "pair {i}-{j}");
        }
    }
}
