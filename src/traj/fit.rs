//! optWP: the min-snap fit through the nodes with times from the speed profile
//! (`profile`), the corridor-safety loop, and the kinematic limits held by stretching
//! only the pieces around a violation.

use super::guard::{guard_constraints, lift, point_at, remedy};
use super::limits::Limits;
use super::minsnap::{solve, NodeDerivs, SolveInput};
use super::polynomial::{falling, heading_speed, Piece, Trajectory, N_COEF};
use super::profile::{
    allocate_times, cap_durations, node_speeds, rest_to_rest_times, split_phases,
};
use super::work::{CorridorFit, Guard, Work};
use super::TrajError;

/// Samples per piece of the limit checks.
const PEAK_SAMPLES: usize = 64;

/// Samples around a coarse maximum when refining it.
const REFINE_SAMPLES: usize = 16;

/// Largest |v|, |a|, |j|, |s| of one piece: on [`PEAK_SAMPLES`] + 1 points, each then
/// refined on [`REFINE_SAMPLES`] points between the neighbours of its largest sample (a
/// sharp peak between two coarse samples once exceeded a limit by 0.7 %).
///
/// The derivative polynomials are formed once per piece, with the same products and
/// the same Horner order as [`Piece::derivative`], and the magnitudes are screened by
/// their squares: `hypot` is taken only where the square is within 1e-9 of the
/// largest, so the result, and which sample wins, are bit for bit those of taking
/// `hypot` everywhere.
pub fn piece_peaks(p: &Piece) -> [f64; 4] {
    let polys = DerivativePolys::of(p);
    let coarse: [f64; PEAK_SAMPLES + 1] = std::array::from_fn(|k| k as f64 / PEAK_SAMPLES as f64);
    let mut xy = Samples::default();
    let mut out = [0.0f64; 4];
    for (d, o) in out.iter_mut().enumerate() {
        polys.at_each(d, &coarse, &mut xy);
        let Some((at, peak)) = largest(&xy, coarse.len()) else {
            return piece_peaks_plain(p);
        };
        let lo = at.saturating_sub(1) as f64 / PEAK_SAMPLES as f64;
        let hi = (at + 1).min(PEAK_SAMPLES) as f64 / PEAK_SAMPLES as f64;
        let fine: [f64; REFINE_SAMPLES + 1] =
            std::array::from_fn(|k| lo + (hi - lo) * k as f64 / REFINE_SAMPLES as f64);
        polys.at_each(d, &fine, &mut xy);
        let Some((_, refined)) = largest(&xy, fine.len()) else {
            return piece_peaks_plain(p);
        };
        *o = peak.max(refined);
    }
    out
}

/// Both axes of one derivative at up to [`PEAK_SAMPLES`] + 1 values of τ.
struct Samples {
    x: [f64; PEAK_SAMPLES + 1],
    y: [f64; PEAK_SAMPLES + 1],
}

impl Default for Samples {
    fn default() -> Self {
        Self {
            x: [0.0; PEAK_SAMPLES + 1],
            y: [0.0; PEAK_SAMPLES + 1],
        }
    }
}

/// The first sample k of the first `n` with the largest `hypot` (0 and 0.0 when all are
/// zero), computing `hypot` only on samples whose squared magnitude is within 1e-9 of
/// the largest; `None` when a square is not finite (the caller then takes `hypot`
/// everywhere).
fn largest(v: &Samples, n: usize) -> Option<(usize, f64)> {
    let n = n.min(v.x.len());
    let (xs, ys) = (v.x.get(..n)?, v.y.get(..n)?);
    // The largest square, over two interleaved lanes (max is exact in any order).
    let mut top = [0.0f64; 2];
    let mut finite = true;
    for (x, y) in xs.chunks(2).zip(ys.chunks(2)) {
        for ((x, y), t) in x.iter().zip(y).zip(top.iter_mut()) {
            let sq = x * x + y * y;
            finite &= sq.is_finite();
            *t = t.max(sq);
        }
    }
    if !finite {
        return None;
    }
    let screen = top[0].max(top[1]) * (1.0 - 1e-9);
    let (mut at, mut best) = (0usize, 0.0f64);
    for (k, (x, y)) in xs.iter().zip(ys).enumerate() {
        if x * x + y * y >= screen {
            let h = x.hypot(*y);
            if h > best {
                (at, best) = (k, h);
            }
        }
    }
    Some((at, best))
}

