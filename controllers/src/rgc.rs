//! The rigid-graph controller (RGC) of Section III-D with a virtual leader.
//!
//! Full form, eq. (15) split by leader and follower columns (DESIGN.md §3):
//! u_F = R_F⁺(p̄)(−k_v z + d_v) + v_{d,F}, R_F⁺ = R_Fᵀ(R_F R_Fᵀ)⁻¹, with
//! z_ab = |p̄_ab|² − d_ab² (10), d_v = [d_ab ḋ_ab] (13), d_ab(t) = d*_ab·F_r(t) (19) and the
//! rigid-motion velocity v_da = v_0 + ω_0 × (p_a − p_L) (16)/(19). The leader moves on
//! T_r(t) exactly, so R·v = −k_v z + d_v and V̇ = −4k_v V (17): V(t) = V(0)·e^{−4k_v t}.
//!
//! Per-agent form, eq. (20) read as the gradient law each agent computes from its own
//! edges: u_a = −k_v Σ_b p̄_ab z_ab + v_da + (Ḟ_r/F_r)(p_a − p_L), i.e. Rᵀ in place of R⁺
//! on the distance errors (k_v then has units 1/(m²·s)). The size rate enters as the
//! dilation about the leader, part of the formation's similarity motion that v_da of
//! (16) describes: at the formation R·(Ḟ_r/F_r)(p − p_L) = d ḋ exactly, as R⁺·d_v gives
//! in (15). (20) as printed adds Σ_b p̄_ab·d_ab ḋ_ab instead, which is R Rᵀ (eigenvalues
//! of order |p̄|²·degree) times too large: with an 8 m formation shrinking at the plan's
//! rate it drove two UAVs into each other on narrow_gap.ron.
//!
//! Distances fix neither rotation nor reflection. An optional weak heading term adds a
//! rotation about the leader, ω_h = −k_heading·θ, θ the least-squares angle between the
//! actual and desired spoke directions, applied to the desired offsets F_r·Rot(ψ)·c_a
//! (u_a += ω_h × F_r·Rot(ψ)·c_a). At the formation this is the rigid rotation, which is in
//! the null space of R and leaves V̇ unchanged. The desired offset, not the measured one,
//! because θ carries each UAV's own measurement noise: with the measured lever arm the
//! product of the two has a positive mean along the spoke and pushes the formation
//! outward (on forest.ron under the paper's noise, k_v 0.5, no acceleration feed-forward:
//! mean radial error 0.065 m vs 0.054 m, GMAE 2 % higher).
//!
//! Acquisition from a scattered start (the paper's chaotic initial state) is not what
//! (15) guarantees: V̇ = −4k_v V holds along R_F's full rank, the velocity saturation
//! breaks it far from the formation, and a minimally rigid graph has flipped equilibria
//! (each Henneberg node mirrored about its two anchors) that distances cannot tell from
//! the right one. On paper_iv_b.ron from a disc three radii wide, RGC alone stalled with
//! slot errors of 6-12 m or settled flipped (GMAE 4.9 m) and UAVs collided. Two optional
//! terms, both zero in the formation, depart from the paper: beyond `acquire_radius` of
//! its slot a UAV blends over to flying to the slot (k_acq·sat(s_a − p_a) with the slot
//! velocity; it picks the right basin and hands back to (15) on the way in), and FIRAS
//! separation below `separation` (the UAVs' own collision avoidance, which (15) lacks).
//! Last, a safety barrier certificate ([`Barrier`], zero in the formation) keeps every
//! pair from closing below the safety distance: over 50 nodes R_F⁺ turns a start's
//! jitter into saturated commands, two of them head-on (decision 074).

use crate::apf::{with_priority, Repulsion};
use crate::barrier::Barrier;
use crate::graph::Formation;
use crate::{
    clamp_norm, dot, rotate, rotate_sc, sub, ControlError, FormationLaw, FormationRef, V2,
};

/// Saturation of the acquisition term's slot error (m).
const ACQUIRE_E_MAX: f64 = 5.0;

