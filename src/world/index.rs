//! The world's obstacles in a spatial index: which obstacles lie near a point, and how
//! far the nearest is, without a scan of the whole list.

use super::Obstacle;
use skyguide_controllers::ugv::Avoid;
use skyguide_controllers::{ObstacleSense, V2};

/// Side of a bucket of the obstacles' spatial index (m).
const BUCKET_M: f64 = 8.0;

/// The world's obstacles in a uniform grid of buckets, each holding (in list order) the
/// obstacles whose bounding square overlaps it: a query looks at the few buckets its
/// range overlaps instead of every obstacle.
#[derive(Debug, Clone)]
pub struct KnownObstacles {
    obstacles: Vec<Obstacle>,
    origin: V2,
    nx: usize,
    ny: usize,
    buckets: Vec<Vec<u32>>,
    /// Obstacle indices of one query (sorted, deduplicated).
    found: Vec<u32>,
}

impl KnownObstacles {
    pub fn new(obstacles: Vec<Obstacle>) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for o in &obstacles {
            let (c, r) = (o.center(), o.bounding_radius());
            for k in 0..2 {
                lo[k] = lo[k].min(c[k] - r);
                hi[k] = hi[k].max(c[k] + r);
            }
        }
        if obstacles.is_empty() || !(lo[0].is_finite() && lo[1].is_finite()) {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let count = |k: usize| (((hi[k] - lo[k]) / BUCKET_M).floor() as usize + 1).min(4096);
        let (nx, ny) = (count(0), count(1));
        let mut me = Self {
            obstacles: Vec::new(),
            origin: lo,
            nx,
            ny,
            buckets: vec![Vec::new(); nx * ny],
            found: Vec::new(),
        };
        for (i, o) in obstacles.iter().enumerate() {
            let (c, r) = (o.center(), o.bounding_radius());
            let [x0, y0, x1, y1] = me.span([c[0] - r, c[1] - r], [c[0] + r, c[1] + r]);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    if let Some(b) = me.buckets.get_mut(y * nx + x) {
                        b.push(i as u32);
                    }
                }
            }
        }
        me.obstacles = obstacles;
        me
    }

    /// The buckets `[x0, y0, x1, y1]` (inclusive, clamped) the box lo..hi overlaps.
    fn span(&self, lo: V2, hi: V2) -> [usize; 4] {
        let at = |v: f64, k: usize, n: usize| {
            let b = ((v - self.origin[k]) / BUCKET_M).floor();
            if b.is_nan() || b < 0.0 {
                0
            } else {
                (b as usize).min(n - 1)
            }
        };
        [
            at(lo[0], 0, self.nx),
            at(lo[1], 1, self.ny),
            at(hi[0], 0, self.nx),
            at(hi[1], 1, self.ny),
        ]
    }

    /// The obstacles listed in the buckets the square `p` ± `range` overlaps, in list
    /// order, each once (none for a point that is not finite).
    fn near(&mut self, p: V2, range: f64) -> impl Iterator<Item = &Obstacle> + '_ {
        let any = self.gather(p, range);
        let found = if any { self.found.as_slice() } else { &[] };
        found.iter().filter_map(|&i| self.obstacles.get(i as usize))
    }

    /// Fill `found` with the obstacles (sorted, deduplicated) listed in the buckets the
    /// square `p` ± `range` overlaps; false when there is nothing to look at.
    fn gather(&mut self, p: V2, range: f64) -> bool {
        if self.obstacles.is_empty() || !(p[0].is_finite() && p[1].is_finite()) {
            return false;
        }
        let [x0, y0, x1, y1] =
            self.span([p[0] - range, p[1] - range], [p[0] + range, p[1] + range]);
        self.found.clear();
        for y in y0..=y1 {
            for x in x0..=x1 {
                if let Some(b) = self.buckets.get(y * self.nx + x) {
                    self.found.extend_from_slice(b);
                }
            }
        }
        self.found.sort_unstable();
        self.found.dedup();
        true
    }

    /// Every obstacle closer than `range` to `p`: its exact signed distance and the
    /// direction away from it (central differences of that distance), in list order.
    pub fn senses(&mut self, p: V2, range: f64, out: &mut Vec<ObstacleSense>) {
        out.clear();
        for o in self.near(p, range) {
            let c = o.center();
            if (p[0] - c[0]).abs() > range + o.bounding_radius()
                || (p[1] - c[1]).abs() > range + o.bounding_radius()
            {
                continue;
            }
            let d = o.signed_distance(p);
            if d < range {
                out.push(ObstacleSense {
                    distance: d.max(1e-3),
                    away: away(o, p),
                });
            }
        }
    }

    /// Every obstacle whose surface lies within `range` of `p`, as a disc about `p`:
    /// its offset from `p` (`Avoid::point`) and radius, a trunk exactly (its centre and
    /// radius), any other shape by the nearest point of its footprint (radius 0); in
    /// list order.
    pub fn discs(&mut self, p: V2, range: f64, out: &mut Vec<Avoid>) {
        out.clear();
        for o in self.near(p, range) {
            let d = o.signed_distance(p);
            if d >= range {
                continue;
            }
            match *o {
                Obstacle::Cylinder { center, radius, .. } => {
                    out.push(Avoid {
                        point: [center[0] - p[0], center[1] - p[1]],
                        radius,
                    });
                }
                Obstacle::Box { .. } => {
                    // The footprint's nearest point: down the distance's gradient.
                    let a = away(o, p);
                    out.push(Avoid {
                        point: [-d * a[0], -d * a[1]],
                        radius: 0.0,
                    });
                }
            }
        }
    }

    /// Distance from `p` to the nearest obstacle surface (negative inside one), exactly
    /// the minimum of every obstacle's signed distance: the squares p ± R of R = one
    /// bucket, two, four, … are searched until the nearest obstacle found lies within R,
    /// since an obstacle not found has its bounding square outside p ± R and so lies
    /// farther than R. Infinite without obstacles.
    pub fn clearance(&self, p: V2) -> f64 {
        let nearest = |b: [usize; 4]| {
            let mut best = f64::INFINITY;
            for y in b[1]..=b[3] {
                for x in b[0]..=b[2] {
                    for &i in self.buckets.get(y * self.nx + x).into_iter().flatten() {
                        if let Some(o) = self.obstacles.get(i as usize) {
                            best = best.min(o.signed_distance(p));
                        }
                    }
                }
            }
            best
        };
        let everything = [0, 0, self.nx.saturating_sub(1), self.ny.saturating_sub(1)];
        if !(p[0].is_finite() && p[1].is_finite()) {
            let all = self.obstacles.iter().map(|o| o.signed_distance(p));
            return all.fold(f64::INFINITY, f64::min);
        }
        let mut range = BUCKET_M;
        loop {
            let span = self.span([p[0] - range, p[1] - range], [p[0] + range, p[1] + range]);
            let best = nearest(span);
            // A margin far above the rounding of a signed distance.
            if span == everything || best < range * (1.0 - 1e-9) - 1e-9 {
                return best;
            }
            range *= 2.0;
        }
    }
}

/// The direction away from obstacle `o` at `p`: central differences of its signed
/// distance, normalised.
fn away(o: &Obstacle, p: V2) -> V2 {
    let h = 1e-3;
    let gx = o.signed_distance([p[0] + h, p[1]]) - o.signed_distance([p[0] - h, p[1]]);
    let gy = o.signed_distance([p[0], p[1] + h]) - o.signed_distance([p[0], p[1] - h]);
    let n = gx.hypot(gy).max(1e-12);
    [gx / n, gy / n]
}
