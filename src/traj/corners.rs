//! Corner rounding of W_fin before gradient sampling: every interior vertex becomes a
//! circular arc tangent to its two legs, with the largest radius up to the one at which
//! the lateral limit allows full speed (v_max²/a_n) whose points all keep the corridor's
//! F_u floor. Min-snap through a polyline pins every vertex, and a trajectory pinned at a
//! vertex between nearby nodes has to turn there on a radius of a few metres, so the
//! speed profile had to slow to about 1 m/s at each of forest.ron's turns. Only the arc's
//! middle is pinned (`Rounded::apexes`): pinning the whole arc would join straight and
//! curved at its ends with a jump in curvature, which the jerk and snap limits forbid
//! at speed; between the apex and the legs min-snap finds its own, smooth transition
//! (and the corridor loop keeps it inside).

/// Segments per radian of an arc (22.5° each).
const ARC_STEP: f64 = std::f64::consts::PI / 8.0;
/// A fillet may take at most this share of either leg (the rest is left to the next
/// vertex's fillet).
const LEG_SHARE: f64 = 0.5;

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// The arc at vertex `v` between unit directions `d1` (in) and `d2` (out) with radius
/// `r`: its points from the first tangent point to the second, `steps` segments.
fn arc(v: [f64; 2], d1: [f64; 2], d2: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    let cross = d1[0] * d2[1] - d1[1] * d2[0];
    let turn = cross.atan2(d1[0] * d2[0] + d1[1] * d2[1]);
    let t = r * (turn.abs() / 2.0).tan();
    let t1 = [v[0] - d1[0] * t, v[1] - d1[1] * t];
    // Centre on the inside of the turn.
    let side = turn.signum();
    let n = [-d1[1] * side, d1[0] * side];
    let c = [t1[0] + n[0] * r, t1[1] + n[1] * r];
    let steps = ((turn.abs() / ARC_STEP).ceil() as usize).max(2);
    let a0 = (t1[1] - c[1]).atan2(t1[0] - c[0]);
    (0..=steps)
        .map(|k| {
            let a = a0 + turn * k as f64 / steps as f64;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect()
}

/// A rounded path and where its arcs lie along it.
#[derive(Debug, Clone, PartialEq)]
pub struct Rounded {
    pub path: Vec<[f64; 2]>,
    /// Per arc, the arclengths along `path` of its start, its middle and its end.
    pub arcs: Vec<[f64; 3]>,
}

impl Rounded {
    /// The rest of the path from `p` (a point near it, where a trajectory along it is
    /// now): `p`, then the path's points after the segment nearest to `p` among those
    /// from segment `from` on, skipping any within `skip` of `p`; the arcs shifted to the
    /// new arclengths. Returns it with the nearest segment's index (the next call's
    /// `from`), or `None` when nothing of the path is left.
    pub fn rest_from(&self, p: [f64; 2], from: usize, skip: f64) -> Option<(Rounded, usize)> {
        let mut best: Option<(f64, usize, f64)> = None;
        let mut acc = 0.0;
        for (i, w) in self.path.windows(2).enumerate() {
            let d = sub(w[1], w[0]);
            let l = norm(d);
            if i >= from {
                let t = if l > 0.0 {
                    (((p[0] - w[0][0]) * d[0] + (p[1] - w[0][1]) * d[1]) / (l * l)).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let q = [w[0][0] + t * d[0], w[0][1] + t * d[1]];
                let dist = norm(sub(p, q));
                if best.is_none_or(|b| dist < b.0) {
                    best = Some((dist, i, acc + t * l));
                }
            }
            acc += l;
        }
        let (_, seg, s_at) = best?;
        let mut path = vec![p];
        let mut s_next = None;
        let mut acc = 0.0;
        for (i, w) in self.path.windows(2).enumerate() {
            acc += norm(sub(w[1], w[0]));
            if i >= seg && (acc - s_at > skip || i + 2 == self.path.len()) {
                if s_next.is_none() {
                    s_next = Some((acc, norm(sub(w[1], p))));
                }
                path.push(w[1]);
            }
        }
        let (s1, l1) = s_next?;
        path.dedup_by(|a, b| norm(sub(*a, *b)) < 1e-9);
        if path.len() < 2 {
            return None;
        }
        // The first kept point is at s1 on the old path and at l1 on the new one.
        let shift = s1 - l1;
        let arcs = self
            .arcs
            .iter()
            .filter(|a| a[2] - shift > 0.0)
            .map(|a| [a[0] - shift, a[1] - shift, a[2] - shift])
            .collect();
        Some((Rounded { path, arcs }, seg))
    }

    /// Whether a node at arclength `s` lies on an arc but not at its middle (such nodes
    /// are not pinned).
    pub fn inside_arc(&self, s: f64) -> bool {
        const EPS: f64 = 1e-9;
        self.arcs
            .iter()
            .any(|[a, m, b]| s >= a - EPS && s <= b + EPS && (s - m).abs() > EPS)
    }
}

/// The polyline `path` with every interior vertex rounded: the radius is the largest of
/// `r_max`, `r_max`/2, ... down to `r_min` whose arc fits both legs' shares and whose
/// points, a quarter of `step` apart, all pass `admits`; a vertex no arc fits stays.
pub fn round_corners(
    path: &[[f64; 2]],
    r_max: f64,
    r_min: f64,
    step: f64,
    admits: impl Fn([f64; 2]) -> bool,
    width: impl Fn([f64; 2]) -> f64,
) -> Rounded {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(path.len() * 4);
    let mut arcs = Vec::new();
    let Some(&first) = path.first() else {
        return Rounded { path: out, arcs };
    };
    out.push(first);
    let mut s = 0.0;
    let push = |out: &mut Vec<[f64; 2]>, s: &mut f64, p: [f64; 2]| {
        if let Some(&q) = out.last() {
            *s += norm(sub(p, q));
        }
        out.push(p);
    };
    for i in 1..path.len().saturating_sub(1) {
        let (v, next) = (path[i], path[i + 1]);
        let prev = out.last().copied().unwrap_or(path[i - 1]);
        let corner = Corner {
            prev,
            v,
            next,
            step,
        };
        match corner.fillet(r_max, r_min, &admits, &width) {
            Some(pts) => {
                let mut at = [0.0; 3];
                let mid = pts.len() / 2;
                for (k, p) in pts.into_iter().enumerate() {
                    push(&mut out, &mut s, p);
                    if k == 0 {
                        at[0] = s;
                    }
                    if k == mid {
                        at[1] = s;
                    }
                    at[2] = s;
                }
                arcs.push(at);
            }
            None => push(&mut out, &mut s, v),
        }
    }
    if let Some(&last) = path.last() {
        push(&mut out, &mut s, last);
    }
    Rounded { path: out, arcs }
}

/// A vertex `v` between the legs from `prev` and to `next`.
struct Corner {
    prev: [f64; 2],
    v: [f64; 2],
    next: [f64; 2],
    step: f64,
}

impl Corner {
    /// The largest arc that fits: halving from `r_max` down to `r_min`, each point
    /// admitted and nowhere narrower (by `width`) than the legs it replaces.
    fn fillet(
        &self,
        r_max: f64,
        r_min: f64,
        admits: &impl Fn([f64; 2]) -> bool,
        width: &impl Fn([f64; 2]) -> f64,
    ) -> Option<Vec<[f64; 2]>> {
        let (u, w) = (sub(self.v, self.prev), sub(self.next, self.v));
        let (lu, lw) = (norm(u), norm(w));
        if lu <= 1e-9 || lw <= 1e-9 {
            return None;
        }
        let (d1, d2) = ([u[0] / lu, u[1] / lu], [w[0] / lw, w[1] / lw]);
        let half = ((d1[0] * d2[0] + d1[1] * d2[1]).clamp(-1.0, 1.0).acos() / 2.0).tan();
        // Nearly straight (or reversing): nothing to round.
        if !(half > 1e-3 && half.is_finite() && half < 20.0) {
            return None;
        }
        let mut r = r_max.min(LEG_SHARE * lu.min(lw) / half);
        while r >= r_min {
            let pts = arc(self.v, d1, d2, r);
            if let (Some(&t1), Some(&t2)) = (pts.first(), pts.last()) {
                let least = narrowest(&[t1, self.v, t2], self.step, width) - 0.1 * self.step;
                let keeps = |p: [f64; 2]| admits(p) && width(p) >= least;
                if arc_admitted(&pts, self.step, &keeps) {
                    return Some(pts);
                }
            }
            r *= 0.5;
        }
        None
    }
}

/// Every point along the arc's polyline, a quarter of `step` apart, is admitted.
fn arc_admitted(pts: &[[f64; 2]], step: f64, admits: &impl Fn([f64; 2]) -> bool) -> bool {
    pts.windows(2).all(|s| points(s[0], s[1], step).all(admits))
}

/// The points of the segment a→b a quarter of `step` apart, both ends included.
fn points(a: [f64; 2], b: [f64; 2], step: f64) -> impl Iterator<Item = [f64; 2]> {
    let n = ((4.0 * norm(sub(b, a)) / step).ceil() as usize).max(1);
    (0..=n).map(move |k| {
        let t = k as f64 / n as f64;
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    })
}

/// The smallest `width` along a polyline, sampled a quarter `step` apart.
fn narrowest(path: &[[f64; 2]], step: f64, width: &impl Fn([f64; 2]) -> f64) -> f64 {
    path.windows(2)
        .flat_map(|s| points(s[0], s[1], step))
        .map(width)
        .fold(f64::INFINITY, f64::min)
}

/// Drop the vertices a straight segment can skip: from each kept vertex, the farthest
/// later vertex whose segment is admitted throughout and nowhere narrower than the path
/// it replaces (`width` sampled a quarter `step` apart on both, less a tenth of `step`):
/// the formation then never has to shrink more than on W_fin. W_fin's own pruning
/// leaves clusters of vertices a cell apart in staircases.
pub fn simplify(
    path: &[[f64; 2]],
    step: f64,
    admits: impl Fn([f64; 2]) -> bool,
    width: impl Fn([f64; 2]) -> f64,
) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(path.len());
    let Some(&first) = path.first() else {
        return out;
    };
    out.push(first);
    let seg: Vec<f64> = path
        .windows(2)
        .map(|s| narrowest(s, step, &width))
        .collect();
    let mut i = 0;
    while i + 1 < path.len() {
        // floor[k]: the narrowest of the path from i to k.
        let mut floor = vec![f64::INFINITY; path.len()];
        for k in i + 1..path.len() {
            floor[k] = floor[k - 1].min(seg[k - 1]);
        }
        let mut j = i + 1;
        for k in (i + 2..path.len()).rev() {
            let least = floor[k] - 0.1 * step;
            if points(path[i], path[k], step).all(|p| admits(p) && width(p) >= least) {
                j = k;
                break;
            }
        }
        out.push(path[j]);
        i = j;
    }
    out
}
