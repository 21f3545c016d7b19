//! The map the formation builds from its scans: each cell unknown, free or occupied, and
//! F_o over the occupied cells, kept exact by recomputing only the window new obstacle
//! cells can change ([`DistanceField::add_seeds`]).
//!
//! Policy. A cell holding an obstacle return is occupied from then on (the obstacles do
//! not move, and a noisy return beside a trunk only fattens it). The cells a ray crosses
//! before its end are free unless already occupied, and so are all the cells of a ray
//! without a return: the sensor cannot tell a dropout from open space, so a dropout may
//! mark an unseen trunk free until a later ray hits it. For planning, unknown cells count
//! as free (F_o is over the occupied cells only); the safety monitor counts them unsafe.

use super::lidar::Scan;
use crate::map::{DistanceField, GridMap};
use crate::plan::bresenham;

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
    /// Bumped whenever a cell becomes occupied.
    pub version: u64,
    known: usize,
}

impl SensedMap {
    /// An all-unknown map of `nx × ny` cells, F_o clamped at `r_f`.
    pub fn unknown(nx: usize, ny: usize, cell: f64, r_f: f64) -> Self {
        let grid = GridMap::empty(nx, ny, cell);
        let f_o = DistanceField::from_seeds(nx, ny, cell, r_f, &grid.occupied);
        Self {
            grid,
            knowledge: vec![Knowledge::Unknown; nx * ny],
            f_o,
            pending: None,
            version: 0,
            known: 0,
        }
    }

    /// What the map knows of the cell containing `p` (outside the map: occupied).
    pub fn knowledge_at(&self, p: [f64; 2]) -> Knowledge {
        match self.grid.cell_of(p) {
            Some(c) => self
                .knowledge
                .get(self.grid.index(c))
                .copied()
                .unwrap_or(Knowledge::Occupied),
            None => Knowledge::Occupied,
        }
    }

    /// Knowledge of every cell, row-major.
    pub fn knowledge(&self) -> &[Knowledge] {
        &self.knowledge
    }

    /// Number of cells seen (free or occupied).
    pub fn known_cells(&self) -> usize {
        self.known
    }

    fn mark(&mut self, i: usize, k: Knowledge) -> bool {
        let Some(old) = self.knowledge.get_mut(i) else {
            return false;
        };
        if *old == Knowledge::Occupied || *old == k {
            return false;
        }
        if *old == Knowledge::Unknown {
            self.known += 1;
        }
        *old = k;
        if k == Knowledge::Occupied {
            if let Some(o) = self.grid.occupied.get_mut(i) {
                *o = true;
            }
            return true;
        }
        false
    }

    /// Mark what one scan saw; returns how many cells became occupied. F_o is brought up
    /// to date by [`SensedMap::update_field`].
    pub fn integrate(&mut self, scan: &Scan) -> usize {
        let o = [scan.origin[0], scan.origin[1]];
        let Some(from) = self.grid.cell_of(o) else {
            return 0;
        };
        let nx = self.grid.nx;
        let mut added = 0;
        for ray in &scan.rays {
            let end = self.clip([ray.end[0], ray.end[1]], o);
            let Some(to) = self.grid.cell_of(end) else {
                continue;
            };
            // Free up to the end cell (and the end cell itself without a return).
            let hit_inside = ray.hit && end == [ray.end[0], ray.end[1]];
            bresenham(from, to, |c| {
                if c != to || !hit_inside {
                    self.mark(c.1 * nx + c.0, Knowledge::Free);
                }
                true
            });
            if hit_inside && self.mark(to.1 * nx + to.0, Knowledge::Occupied) {
                added += 1;
                self.pending = Some(match self.pending {
                    None => [to.0, to.1, to.0, to.1],
                    Some(w) => [
                        w[0].min(to.0),
                        w[1].min(to.1),
                        w[2].max(to.0),
                        w[3].max(to.1),
                    ],
                });
            }
        }
        if added > 0 {
            self.version += 1;
        }
        added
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

    /// Recompute F_o where the cells occupied since the last update can change it;
    /// returns the recomputed window (`None`: nothing changed).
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
