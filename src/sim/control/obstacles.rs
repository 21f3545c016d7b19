//! What the formation senses of the obstacles, for the laws that read them
//! ([`FormationLaw::obstacle_range`]): on a known map the world's obstacles near each
//! follower's measured position, found through a spatial index and measured exactly
//! ([`KnownObstacles`]); on a sensing world only what the lidars have put into the
//! sensed map, from its F_o ([`ObstacleSource::Sensed`]). [`PotentialField`] carries APF
//! and `apf_pairwise` as laws that read them.

use crate::sensing::SensedMap;
use crate::world::Obstacle;
use skyguide_controllers::apf::Apf;
use skyguide_controllers::apf_pairwise::ApfPairwise;
use skyguide_controllers::{ControlError, FormationLaw, FormationRef, ObstacleSense, V2};

/// The potential-field laws that read obstacle senses.
pub enum PotentialLaw {
    /// Slot-tracking APF (`apf`).
    Slots(Apf),
    /// Pairwise potentials on the graph's edges (`apf_pairwise`).
    Pairwise(ApfPairwise),
}

/// APF or `apf_pairwise` with the senses the simulator handed it for this step.
pub struct PotentialField {
    pub law: PotentialLaw,
    senses: Vec<Vec<ObstacleSense>>,
}

impl PotentialField {
    pub fn new(law: PotentialLaw) -> Self {
        let n = match &law {
            PotentialLaw::Slots(a) => a.formation.followers(),
            PotentialLaw::Pairwise(a) => a.formation.followers(),
        };
        Self {
            law,
            senses: vec![Vec::new(); n],
        }
    }
}

impl FormationLaw for PotentialField {
    fn name(&self) -> &str {
        match &self.law {
            PotentialLaw::Slots(_) => "apf",
            PotentialLaw::Pairwise(_) => "apf_pairwise",
        }
    }

    fn obstacle_range(&self) -> Option<f64> {
        Some(match &self.law {
            PotentialLaw::Slots(a) => a.gains.rho_obs,
            PotentialLaw::Pairwise(a) => a.gains.rho_obs,
        })
    }

    fn sense_obstacles(&mut self, senses: &[Vec<ObstacleSense>]) {
        self.senses.resize(senses.len(), Vec::new());
        for (mine, given) in self.senses.iter_mut().zip(senses) {
            mine.clone_from(given);
        }
    }

    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        self.senses.resize(followers.len(), Vec::new());
        let refs: Vec<&[ObstacleSense]> = self.senses.iter().map(Vec::as_slice).collect();
        match &mut self.law {
            PotentialLaw::Slots(a) => a.control(followers, r, &refs, out),
            PotentialLaw::Pairwise(a) => a.control(followers, r, &refs, out),
        }
    }
}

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

    /// Every obstacle closer than `range` to `p`: its exact signed distance and the
    /// direction away from it (central differences of that distance), in list order.
    pub fn senses(&mut self, p: V2, range: f64, out: &mut Vec<ObstacleSense>) {
        out.clear();
        if self.obstacles.is_empty() || !(p[0].is_finite() && p[1].is_finite()) {
            return;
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
        for &i in &self.found {
            let Some(o) = self.obstacles.get(i as usize) else {
                continue;
            };
            let c = o.center();
            if (p[0] - c[0]).abs() > range + o.bounding_radius()
                || (p[1] - c[1]).abs() > range + o.bounding_radius()
            {
                continue;
            }
            let d = o.signed_distance(p);
            if d < range {
                // Away direction by central differences of the signed distance.
                let h = 1e-3;
                let gx = o.signed_distance([p[0] + h, p[1]]) - o.signed_distance([p[0] - h, p[1]]);
                let gy = o.signed_distance([p[0], p[1] + h]) - o.signed_distance([p[0], p[1] - h]);
                let n = gx.hypot(gy).max(1e-12);
                out.push(ObstacleSense {
                    distance: d.max(1e-3),
                    away: [gx / n, gy / n],
                });
            }
        }
    }
}

/// Where the control component takes the obstacle senses from.
#[derive(Debug, Clone)]
pub enum ObstacleSource {
    /// The world's obstacles (the map is known).
    Known(KnownObstacles),
    /// The sensed map in the state (a sensing world): only what has been seen.
    Sensed,
}

/// The nearest sensed obstacle within `range` of `p` on `map`: F_o there, and the
/// direction F_o grows fastest (central differences half a cell wide).
pub fn sensed_obstacle(map: &SensedMap, p: V2, range: f64) -> Option<ObstacleSense> {
    let f = &map.f_o;
    let d = f.sample(p);
    if !d.is_finite() || d >= range {
        return None;
    }
    let h = 0.5 * f.cell;
    let gx = f.sample([p[0] + h, p[1]]) - f.sample([p[0] - h, p[1]]);
    let gy = f.sample([p[0], p[1] + h]) - f.sample([p[0], p[1] - h]);
    let n = gx.hypot(gy);
    (n > 1e-9).then(|| ObstacleSense {
        distance: d.max(1e-3),
        away: [gx / n, gy / n],
    })
}

impl ObstacleSource {
    /// What each follower at `followers[i]` senses within `range`, into `out[i]`.
    pub fn senses(
        &mut self,
        sensed: Option<&SensedMap>,
        followers: &[V2],
        range: f64,
        out: &mut Vec<Vec<ObstacleSense>>,
    ) {
        out.resize(followers.len(), Vec::new());
        for (p, o) in followers.iter().zip(out.iter_mut()) {
            match self {
                ObstacleSource::Known(k) => k.senses(*p, range, o),
                ObstacleSource::Sensed => {
                    o.clear();
                    o.extend(sensed.and_then(|m| sensed_obstacle(m, *p, range)));
                }
            }
        }
    }
}
