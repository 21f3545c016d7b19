//! Formation shapes for many UAVs: the paper's regular polygon, concentric rings and a
//! hexagonal lattice around the virtual leader, and slot lists, each with a minimally
//! rigid graph grown by Henneberg type-I steps ([`henneberg`]).

use crate::graph::Formation;
use crate::{norm, sub, ControlError, V2};
use std::f64::consts::{PI, TAU};

/// Where the followers sit around the leader at full size.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// One regular polygon of radius r_max (the paper's; its default graph is the fan
    /// of [`crate::graph::default_edges`]: every spoke and the open ring).
    Polygon,
    /// Concentric rings at r_max·k/K, k = 1..K, the fewest rings whose chords hold
    /// the followers at least r_max/K apart ([`ring_slots`]).
    Rings,
    /// The followers on the hexagonal lattice points nearest the leader, the lattice
    /// scaled so that the farthest is at r_max ([`lattice_slots`]).
    Lattice,
    /// Explicit offsets from the leader (m at full size), one per follower.
    Slots(Vec<V2>),
}

impl Formation {
    /// `followers` UAVs in `shape` within radius `r_max`; the polygon keeps its fan graph,
    /// every other shape gets the Henneberg graph of its slots (their order as grown).
    pub fn of_shape(shape: &Shape, followers: usize, r_max: f64) -> Result<Self, ControlError> {
        if !(r_max.is_finite() && r_max > 0.0) {
            return Err(ControlError::BadParameter {
                what: "r_max",
                value: r_max,
            });
        }
        let offsets = match shape {
            Shape::Polygon => return Self::regular_polygon(followers, r_max),
            Shape::Rings => ring_slots(followers, r_max),
            Shape::Lattice => lattice_slots(followers, r_max),
            Shape::Slots(s) => {
                if s.len() != followers {
                    return Err(ControlError::WrongAgentCount {
                        expected: followers,
                        got: s.len(),
                    });
                }
                s.clone()
            }
        };
        let slots: Vec<V2> = std::iter::once([0.0, 0.0]).chain(offsets).collect();
        let (slots, edges) = henneberg(&slots)?;
        Self::new(slots, edges)
    }
}

/// One or two followers at r_max: two opposite each other would be collinear with the
/// leader (no rigid graph), so they sit 120° apart (the lattice's and the rings' rule
/// for two).
fn pair(followers: usize, r_max: f64) -> Vec<V2> {
    let a = TAU / 3.0;
    [[r_max, 0.0], [r_max * a.cos(), r_max * a.sin()]]
        .into_iter()
        .take(followers)
        .collect()
}

/// Followers a ring of radius `k·Δ` holds with chords of at least Δ: ⌊π / asin(1/(2k))⌋
/// (6, 12, 18, 25, 31, ...).
fn ring_capacity(k: usize) -> usize {
    (PI / (0.5 / k as f64).asin() + 1e-9).floor() as usize
}

/// Concentric rings at radii r_max·k/K (k = 1..K), K the fewest rings that hold
/// `followers` with neighbours on a ring at least Δ = r_max/K apart; the followers are
/// shared out in proportion to each ring's capacity (largest remainders, outer rings
/// first), each ring's first slot at angle 0 turned by half a step on every other ring.
/// Every pair is at least Δ apart: on a ring by its capacity, across rings by Δ of
/// radius. Outer ring first, counter-clockwise from the direction of travel; with one
/// ring (up to 6 followers) the polygon's slots.
pub fn ring_slots(followers: usize, r_max: f64) -> Vec<V2> {
    if followers < 3 {
        return pair(followers, r_max);
    }
    let mut rings = 1;
    while (1..=rings).map(ring_capacity).sum::<usize>() < followers {
        rings += 1;
    }
    let caps: Vec<usize> = (1..=rings).map(ring_capacity).collect();
    let total: usize = caps.iter().sum();
    // Largest remainders of followers·cap_k/total, capped at each ring's capacity.
    let mut counts: Vec<usize> = caps.iter().map(|&c| followers * c / total).collect();
    let mut order: Vec<usize> = (0..rings).rev().collect();
    order.sort_by_key(|&k| std::cmp::Reverse((followers * caps[k]) % total));
    let mut left = followers - counts.iter().sum::<usize>();
    while left > 0 {
        let before = left;
        for &k in &order {
            if left > 0 && counts[k] < caps[k] {
                counts[k] += 1;
                left -= 1;
            }
        }
        if left == before {
            break; // unreachable: the rings hold them all
        }
    }
    let step = r_max / rings as f64;
    let mut out = Vec::with_capacity(followers);
    for k in (1..=rings).rev() {
        let c = counts[k - 1];
        let r = step * k as f64;
        let turn = if (rings - k) % 2 == 1 { 0.5 } else { 0.0 };
        for i in 0..c {
            let a = TAU * (i as f64 + turn) / c as f64;
            out.push([r * a.cos(), r * a.sin()]);
        }
    }
    out
}

