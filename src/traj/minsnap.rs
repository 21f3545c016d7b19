//! Minimum-snap fitting, eq. (7): degree-7 pieces through every node, C³ at interior nodes
//! (C⁶ when no corridor constraint is active, which is what the optimum gives), at rest at
//! the end and at rest or at a given state at the start.
//!
//! Formulation. Each piece is the septic Hermite polynomial fixed by position, velocity,
//! acceleration and jerk at its two nodes, on a normalised time τ ∈ [0, 1]. With the node
//! positions known, the only unknowns are (v, a, j) at the interior nodes: interpolation
//! and C³ continuity hold by construction, so the equality constraints of the textbook
//! coefficient QP are eliminated. The snap cost ∫(p⁽⁴⁾)² dt = T⁻⁷ h̃ᵀKh̃ (K constant 8×8) is
//! block-tridiagonal in the unknowns:
//! - without corridor constraints it is minimised by one block-Thomas solve (3×3 blocks,
//!   both axes share the matrix): linear in the number of pieces;
//! - with corridor constraints (linear inequalities on sampled points of the pieces that
//!   left the corridor) the same P (upper triangle, CSC) goes to clarabel.

use super::polynomial::{falling, Piece, Trajectory, N_COEF};
use super::TrajError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{Matrix3, Matrix3x2, SMatrix, Vector3};
use std::sync::OnceLock;

type M8 = SMatrix<f64, 8, 8>;

/// The constant matrices of the septic Hermite basis.
struct Hermite {
    /// Coefficients from scaled end values: c = M⁻¹·h̃.
    minv: M8,
    /// Snap cost on τ ∈ [0, 1]: ∫(p⁽⁴⁾)² dτ = h̃ᵀ K h̃.
    k: M8,
}

fn hermite() -> &'static Hermite {
    static H: OnceLock<Hermite> = OnceLock::new();
    H.get_or_init(|| {
        let mut m = M8::zeros();
        for d in 0..4 {
            m[(d, d)] = falling(d, d);
            for k in d..N_COEF {
                m[(4 + d, k)] = falling(k, d);
            }
        }
        // The Hermite constraint matrix is invertible (unit lower-triangular blocks).
        let minv = m.try_inverse().unwrap_or_else(M8::identity);
        let mut s = M8::zeros();
        for a in 4..N_COEF {
            for b in 4..N_COEF {
                s[(a, b)] = falling(a, 4) * falling(b, 4) / (a + b - 7) as f64;
            }
        }
        let k = minv.transpose() * s * minv;
        Hermite { minv, k }
    })
}

/// Velocity, acceleration and jerk at a node, per axis: `[axis][derivative-1]`.
pub type NodeDerivs = [[f64; 3]; 2];

/// Cost matrix of one piece of (normalised) duration T in raw end values
/// h = [p0, v0, a0, j0, p1, v1, a1, j1]: Q = D K D / T⁷, D = diag(1, T, T², T³, ...).
fn piece_cost(t: f64) -> M8 {
    let h = hermite();
    let mut d = [0.0; 8];
    for r in 0..4 {
        d[r] = t.powi(r as i32);
        d[4 + r] = d[r];
    }
    let inv7 = t.powi(-7);
    M8::from_fn(|i, j| d[i] * h.k[(i, j)] * d[j] * inv7)
}

fn block(q: &M8, r0: usize, c0: usize) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| q[(r0 + i, c0 + j)])
}

/// The block-tridiagonal normal equations in the interior unknowns (normalised time).
struct Normal {
    /// Diagonal blocks A_nn and super-diagonal blocks A_n,n+1 for interior nodes 1..M−1.
    diag: Vec<Matrix3<f64>>,
    upper: Vec<Matrix3<f64>>,
    /// Right-hand sides, one column per axis.
    rhs: Vec<Matrix3x2<f64>>,
}