/// The 1st to 4th derivatives of a piece, both axes, as polynomials in τ.
struct DerivativePolys {
    /// `coef[d][axis][k]` = falling(k, d+1)·c_k, as [`Piece::derivative`] forms them.
    coef: [[[f64; N_COEF]; 2]; 4],
    /// T^(d+1), the divisor of [`Piece::derivative`].
    scale: [f64; 4],
}

impl DerivativePolys {
    fn of(p: &Piece) -> Self {
        let mut coef = [[[0.0; N_COEF]; 2]; 4];
        let mut scale = [1.0; 4];
        for (d, (c, s)) in coef.iter_mut().zip(scale.iter_mut()).enumerate() {
            for (axis, row) in c.iter_mut().enumerate() {
                for (k, v) in row.iter_mut().enumerate().skip(d + 1) {
                    *v = falling(k, d + 1) * p.coef[axis][k];
                }
            }
            *s = p.duration.powi(d as i32 + 1);
        }
        Self { coef, scale }
    }

    /// The (d+1)-th derivative of both axes at each τ of `taus` (at most
    /// [`PEAK_SAMPLES`] + 1), into `out`: per sample the Horner steps and the division of
    /// [`Piece::derivative`], run across the samples so that they proceed side by side.
    fn at_each(&self, d: usize, taus: &[f64], out: &mut Samples) {
        let (Some(cx), Some(cy), Some(scale)) = (
            self.coef.get(d).map(|c| &c[0]),
            self.coef.get(d).map(|c| &c[1]),
            self.scale.get(d),
        ) else {
            return;
        };
        let n = taus.len().min(out.x.len());
        out.x
            .iter_mut()
            .chain(out.y.iter_mut())
            .for_each(|v| *v = 0.0);
        for (a, b) in cx.iter().zip(cy).skip(d + 1).rev() {
            for ((x, y), t) in out.x.iter_mut().zip(out.y.iter_mut()).zip(taus).take(n) {
                *x = *x * t + a;
                *y = *y * t + b;
            }
        }
        for (x, y) in out.x.iter_mut().zip(out.y.iter_mut()).take(n) {
            *x /= scale;
            *y /= scale;
        }
    }
}

/// [`piece_peaks`] by `hypot` on every sample (for non-finite pieces).
fn piece_peaks_plain(p: &Piece) -> [f64; 4] {
    let norm = |tau: f64, d: usize| {
        p.derivative(0, tau, d + 1)
            .hypot(p.derivative(1, tau, d + 1))
    };
    let mut out = [0.0f64; 4];
    let mut at = [0usize; 4];
    for k in 0..=PEAK_SAMPLES {
        let tau = k as f64 / PEAK_SAMPLES as f64;
        for (d, o) in out.iter_mut().enumerate() {
            let n = norm(tau, d);
            if n > *o {
                *o = n;
                at[d] = k;
            }
        }
    }
    for (d, o) in out.iter_mut().enumerate() {
        let lo = at[d].saturating_sub(1) as f64 / PEAK_SAMPLES as f64;
        let hi = (at[d] + 1).min(PEAK_SAMPLES) as f64 / PEAK_SAMPLES as f64;
        for k in 0..=REFINE_SAMPLES {
            let tau = lo + (hi - lo) * k as f64 / REFINE_SAMPLES as f64;
            *o = o.max(norm(tau, d));
        }
    }
    out
}

/// Largest |v|, |a|, |j|, |s| of a trajectory on the dense sampling.
pub fn peaks(traj: &Trajectory) -> [f64; 4] {
    let each: Vec<[f64; 4]> = traj.pieces.iter().map(piece_peaks).collect();
    fold_peaks(&each)
}

