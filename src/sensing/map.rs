//! The map the formation builds from its scans: each cell unknown, free or occupied, and
//! F_o over the occupied cells, kept exact by recomputing only the window the cells that
//! changed can affect ([`DistanceField::add_seeds`]).
//!
//! Policy (`sensing.occupancy`). With `LogOdds` each cell holds a belief as log-odds, as
//! OctoMap does: per scan, a cell holding a return gains `hit`, a cell a ray crosses
//! before its end (or any cell of a ray without a return) gains `miss` (< 0) unless the
//! same scan hit it or a cell next to it, clamped to [`min`, `max`]; it is occupied while
//! its log-odds are above 0. (Without the guard beside a return, the rays grazing a thin
//! trunk freed its cells: a sensed dense_forest mission flew a UAV into one.) Range noise and a cell boundary then put a return in a free cell only until
//! later rays cross it. `Sticky` keeps the first model: a cell once hit stays occupied.
//! The sensor cannot tell a dropout from open space, so a dropout may mark an unseen
//! trunk free until a later ray hits it. For planning, unknown cells count as free (F_o
//! is over the occupied cells only); the safety monitor counts them unsafe.

use super::lidar::Scan;
use crate::map::{DistanceField, GridMap};
use crate::plan::bresenham;
use crate::world::OccupancyModel;

/// What the map knows of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Knowledge {
    Unknown = 0,
    Free = 1,
    Occupied = 2,
}

/// The sensed map: knowledge per cell, the occupancy grid the planner reads and F_o.
#[derive(Debug, Clone)]
pub struct SensedMap {
    /// The occupied cells as a grid map (the planner's M_0).
    pub grid: GridMap,
    knowledge: Vec<Knowledge>,
    /// F_o over the occupied cells, clamped at r_F; exact after every [`SensedMap::update_field`].
    pub f_o: DistanceField,
    /// Bounding box `[x0, y0, x1, y1]` of the cells that became occupied since the field
    /// was last updated.
    pending: Option<[usize; 4]>,
    /// Bumped whenever a cell becomes occupied or free again.
    pub version: u64,
    known: usize,
    model: OccupancyModel,
    /// Log-odds of each cell's occupancy (`LogOdds` model).
    log_odds: Vec<f32>,
    /// Per cell, which scans last touched it (side by side: a ray's step reads all three).
    marks: Vec<Marks>,
    /// Per cell, whether a miss would leave it as it is ([`SensedMap::observe`]): under
    /// `Sticky` a cell seen, under `LogOdds` a free cell at the floor `min`. Most cells a
    /// ray crosses are; their marks need not be read.
    inert: Vec<bool>,
    /// The cells one scan's misses may change, in walk order (kept to reuse its space).
    walk: Vec<(usize, (usize, usize))>,
    scans: u32,
}

/// The scans that last touched a cell: a scan updates a cell once, a hit outranking a
/// miss.
#[derive(Debug, Clone, Copy, Default)]
struct Marks {
    /// The scan that last hit the cell.
    hit: u32,
    /// The scan that last crossed it.
    missed: u32,
    /// The scan that last hit a cell within one cell of it (no miss of that scan counts
    /// there).
    guarded: u32,
}

impl SensedMap {
    /// An all-unknown map of `nx × ny` cells, F_o clamped at `r_f`, with the default
    /// model.
    pub fn unknown(nx: usize, ny: usize, cell: f64, r_f: f64) -> Self {
        Self::with_model(nx, ny, cell, r_f, OccupancyModel::default())
    }

    /// An all-unknown map whose cells follow `model`.
    pub fn with_model(nx: usize, ny: usize, cell: f64, r_f: f64, model: OccupancyModel) -> Self {
        let grid = GridMap::empty(nx, ny, cell);
        let f_o = DistanceField::from_seeds(nx, ny, cell, r_f, &grid.occupied);
        let n = nx * ny;
        Self {
            grid,
            knowledge: vec![Knowledge::Unknown; n],
            f_o,
            pending: None,
            version: 0,
            known: 0,
            model,
            log_odds: vec![0.0; n],
            marks: vec![Marks::default(); n],
            inert: vec![false; n],
            walk: Vec::new(),
            scans: 0,
        }
    }

    /// The log-odds of the cell containing `p` (0 outside the map or never seen).
    pub fn log_odds_at(&self, p: [f64; 2]) -> f32 {
        self.grid
            .cell_of(p)
            .and_then(|c| self.log_odds.get(self.grid.index(c)).copied())
            .unwrap_or(0.0)
    }

    /// What the map knows of the cell containing `p` (outside the map: occupied).
    pub fn knowledge_at(&self, p: [f64; 2]) -> Knowledge {
        self.grid
            .cell_of(p)
            .map_or(Knowledge::Occupied, |c| self.knowledge_of(c))
    }

