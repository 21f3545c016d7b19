//! optWP: time allocation, the min-snap solve, the corridor-safety loop and uniform time
//! scaling to the kinematic limits.

use super::minsnap::{solve, NodeDerivs, PointConstraint, SolveInput};
use super::polynomial::Trajectory;
use super::TrajError;
use crate::plan::Corridor;

/// Kinematic limits v, a, j, s (m/sⁿ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub v: f64,
    pub a: f64,
    pub j: f64,
    pub s: f64,
}

impl Limits {
    /// The planner section's v_max, a_max, j_max, s_max.
    pub fn of(p: &crate::world::PlannerSpec) -> Self {
        Self {
            v: p.v_max,
            a: p.a_max,
            j: p.j_max,
            s: p.s_max,
        }
    }
}

/// Largest |v|, |a|, |j|, |s| of a trajectory on a dense sampling (32 points per piece).
pub fn peaks(traj: &Trajectory) -> [f64; 4] {
    let mut out = [0.0f64; 4];
    for p in &traj.pieces {
        for k in 0..=32 {
            let tau = k as f64 / 32.0;
            for (d, o) in out.iter_mut().enumerate() {
                let n = p
                    .derivative(0, tau, d + 1)
                    .hypot(p.derivative(1, tau, d + 1));
                *o = o.max(n);
            }
        }
    }
    out
}

/// Segment times: each segment gets the time of a rest-to-rest trapezoidal profile
/// (a_max up to at most v_max and back): 2·√(L/a) when L ≤ v²/a, else L/v + v/a. This
/// keeps short pieces (dense nodes near obstacles) from being rushed relative to long
/// ones; the uniform time scaling that follows then sets the overall pace to the limits.
pub fn allocate_times(nodes: &[[f64; 2]], lim: &Limits) -> Vec<f64> {
    nodes
        .windows(2)
        .map(|w| {
            let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            let t = if l <= lim.v * lim.v / lim.a {
                2.0 * (l / lim.a).sqrt()
            } else {
                l / lim.v + lim.v / lim.a
            };
            t.max(1e-3)
        })
        .collect()
}

/// Options of a fit.
pub struct FitOptions<'a> {
    pub limits: Limits,
    /// Join a moving formation: (v, a, j) per axis at the first node; `None` = at rest.
    pub start: Option<NodeDerivs>,
    /// Keep the trajectory inside this corridor (and the polyline the nodes lie on, with
    /// the nodes' arclengths, for splitting pieces).
    pub corridor: Option<CorridorFit<'a>>,
    pub max_rounds: usize,
}

/// The corridor and the path the nodes were sampled from.
pub struct CorridorFit<'a> {
    pub corridor: &'a Corridor,
    pub path: &'a [[f64; 2]],
    pub node_s: &'a [f64],
}

/// The fitted trajectory and how it was obtained.
#[derive(Debug, Clone)]
pub struct Fit {
    pub traj: Trajectory,
    /// Final nodes (after any split).
    pub nodes: Vec<[f64; 2]>,
    /// Corridor rounds run (0 = unconstrained solution was already inside).
    pub rounds: usize,
    pub constrained_pieces: usize,
    /// Uniform time scale applied after allocation.
    pub time_scale: f64,
    /// Peaks |v|, |a|, |j|, |s| on the dense sampling.
    pub peaks: [f64; 4],
}

fn point_at(path: &[[f64; 2]], s: f64) -> [f64; 2] {
    let mut acc = 0.0;
    for w in path.windows(2) {
        let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        if acc + l >= s && l > 0.0 {
            let t = ((s - acc) / l).clamp(0.0, 1.0);
            return [
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ];
        }
        acc += l;
    }
    path.last().copied().unwrap_or([0.0, 0.0])
}

/// Pieces with a dense sample outside the corridor.
fn violations(traj: &Trajectory, c: &Corridor) -> Vec<usize> {
    traj.pieces
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            (0..=48).any(|k| {
                let tau = k as f64 / 48.0;
                !cell_in_corridor(c, [p.derivative(0, tau, 0), p.derivative(1, tau, 0)])
            })
        })
        .map(|(i, _)| i)
        .collect()
}

/// Per-piece corridor state in the safety loop.
#[derive(Clone, Copy)]
struct Guard {
    active: bool,
    width: f64,
    samples: usize,
    tightened: usize,
    /// How often this piece's ancestors were split.
    splits: usize,
}