/// Options of a fit.
pub struct FitOptions<'a> {
    pub limits: Limits,
    /// Join a moving formation: (v, a, j) per axis at the first node; `None` = at rest.
    pub start: Option<NodeDerivs>,
    /// Keep the trajectory inside this corridor (and the polyline the nodes lie on, with
    /// the nodes' arclengths, for splitting pieces).
    pub corridor: Option<CorridorFit<'a>>,
    /// Corridor rounds (splits and slab constraints) before giving up.
    pub max_rounds: usize,
    /// Stretch rounds before the uniform scale takes over, or, from a moving start,
    /// before the fit's best state is taken as it is (refused if over the limits).
    pub stretch_rounds: usize,
}

/// The fitted trajectory and how it was obtained.
#[derive(Debug, Clone)]
pub struct Fit {
    pub traj: Trajectory,
    /// Final nodes (after any split).
    pub nodes: Vec<[f64; 2]>,
    /// Corridor rounds run (0 = the first solution was already inside).
    pub rounds: usize,
    /// Rounds that stretched pieces around a limit violation.
    pub stretch_rounds: usize,
    pub constrained_pieces: usize,
    /// Uniform time scale applied at the end when local stretching did not suffice (1:
    /// none).
    pub time_scale: f64,
    /// Peaks |v|, |a|, |j|, |s| on the dense sampling.
    pub peaks: [f64; 4],
    /// The speed profile's speed at each node (after the local slowdowns and the uniform
    /// scale): what the limits allow there.
    pub profile: Vec<f64>,
}

/// Local stretching rounds before the uniform scale takes over (from rest), or before a
/// fit from a moving start is refused: the world's [`crate::world::STRETCH_ROUNDS`], the
/// default of `planner.replan_stretch_rounds`.
pub const MAX_STRETCH_ROUNDS: usize = crate::world::STRETCH_ROUNDS;
/// Margin of every local stretch (the neighbours' response takes some of it back).
const STRETCH_MARGIN: f64 = 1.01;
/// Most pieces the corridor remedies may grow a fit to.
pub const MAX_REMEDY_PIECES: usize = 4000;
/// Margin of the uniform scale: exact from rest, so the dense sampling's resolution only.
const SCALE_MARGIN: f64 = 1.001;
/// Largest duration of a fitted trajectory (s): beyond it the fit is refused (the
/// world's validation keeps ordinary limits far from it).
pub const MAX_DURATION_S: f64 = 2.0e5;

/// Drop repeated nodes (zero-length pieces), keeping arclengths aligned.
fn distinct_nodes(input: &[[f64; 2]], given_s: Option<&[f64]>) -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut nodes: Vec<[f64; 2]> = Vec::with_capacity(input.len());
    let mut node_s: Vec<f64> = Vec::with_capacity(input.len());
    for (i, p) in input.iter().enumerate() {
        if let Some(last) = nodes.last() {
            if (p[0] - last[0]).hypot(p[1] - last[1]) < 1e-9 {
                continue;
            }
        }
        nodes.push(*p);
        node_s.push(given_s.and_then(|s| s.get(i).copied()).unwrap_or(0.0));
    }
    (nodes, node_s)
}

/// Cumulative chord lengths of a polyline of nodes.
fn chord_arclengths(nodes: &[[f64; 2]]) -> Vec<f64> {
    let mut s = Vec::with_capacity(nodes.len());
    let mut acc = 0.0;
    for (i, p) in nodes.iter().enumerate() {
        if let Some(q) = i.checked_sub(1).and_then(|j| nodes.get(j)) {
            acc += (p[0] - q[0]).hypot(p[1] - q[1]);
        }
        s.push(acc);
    }
    s
}

impl Work {
    fn solve(&self) -> Result<Trajectory, TrajError> {
        let cons = guard_constraints(&self.guards, &self.nodes);
        solve(&SolveInput {
            nodes: &self.nodes,
            times: &self.times,
            start: self.start,
            constraints: &cons,
        })
    }