/// Which form of the law to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RgcForm {
    /// Eq. (15): R_F⁺ with a small linear solve.
    Pseudoinverse,
    /// Eq. (20): per-agent gradient form.
    Distributed,
}

/// RGC gains and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RgcGains {
    /// k_v of eq. (15).
    pub k_v: f64,
    /// Weak heading gain (1/s); 0 disables it.
    pub k_heading: f64,
    /// Saturation of each commanded velocity (m/s).
    pub u_max: f64,
    /// Acquisition gain k_acq (1/s) of the slot attraction that flies a UAV far from its
    /// slot into the right basin (see the module doc); 0 = the paper's law alone.
    pub k_acquire: f64,
    /// Distance from its slot (m) within which a UAV flies (15) alone; beyond it the
    /// acquisition law takes over linearly, entirely at twice this distance.
    pub acquire_radius: f64,
    /// Distance (m) below which two UAVs repel each other (Khatib's FIRAS with unit gain,
    /// as in APF); 0 = off.
    pub separation: f64,
    /// Safety barrier certificate between the UAVs ([`Barrier`]); γ = 0 = off.
    pub barrier: Barrier,
}

impl Default for RgcGains {
    fn default() -> Self {
        Self {
            k_v: 0.5,
            k_heading: 0.05,
            u_max: 8.0,
            k_acquire: 0.0,
            acquire_radius: 1.0,
            separation: 0.0,
            barrier: Barrier {
                gamma: 0.0,
                distance: 0.0,
            },
        }
    }
}

/// The controller with its preallocated workspace (no allocation per step).
#[derive(Debug, Clone)]
pub struct Rgc {
    pub formation: Formation,
    pub gains: RgcGains,
    pub form: RgcForm,
    d_star: Vec<f64>,
    pbar: Vec<V2>,
    rhs: Vec<f64>,
    /// Band of R_F R_Fᵀ and then of its Cholesky factor: row e holds columns
    /// e−band..=e at `m[e·(band+1) + (e − f)]`.
    m: Vec<f64>,
    /// 1/D_i of the LDLᵀ factorisation (D_i itself is kept on the band's diagonal).
    dinv: Vec<f64>,
    /// Structure of the band: (R_F R_Fᵀ)_ef = coef_ef · p̄_e·p̄_f, where coef_ef sums the
    /// sign products s_e(n)·s_f(n) over the follower nodes the two edges share.
    coef: Vec<f64>,
    pos: Vec<V2>,
    /// Half-bandwidth of R_F R_Fᵀ in the internal edge order.
    band: usize,
    /// For a graph built by Henneberg type-I steps in node order (node 1 tied to the
    /// leader, every later node to exactly two earlier nodes, as the default graph is):
    /// follower i's edges to earlier nodes, as (edge index, other node, σ = +1 when the
    /// follower is the edge's first node, else −1). Enables the
    /// sequential min-norm solve of [`Rgc::solve_sequential`].
    henneberg: Option<Vec<[(usize, usize, f64); 2]>>,
    /// Minimum-norm solution of R_F u = rhs in the sequential solve.
    u: Vec<V2>,
    /// Scratch: the pairs the barrier checks.
    pairs: Vec<(usize, usize)>,
}

