//! The corridor remedies of the fit: a piece with a point the corridor does not admit is
//! first split with a node on the path (keeps the fit unconstrained and smooth), then
//! constrained to a slab around its chord (linear inequalities on sampled points, the SC
//! constraints of eq. (7)), the slab tightened twice, then split again.

use super::minsnap::PointConstraint;
use super::work::{CorridorFit, Guard, Work};
use crate::plan::Corridor;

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
        for (a_row, beta) in [
            (n, dot(n, a) + g.width),
            ([-n[0], -n[1]], -dot(n, a) + g.width),
            (t, dot(t, a) + l + e),
            ([-t[0], -t[1]], -dot(t, a) + e),
        ] {
            out.push(PointConstraint {
                piece,
                tau,
                a: a_row,
                beta,
            });
        }
    }
}

/// The slab constraints of every guarded piece.
pub(super) fn guard_constraints(guards: &[Guard], nodes: &[[f64; 2]]) -> Vec<PointConstraint> {
    let mut cons = Vec::new();
    for (i, g) in guards.iter().enumerate() {
        if let (true, Some(a), Some(b)) = (g.active, nodes.get(i), nodes.get(i + 1)) {
            slab(i, *a, *b, g, &mut cons);
        }
    }
    cons
}

/// Room around the chord a→b: 90 % of the smallest F_u along it above the corridor's
/// floor (F_u is 1-Lipschitz, so points within that of the chord keep F_u above the
/// floor), never below 5 % of a cell.
fn chord_width(c: &Corridor, floor: f64, a: [f64; 2], b: [f64; 2]) -> f64 {
    let l = (b[0] - a[0]).hypot(b[1] - a[1]);
    let n = ((l / (0.25 * c.f_u.cell)).ceil() as usize).max(1);
    let min = (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            c.f_u
                .sample([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
        })
        .fold(f64::INFINITY, f64::min);
    (0.9 * (min - floor)).max(0.05 * c.f_u.cell)
}

/// The point at arclength `s` along a polyline.
pub(super) fn point_at(path: &[[f64; 2]], s: f64) -> [f64; 2] {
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

/// One remedy for each piece in `bad` (from the back, so that indices stay valid).
pub(super) fn remedy(w: &mut Work, bad: &[usize], cf: &CorridorFit<'_>) {
    let width = |a, b| chord_width(cf.corridor, cf.floor, a, b);
    for &i in bad.iter().rev() {
        let (Some(&g), Some(&a), Some(&b)) = (w.guards.get(i), w.nodes.get(i), w.nodes.get(i + 1))
        else {
            continue;
        };
        if !g.active && g.splits >= 1 {
            w.guards[i] = Guard {
                active: true,
                width: width(a, b),
                splits: g.splits,
                ..Guard::default()
            };
        } else if g.active && g.tightened < 2 {
            w.guards[i] = Guard {
                width: 0.5 * g.width,
                samples: 2 * g.samples,
                tightened: g.tightened + 1,
                ..g
            };
        } else {
            split(w, i, g, cf, &width);
        }
    }
}

/// Most distance a split node is moved up F_u to where the corridor admits it, in cells.
const MAX_LIFT_CELLS: f64 = 1.0;

/// `p`, or where climbing F_u from it first reaches a point the corridor admits (steps
/// of a twentieth of a cell, at most [`MAX_LIFT_CELLS`]; `p` itself when none does). The
/// path a fit follows is admitted at its vertices but, sampled bilinearly, may dip a few
/// centimetres below the floor between them; a split node there was outside and every
/// later split converged on the crossing, doubling the pieces each round.
pub(super) fn lift(cf: &CorridorFit<'_>, p: [f64; 2]) -> [f64; 2] {
    let f = &cf.corridor.f_u;
    let (h, step) = (0.25 * f.cell, 0.05 * f.cell);
    let mut q = p;
    for _ in 0..(MAX_LIFT_CELLS / 0.05).round() as usize {
        if cf.admits(q) {
            return q;
        }
        let g = [
            f.sample([q[0] + h, q[1]]) - f.sample([q[0] - h, q[1]]),
            f.sample([q[0], q[1] + h]) - f.sample([q[0], q[1] - h]),
        ];
        let n = g[0].hypot(g[1]);
        if n.is_nan() || n <= 1e-12 {
            break;
        }
        q = [q[0] + step * g[0] / n, q[1] + step * g[1] / n];
    }
    if cf.admits(q) {
        q
    } else {
        p
    }
}

/// Split piece `i` with a node on the path mid-piece (lifted into the corridor by
/// [`lift`] where the path dips out of it); the halves inherit its slowdown and
/// its guard, each with its own slab.
fn split(
    w: &mut Work,
    i: usize,
    g: Guard,
    cf: &CorridorFit<'_>,
    width: &dyn Fn([f64; 2], [f64; 2]) -> f64,
) {
    let (a, b) = (w.nodes[i], w.nodes[i + 1]);
    let mid_s = 0.5 * (w.node_s[i] + w.node_s[i + 1]);
    let on_path = if w.node_s[i + 1] > w.node_s[i] {
        point_at(cf.path, mid_s)
    } else {
        [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
    };
    let mid = lift(cf, on_path);
    w.nodes.insert(i + 1, mid);
    w.node_s.insert(i + 1, mid_s);
    // Both halves keep the piece's slowdown; the caller allocates the times again.
    let f = w.slowdown[i];
    w.slowdown.splice(i..=i, [f, f]);
    let child = |p: [f64; 2], q: [f64; 2]| Guard {
        active: g.active,
        width: if g.active { width(p, q) } else { 0.0 },
        splits: g.splits + 1,
        ..Guard::default()
    };
    let (left, right) = (child(a, mid), child(mid, b));
    w.guards.splice(i..=i, [left, right]);
}
