//! Time allocation from a speed profile along the nodes: each interior node gets the
//! largest speed its turn allows under the lateral acceleration limit (a_n = v²·κ, κ of
//! the turn through it and its neighbours), the start and the goal their given speeds;
//! a forward and a backward pass bound each node's speed by what the tangential limit can
//! reach from its neighbours (v_{i+1}² ≤ v_i² + 2·a·L_i); each piece then takes the
//! time of the fastest trapezoid between its end speeds under v_max. The profile does not
//! stop at interior nodes, unlike a rest-to-rest allocation per piece.

use super::limits::Limits;

/// Share of a_max the profile gives the tangential and the lateral acceleration each: at
/// √(2·0.7²) ≈ 0.99 the two together stay below a_max.
const ACCEL_SHARE: f64 = 0.7;

/// The speed profile's accelerations, tangential and lateral: a share of the most a
/// speed change of v_max can use under all four limits. Under the jerk limit a change of
/// v takes at least 2√(v/j), an average of √(v·j); under the snap limit about (v/s)^¼,
/// an average of v^¾·s^¼. With a_max 100 m/s² and j, s 0.8 the profile otherwise
/// planned ramps no polynomial could follow.
fn accel(lim: &Limits) -> f64 {
    let a = lim
        .a
        .min((lim.v * lim.j).sqrt())
        .min(lim.v.powf(0.75) * lim.s.powf(0.25));
    ACCEL_SHARE * a
}

/// The turn radius at which the profile allows v_max: v_max² over its lateral
/// acceleration.
pub fn full_speed_radius(lim: &Limits) -> f64 {
    lim.v * lim.v / accel(lim)
}

/// Curvature of the turn at b between a and c: 2·sin(θ/2)/ℓ for the turn angle θ over
/// ℓ = the shorter leg, at most `reach`. With equal legs below `reach` this is the circle
/// through the three points; a trajectory pinned at a vertex between long legs still has
/// to turn within a few v²/a of it, so the legs count up to that reach only.
fn turn_curvature(a: [f64; 2], b: [f64; 2], c: [f64; 2], reach: f64) -> f64 {
    let (u, w) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
    let (lu, lw) = (u[0].hypot(u[1]), w[0].hypot(w[1]));
    if lu <= 0.0 || lw <= 0.0 {
        return 0.0;
    }
    let cos = ((u[0] * w[0] + u[1] * w[1]) / (lu * lw)).clamp(-1.0, 1.0);
    let half_sin = ((1.0 - cos) / 2.0).sqrt();
    2.0 * half_sin / lu.min(lw).min(reach)
}

/// The speed at each node: the turn limit, then the forward and backward passes. `start`
/// is the speed at the first node (0 from rest); the goal is reached at rest.
/// `slowdown[i]` ≥ 1 dilates piece i's time locally: its speeds are divided by it and its
/// acceleration by its square, as a uniform time scaling would (missing entries are 1).
pub fn node_speeds(nodes: &[[f64; 2]], start: f64, lim: &Limits, slowdown: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    let f = |i: usize| slowdown.get(i).copied().unwrap_or(1.0).max(1.0);
    let a = |i: usize| accel(lim) / (f(i) * f(i));
    let mut v: Vec<f64> = (0..n)
        .map(|i| {
            let slow = f(i).max(i.checked_sub(1).map_or(1.0, f));
            let turn = match (i.checked_sub(1), nodes.get(i + 1)) {
                (Some(p), Some(&q)) => {
                    let k = turn_curvature(nodes[p], nodes[i], q, f64::INFINITY);
                    (accel(lim) / k).sqrt()
                }
                _ => f64::INFINITY,
            };
            turn.min(lim.v) / slow
        })
        .collect();
    if let Some(first) = v.first_mut() {
        *first = start.clamp(0.0, lim.v);
    }
    if let Some(last) = v.last_mut() {
        *last = 0.0;
    }
    let len = |i: usize| (nodes[i + 1][0] - nodes[i][0]).hypot(nodes[i + 1][1] - nodes[i][1]);
    for i in 0..n.saturating_sub(1) {
        v[i + 1] = v[i + 1].min((v[i] * v[i] + 2.0 * a(i) * len(i)).sqrt());
    }
    for i in (0..n.saturating_sub(1)).rev() {
        v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * a(i) * len(i)).sqrt());
    }
    v
}

