//! Formation graphs: templates (slots around a virtual leader), minimally rigid edge
//! sets, the edge function φ, the rigidity matrix R(p) of eqs. (3)/(4) and the rank test
//! of Section II-B.

use crate::{sub, ControlError, V2};

/// A formation: node 0 is the virtual leader at the origin of the template, nodes
/// 1..=n the followers; `slots[i]` is node i's offset from the leader at full size.
#[derive(Debug, Clone, PartialEq)]
pub struct Formation {
    pub slots: Vec<V2>,
    pub edges: Vec<(usize, usize)>,
}

impl Formation {
    /// `followers` UAVs on a regular polygon of radius `r_max` around the leader, the first
    /// at angle 0 (pointing along the direction of travel), with the default minimally
    /// rigid edges.
    pub fn regular_polygon(followers: usize, r_max: f64) -> Result<Self, ControlError> {
        if !(r_max.is_finite() && r_max > 0.0) {
            return Err(ControlError::BadParameter {
                what: "r_max",
                value: r_max,
            });
        }
        let mut slots = vec![[0.0, 0.0]];
        for i in 0..followers {
            let a = 2.0 * std::f64::consts::PI * i as f64 / followers as f64;
            slots.push([r_max * a.cos(), r_max * a.sin()]);
        }
        let edges = default_edges(slots.len())?;
        Self::new(slots, edges)
    }

    /// A formation from explicit slots (node 0 = leader) and edges, rejected unless the
    /// graph is minimally rigid at the slots.
    pub fn new(slots: Vec<V2>, edges: Vec<(usize, usize)>) -> Result<Self, ControlError> {
        let n = slots.len();
        if n < 3 {
            return Err(ControlError::TooFewNodes(n));
        }
        let mut seen = std::collections::BTreeSet::new();
        for &(a, b) in &edges {
            if a == b || a >= n || b >= n {
                return Err(ControlError::BadEdge(a, b, n));
            }
            if !seen.insert((a.min(b), a.max(b))) {
                return Err(ControlError::DuplicateEdge(a, b));
            }
        }
        let needed = 2 * n - 3;
        if edges.len() != needed {
            return Err(ControlError::WrongEdgeCount {
                edges: edges.len(),
                nodes: n,
                needed,
            });
        }
        let rank = rigidity_rank(&slots, &edges);
        if rank != needed {
            return Err(ControlError::NotRigid { rank, needed });
        }
        Ok(Self { slots, edges })
    }

    pub fn nodes(&self) -> usize {
        self.slots.len()
    }

    pub fn followers(&self) -> usize {
        self.slots.len() - 1
    }

    /// Desired distances d*_ab at full size, one per edge.
    pub fn distances(&self) -> Vec<f64> {
        self.edges
            .iter()
            .map(|&(a, b)| crate::norm(sub(self.slots[a], self.slots[b])))
            .collect()
    }

    /// Smallest distance between any two nodes at full size.
    pub fn min_pair_distance(&self) -> f64 {
        let mut m = f64::INFINITY;
        for i in 0..self.slots.len() {
            for j in i + 1..self.slots.len() {
                m = m.min(crate::norm(sub(self.slots[i], self.slots[j])));
            }
        }
        m
    }

    /// Smallest distance between two followers (the physical UAVs) at full size.
    pub fn min_follower_distance(&self) -> f64 {
        let mut m = f64::INFINITY;
        for i in 1..self.slots.len() {
            for j in i + 1..self.slots.len() {
                m = m.min(crate::norm(sub(self.slots[i], self.slots[j])));
            }
        }
        m
    }

    /// Radius of the enclosing circle about the leader at full size.
    pub fn radius(&self) -> f64 {
        self.slots
            .iter()
            .map(|&s| crate::norm(s))
            .fold(0.0, f64::max)
    }
}

/// The default minimally rigid edge set for `nodes` nodes (0 = leader): every spoke
/// (0, i) and the ring (i, i+1) without its closing edge: (n−1) + (n−2) = 2n − 3 edges.
pub fn default_edges(nodes: usize) -> Result<Vec<(usize, usize)>, ControlError> {
    if nodes < 3 {
        return Err(ControlError::TooFewNodes(nodes));
    }
    let mut e: Vec<(usize, usize)> = (1..nodes).map(|i| (0, i)).collect();
    e.extend((1..nodes - 1).map(|i| (i, i + 1)));
    Ok(e)
}

/// Edge function φ(p): squared lengths of the edges.
pub fn edge_function(p: &[V2], edges: &[(usize, usize)]) -> Vec<f64> {
    edges
        .iter()
        .map(|&(a, b)| {
            let d = sub(p[a], p[b]);
            d[0] * d[0] + d[1] * d[1]
        })
        .collect()
}

/// The rigidity matrix R(p) = ½ ∂φ/∂p of eq. (3), row-major l × 2n: the row of edge
/// (a, b) holds (p_a − p_b)ᵀ in a's columns and (p_b − p_a)ᵀ in b's, eq. (4).
pub fn rigidity_matrix(p: &[V2], edges: &[(usize, usize)]) -> Vec<f64> {
    let cols = 2 * p.len();
    let mut r = vec![0.0; edges.len() * cols];
    for (e, &(a, b)) in edges.iter().enumerate() {
        let d = sub(p[a], p[b]);
        let row = &mut r[e * cols..(e + 1) * cols];
        row[2 * a] = d[0];
        row[2 * a + 1] = d[1];
        row[2 * b] = -d[0];
        row[2 * b + 1] = -d[1];
    }
    r
}

/// Numerical rank of R(p) (Gaussian elimination with partial pivoting, relative
/// tolerance). A 2D framework of n nodes is rigid iff the rank is 2n − 3.
pub fn rigidity_rank(p: &[V2], edges: &[(usize, usize)]) -> usize {
    let rows = edges.len();
    let cols = 2 * p.len();
    let mut m = rigidity_matrix(p, edges);
    let scale = m
        .iter()
        .fold(0.0f64, |s, v| s.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let tol = 1e-9 * scale * (rows.max(cols) as f64);
    let mut rank = 0;
    for c in 0..cols {
        if rank == rows {
            break;
        }
        let (piv, val) = (rank..rows)
            .map(|r| (r, m[r * cols + c].abs()))
            .fold((rank, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        if val <= tol {
            continue;
        }
        for k in 0..cols {
            m.swap(rank * cols + k, piv * cols + k);
        }
        let pv = m[rank * cols + c];
        for r in 0..rows {
            if r != rank {
                let f = m[r * cols + c] / pv;
                if f != 0.0 {
                    for k in c..cols {
                        m[r * cols + k] -= f * m[rank * cols + k];
                    }
                }
            }
        }
        rank += 1;
    }
    rank
}