    /// What the map knows of cell `c` (outside the map: occupied).
    pub fn knowledge_of(&self, c: (usize, usize)) -> Knowledge {
        if c.0 >= self.grid.nx {
            return Knowledge::Occupied;
        }
        self.knowledge
            .get(self.grid.index(c))
            .copied()
            .unwrap_or(Knowledge::Occupied)
    }

    /// Knowledge of every cell, row-major.
    pub fn knowledge(&self) -> &[Knowledge] {
        &self.knowledge
    }

    /// Number of cells seen (free or occupied).
    pub fn known_cells(&self) -> usize {
        self.known
    }

    /// Cell `i` becomes `k`; returns whether its occupancy changed (then the field must
    /// be updated around it).
    fn set(&mut self, i: usize, k: Knowledge) -> bool {
        let Some(old) = self.knowledge.get_mut(i) else {
            return false;
        };
        if *old == k {
            return false;
        }
        if *old == Knowledge::Unknown {
            self.known += 1;
        }
        let flips = (*old == Knowledge::Occupied) != (k == Knowledge::Occupied);
        *old = k;
        if flips {
            if let Some(o) = self.grid.occupied.get_mut(i) {
                *o = k == Knowledge::Occupied;
            }
        }
        flips
    }

    /// One scan's evidence on cell `i`: a return in it (`hit`) or a ray through it; the
    /// caller gives each cell at most one of each per scan and the hits first. Returns
    /// whether the cell's occupancy changed; the cell's inert flag follows its new state.
    fn observe(&mut self, i: usize, hit: bool) -> bool {
        let changed = self.weigh(i, hit);
        let flag = self.miss_is_inert(i);
        if let Some(f) = self.inert.get_mut(i) {
            *f = flag;
        }
        changed
    }

    /// The belief update of [`SensedMap::observe`].
    fn weigh(&mut self, i: usize, hit: bool) -> bool {
        let OccupancyModel::LogOdds {
            hit: l_hit,
            miss: l_miss,
            min,
            max,
        } = self.model
        else {
            // Sticky: occupied for good once hit; crossed cells free unless occupied.
            if self.knowledge.get(i) == Some(&Knowledge::Occupied) {
                return false;
            }
            return self.set(
                i,
                if hit {
                    Knowledge::Occupied
                } else {
                    Knowledge::Free
                },
            );
        };
        let Some(l) = self.log_odds.get_mut(i) else {
            return false;
        };
        *l = if hit {
            (*l + l_hit as f32).min(max as f32)
        } else {
            (*l + l_miss as f32).max(min as f32)
        };
        let k = if *l > 0.0 {
            Knowledge::Occupied
        } else {
            Knowledge::Free
        };
        self.set(i, k)
    }

    /// Whether a miss would leave cell `i` as it is ([`SensedMap::observe`]): under
    /// `Sticky` once seen, under `LogOdds` when free at the floor `min` (miss < 0 and
    /// min < 0, as validated).
    fn miss_is_inert(&self, i: usize) -> bool {
        let seen = self.knowledge.get(i).copied();
        match self.model {
            OccupancyModel::Sticky => seen.is_some_and(|k| k != Knowledge::Unknown),
            OccupancyModel::LogOdds { miss, min, .. } => {
                miss <= 0.0
                    && seen == Some(Knowledge::Free)
                    && self.log_odds.get(i) == Some(&(min as f32))
            }
        }
    }

    /// Widen the window of cells whose occupancy changed since the field's last update.
    fn touch(&mut self, c: (usize, usize)) {
        self.pending = Some(match self.pending {
            None => [c.0, c.1, c.0, c.1],
            Some(w) => [w[0].min(c.0), w[1].min(c.1), w[2].max(c.0), w[3].max(c.1)],
        });
    }