/// Time of the fastest trapezoid over length `l` from speed `u` to speed `w` (which the
/// passes made reachable) under the cap `cap` and acceleration `a`.
fn trapezoid_time(l: f64, u: f64, w: f64, cap: f64, a: f64) -> f64 {
    let peak = ((2.0 * a * l + u * u + w * w) / 2.0).sqrt();
    if peak <= cap {
        (2.0 * peak - u - w) / a
    } else {
        let ramps = (cap * cap - u * u + cap * cap - w * w) / (2.0 * a);
        (cap - u) / a + (cap - w) / a + (l - ramps).max(0.0) / cap
    }
}

/// Least share of its piece a phase must take to get a piece of its own.
const CUT_SHARE: f64 = 0.2;

/// Where a piece of length `l` from speed `u` to `w` changes phase (as fractions of `l`):
/// the end of the acceleration and the start of the braking, or the peak when the piece
/// never reaches `cap`; only cuts that leave both sides more than a sliver.
fn phase_cuts(l: f64, u: f64, w: f64, cap: f64, a: f64) -> Vec<f64> {
    let peak = ((2.0 * a * l + u * u + w * w) / 2.0).sqrt();
    let cuts = if peak <= cap {
        vec![(peak * peak - u * u) / (2.0 * a)]
    } else {
        vec![
            (cap * cap - u * u) / (2.0 * a),
            l - (cap * cap - w * w) / (2.0 * a),
        ]
    };
    // A cut near an end would make a sliver, whose T⁻⁷ weight then dominates the fit
    // (0.15 m of braking into the goal at Section IV-B's limits drove the pieces before
    // it to 0.005 m/s); such a ramp stays inside its piece.
    let keep = |d: f64| d.min(l - d) > CUT_SHARE * l;
    cuts.into_iter()
        .filter(|&d| l > 0.0 && keep(d))
        .map(|d| d / l)
        .collect()
}

/// Nodes split at their pieces' phase boundaries, with the piece each new piece came from.
pub struct Split {
    pub nodes: Vec<[f64; 2]>,
    pub node_s: Vec<f64>,
    /// `parent[k]`: the index of the old piece new piece k is part of.
    pub parent: Vec<usize>,
}

