//! Reconfiguration after a UAV is lost: new slots for the survivors (a regular polygon of
//! n − 1, or the old slots kept), slots assigned to minimise the total squared travel
//! (Hungarian method), and a new minimally rigid graph grown by Henneberg type-I steps.
//! The simulator's fault handling (issue 19) builds on these; the RGC precomputation is
//! [`crate::rgc::Rgc::new`] on the result.

use crate::graph::Formation;
pub use crate::shapes::{henneberg, Grown};
use crate::{sub, ControlError, V2};

/// Rotations of the new polygon tried over one symmetry period, by default (world file
/// `faults_monitor.polygon_turns`).
pub const POLYGON_TURNS: usize = 24;

/// How the survivors' slots are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotRule {
    /// A regular polygon of the survivors at the same radius, turned (in `1/turns` steps
    /// of its symmetry period) to the least total travel; with two survivors (a "2-gon"
    /// is collinear with the leader, not rigid) the old slots are kept.
    RegularPolygon { turns: usize },
    /// Each survivor may take any of the old slots of the survivors (the lost UAV's slot
    /// stays empty).
    KeepSlots,
}

/// The rebuilt formation and who flies where.
#[derive(Debug, Clone, PartialEq)]
pub struct Reconfiguration {
    pub formation: Formation,
    /// `node_of[k]`: the new node (1-based follower index) of the k-th survivor.
    pub node_of: Vec<usize>,
    /// Total squared distance from the survivors' positions to their new slots (m²).
    pub cost: f64,
}

/// Optimal assignment for a square cost matrix (row-major, `n`×`n`): `col_of[row]`,
/// minimising Σ cost[row][col_of[row]]. The Hungarian method with potentials
/// (Kuhn–Munkres, O(n³)). Non-finite costs count as +∞ (never chosen while a finite
/// assignment exists).
pub fn hungarian(cost: &[f64], n: usize) -> Vec<usize> {
    if n == 0 || cost.len() != n * n {
        return Vec::new();
    }
    let big = cost
        .iter()
        .filter(|c| c.is_finite())
        .fold(0.0f64, |m, c| m.max(c.abs()))
        * (n as f64 + 1.0)
        + 1.0;
    let c = |i: usize, j: usize| {
        let v = cost[i * n + j];
        if v.is_finite() {
            v
        } else {
            big
        }
    };
    // 1-based potentials u (rows), v (columns); p[j] = row matched to column j.
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0);
            for j in 1..=n {
                if !used[j] {
                    let cur = c(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            if j1 == 0 {
                break; // only on NaN input; the costs are sanitised above
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut col_of = vec![0usize; n];
    for (j, &row) in p.iter().enumerate().skip(1) {
        if let Some(r) = row.checked_sub(1).and_then(|r| col_of.get_mut(r)) {
            *r = j - 1;
        }
    }
    col_of
}

/// Rebuild a formation for the survivors: `old` the formation before the loss, `lost`
/// the lost follower's node (1-based), `positions[k]` the k-th survivor's position in the
/// template frame (Rot(−ψ)(p − p_L)/F_r), survivors in the order of their old nodes.
pub fn reconfigure(
    old: &Formation,
    lost: usize,
    positions: &[V2],
    rule: SlotRule,
) -> Result<Reconfiguration, ControlError> {
    let n_old = old.followers();
    if lost == 0 || lost > n_old {
        return Err(ControlError::BadLostNode {
            lost,
            followers: n_old,
        });
    }
    let m = n_old - 1;
    if positions.len() != m {
        return Err(ControlError::WrongAgentCount {
            expected: m,
            got: positions.len(),
        });
    }
    if m < 2 {
        return Err(ControlError::TooFewNodes(m + 1));
    }
    let candidates: Vec<Vec<V2>> = match rule {
        SlotRule::RegularPolygon { turns } if m >= 3 => {
            // The polygon's rotation is free: try `turns` turns over one symmetry period
            // and keep the one with the least total travel.
            let turns = turns.max(1);
            let base = Formation::regular_polygon(m, old.radius())?.slots;
            let period = std::f64::consts::TAU / m as f64;
            (0..turns)
                .map(|k| {
                    let a = period * k as f64 / turns as f64;
                    base.iter().map(|&q| crate::rotate(q, a)).collect()
                })
                .collect()
        }
        _ => vec![std::iter::once([0.0, 0.0])
            .chain(
                old.slots
                    .iter()
                    .enumerate()
                    .skip(1)
                    .filter(|(i, _)| *i != lost)
                    .map(|(_, s)| *s),
            )
            .collect()],
    };
    let mut best: Option<(f64, Vec<V2>, Vec<usize>)> = None;
    for slots in candidates {
        let mut cost = Vec::with_capacity(m * m);
        for p in positions {
            for s in &slots[1..] {
                let d = sub(*p, *s);
                cost.push(d[0] * d[0] + d[1] * d[1]);
            }
        }
        let col_of = hungarian(&cost, m);
        let total: f64 = col_of
            .iter()
            .enumerate()
            .map(|(r, &c)| cost.get(r * m + c).copied().unwrap_or(f64::INFINITY))
            .sum();
        if best.as_ref().is_none_or(|b| total < b.0) {
            best = Some((total, slots, col_of));
        }
    }
    let Some((total, slots, col_of)) = best else {
        return Err(ControlError::TooFewNodes(m + 1));
    };
    // Grow the graph on the chosen slots; the order it picks renumbers the nodes.
    let (ordered, edges) = henneberg(&slots)?;
    let node_of_slot: Vec<usize> = slots[1..]
        .iter()
        .map(|q| ordered.iter().position(|o| o == q).unwrap_or(0))
        .collect();
    let col_of: Vec<usize> = col_of
        .iter()
        .map(|&c| node_of_slot.get(c).copied().unwrap_or(0).saturating_sub(1))
        .collect();
    let slots = ordered;
    let formation = Formation::new(slots, edges)?;
    Ok(Reconfiguration {
        formation,
        node_of: col_of.iter().map(|c| c + 1).collect(),
        cost: total,
    })
}

/// The formation's graph without the edges in `lost` (node pairs, either order; pairs
/// that are not edges are ignored), made minimally rigid again on the same slots: each
/// removed edge is replaced by the first pair (edges to the virtual leader first, then
/// the others in node order) that is neither an edge nor lost and restores the rank
/// 2n − 3. The virtual leader is every UAV's own reference, so its edges never fail.
pub fn without_edges(old: &Formation, lost: &[(usize, usize)]) -> Result<Formation, ControlError> {
    let same = |e: (usize, usize), f: (usize, usize)| e == f || (e.1, e.0) == f;
    let banned = |e: (usize, usize)| lost.iter().any(|&l| same(e, l));
    let mut edges: Vec<(usize, usize)> =
        old.edges.iter().copied().filter(|&e| !banned(e)).collect();
    let n = old.nodes();
    let needed = (2 * n).saturating_sub(3);
    let mut rank = crate::graph::rigidity_rank(&old.slots, &edges);
    for i in 0..n {
        for j in i + 1..n {
            if rank >= needed {
                break;
            }
            let e = (i, j);
            if banned(e) || edges.iter().any(|&f| same(e, f)) {
                continue;
            }
            edges.push(e);
            let r = crate::graph::rigidity_rank(&old.slots, &edges);
            if r > rank {
                rank = r;
            } else {
                edges.pop();
            }
        }
    }
    if rank < needed {
        return Err(ControlError::NotRigid { rank, needed });
    }
    Formation::new(old.slots.clone(), edges)
}