/// Slab constraints keeping sampled points of a piece within `width` of its chord and
/// within the chord's extent (plus half a width).
fn slab(piece: usize, a: [f64; 2], b: [f64; 2], g: &Guard, out: &mut Vec<PointConstraint>) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy);
    if l <= 1e-9 {
        return;
    }
    let t = [dx / l, dy / l];
    let n = [-t[1], t[0]];
    let dot = |u: [f64; 2], p: [f64; 2]| u[0] * p[0] + u[1] * p[1];
    let e = 0.5 * g.width;
    for k in 1..=g.samples {
        let tau = k as f64 / (g.samples + 1) as f64;
        out.push(PointConstraint {
            piece,
            tau,
            a: n,
            beta: dot(n, a) + g.width,
        });
        out.push(PointConstraint {
            piece,
            tau,
            a: [-n[0], -n[1]],
            beta: -dot(n, a) + g.width,
        });
        out.push(PointConstraint {
            piece,
            tau,
            a: t,
            beta: dot(t, a) + l + e,
        });
        out.push(PointConstraint {
            piece,
            tau,
            a: [-t[0], -t[1]],
            beta: -dot(t, a) + e,
        });
    }
}

/// The slab constraints of every guarded piece.
fn guard_constraints(guards: &[Guard], nodes: &[[f64; 2]]) -> Vec<PointConstraint> {
    let mut cons = Vec::new();
    for (i, g) in guards.iter().enumerate() {
        if g.active {
            slab(i, nodes[i], nodes[i + 1], g, &mut cons);
        }
    }
    cons
}