    /// Take in what one scan saw; returns how many cells changed occupancy. Each cell is
    /// updated once per scan: by a hit if any ray of the scan ended in it, else by a
    /// miss if any crossed it. F_o is brought up to date by [`SensedMap::update_field`].
    pub fn integrate(&mut self, scan: &Scan) -> usize {
        let o = [scan.origin[0], scan.origin[1]];
        let Some(from) = self.grid.cell_of(o) else {
            return 0;
        };
        self.scans = self.scans.wrapping_add(1).max(1);
        let (nx, id) = (self.grid.nx, self.scans);
        let mut changed = 0;
        // The rays' end cells, and whether each holds a return.
        let ends: Vec<Option<((usize, usize), bool)>> = scan
            .rays
            .iter()
            .map(|ray| {
                let end = self.clip([ray.end[0], ray.end[1]], o);
                let to = self.grid.cell_of(end)?;
                Some((to, ray.hit && end == [ray.end[0], ray.end[1]]))
            })
            .collect();
        let ny = self.grid.ny;
        for &(to, hit) in ends.iter().flatten() {
            let i = to.1 * nx + to.0;
            if hit && self.marks.get(i).is_some_and(|m| m.hit != id) {
                // A ray of this scan that grazes a cell beside a return does not count
                // as seeing it free: a thin trunk's cells are crossed beside it by the
                // very rays that pass it.
                for y in to.1.saturating_sub(1)..=(to.1 + 1).min(ny - 1) {
                    for x in to.0.saturating_sub(1)..=(to.0 + 1).min(nx - 1) {
                        if let Some(m) = self.marks.get_mut(y * nx + x) {
                            m.guarded = id;
                        }
                    }
                }
                if let Some(m) = self.marks.get_mut(i) {
                    m.hit = id;
                }
                if self.observe(i, true) {
                    changed += 1;
                    self.touch(to);
                }
            }
        }
        let guards = matches!(self.model, OccupancyModel::LogOdds { .. });
        // First the walk: along every ray, the cells a miss may still change (most a
        // ray crosses are free at the floor already, and a miss leaves them as they
        // are). A tight loop on one byte per cell; the updates follow, in the same order.
        // (A cell a miss leaves inert is met again only by later rays of this scan,
        // which its mark turns away, so the walk may precede the updates.)
        let mut walk = std::mem::take(&mut self.walk);
        walk.clear();
        for &(to, hit) in ends.iter().flatten() {
            // Free up to the end cell (and the end cell itself without a return).
            let inert = &self.inert;
            bresenham(from, to, |c| {
                let i = c.1 * nx + c.0;
                if inert.get(i) == Some(&false) && (c != to || !hit) {
                    walk.push((i, c));
                }
                true
            });
        }
        for &(i, c) in &walk {
            let Some(m) = self.marks.get_mut(i) else {
                continue;
            };
            if m.hit != id && m.missed != id && !(guards && m.guarded == id) {
                m.missed = id;
                if self.observe(i, false) {
                    changed += 1;
                    self.touch(c);
                }
            }
        }
        self.walk = walk;
        if changed > 0 {
            self.version += 1;
        }
        changed
    }

    /// The end of a ray cut back to the map's edge (a ray leaving the map ends on it).
    fn clip(&self, end: [f64; 2], origin: [f64; 2]) -> [f64; 2] {
        let (w, h) = (
            self.grid.nx as f64 * self.grid.cell,
            self.grid.ny as f64 * self.grid.cell,
        );
        let inside = |p: [f64; 2]| p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= w && p[1] <= h;
        if inside(end) {
            return end;
        }
        // Largest s in [0, 1] with origin + s·(end − origin) inside the map.
        let d = [end[0] - origin[0], end[1] - origin[1]];
        let mut s: f64 = 1.0;
        for (k, lim) in [(0usize, w), (1, h)] {
            let dk = d[k];
            if dk > 0.0 {
                s = s.min((lim - origin[k]) / dk);
            } else if dk < 0.0 {
                s = s.min(-origin[k] / dk);
            }
        }
        let s = s.clamp(0.0, 1.0) * (1.0 - 1e-9);
        [origin[0] + s * d[0], origin[1] + s * d[1]]
    }

    /// F_o with every unknown cell lowered to the mean F_o of the known free cells (the
    /// clearance unseen ground of the same forest may be expected to have); `None` while
    /// no cell is known free.
    pub fn expected_field(&self) -> Option<DistanceField> {
        let (mut sum, mut n) = (0.0f64, 0usize);
        for (k, v) in self.knowledge.iter().zip(&self.f_o.values) {
            if *k == Knowledge::Free {
                sum += f64::from(*v);
                n += 1;
            }
        }
        if n == 0 {
            return None;
        }
        let typical = (sum / n as f64) as f32;
        let mut f = self.f_o.clone();
        for (k, v) in self.knowledge.iter().zip(f.values.iter_mut()) {
            if *k == Knowledge::Unknown {
                *v = v.min(typical);
            }
        }
        Some(f)
    }

    /// Recompute F_o where the cells that became occupied or free since the last update
    /// can change it; returns the recomputed window (`None`: nothing changed).
    pub fn update_field(&mut self) -> Option<[usize; 4]> {
        let w = self.pending.take()?;
        self.f_o.add_seeds(&self.grid.occupied, w)
    }

    /// F_o of the occupied cells by a full distance transform (what the incremental
    /// updates must equal).
    pub fn full_field(&self) -> DistanceField {
        DistanceField::from_seeds(
            self.grid.nx,
            self.grid.ny,
            self.grid.cell,
            self.f_o.clamp as f64,
            &self.grid.occupied,
        )
    }
}