fn normal_equations(
    nodes: &[[f64; 2]],
    times: &[f64],
    start: &NodeDerivs,
    end: &NodeDerivs,
) -> Normal {
    let m = times.len();
    let costs: Vec<M8> = times.iter().map(|&t| piece_cost(t)).collect();
    let n_int = m.saturating_sub(1);
    let mut diag = vec![Matrix3::zeros(); n_int];
    let mut upper = vec![Matrix3::zeros(); n_int.saturating_sub(1)];
    let mut rhs = vec![Matrix3x2::zeros(); n_int];
    let known = |n: usize, axis: usize| -> Vector3<f64> {
        let d = if n == 0 { start } else { end };
        Vector3::new(d[axis][0], d[axis][1], d[axis][2])
    };
    for k in 0..n_int {
        let node = k + 1;
        let (ql, qr) = (&costs[node - 1], &costs[node]);
        diag[k] = block(ql, 5, 5) + block(qr, 1, 1);
        if k + 1 < n_int {
            upper[k] = block(qr, 1, 5);
        }
        let (prev, here, next) = (nodes[node - 1], nodes[node], nodes[node + 1]);
        for axis in 0..2 {
            let mut b = Vector3::zeros();
            for (i, bi) in b.iter_mut().enumerate() {
                *bi -= ql[(5 + i, 0)] * prev[axis] + ql[(5 + i, 4)] * here[axis];
                *bi -= qr[(1 + i, 0)] * here[axis] + qr[(1 + i, 4)] * next[axis];
            }
            if node - 1 == 0 {
                b -= block(ql, 5, 1) * known(0, axis);
            }
            if node + 1 == m {
                b -= block(qr, 1, 5) * known(m, axis);
            }
            rhs[k].set_column(axis, &b);
        }
    }
    Normal { diag, upper, rhs }
}

/// Symmetric Jacobi scaling S·A·S of the normal equations, S = diag(1/√A_ii) per
/// unknown: the cost weighs a piece by T⁻⁷, so with pieces of 0.8 s and 110 s beside each
/// other (Section IV-B's limits) the unscaled blocks spanned 10¹⁰ and the solve lost its
/// digits. Returns the scaled system and S per node.
fn jacobi_scaled(nm: &Normal) -> (Normal, Vec<Matrix3<f64>>) {
    let s: Vec<Matrix3<f64>> = nm
        .diag
        .iter()
        .map(|d| {
            Matrix3::from_diagonal(&Vector3::from_fn(|i, _| {
                let v = d[(i, i)];
                if v.is_finite() && v > 0.0 {
                    1.0 / v.sqrt()
                } else {
                    1.0
                }
            }))
        })
        .collect();
    let diag = nm.diag.iter().zip(&s).map(|(d, sk)| sk * d * sk).collect();
    let upper = nm
        .upper
        .iter()
        .enumerate()
        .map(|(k, u)| s[k] * u * s[k + 1])
        .collect();
    let rhs = nm.rhs.iter().zip(&s).map(|(r, sk)| sk * r).collect();
    (Normal { diag, upper, rhs }, s)
}

/// Block-Thomas solve of the unconstrained problem (on the Jacobi-scaled system).
/// Returns the interior unknowns.
fn solve_tridiagonal(nm: &Normal) -> Result<Vec<Matrix3x2<f64>>, TrajError> {
    let (nm, s) = jacobi_scaled(nm);
    let x = solve_scaled(&nm)?;
    Ok(x.iter().zip(&s).map(|(y, sk)| sk * y).collect())
}

fn solve_scaled(nm: &Normal) -> Result<Vec<Matrix3x2<f64>>, TrajError> {
    let n = nm.diag.len();
    let mut c: Vec<Matrix3<f64>> = Vec::with_capacity(n);
    let mut g: Vec<Matrix3x2<f64>> = Vec::with_capacity(n);
    for k in 0..n {
        let (mut d, mut r) = (nm.diag[k], nm.rhs[k]);
        if k > 0 {
            let l = nm.upper[k - 1].transpose();
            d -= l * c[k - 1];
            r -= l * g[k - 1];
        }
        let inv = d.try_inverse().ok_or(TrajError::Singular)?;
        c.push(if k + 1 < n {
            inv * nm.upper[k]
        } else {
            Matrix3::zeros()
        });
        g.push(inv * r);
    }
    let mut x = vec![Matrix3x2::zeros(); n];
    for k in (0..n).rev() {
        x[k] = if k + 1 < n {
            g[k] - c[k] * x[k + 1]
        } else {
            g[k]
        };
    }
    Ok(x)
}

/// A linear inequality a·p(τ) ≤ β on the point at τ of piece `piece`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointConstraint {
    pub piece: usize,
    pub tau: f64,
    pub a: [f64; 2],
    pub beta: f64,
}