impl Rgc {
    pub fn new(formation: Formation, gains: RgcGains, form: RgcForm) -> Result<Self, ControlError> {
        crate::check_gains(
            crate::GainRule::Positive,
            &[("k_v", gains.k_v), ("u_max", gains.u_max)],
        )?;
        crate::check_gains(
            crate::GainRule::NonNegative,
            &[
                ("k_acquire", gains.k_acquire),
                ("acquire_radius", gains.acquire_radius),
                ("separation", gains.separation),
                ("barrier gamma", gains.barrier.gamma),
                ("barrier distance", gains.barrier.distance),
            ],
        )?;
        if !(gains.k_heading.is_finite() && gains.k_heading >= 0.0) {
            return Err(ControlError::BadParameter {
                what: "k_heading",
                value: gains.k_heading,
            });
        }
        // Order edges by their larger node (then smaller): for the default spokes + ring
        // graph this interleaves spoke i with ring edge (i−1, i), so R_F R_Fᵀ is banded
        // (half-bandwidth 2) and the solve is linear in the number of UAVs.
        let mut formation = formation;
        formation.edges.sort_by_key(|&(a, b)| (a.max(b), a.min(b)));
        let l = formation.edges.len();
        let n = formation.nodes();
        let edges = &formation.edges;
        let sign = |e: (usize, usize), n: usize| -> f64 {
            if n == 0 {
                0.0 // the leader's column is not in R_F
            } else if e.0 == n {
                1.0
            } else if e.1 == n {
                -1.0
            } else {
                0.0
            }
        };
        let coef_of = |e: usize, f: usize| -> f64 {
            let (ea, fa) = (edges[e], edges[f]);
            [ea.0, ea.1]
                .iter()
                .map(|&n| sign(ea, n) * sign(fa, n))
                .sum()
        };
        let mut band = 0;
        for e in 0..l {
            for f in 0..e {
                if coef_of(e, f) != 0.0 {
                    band = band.max(e - f);
                }
            }
        }
        let w = band + 1;
        let mut coef = vec![0.0; l * w];
        for e in 0..l {
            for f in e.saturating_sub(band)..=e {
                coef[e * w + (e - f)] = coef_of(e, f);
            }
        }
        let henneberg = henneberg_order(&formation.edges, n);
        Ok(Self {
            band,
            coef,
            henneberg,
            u: vec![[0.0; 2]; n],
            pairs: Vec::new(),
            d_star: formation.distances(),
            pbar: vec![[0.0; 2]; l],
            rhs: vec![0.0; l],
            m: vec![0.0; l * w],
            dinv: vec![0.0; l],
            pos: vec![[0.0; 2]; n],
            formation,
            gains,
            form,
        })
    }

    /// Always use the general banded solve of R_F R_Fᵀ, never the sequential one (for
    /// comparisons and tests; both give R_F⁺·rhs).
    pub fn with_general_solver(mut self) -> Self {
        self.henneberg = None;
        self
    }

    /// Lyapunov function V = ¼ Σ z_ab² of eq. (11) for node positions `p` (leader first).
    pub fn lyapunov(&self, p: &[V2], scale: f64) -> f64 {
        self.formation
            .edges
            .iter()
            .zip(&self.d_star)
            .map(|(&(a, b), &ds)| {
                let d = sub(p[a], p[b]);
                let z = dot(d, d) - (ds * scale).powi(2);
                0.25 * z * z
            })
            .sum()
    }

