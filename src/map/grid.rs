//! Occupancy grid: cell indexing, world <-> cell conversion, rasterization of obstacles.

use crate::world::World;

/// A cell as (column x, row y).
pub type Cell = (usize, usize);

/// Occupancy grid over `[0, nx·cell] × [0, ny·cell]`; row-major, index = y·nx + x.
#[derive(Debug, Clone, PartialEq)]
pub struct GridMap {
    pub nx: usize,
    pub ny: usize,
    /// Cell edge length in metres.
    pub cell: f64,
    pub occupied: Vec<bool>,
}

impl GridMap {
    /// An empty map of `nx × ny` cells.
    pub fn empty(nx: usize, ny: usize, cell: f64) -> Self {
        Self {
            nx,
            ny,
            cell,
            occupied: vec![false; nx * ny],
        }
    }

    /// Rasterize the world's obstacles: a cell is occupied when its centre lies within
    /// half a cell of an obstacle footprint (so thin obstacles are never lost).
    pub fn rasterize(world: &World) -> Self {
        let (w, h) = world.spec.map.size;
        let cell = world.spec.map.cell;
        let nx = ((w / cell).ceil() as usize).max(1);
        let ny = ((h / cell).ceil() as usize).max(1);
        let mut map = Self::empty(nx, ny, cell);
        for o in &world.obstacles {
            let c = o.center();
            let r = o.bounding_radius() + cell;
            let x0 = ((c[0] - r) / cell).floor().max(0.0) as usize;
            let y0 = ((c[1] - r) / cell).floor().max(0.0) as usize;
            let x1 = (((c[0] + r) / cell).ceil().max(0.0) as usize).min(nx);
            let y1 = (((c[1] + r) / cell).ceil().max(0.0) as usize).min(ny);
            for y in y0..y1 {
                for x in x0..x1 {
                    if o.signed_distance(map.center((x, y))) < 0.5 * cell {
                        map.occupied[y * nx + x] = true;
                    }
                }
            }
        }
        map
    }

    #[inline]
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    #[inline]
    pub fn index(&self, c: Cell) -> usize {
        c.1 * self.nx + c.0
    }

    #[inline]
    pub fn cell_at(&self, i: usize) -> Cell {
        (i % self.nx, i / self.nx)
    }

    /// Centre of a cell in metres.
    #[inline]
    pub fn center(&self, c: Cell) -> [f64; 2] {
        [
            (c.0 as f64 + 0.5) * self.cell,
            (c.1 as f64 + 0.5) * self.cell,
        ]
    }

    /// The cell containing a point; points on the far map edge belong to the last cell.
    pub fn cell_of(&self, p: [f64; 2]) -> Option<Cell> {
        if !(p[0].is_finite() && p[1].is_finite()) || p[0] < 0.0 || p[1] < 0.0 {
            return None;
        }
        // `as usize` truncates and saturates, so it floors every non-negative value and
        // takes the rest to 0 as floor() would: the same cell, without a libm call.
        let x = (p[0] / self.cell) as usize;
        let y = (p[1] / self.cell) as usize;
        let x = if x == self.nx && p[0] <= self.nx as f64 * self.cell {
            self.nx - 1
        } else {
            x
        };
        let y = if y == self.ny && p[1] <= self.ny as f64 * self.cell {
            self.ny - 1
        } else {
            y
        };
        (x < self.nx && y < self.ny).then_some((x, y))
    }

    /// Number of occupied cells.
    pub fn occupied_count(&self) -> usize {
        self.occupied.iter().filter(|&&o| o).count()
    }
}
