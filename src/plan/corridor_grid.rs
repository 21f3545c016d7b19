//! W_fin's search layout: the corridor R_s compacted to its row spans, with the grid's
//! neighbour order and step costs (Section III-B, step 6).

use super::corridor::Corridor;
use super::grid_search::Layout;

/// R_s as a compact search layout for W_fin: each row of the corridor's bounding box
/// keeps only the columns from its first to its last corridor cell, widened to cover
/// the neighbouring rows' columns and one cell either side, plus an empty row above and
/// below; rows are stored one after another. Every neighbour of a corridor cell then
/// lies in the layout at a fixed offset per row (±1, or the row's offset up or down), so
/// a neighbour lookup is one addition, as on the full grid. Neighbour order and costs
/// are those of the full grid, so the search finds the same path.
pub struct CorridorGrid {
    cell: f64,
    /// Map row of layout row 1 (row 0 is the padding row below the box).
    y0: usize,
    /// Per layout row: map column of its first cell plus one (0 is a padding column
    /// left of map column 0), index of its first cell, and the index offsets to the same
    /// column one row up and one row down.
    rows: Vec<Row>,
    /// Layout row of each cell.
    row_of: Vec<u32>,
    /// In R_s with F_u at or above the floor, per layout cell (false on the padding).
    pub passable: Vec<bool>,
    /// F_u per layout cell.
    pub f_u: Vec<f32>,
}

#[derive(Clone, Copy, Default)]
struct Row {
    lo: usize,
    len: usize,
    base: usize,
    up: isize,
    down: isize,
}

impl CorridorGrid {
    /// The layout of `c` with the cells of F_u ≥ `floor` enterable (`None` for an empty
    /// corridor).
    pub fn new(c: &Corridor, floor: f32) -> Option<Self> {
        let [x0, y0, x1, y1] = c.bbox?;
        let nx = c.f_u.nx;
        // Corridor columns per box row, shifted by one: [lo, hi] inclusive.
        let spans: Vec<Option<(usize, usize)>> = (y0..=y1)
            .map(|y| {
                let (a, b) = c.row_span(y)?;
                (a >= x0 && b <= x1).then_some((a + 1, b + 1))
            })
            .collect();
        // Layout row r covers box rows r-2..=r (0 and the last are the padding rows),
        // widened by one column either side.
        let mut rows = Vec::with_capacity(spans.len() + 2);
        let mut cells = 0usize;
        for r in 0..spans.len() + 2 {
            let near = (r.saturating_sub(2)..=r).filter_map(|k| spans.get(k).copied().flatten());
            let (lo, hi) = near.fold((usize::MAX, 0), |(a, b), (l, h)| (a.min(l), b.max(h)));
            let (lo, len) = if lo <= hi {
                (lo - 1, hi + 3 - lo)
            } else {
                (0, 0)
            };
            rows.push(Row {
                lo,
                len,
                base: cells,
                ..Row::default()
            });
            cells += len;
        }
        // Offset from (column, row r) to (column, row r ± 1) in layout indices.
        let origin = |r: &Row| r.base as isize - r.lo as isize;
        for r in 0..rows.len() {
            let here = rows.get(r).map(origin)?;
            let up = rows.get(r + 1).map_or(0, |u| origin(u) - here);
            let down = r
                .checked_sub(1)
                .and_then(|d| rows.get(d))
                .map_or(0, |d| origin(d) - here);
            if let Some(row) = rows.get_mut(r) {
                row.up = up;
                row.down = down;
            }
        }
        let (mut passable, mut f_u) = (vec![false; cells], vec![0.0f32; cells]);
        let mut row_of = Vec::with_capacity(cells);
        for (r, row) in rows.iter().enumerate() {
            row_of.resize(row_of.len() + row.len, r as u32);
            // Layout rows 1..=box rows hold map rows y0.. (padding rows hold nothing).
            let Some(y) = (r >= 1 && r <= spans.len()).then(|| y0 + r - 1) else {
                continue;
            };
            if row.len == 0 {
                continue;
            }
            // Map columns row.lo - 1 ..= row.lo + len - 2, clipped to the map.
            let xa = row.lo.max(1) - 1;
            let xb = (row.lo + row.len - 2).min(nx - 1);
            let src = y * nx + xa..=y * nx + xb;
            let dst = row.base + (xa + 1 - row.lo)..=row.base + (xb + 1 - row.lo);
            passable
                .get_mut(dst.clone())?
                .copy_from_slice(c.mask.get(src.clone())?);
            f_u.get_mut(dst.clone())?
                .copy_from_slice(c.f_u.values.get(src)?);
            if floor > 0.0 {
                for (p, f) in passable.get_mut(dst.clone())?.iter_mut().zip(f_u.get(dst)?) {
                    *p &= *f >= floor;
                }
            }
        }
        Some(Self {
            cell: c.f_u.cell,
            y0,
            rows,
            row_of,
            passable,
            f_u,
        })
    }

    /// Layout index of map cell (x, y), if it lies in a stored row.
    #[inline]
    pub fn index(&self, x: usize, y: usize) -> Option<usize> {
        let row = self.rows.get(y.checked_sub(self.y0)? + 1)?;
        let x = x + 1;
        (x >= row.lo && x < row.lo + row.len).then(|| row.base + x - row.lo)
    }
}

impl Layout for CorridorGrid {
    #[inline]
    fn cells(&self) -> usize {
        self.passable.len()
    }
    #[inline]
    fn enterable(&self, i: usize) -> bool {
        self.passable.get(i).copied().unwrap_or(false)
    }
    /// Map coordinates of a layout cell (a padding cell left of column 0 or below row 0
    /// is never entered, so its wrapped coordinates are never used).
    #[inline]
    fn coords(&self, i: usize) -> (usize, usize) {
        let r = self.row_of.get(i).copied().unwrap_or(0) as usize;
        let row = self.rows.get(r).copied().unwrap_or_default();
        (
            (row.lo + i - row.base).wrapping_sub(1),
            (self.y0 + r).wrapping_sub(1),
        )
    }
    #[inline]
    fn cell_size(&self) -> f64 {
        self.cell
    }
    /// As `SearchGrid::for_neighbours`: E, W, N, S, then the diagonals NE, NW, SE, SW,
    /// a diagonal only when both side cells are enterable. `i` must be enterable, so
    /// that all eight neighbours lie in the layout.
    #[inline]
    fn for_neighbours(&self, i: usize, mut f: impl FnMut(usize, f64)) {
        let Some(&r) = self.row_of.get(i) else {
            return;
        };
        let Some(row) = self.rows.get(r as usize) else {
            return;
        };
        let p = &self.passable;
        let at = |k: usize| p.get(k).copied().unwrap_or(false);
        let (n, s) = (
            i.wrapping_add_signed(row.up),
            i.wrapping_add_signed(row.down),
        );
        let (ee, ww, nn, ss) = (at(i + 1), at(i.wrapping_sub(1)), at(n), at(s));
        let diag = self.cell * std::f64::consts::SQRT_2;
        if ee {
            f(i + 1, self.cell);
        }
        if ww {
            f(i - 1, self.cell);
        }
        if nn {
            f(n, self.cell);
        }
        if ss {
            f(s, self.cell);
        }
        if nn && ee && at(n + 1) {
            f(n + 1, diag);
        }
        if nn && ww && at(n.wrapping_sub(1)) {
            f(n - 1, diag);
        }
        if ss && ee && at(s + 1) {
            f(s + 1, diag);
        }
        if ss && ww && at(s.wrapping_sub(1)) {
            f(s - 1, diag);
        }
    }
}