    /// Velocity commands for the followers. `followers[i]` is the measured position of
    /// node i+1; the leader is at `r.leader`. Writes `out[i]`.
    pub fn control(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        crate::check_inputs("RGC", self.formation.followers(), followers, r, out)?;
        self.pos[0] = r.leader;
        self.pos[1..].copy_from_slice(followers);
        let g = self.gains;
        // (15) carries the size rate in d_v = [d_ab ḋ_ab]; (20) as the dilation below.
        let distributed = self.form == RgcForm::Distributed;
        let dilation_term = if distributed { 0.0 } else { 1.0 };
        let dilation = if distributed && r.scale > 0.0 {
            r.scale_rate / r.scale
        } else {
            0.0
        };
        // Edge vectors, with a collapsed edge given its desired direction (tiny length)
        // so the law can separate agents that start on top of each other.
        for (e, &(a, b)) in self.formation.edges.iter().enumerate() {
            let mut d = sub(self.pos[a], self.pos[b]);
            if dot(d, d) < 1e-12 {
                let want = rotate(
                    sub(self.formation.slots[a], self.formation.slots[b]),
                    r.heading,
                );
                let n = crate::norm(want).max(1e-12);
                d = [1e-6 * want[0] / n, 1e-6 * want[1] / n];
            }
            self.pbar[e] = d;
            let de = self.d_star[e] * r.scale;
            let z = dot(d, d) - de * de;
            self.rhs[e] = -g.k_v * z + dilation_term * de * self.d_star[e] * r.scale_rate;
        }
        // Rigid-motion velocity (16) about the measured positions; the heading term turns
        // the desired offsets F_r·Rot(ψ)·c_a instead (see the module doc).
        let omega_h = if g.k_heading > 0.0 {
            -g.k_heading * self.rotation_error(r)
        } else {
            0.0
        };
        let heading = r.heading.sin_cos();
        for (i, o) in out.iter_mut().enumerate() {
            let rel = sub(self.pos[i + 1], r.leader);
            let c = self.formation.slots.get(i + 1).copied().unwrap_or([0.0; 2]);
            // Desired offset F_r·Rot(ψ)·c_a.
            let rot = rotate_sc(c, heading);
            let want = [r.scale * rot[0], r.scale * rot[1]];
            *o = [
                r.velocity[0] - r.omega * rel[1] - omega_h * want[1] + dilation * rel[0],
                r.velocity[1] + r.omega * rel[0] + omega_h * want[0] + dilation * rel[1],
            ];
        }
        let solved = self.form == RgcForm::Pseudoinverse && self.solve_sequential(out);
        if !solved {
            if self.form == RgcForm::Pseudoinverse {
                self.solve_rrt();
            }
            // u_F += R_Fᵀ y (y = solved multipliers, or the right-hand side itself for (20)).
            for (e, &(a, b)) in self.formation.edges.iter().enumerate() {
                let y = self.rhs[e];
                let d = self.pbar[e];
                if a > 0 {
                    out[a - 1][0] += y * d[0];
                    out[a - 1][1] += y * d[1];
                }
                if b > 0 {
                    out[b - 1][0] -= y * d[0];
                    out[b - 1][1] -= y * d[1];
                }
            }
        }
        self.acquire_and_separate(r, out);
        self.bound(out);
        if g.barrier.is_on() {
            g.barrier
                .certify(&self.pos[1..], out, g.u_max, &mut self.pairs);
            self.bound(out);
        }
        Ok(())
    }

    /// Each command within u_max, a non-finite one replaced by zero.
    fn bound(&self, out: &mut [V2]) {
        for o in out.iter_mut() {
            *o = clamp_norm(*o, self.gains.u_max);
            if !(o[0].is_finite() && o[1].is_finite()) {
                *o = [0.0, 0.0];
            }
        }
    }

    /// Acquisition: u_a ← (1 − w_a)·u_a + w_a·(ṡ_a + k_acq·sat(s_a − p_a, 5 m)),
    /// w_a = clamp(|e_a|/r_acq − 1, 0, 1), so a UAV far from its slot flies to it (slot
    /// velocity as feed-forward) and hands over to (15) on the way in; then the
    /// separation Σ_b (1/d_ab − 1/ρ)/d_ab² · p̂_ab below ρ. Both are zero in the formation
    /// (every slot error under r_acq, every pair farther than ρ). The separation has
    /// priority within the saturation u_max.
    fn acquire_and_separate(&self, r: &FormationRef, out: &mut [V2]) {
        let g = self.gains;
        for (i, o) in out.iter_mut().enumerate() {
            let p = self.pos[i + 1];
            if g.k_acquire > 0.0 && g.acquire_radius > 0.0 {
                let slot = self.formation.slots.get(i + 1).copied().unwrap_or([0.0; 2]);
                let e = sub(r.slot(slot), p);
                let w = (crate::norm(e) / g.acquire_radius - 1.0).clamp(0.0, 1.0);
                if w > 0.0 {
                    let e = clamp_norm(e, ACQUIRE_E_MAX);
                    let ff = r.slot_velocity(slot);
                    for k in 0..2 {
                        o[k] = (1.0 - w) * o[k] + w * (ff[k] + g.k_acquire * e[k]);
                    }
                }
            }
            if g.separation > 0.0 {
                let sep = Repulsion {
                    k_rep: 1.0,
                    rho: g.separation,
                    k_obs: 0.0,
                    rho_obs: 1.0,
                }
                .of(&self.pos[1..], i, &[]);
                *o = with_priority(sep, *o, g.u_max);
            }
        }
    }