/// Split the pieces at the phase boundaries of their trapezoids (under `slowdown`, see
/// [`node_speeds`]), so that every piece is one phase: a septic piece follows a ramp or a
/// cruise closely, while one spanning a slow end and a long cruise overshoots the profile
/// (it peaked at twice v_max on A*'s long straight pieces). Pieces for which `splittable`
/// says no stay whole. A new node lies on the path the nodes came from (`on_path` of its
/// arclength; the chord where it gives none).
pub fn split_phases(
    nodes: &[[f64; 2]],
    node_s: &[f64],
    start: f64,
    lim: &Limits,
    slowdown: &[f64],
    on_path: &dyn Fn(f64) -> Option<[f64; 2]>,
    splittable: &dyn Fn(usize) -> bool,
) -> Split {
    let v = node_speeds(nodes, start, lim, slowdown);
    let mut out = Split {
        nodes: Vec::with_capacity(2 * nodes.len()),
        node_s: Vec::with_capacity(2 * nodes.len()),
        parent: Vec::with_capacity(2 * nodes.len()),
    };
    for (i, p) in nodes.windows(2).enumerate() {
        let (p0, p1) = (p[0], p[1]);
        let (s0, s1) = (
            node_s.get(i).copied().unwrap_or(0.0),
            node_s.get(i + 1).copied().unwrap_or(0.0),
        );
        out.nodes.push(p0);
        out.node_s.push(s0);
        out.parent.push(i);
        if !splittable(i) {
            continue;
        }
        let f = slowdown.get(i).copied().unwrap_or(1.0).max(1.0);
        let l = (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
        for c in phase_cuts(l, v[i], v[i + 1], lim.v / f, accel(lim) / (f * f)) {
            let s = s0 + c * (s1 - s0);
            let chord = [p0[0] + c * (p1[0] - p0[0]), p0[1] + c * (p1[1] - p0[1])];
            out.nodes.push(on_path(s).unwrap_or(chord));
            out.node_s.push(s);
            out.parent.push(i);
        }
    }
    if let (Some(&last), Some(&ls)) = (nodes.last(), node_s.last()) {
        out.nodes.push(last);
        out.node_s.push(ls);
    }
    out
}

/// Longest piece, in ramp times v_max/a_max, after [`cap_durations`].
const PIECE_RAMPS: f64 = 16.0;
/// Most pieces [`cap_durations`] makes of a path.
const MAX_PIECES: usize = 2000;

/// Split every piece that would last longer than [`PIECE_RAMPS`] ramp times into equal
/// parts. Min-snap's cost weighs a piece by T⁻⁷: next to pieces of a few ramp times, one
/// of 110 s (Section IV-B's limits, nodes 20 m apart at 0.25 m/s) costs nothing whatever
/// it does, and it swung out of the corridor. New nodes lie on the path (`on_path`,
/// else the chord).
pub fn cap_durations(
    nodes: &[[f64; 2]],
    node_s: &[f64],
    start: f64,
    lim: &Limits,
    on_path: &dyn Fn(f64) -> Option<[f64; 2]>,
) -> (Vec<[f64; 2]>, Vec<f64>) {
    let t = allocate_times(nodes, start, lim, &[]);
    // At most MAX_PIECES pieces in all, whatever the limits.
    let total: f64 = t.iter().sum();
    let cap = (PIECE_RAMPS * ACCEL_SHARE * lim.v / accel(lim)).max(total / MAX_PIECES as f64);
    let mut out = Vec::with_capacity(nodes.len());
    let mut out_s = Vec::with_capacity(nodes.len());
    for (i, w) in nodes.windows(2).enumerate() {
        out.push(w[0]);
        out_s.push(node_s.get(i).copied().unwrap_or(0.0));
        let parts = (t.get(i).copied().unwrap_or(0.0) / cap)
            .ceil()
            .clamp(1.0, 1e4) as usize;
        let (s0, s1) = (
            node_s.get(i).copied().unwrap_or(0.0),
            node_s.get(i + 1).copied().unwrap_or(0.0),
        );
        for k in 1..parts {
            let f = k as f64 / parts as f64;
            let s = s0 + f * (s1 - s0);
            let chord = [
                w[0][0] + f * (w[1][0] - w[0][0]),
                w[0][1] + f * (w[1][1] - w[0][1]),
            ];
            out.push(on_path(s).unwrap_or(chord));
            out_s.push(s);
        }
    }
    if let (Some(&last), Some(&ls)) = (nodes.last(), node_s.last()) {
        out.push(last);
        out_s.push(ls);
    }
    (out, out_s)
}

/// Rest-to-rest piece times: each piece alone from rest to rest under v_max and a_max
/// (2·√(L/a), or L/v + v/a when it reaches v_max). Slow, but a min-snap through sharp
/// pinned vertices follows it where it cannot follow the speed profile; the fit keeps
/// it as a fallback for fits without a corridor (the baselines' waypoints).
pub fn rest_to_rest_times(nodes: &[[f64; 2]], lim: &Limits) -> Vec<f64> {
    nodes
        .windows(2)
        .map(|w| {
            let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            trapezoid_time(l, 0.0, 0.0, lim.v, lim.a).max(1e-3)
        })
        .collect()
}

/// Piece durations along the nodes from the speed profile (start speed `start`), with
/// piece i dilated by `slowdown[i]` (see [`node_speeds`]).
pub fn allocate_times(nodes: &[[f64; 2]], start: f64, lim: &Limits, slowdown: &[f64]) -> Vec<f64> {
    let v = node_speeds(nodes, start, lim, slowdown);
    nodes
        .windows(2)
        .zip(v.windows(2))
        .enumerate()
        .map(|(i, (p, s))| {
            let f = slowdown.get(i).copied().unwrap_or(1.0).max(1.0);
            let l = (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]);
            trapezoid_time(l, s[0], s[1], lim.v / f, accel(lim) / (f * f)).max(1e-3)
        })
        .collect()
}

/// The simple lower bound on the time a trajectory needs along a path of length `l` from
/// rest to rest (when `l` ≥ v²/a): all of it at v_max, plus the v/a that accelerating to
/// it and braking from it at a_max lose. Jerk and snap limits and turns only add to it.
pub fn time_bound(l: f64, lim: &Limits) -> f64 {
    l / lim.v + lim.v / lim.a
}

/// The distance the speed profile needs to bring speed `v` to rest: v²/(2a) at its
/// tangential acceleration a, plus v·a/j_max for the jerk-limited ramps into and out of
/// that deceleration (a stop trajectory ending closer would have to overshoot).
pub fn stopping_distance(v: f64, lim: &Limits) -> f64 {
    let a = accel(lim);
    v * v / (2.0 * a) + v * a / lim.j
}