    /// The piece times of the current speed profile.
    pub fn allocate(&mut self, lim: &Limits) {
        let v0 = self.start[0][0].hypot(self.start[1][0]);
        self.times = allocate_times(&self.nodes, v0, lim, &self.slowdown);
    }

    /// Slow the profile down on the pieces that exceed a limit by their excess, and
    /// allocate the times again (the passes carry the change smoothly to the neighbours);
    /// `false` when every piece is within the limits.
    fn stretch(&mut self, piece_peaks: &[[f64; 4]], lim: &Limits) -> bool {
        let mut any = false;
        for (f, p) in self.slowdown.iter_mut().zip(piece_peaks) {
            let k = lim.excess(*p);
            if k > 1.0 {
                *f *= k * STRETCH_MARGIN;
                any = true;
            }
        }
        if any {
            // The slowdown spreads to the neighbours, fading over the dynamics' length
            // scale D = v_max²/a_max: f_j ≥ f_i^exp(−d_ij/D), d the distance between the
            // pieces' middles. A slowed piece between fast short ones made min-snap swing
            // through it, and the excess grew without bound on A*'s zig-zag pieces.
            let reach = lim.v * lim.v / lim.a;
            let len: Vec<f64> = self
                .nodes
                .windows(2)
                .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
                .collect();
            let f = &mut self.slowdown;
            let fade = |i: usize, j: usize| (-(len[i] + len[j]) / (2.0 * reach)).exp();
            for i in 1..f.len() {
                f[i] = f[i].max(f[i - 1].powf(fade(i - 1, i)));
            }
            for i in (0..f.len().saturating_sub(1)).rev() {
                f[i] = f[i].max(f[i + 1].powf(fade(i, i + 1)));
            }
            self.allocate(lim);
        }
        any
    }
}

/// Fit a min-snap trajectory through `nodes` (metres) within the limits and, when given,
/// inside the corridor. Piece times come from the speed profile; then, until both hold:
/// solve; remedy each piece with a point the corridor does not admit (split it with a
/// node on the path, then constrain it to a slab around its chord, tighten the slab
/// twice, split again); stretch each piece that exceeds a limit (and its neighbours). If
/// local stretching has not met the limits after `opts.stretch_rounds`, all times are
/// scaled by the largest remaining excess (from rest the path is then the same, so the
/// corridor still holds).
pub fn fit(input_nodes: &[[f64; 2]], opts: &FitOptions<'_>) -> Result<Fit, TrajError> {
    if input_nodes.iter().flatten().any(|v| !v.is_finite()) {
        return Err(TrajError::NonFinite);
    }
    let (nodes, node_s) = distinct_nodes(input_nodes, opts.corridor.as_ref().map(|c| c.node_s));
    if nodes.len() < 2 {
        return Err(TrajError::TooFewNodes(nodes.len()));
    }
    let mut w = prepare(&nodes, node_s, opts)?;
    let Solved {
        mut traj,
        peaks: solved_peaks,
        rounds,
        stretch_rounds,
    } = solve_loop(&mut w, opts)?;
    let lim = &opts.limits;
    let mut time_scale = scale_onto_limits(&mut traj, solved_peaks, &mut w, opts)?;
    // The peaks found in the loop hold while the trajectory is the loop's own.
    let mut final_peaks = (time_scale == 1.0).then_some(solved_peaks);
    if opts.corridor.is_none() && opts.start.is_none() {
        if let Some((t, k)) = rest_to_rest(&nodes, lim) {
            if t.duration() < traj.duration() {
                (traj, time_scale, w.nodes) = (t, k, nodes);
                w.slowdown.clear();
                final_peaks = None;
            }
        }
    }
    traj.heading_speed = heading_speed(lim.v);
    let duration = traj.duration();
    if !(duration.is_finite() && duration <= MAX_DURATION_S) {
        return Err(TrajError::TooLong {
            duration,
            limit: MAX_DURATION_S,
        });
    }
    let v0 = w.start[0][0].hypot(w.start[1][0]);
    let profile = if w.nodes.len() == w.slowdown.len() + 1 {
        node_speeds(&w.nodes, v0, lim, &w.slowdown)
    } else {
        rest_to_rest_speeds(&w.nodes)
    }
    .into_iter()
    .map(|v| v / time_scale)
    .collect();
    Ok(Fit {
        peaks: final_peaks.unwrap_or_else(|| peaks(&traj)),
        traj,
        rounds,
        stretch_rounds,
        constrained_pieces: w.guards.iter().filter(|g| g.active).count(),
        time_scale,
        nodes: w.nodes,
        profile,
    })
}