    /// Least-squares rotation angle from the desired spoke directions to the actual ones.
    pub fn rotation_error(&self, r: &FormationRef) -> f64 {
        // Angle φ of the actual spokes against the unrotated template (least squares);
        // the template should be turned by ψ, so θ = φ − ψ wrapped to (−π, π]. One atan2
        // per call, no sin/cos.
        let (mut s, mut c) = (0.0, 0.0);
        for (slot, p) in self.formation.slots.iter().zip(&self.pos).skip(1) {
            let have = sub(*p, r.leader);
            s += slot[0] * have[1] - slot[1] * have[0];
            c += dot(*slot, have);
        }
        if s == 0.0 && c == 0.0 {
            return 0.0;
        }
        let mut theta = s.atan2(c) - r.heading;
        if !(-std::f64::consts::PI..=std::f64::consts::PI).contains(&theta) {
            theta -= (theta / std::f64::consts::TAU).round() * std::f64::consts::TAU;
        }
        theta
    }

    /// u_F += R_F⁺·rhs without forming R_F R_Fᵀ, for Henneberg-ordered graphs: R_F is
    /// block lower-triangular in node order (node 1 has one equation, every later node
    /// two on its own velocity given the earlier ones), so a particular solution comes
    /// by forward substitution with 2×2 solves; the null space of R_F (leader fixed) is
    /// the rotation about the leader, n_a = J(p_a − p_L), and removing its component
    /// gives the minimum-norm solution, i.e. R_F⁺·rhs. Linear in the number of UAVs with
    /// a short dependency chain. Returns false (nothing written) when a step is
    /// ill-conditioned, and the caller falls back to the regularised banded solve.
    fn solve_sequential(&mut self, out: &mut [V2]) -> bool {
        let Some(order) = self.henneberg.as_ref() else {
            return false;
        };
        let nodes = self.pos.len();
        if order.len() + 1 != nodes || self.u.len() != nodes || out.len() + 1 != nodes {
            return false;
        }
        self.u[0] = [0.0, 0.0];
        // Row of edge e for node b: g·u_b = σ·rhs_e + g·u_c with g = p̄_e, σ = ±1 by
        // which end b is, and c the other (earlier) node.
        let row = |(e, c, sigma): (usize, usize, f64), u: &[V2]| -> (V2, f64) {
            let g = self.pbar[e];
            (g, sigma * self.rhs[e] + dot(g, u[c]))
        };
        for (i, edges) in order.iter().enumerate() {
            let b = i + 1;
            let (g1, h1) = row(edges[0], &self.u);
            let n1 = dot(g1, g1);
            if i == 0 {
                if !above(n1, 1e-12) {
                    return false;
                }
                self.u[b] = [h1 * g1[0] / n1, h1 * g1[1] / n1];
                continue;
            }
            let (g2, h2) = row(edges[1], &self.u);
            let det = g1[0] * g2[1] - g1[1] * g2[0];
            if !above(det.abs(), 1e-6 * (n1 * dot(g2, g2)).sqrt()) {
                return false;
            }
            let inv = 1.0 / det;
            self.u[b] = [
                (h1 * g2[1] - h2 * g1[1]) * inv,
                (g1[0] * h2 - g2[0] * h1) * inv,
            ];
        }
        let (mut nu, mut nn) = (0.0, 0.0);
        for (p, u) in self.pos.iter().zip(&self.u).skip(1) {
            let n = [-(p[1] - self.pos[0][1]), p[0] - self.pos[0][0]];
            nu += dot(n, *u);
            nn += dot(n, n);
        }
        if !above(nn, 1e-12) {
            return false;
        }
        let alpha = nu / nn;
        for ((p, u), o) in self.pos.iter().zip(&self.u).skip(1).zip(out.iter_mut()) {
            let n = [-(p[1] - self.pos[0][1]), p[0] - self.pos[0][0]];
            o[0] += u[0] - alpha * n[0];
            o[1] += u[1] - alpha * n[1];
        }
        true
    }