/// Weights of the scaled end values at τ: p(τ) = Σ_r w_r h̃_r.
fn basis(tau: f64) -> [f64; 8] {
    let h = hermite();
    let mut pw = [1.0; 8];
    for k in 1..8 {
        pw[k] = pw[k - 1] * tau;
    }
    let mut w = [0.0; 8];
    for (r, wr) in w.iter_mut().enumerate() {
        *wr = (0..8).map(|k| pw[k] * h.minv[(k, r)]).sum();
    }
    w
}

/// Solve with point constraints through clarabel (normalised time).
fn solve_qp(
    nm: &Normal,
    nodes: &[[f64; 2]],
    times: &[f64],
    start: &NodeDerivs,
    end: &NodeDerivs,
    cons: &[PointConstraint],
) -> Result<Vec<Matrix3x2<f64>>, TrajError> {
    let n_int = nm.diag.len();
    let m = times.len();
    let nv = 6 * n_int;
    let var = |node: usize, axis: usize, d: usize| ((node - 1) * 2 + axis) * 3 + d;
    // P = 2A per axis (upper triangle), q = −2b.
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    let mut q = vec![0.0; nv];
    let scale = nm
        .diag
        .iter()
        .map(|d| d.abs().max())
        .fold(0.0f64, f64::max)
        .max(1e-300);
    for k in 0..n_int {
        let node = k + 1;
        for axis in 0..2 {
            for i in 0..3 {
                for j in i..3 {
                    pi.push(var(node, axis, i));
                    pj.push(var(node, axis, j));
                    pv.push(2.0 * nm.diag[k][(i, j)] / scale);
                }
                if k + 1 < n_int {
                    for j in 0..3 {
                        pi.push(var(node, axis, i));
                        pj.push(var(node + 1, axis, j));
                        pv.push(2.0 * nm.upper[k][(i, j)] / scale);
                    }
                }
                q[var(node, axis, i)] = -2.0 * nm.rhs[k][(i, axis)] / scale;
            }
        }
    }
    let p = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);
    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::with_capacity(cons.len());
    for (row, c) in cons.iter().enumerate() {
        let w = basis(c.tau);
        let t = times[c.piece];
        let (n0, n1) = (c.piece, c.piece + 1);
        let mut constant = 0.0;
        for axis in 0..2 {
            let a = c.a[axis];
            if a == 0.0 {
                continue;
            }
            constant += a * (w[0] * nodes[n0][axis] + w[4] * nodes[n1][axis]);
            for d in 0..3 {
                let f = t.powi(d as i32 + 1);
                for (node, wr) in [(n0, w[1 + d]), (n1, w[5 + d])] {
                    if node == 0 {
                        constant += a * wr * f * start[axis][d];
                    } else if node == m {
                        constant += a * wr * f * end[axis][d];
                    } else {
                        ai.push(row);
                        aj.push(var(node, axis, d));
                        av.push(a * wr * f);
                    }
                }
            }
        }
        b.push(c.beta - constant);
    }
    let a = CscMatrix::new_from_triplets(cons.len(), nv, ai, aj, av);
    let cones = [SupportedConeT::NonnegativeConeT(cons.len())];
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 100,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|e| TrajError::Solver(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err(TrajError::Infeasible)
        }
        other => return Err(TrajError::Solver(format!("{other:?}"))),
    }
    let x = &solver.solution.x;
    if x.iter().any(|v| !v.is_finite()) {
        return Err(TrajError::NonFinite);
    }
    Ok((0..n_int)
        .map(|k| Matrix3x2::from_fn(|d, axis| x[var(k + 1, axis, d)]))
        .collect())
}

/// Inputs of one solve. Times are the piece durations (s).
pub struct SolveInput<'a> {
    pub nodes: &'a [[f64; 2]],
    pub times: &'a [f64],
    /// (v, a, j) at the first node, real units.
    pub start: NodeDerivs,
    pub constraints: &'a [PointConstraint],
}