/// Room around the chord a→b: the smallest F_u along it, less half a cell (the cell
/// test's resolution), never below 5 % of a cell.
fn chord_width(c: &Corridor, a: [f64; 2], b: [f64; 2]) -> f64 {
    let l = (b[0] - a[0]).hypot(b[1] - a[1]);
    let n = ((l / (0.25 * c.f_u.cell)).ceil() as usize).max(1);
    let min = (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            c.f_u
                .sample([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
        })
        .fold(f64::INFINITY, f64::min);
    (0.9 * (min - 0.5 * c.f_u.cell)).max(0.05 * c.f_u.cell)
}

/// Fit a min-snap trajectory through `nodes` (metres) within the limits and, when given,
/// inside the corridor: solve, find the pieces with a sample outside, and remedy each in
/// turn — split it with a node on the path (keeps the fit unconstrained and smooth),
/// then constrain it to a slab around its chord, tighten the slab twice, split again —
/// and solve again, for at most `max_rounds` rounds. Then scale time uniformly so every
/// limit holds.
pub fn fit(input_nodes: &[[f64; 2]], opts: &FitOptions<'_>) -> Result<Fit, TrajError> {
    if input_nodes.iter().flatten().any(|v| !v.is_finite()) {
        return Err(TrajError::NonFinite);
    }
    // Drop repeated nodes (zero-length pieces), keeping arclengths aligned.
    let given_s = opts.corridor.as_ref().map(|c| c.node_s);
    let mut nodes: Vec<[f64; 2]> = Vec::with_capacity(input_nodes.len());
    let mut node_s: Vec<f64> = Vec::with_capacity(input_nodes.len());
    for (i, p) in input_nodes.iter().enumerate() {
        if let Some(last) = nodes.last() {
            if (p[0] - last[0]).hypot(p[1] - last[1]) < 1e-9 {
                continue;
            }
        }
        nodes.push(*p);
        node_s.push(given_s.and_then(|s| s.get(i).copied()).unwrap_or(0.0));
    }
    if nodes.len() < 2 {
        return Err(TrajError::TooFewNodes(nodes.len()));
    }
    if let Some(cf) = &opts.corridor {
        for (index, p) in nodes.iter().enumerate() {
            if !cell_in_corridor(cf.corridor, *p) {
                return Err(TrajError::NodeOutsideCorridor {
                    index,
                    x: p[0],
                    y: p[1],
                });
            }
        }
    }
    let start = opts.start.unwrap_or([[0.0; 3]; 2]);
    let mut times = allocate_times(&nodes, &opts.limits);
    let mut guards = vec![
        Guard {
            active: false,
            width: 0.0,
            samples: 8,
            tightened: 0,
            splits: 0
        };
        times.len()
    ];
    let mut rounds = 0usize;
    let mut traj;
    loop {
        let cons = guard_constraints(&guards, &nodes);
        traj = solve(&SolveInput {
            nodes: &nodes,
            times: &times,
            start,
            constraints: &cons,
        })?;
        let Some(cf) = &opts.corridor else { break };
        let bad = violations(&traj, cf.corridor);
        if bad.is_empty() {
            break;
        }
        rounds += 1;
        if rounds > opts.max_rounds {
            return Err(TrajError::Unsafe {
                rounds: opts.max_rounds,
                pieces: bad.len(),
            });
        }
        // Split from the back so indices stay valid.
        for &i in bad.iter().rev() {
            let g = guards[i];
            if !g.active && g.splits >= 1 {
                guards[i] = Guard {
                    active: true,
                    width: chord_width(cf.corridor, nodes[i], nodes[i + 1]),
                    samples: 8,
                    tightened: 0,
                    splits: g.splits,
                };
            } else if g.active && g.tightened < 2 {
                guards[i] = Guard {
                    width: 0.5 * g.width,
                    samples: 2 * g.samples,
                    tightened: g.tightened + 1,
                    ..g
                };
            } else {
                // First remedy (and last resort): one more node on the path, mid-piece.
                let mid_s = 0.5 * (node_s[i] + node_s[i + 1]);
                let mid = if given_s.is_some() && node_s[i + 1] > node_s[i] {
                    point_at(cf.path, mid_s)
                } else {
                    [
                        0.5 * (nodes[i][0] + nodes[i + 1][0]),
                        0.5 * (nodes[i][1] + nodes[i + 1][1]),
                    ]
                };
                nodes.insert(i + 1, mid);
                node_s.insert(i + 1, mid_s);
                // Re-allocate both halves the way the whole was allocated.
                let halves = allocate_times(&[nodes[i], mid, nodes[i + 2]], &opts.limits);
                let whole = allocate_times(&[nodes[i], nodes[i + 2]], &opts.limits);
                let f = times[i] / whole.first().copied().unwrap_or(1.0).max(1e-9);
                times.splice(i..=i, halves.iter().map(|h| h * f));
                let child = |a: [f64; 2], b: [f64; 2]| Guard {
                    active: g.active,
                    width: if g.active {
                        chord_width(cf.corridor, a, b)
                    } else {
                        0.0
                    },
                    samples: 8,
                    tightened: 0,
                    splits: g.splits + 1,
                };
                let (left, right) = (child(nodes[i], mid), child(mid, nodes[i + 2]));
                guards.splice(i..=i, [left, right]);
            }
        }
    }
    // Uniform time scaling onto the limits: with the start at rest the curve is the same
    // and derivative d scales by k^−d; with a moving start the solve is repeated.
    let lim = &opts.limits;
    let mut time_scale = 1.0;
    for _ in 0..8 {
        let pk = peaks(&traj);
        let k = (pk[0] / lim.v)
            .max((pk[1] / lim.a).sqrt())
            .max((pk[2] / lim.j).cbrt())
            .max((pk[3] / lim.s).powf(0.25))
            * (1.0 + 1e-3);
        if !k.is_finite() || k <= 0.0 {
            return Err(TrajError::NonFinite);
        }
        if opts.start.is_none() {
            time_scale *= k;
            let mut t0 = 0.0;
            for p in traj.pieces.iter_mut() {
                p.duration *= k;
                p.t0 = t0;
                t0 += p.duration;
            }
            for t in times.iter_mut() {
                *t *= k;
            }
            break;
        }
        if k <= 1.0 {
            break;
        }
        time_scale *= k;
        for t in times.iter_mut() {
            *t *= k;
        }
        let cons = guard_constraints(&guards, &nodes);
        traj = solve(&SolveInput {
            nodes: &nodes,
            times: &times,
            start,
            constraints: &cons,
        })?;
    }
    let constrained_pieces = guards.iter().filter(|g| g.active).count();
    let peaks = peaks(&traj);
    Ok(Fit {
        traj,
        nodes,
        rounds,
        constrained_pieces,
        time_scale,
        peaks,
    })
}

/// The cell containing `p` is in R_s.
pub fn cell_in_corridor(c: &Corridor, p: [f64; 2]) -> bool {
    let f = &c.f_u;
    if !(p[0].is_finite() && p[1].is_finite()) || p[0] < 0.0 || p[1] < 0.0 {
        return false;
    }
    let x = ((p[0] / f.cell) as usize).min(f.nx - 1);
    let y = ((p[1] / f.cell) as usize).min(f.ny - 1);
    if p[0] > f.nx as f64 * f.cell || p[1] > f.ny as f64 * f.cell {
        return false;
    }
    c.contains(y * f.nx + x)
}
