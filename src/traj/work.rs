//! The fit's shared data: the corridor a fit keeps to ([`CorridorFit`]), the working set
//! of nodes, times and per-piece corridor guards ([`Work`], [`Guard`]). A leaf: the fit
//! loop (`fit`) and the corridor remedies (`guard`) both act on it.

use super::minsnap::NodeDerivs;
use super::polynomial::{Piece, Trajectory};
use crate::plan::Corridor;

/// The corridor, the F_u floor the trajectory keeps, and the path the nodes were
/// sampled from.
pub struct CorridorFit<'a> {
    pub corridor: &'a Corridor,
    /// Every checked point of the trajectory has F_u ≥ this (0: inside R_s is enough).
    pub floor: f64,
    pub path: &'a [[f64; 2]],
    pub node_s: &'a [f64],
}

impl CorridorFit<'_> {
    /// The point is in R_s with F_u at or above the floor.
    pub fn admits(&self, p: [f64; 2]) -> bool {
        cell_in_corridor(self.corridor, p) && self.corridor.f_u.sample(p) >= self.floor
    }

    /// Every point of `p` at τ = k/n, k = 0..=n, is admitted: the points, in order, are
    /// [`Piece::derivative`]'s positions, evaluated a batch at a time with the same
    /// Horner steps side by side, and the first one refused ends the check.
    fn admits_along(&self, p: &Piece, n: usize) -> bool {
        const BATCH: usize = 32;
        let [cx, cy] = &p.coef;
        let mut from = 0usize;
        while from <= n {
            let m = (n + 1 - from).min(BATCH);
            let tau: [f64; BATCH] = std::array::from_fn(|k| (from + k) as f64 / n as f64);
            let (mut x, mut y) = ([0.0f64; BATCH], [0.0f64; BATCH]);
            for (a, b) in cx.iter().zip(cy).rev() {
                for ((x, y), t) in x.iter_mut().zip(y.iter_mut()).zip(&tau) {
                    *x = *x * t + a;
                    *y = *y * t + b;
                }
            }
            if x.iter()
                .zip(&y)
                .take(m)
                .any(|(x, y)| !self.admits([*x, *y]))
            {
                return false;
            }
            from += m;
        }
        true
    }

    /// Pieces with a checked point the corridor does not admit (points at most a
    /// quarter cell apart along each piece, and at least 48 per piece).
    pub fn violations(&self, traj: &Trajectory) -> Vec<usize> {
        let step = 0.25 * self.corridor.f_u.cell;
        traj.pieces
            .iter()
            .enumerate()
            .filter(|(_, p)| {
                let chord = (p.derivative(0, 1.0, 0) - p.derivative(0, 0.0, 0))
                    .hypot(p.derivative(1, 1.0, 0) - p.derivative(1, 0.0, 0));
                // Chord plus a bound on the bulge, over the step (capped).
                let n = ((2.0 * chord / step).ceil() as usize).clamp(48, 20_000);
                !self.admits_along(p, n)
            })
            .map(|(i, _)| i)
            .collect()
    }
}

/// The fit's working set: nodes (growing with splits), their arclengths, piece times and
/// the pieces' corridor guards.
#[derive(Clone)]
pub(super) struct Work {
    pub nodes: Vec<[f64; 2]>,
    pub node_s: Vec<f64>,
    pub times: Vec<f64>,
    /// Per piece, how much the speed profile is slowed there (≥ 1).
    pub slowdown: Vec<f64>,
    pub guards: Vec<Guard>,
    pub start: NodeDerivs,
}

/// Per-piece corridor state in the safety loop.
#[derive(Clone, Copy, Debug)]
pub(super) struct Guard {
    pub active: bool,
    pub width: f64,
    pub samples: usize,
    pub tightened: usize,
    /// How often this piece's ancestors were split.
    pub splits: usize,
}

impl Default for Guard {
    fn default() -> Self {
        Self {
            active: false,
            width: 0.0,
            samples: 8,
            tightened: 0,
            splits: 0,
        }
    }
}

/// The cell containing `p` is in R_s. A point on the map's edge (a goal there, within
/// rounding of the polynomial evaluation) belongs to the edge cell.
pub fn cell_in_corridor(c: &Corridor, p: [f64; 2]) -> bool {
    const EDGE: f64 = 1e-6;
    let f = &c.f_u;
    let (w, h) = (f.nx as f64 * f.cell, f.ny as f64 * f.cell);
    if !(p[0].is_finite() && p[1].is_finite())
        || p[0] < -EDGE
        || p[1] < -EDGE
        || p[0] > w + EDGE
        || p[1] > h + EDGE
    {
        return false;
    }
    let x = ((p[0].max(0.0) / f.cell) as usize).min(f.nx - 1);
    let y = ((p[1].max(0.0) / f.cell) as usize).min(f.ny - 1);
    c.contains(y * f.nx + x)
}