/// The working set of a fit: the nodes split at their profile's phases and capped in
/// duration (new nodes on the path), checked against the corridor, with the profile's
/// piece times.
fn prepare(nodes: &[[f64; 2]], node_s: Vec<f64>, opts: &FitOptions<'_>) -> Result<Work, TrajError> {
    let start = opts.start.unwrap_or([[0.0; 3]; 2]);
    let lim = &opts.limits;
    let start_speed = start[0][0].hypot(start[1][0]);
    let node_s = match &opts.corridor {
        Some(_) => node_s,
        None => chord_arclengths(nodes),
    };
    let on_path = |s: f64| opts.corridor.as_ref().map(|cf| point_at(cf.path, s));
    let split = split_phases(nodes, &node_s, start_speed, lim, &[], &on_path, &|_| true);
    let (mut nodes, node_s) =
        cap_durations(&split.nodes, &split.node_s, start_speed, lim, &on_path);
    if let Some(cf) = &opts.corridor {
        // Nodes the phases and caps put on the path where it dips out of the corridor are
        // lifted back in (the ends stay: the start is the formation's state).
        let last = nodes.len().saturating_sub(1);
        for p in nodes.iter_mut().take(last).skip(1) {
            *p = lift(cf, *p);
        }
        if let Some((index, p)) = nodes.iter().enumerate().find(|(_, p)| !cf.admits(**p)) {
            return Err(TrajError::NodeOutsideCorridor {
                index,
                x: p[0],
                y: p[1],
            });
        }
    }
    let pieces = nodes.len() - 1;
    let mut w = Work {
        nodes,
        node_s,
        times: Vec::new(),
        slowdown: vec![1.0; pieces],
        guards: vec![Guard::default(); pieces],
        start,
    };
    w.allocate(lim);
    Ok(w)
}

/// Solve, remedy corridor violations, stretch around limit violations, until both hold
/// or the rounds run out; returns the best state's trajectory (the one that scaled onto
/// the limits is fastest), the corridor rounds and the stretch rounds, and leaves `w` in
/// that state.
fn solve_loop(w: &mut Work, opts: &FitOptions<'_>) -> Result<Solved, TrajError> {
    let lim = &opts.limits;
    let (mut rounds, mut stretch_rounds) = (0usize, 0usize);
    let mut best: Option<(f64, Work, Trajectory, [f64; 4])> = None;
    loop {
        let traj = match (w.solve(), &best) {
            (Ok(t), _) => t,
            // A stretch that the solve cannot take ends the stretching at the best state.
            (Err(_), Some(_)) if stretch_rounds > 0 => break,
            (Err(e), _) => return Err(e),
        };
        if let Some(cf) = &opts.corridor {
            let bad = cf.violations(&traj);
            if !bad.is_empty() {
                rounds += 1;
                // Each remedy may split its pieces: a violation that splitting does not
                // cure doubles the work every few rounds, so the pieces are bounded too.
                if rounds > opts.max_rounds || w.nodes.len() > MAX_REMEDY_PIECES {
                    return Err(TrajError::Unsafe {
                        rounds: opts.max_rounds,
                        pieces: bad.len(),
                    });
                }
                remedy(w, &bad, cf);
                w.allocate(lim);
                continue;
            }
        }
        let each: Vec<[f64; 4]> = traj.pieces.iter().map(piece_peaks).collect();
        let all = fold_peaks(&each);
        let excess = lim.excess(all);
        if !excess.is_finite() {
            break;
        }
        // From rest the uniform scale meets the limits at duration × excess; from a moving
        // start it cannot, so a state within the limits beats any over them there.
        let feasible = match opts.start.is_some() && excess > 1.0 {
            true => MAX_DURATION_S * excess,
            false => traj.duration() * excess.max(1.0),
        };
        if best.as_ref().is_none_or(|b| feasible < b.0) {
            best = Some((feasible, w.clone(), traj.clone(), all));
        }
        if excess <= 1.0 || stretch_rounds >= opts.stretch_rounds || !w.stretch(&each, lim) {
            break;
        }
        stretch_rounds += 1;
    }
    let (_, state, traj, peaks) = best.ok_or(TrajError::NonFinite)?;
    *w = state;
    Ok(Solved {
        traj,
        peaks,
        rounds,
        stretch_rounds,
    })
}