    /// Solve (R_F R_Fᵀ + εI) y = rhs in place by a banded LDLᵀ factorisation in band
    /// storage (no square roots, one division per row: the solve is latency-bound);
    /// ε guards near-singular frames.
    fn solve_rrt(&mut self) {
        let l = self.rhs.len();
        let bw = self.band;
        let w = bw + 1;
        let m = &mut self.m[..l * w];
        let dinv = &mut self.dinv[..l];
        let coef = &self.coef[..l * w];
        let pbar = &self.pbar[..l];
        let mut trace = 0.0;
        for e in 0..l {
            for k in 0..w.min(e + 1) {
                m[e * w + k] = coef[e * w + k] * dot(pbar[e], pbar[e - k]);
            }
            trace += m[e * w];
        }
        let eps = 1e-10 * (trace / l as f64) + 1e-18;
        // Row i holds L(i, j) at m[i·w + (i − j)] for j < i, and D_i at m[i·w].
        for i in 0..l {
            let lo = i.saturating_sub(bw);
            for j in lo..i {
                // L(i, j) = (A_ij − Σ_{k<j} L_ik·D_k·L_jk) / D_j
                let mut s = m[i * w + (i - j)];
                for k in lo.max(j.saturating_sub(bw))..j {
                    s -= m[i * w + (i - k)] * m[j * w + (j - k)] * m[k * w];
                }
                m[i * w + (i - j)] = s * dinv[j];
            }
            // D_i = A_ii − Σ_{k<i} L_ik²·D_k
            let mut d = m[i * w] + eps;
            for k in lo..i {
                let v = m[i * w + (i - k)];
                d -= v * v * m[k * w];
            }
            let d = d.max(eps);
            m[i * w] = d;
            dinv[i] = 1.0 / d;
        }
        let y = &mut self.rhs[..l];
        for i in 0..l {
            let mut s = y[i];
            for k in i.saturating_sub(bw)..i {
                s -= m[i * w + (i - k)] * y[k];
            }
            y[i] = s;
        }
        for (yi, di) in y.iter_mut().zip(dinv.iter()) {
            *yi *= di;
        }
        for i in (0..l).rev() {
            let mut s = y[i];
            for k in i + 1..(i + w).min(l) {
                s -= m[k * w + (k - i)] * y[k];
            }
            y[i] = s;
        }
    }
}

impl FormationLaw for Rgc {
    /// `rgc` for eq. (15), `rgc_distributed` for eq. (20).
    fn name(&self) -> &str {
        match self.form {
            RgcForm::Pseudoinverse => "rgc",
            RgcForm::Distributed => "rgc_distributed",
        }
    }

    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        self.control(followers, r, out)
    }
}

/// Follower i's edges to earlier nodes, if the graph is a Henneberg type-I sequence in
/// node order: node 1 has exactly one edge, to the leader; every later node exactly two,
/// both to earlier nodes (counting the edge at its larger node).
fn henneberg_order(
    edges: &[(usize, usize)],
    nodes: usize,
) -> Option<Vec<[(usize, usize, f64); 2]>> {
    let mut per: Vec<Vec<(usize, usize, f64)>> = vec![Vec::new(); nodes];
    for (e, &(a, b)) in edges.iter().enumerate() {
        let (lo, hi) = (a.min(b), a.max(b));
        let sigma = if a == hi { 1.0 } else { -1.0 };
        per.get_mut(hi)?.push((e, lo, sigma));
    }
    let mut out = Vec::with_capacity(nodes.saturating_sub(1));
    for (b, list) in per.iter().enumerate().skip(1) {
        match (b, list.as_slice()) {
            (1, [x]) if x.1 == 0 => out.push([*x, *x]),
            (1, _) => return None,
            (_, [x, y]) => out.push([*x, *y]),
            _ => return None,
        }
    }
    per.first().filter(|l| l.is_empty())?;
    Some(out)
}

/// x > bound, false when either is NaN.
fn above(x: f64, bound: f64) -> bool {
    x.partial_cmp(&bound) == Some(std::cmp::Ordering::Greater)
}