/// Solve for the trajectory. Times are normalised by their mean internally.
pub fn solve(input: &SolveInput<'_>) -> Result<Trajectory, TrajError> {
    let m = input.times.len();
    if input.nodes.len() != m + 1 || m == 0 {
        return Err(TrajError::TooFewNodes(input.nodes.len()));
    }
    let ts = input.times.iter().sum::<f64>() / m as f64;
    if !(ts.is_finite() && ts > 0.0) || input.times.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(TrajError::NonFinite);
    }
    let times: Vec<f64> = input.times.iter().map(|t| t / ts).collect();
    let mut start = input.start;
    for axis in start.iter_mut() {
        for (d, v) in axis.iter_mut().enumerate() {
            *v *= ts.powi(d as i32 + 1);
        }
    }
    let end: NodeDerivs = [[0.0; 3]; 2];
    let nm = normal_equations(input.nodes, &times, &start, &end);
    let constraints: Vec<PointConstraint> = input.constraints.to_vec();
    let x = if m == 1 {
        Vec::new()
    } else if constraints.is_empty() {
        solve_tridiagonal(&nm)?
    } else {
        solve_qp(&nm, input.nodes, &times, &start, &end, &constraints)?
    };
    // Assemble pieces in real time.
    let derivs = |node: usize| -> NodeDerivs {
        if node == 0 {
            start
        } else if node == m {
            end
        } else {
            let v = &x[node - 1];
            [
                [v[(0, 0)], v[(1, 0)], v[(2, 0)]],
                [v[(0, 1)], v[(1, 1)], v[(2, 1)]],
            ]
        }
    };
    let h = hermite();
    let mut pieces = Vec::with_capacity(m);
    let mut t0 = 0.0;
    for (i, &tn) in times.iter().enumerate() {
        let (d0, d1) = (derivs(i), derivs(i + 1));
        let mut coef = [[0.0; N_COEF]; 2];
        for axis in 0..2 {
            let mut hs = nalgebra::SVector::<f64, 8>::zeros();
            hs[0] = input.nodes[i][axis];
            hs[4] = input.nodes[i + 1][axis];
            for d in 0..3 {
                let f = tn.powi(d as i32 + 1);
                hs[1 + d] = d0[axis][d] * f;
                hs[5 + d] = d1[axis][d] * f;
            }
            let c = h.minv * hs;
            coef[axis].copy_from_slice(c.as_slice());
        }
        let duration = input.times[i];
        pieces.push(Piece { t0, duration, coef });
        t0 += duration;
    }
    let first = input
        .nodes
        .iter()
        .skip(1)
        .find(|p| (p[0] - input.nodes[0][0]).hypot(p[1] - input.nodes[0][1]) > 1e-9);
    let rest_heading = first.map_or(0.0, |p| {
        (p[1] - input.nodes[0][1]).atan2(p[0] - input.nodes[0][0])
    });
    let last = input.nodes[input.nodes.len() - 1];
    let before = input
        .nodes
        .iter()
        .rev()
        .skip(1)
        .find(|p| (p[0] - last[0]).hypot(p[1] - last[1]) > 1e-9);
    let end_heading = before.map_or(rest_heading, |p| (last[1] - p[1]).atan2(last[0] - p[0]));
    let traj = Trajectory {
        pieces,
        rest_heading,
        end_heading,
        heading_speed: skyguide_controllers::HEADING_SPEED,
    };
    if traj
        .pieces
        .iter()
        .any(|p| p.coef.iter().flatten().any(|c| !c.is_finite()))
    {
        return Err(TrajError::NonFinite);
    }
    Ok(traj)
}

/// The septic Hermite piece of duration `duration` starting at `t0` that has the given
/// position, velocity, acceleration and jerk per axis at its start (`from[axis]`) and its
/// end (`to[axis]`), in real units.
pub fn hermite_piece(t0: f64, duration: f64, from: [[f64; 4]; 2], to: [[f64; 4]; 2]) -> Piece {
    let h = hermite();
    let mut coef = [[0.0; N_COEF]; 2];
    for axis in 0..2 {
        let mut hs = nalgebra::SVector::<f64, 8>::zeros();
        hs[0] = from[axis][0];
        hs[4] = to[axis][0];
        for d in 0..3 {
            let f = duration.powi(d as i32 + 1);
            hs[1 + d] = from[axis][1 + d] * f;
            hs[5 + d] = to[axis][1 + d] * f;
        }
        let c = h.minv * hs;
        coef[axis].copy_from_slice(c.as_slice());
    }
    Piece { t0, duration, coef }
}