/// What [`solve_loop`] leaves: the best state's trajectory with its [`peaks`], and the
/// corridor and stretch rounds taken.
struct Solved {
    traj: Trajectory,
    peaks: [f64; 4],
    rounds: usize,
    stretch_rounds: usize,
}

/// The largest of each of v, a, j, s over the pieces' [`piece_peaks`].
fn fold_peaks(each: &[[f64; 4]]) -> [f64; 4] {
    each.iter().fold([0.0; 4], |a, b| {
        [
            a[0].max(b[0]),
            a[1].max(b[1]),
            a[2].max(b[2]),
            a[3].max(b[3]),
        ]
    })
}

/// Node speeds of the rest-to-rest allocation: at rest at every node.
fn rest_to_rest_speeds(nodes: &[[f64; 2]]) -> Vec<f64> {
    vec![0.0; nodes.len()]
}

/// The fallback of a fit from rest without a corridor: rest-to-rest piece times through
/// the given nodes, scaled uniformly onto the limits. Returns the trajectory and its
/// scale; `None` when it cannot be solved.
fn rest_to_rest(nodes: &[[f64; 2]], lim: &Limits) -> Option<(Trajectory, f64)> {
    let times = rest_to_rest_times(nodes, lim);
    let mut traj = solve(&SolveInput {
        nodes,
        times: &times,
        start: [[0.0; 3]; 2],
        constraints: &[],
    })
    .ok()?;
    let k = lim.excess(peaks(&traj)) * SCALE_MARGIN;
    if !(k.is_finite() && k > 0.0) {
        return None;
    }
    let mut t0 = 0.0;
    for p in traj.pieces.iter_mut() {
        p.duration *= k;
        p.t0 = t0;
        t0 += p.duration;
    }
    Some((traj, k))
}

/// The uniform scale onto the limits, when local stretching left an excess: from rest
/// the curve is the same and derivative d scales by k^−d. From a moving start a uniform
/// scale is no remedy (the start's velocity is given, so longer pieces make the curve
/// swing): any excess is refused there (it lies on the first pieces, where the given
/// start state and the new path meet; the replanner keeps its committed plan).
fn scale_onto_limits(
    traj: &mut Trajectory,
    traj_peaks: [f64; 4],
    w: &mut Work,
    opts: &FitOptions<'_>,
) -> Result<f64, TrajError> {
    let k = opts.limits.excess(traj_peaks);
    if !k.is_finite() || k <= 0.0 {
        return Err(TrajError::NonFinite);
    }
    if k <= 1.0 {
        return Ok(1.0);
    }
    if opts.start.is_some() {
        return Err(TrajError::OverLimits { excess: k });
    }
    let k = k * SCALE_MARGIN;
    for t in w.times.iter_mut() {
        *t *= k;
    }
    let mut t0 = 0.0;
    for p in traj.pieces.iter_mut() {
        p.duration *= k;
        p.t0 = t0;
        t0 += p.duration;
    }
    Ok(k)
}