/// The `followers` points of a hexagonal lattice nearest the leader (the leader's own
/// point left out), by shells of equal radius; a shell only partly taken gives up
/// points spread evenly in angle. Scaled so that the farthest is at `r_max`: every
/// pair is at least the lattice spacing apart, r_max / (the farthest shell's radius).
pub fn lattice_slots(followers: usize, r_max: f64) -> Vec<V2> {
    if followers < 3 {
        return pair(followers, r_max);
    }
    let half = 3.0_f64.sqrt() / 2.0;
    let mut extent: i64 = 1;
    loop {
        // Shells, in unit spacing, of the lattice points within `extent` steps.
        let mut pts: Vec<(f64, f64, V2)> = Vec::new();
        for i in -extent..=extent {
            for j in -extent..=extent {
                let p = [i as f64 + 0.5 * j as f64, half * j as f64];
                let r = norm(p);
                if r > 1e-9 {
                    let a = p[1].atan2(p[0]).rem_euclid(TAU);
                    pts.push((r, a, p));
                }
            }
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        // Only shells within `extent·half` are complete in this window.
        let complete = extent as f64 * half;
        let inside = pts.iter().filter(|p| p.0 <= complete + 1e-9).count();
        if inside < followers {
            extent += 1;
            continue;
        }
        let mut out = Vec::with_capacity(followers);
        let mut k = 0;
        while k < pts.len() && out.len() < followers {
            let shell_r = pts[k].0;
            let end = pts[k..]
                .iter()
                .position(|p| p.0 > shell_r + 1e-9)
                .map_or(pts.len(), |e| k + e);
            let shell = &pts[k..end];
            let want = (followers - out.len()).min(shell.len());
            for j in 0..want {
                out.push(shell[j * shell.len() / want].2);
            }
            k = end;
        }
        let far = out.iter().map(|&p| norm(p)).fold(0.0, f64::max);
        let s = r_max / far.max(1e-12);
        return out.into_iter().map(|p| [p[0] * s, p[1] * s]).collect();
    }
}

/// The two placed nodes nearest to `p` whose directions from it are not (nearly)
/// collinear, if any.
fn anchors(slots: &[V2], placed: &[usize], p: V2) -> Option<(usize, usize)> {
    let mut near: Vec<(f64, usize)> = placed
        .iter()
        .map(|&j| {
            let d = sub(slots[j], p);
            (d[0].hypot(d[1]), j)
        })
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let (_, first) = *near.first()?;
    let u = sub(slots[first], p);
    let second = near[1..].iter().map(|&(_, j)| j).find(|&j| {
        let w = sub(slots[j], p);
        let cross = u[0] * w[1] - u[1] * w[0];
        cross.abs() > 1e-3 * (u[0].hypot(u[1]) * w[0].hypot(w[1]))
    })?;
    Some((first, second))
}

/// Reordered slots and the edges over them.
pub type Grown = (Vec<V2>, Vec<(usize, usize)>);

/// A minimally rigid graph over `slots` (node 0 = leader) by Henneberg type-I steps:
/// the slots reordered so that node 1 is tied to the leader and every later node to the
/// two nearest earlier nodes whose directions from it are not (nearly) collinear (each
/// step keeps the rank: 2n − 3 edges). Returns the reordered slots and the edges.
pub fn henneberg(slots: &[V2]) -> Result<Grown, ControlError> {
    let n = slots.len();
    if n < 3 {
        return Err(ControlError::TooFewNodes(n));
    }
    // `order[k]`: the input index of node k.
    let mut order = vec![0usize, 1];
    let mut edges = vec![(0, 1)];
    let mut rest: Vec<usize> = (2..n).collect();
    while !rest.is_empty() {
        let next = rest
            .iter()
            .enumerate()
            .find_map(|(i, &c)| anchors(slots, &order, slots[c]).map(|a| (i, c, a)));
        let Some((i, c, (a, b))) = next else {
            return Err(ControlError::NotRigid {
                rank: 2 * order.len() - 3,
                needed: 2 * n - 3,
            });
        };
        rest.remove(i);
        let k = order.len();
        let node = |input: usize| order.iter().position(|&o| o == input).unwrap_or(0);
        edges.push((node(a), k));
        edges.push((node(b), k));
        order.push(c);
    }
    Ok((order.iter().map(|&i| slots[i]).collect(), edges))
}
