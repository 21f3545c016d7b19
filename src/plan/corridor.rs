//! genCorridor: the layered safe corridor R_s of eq. (6) around W_opt, its boundary and
//! the boundary distance field F_u (Section III-B, steps 5–6).

use super::bitrows::{set_bits, BitRows};
use super::grid_search::{bresenham, supercover, Layout};
use super::layers::{FreeCells, Growth};
use crate::map::{transform_1d, DistanceField, Envelope, FAR};

/// The safe corridor on the map grid.
#[derive(Debug, Clone)]
pub struct Corridor {
    /// R_s = ∪ B_i (row-major over the whole map).
    pub mask: Vec<bool>,
    /// Layer index i of each corridor cell (B_i), `u16::MAX` outside.
    pub layer: Vec<u16>,
    /// Boundary: every corridor cell with an in-map 8-neighbour outside R_s.
    pub boundary: Vec<usize>,
    /// F_u: distance (m) to the boundary, 0 outside the corridor, clamped at (n+1)·cell.
    pub f_u: DistanceField,
    /// Number of corridor cells.
    pub cells: usize,
    /// Bounding box of R_s in cells, `[x0, y0, x1, y1]` inclusive (`None` when empty).
    pub bbox: Option<[usize; 4]>,
}

impl Corridor {
    #[inline]
    pub fn contains(&self, i: usize) -> bool {
        self.mask.get(i).copied().unwrap_or(false)
    }
}

/// Build R_s from the polyline W_opt (cell indices): B_0 = its Bresenham cells,
/// B_k = 8-neighbours of B_{k−1} not in earlier layers and with F_o ≥ d_min, n layers.
/// The layers are grown on row bitsets (one dilation per layer, over the words the
/// previous layer touches); the boundary is R_s minus its 8-neighbour erosion.
pub fn gen_corridor(w_opt: &[usize], f_o: &DistanceField, d_min: f64, layers: usize) -> Corridor {
    let (nx, ny) = (f_o.nx, f_o.ny);
    let n = nx * ny;
    let mut layer = vec![u16::MAX; n];
    let mut grown = Growth::new(nx, ny);
    match w_opt {
        [] => {}
        [only] => grown.seed(only % nx, only / nx, &mut layer),
        _ => {
            for w in w_opt.windows(2) {
                bresenham((w[0] % nx, w[0] / nx), (w[1] % nx, w[1] / nx), |c| {
                    grown.seed(c.0, c.1, &mut layer);
                    true
                });
            }
        }
    }
    let mut free = FreeCells::new(f_o, d_min as f32);
    let layers = layers.min(u16::MAX as usize - 1);
    for k in 1..=layers {
        if !grown.next_layer(&mut free, k as u16, &mut layer) {
            break;
        }
    }
    let r_s = &grown.visited;
    // Zeroed allocation: only the pages the corridor touches are ever written.
    let mut mask = vec![false; n];
    let mut core = BitRows::new(nx, ny);
    let mut boundary = Vec::new();
    let (mut bx0, mut by0, mut bx1, mut by1) = (nx, ny, 0usize, 0usize);
    let mut cells = 0usize;
    // Per column and per row, the span of corridor cells that are not boundary (the
    // cells F_u is computed for).
    let mut span = vec![(usize::MAX, 0usize); nx];
    let mut rspan = vec![(usize::MAX, 0usize); ny];
    for (y, s) in grown.seen.iter().enumerate() {
        let Some([w0, w1]) = *s else {
            continue;
        };
        for w in w0..=w1 {
            let v = r_s.word(y, w);
            if v == 0 {
                continue;
            }
            // Boundary: a corridor cell with an in-map 8-neighbour outside R_s.
            let inner = r_s.narrow(y.checked_sub(1), w)
                & r_s.narrow(Some(y), w)
                & r_s.narrow(Some(y + 1), w);
            let (edge, inside) = (v & !inner, v & inner);
            if let Some(c) = core.word_mut(y, w) {
                *c = inside;
            }
            cells += v.count_ones() as usize;
            let (lo, hi) = (
                w * 64 + v.trailing_zeros() as usize,
                w * 64 + 63 - v.leading_zeros() as usize,
            );
            bx0 = bx0.min(lo);
            bx1 = bx1.max(hi);
            by0 = by0.min(y);
            by1 = by1.max(y);
            let row = y * nx;
            for x in set_bits(v, w * 64) {
                if let Some(m) = mask.get_mut(row + x) {
                    *m = true;
                }
            }
            boundary.extend(set_bits(edge, row + w * 64));
            for x in set_bits(inside, w * 64) {
                if let Some(s) = span.get_mut(x) {
                    s.0 = s.0.min(y);
                    s.1 = s.1.max(y);
                }
                if let Some(s) = rspan.get_mut(y) {
                    s.0 = s.0.min(x);
                    s.1 = s.1.max(x);
                }
            }
        }
    }
    let clamp = (layers as f64 + 1.0) * f_o.cell;
    let values = if cells == 0 {
        vec![0.0f32; n]
    } else {
        // One cell of margin (clamped to the map: beyond the edge is not a boundary).
        let bbox = [
            bx0.saturating_sub(1),
            by0.saturating_sub(1),
            (bx1 + 1).min(nx - 1),
            (by1 + 1).min(ny - 1),
        ];
        boundary_distance(&core, [&span, &rspan], bbox, f_o.cell, clamp)
    };
    let f_u = DistanceField {
        nx,
        ny,
        cell: f_o.cell,
        clamp: clamp as f32,
        values,
    };
    Corridor {
        mask,
        layer,
        boundary,
        f_u,
        cells,
        bbox: (cells > 0).then_some([bx0, by0, bx1, by1]),
    }
}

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
    /// In R_s, per layout cell (false on the padding).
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
    /// The layout of `c` (`None` for an empty corridor).
    pub fn new(c: &Corridor) -> Option<Self> {
        let [x0, y0, x1, y1] = c.bbox?;
        let nx = c.f_u.nx;
        // Corridor columns per box row, shifted by one: [lo, hi] inclusive.
        let spans: Vec<Option<(usize, usize)>> = (y0..=y1)
            .map(|y| {
                let row = c.mask.get(y * nx + x0..=y * nx + x1)?;
                let a = row.iter().position(|&m| m)?;
                let b = row.iter().rposition(|&m| m)?;
                Some((x0 + a + 1, x0 + b + 1))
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
            f_u.get_mut(dst)?.copy_from_slice(c.f_u.values.get(src)?);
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

/// How many consecutive rejected candidates end the forward scan in [`prune_in_corridor`].
const PRUNE_MAX_MISSES: usize = 8;

/// Remove the grid zig-zag from W_fin without giving up corridor margin: from each kept
/// cell P_i, the farthest later path cell P_j is taken whose segment (every cell it
/// touches) stays in R_s
/// with F_u at least the smallest F_u the path itself has between P_i and P_j. The
/// narrowest point the formation meets therefore never gets narrower.
pub fn prune_in_corridor(path: &[usize], corridor: &Corridor) -> Vec<usize> {
    let nx = corridor.f_u.nx;
    let f_u = &corridor.f_u.values;
    if path.len() <= 2 {
        return path.to_vec();
    }
    let value = |i: usize| f_u.get(i).copied().unwrap_or(0.0);
    let slack = corridor.f_u.cell as f32;
    let last = path.len() - 1;
    let mut out = vec![path[0]];
    let mut i = 0usize;
    while i < last {
        let mut best = i + 1;
        let mut floor = value(path[i]).min(value(path[i + 1]));
        let mut misses = 0usize;
        for j in i + 2..=last {
            floor = floor.min(value(path[j]));
            let (a, b) = (path[i], path[j]);
            // Every cell the continuous segment touches (not only its Bresenham cells),
            // so a curve hugging the segment stays in corridor cells.
            // Side cells of the supercover lie up to a cell off the segment, so their F_u
            // may be a cell below the segment's own: that much slack on the floor.
            let ok = supercover((a % nx, a / nx), (b % nx, b / nx), |c| {
                let k = c.1 * nx + c.0;
                corridor.contains(k) && value(k) + slack >= floor
            });
            if ok {
                best = j;
                misses = 0;
            } else {
                misses += 1;
                if misses >= PRUNE_MAX_MISSES {
                    break;
                }
            }
        }
        out.push(path[best]);
        i = best;
    }
    out
}

/// Exact Euclidean distance (m), clamped at `clamp`, from each non-seed cell of the box
/// `[x0, y0, x1, y1]` to the nearest seed inside the box (0 on seeds and outside the
/// box), in two passes. Columns: the squared distance to the nearest seed above or
/// below, scanning column x only over `span[x]` (its non-seed cells) plus one cell each
/// side, since every cell beyond is a seed or the box edge. Rows, over `rspan[y]`:
/// squared distances (in cells) from `cap = ⌈clamp/cell⌉²` on all give `clamp`, so
/// d(x) = min over |o| < ⌈clamp/cell⌉ of col(x + o) + o² ([`RowPass`]: by windows up to
/// [`WINDOW_MAX`], by the lower envelope beyond). Cost: proportional to the corridor,
/// not to the box.
fn boundary_distance(
    core: &BitRows,
    [span, rspan]: [&[(usize, usize)]; 2],
    bbox: [usize; 4],
    cell: f64,
    clamp: f64,
) -> Vec<f32> {
    let [x0, y0, x1, y1] = bbox;
    let nx = core.nx;
    let n = nx * core.ny;
    // Seeds: every cell outside R_s and every boundary cell, i.e. all but the core.
    let seed = |x: usize, y: usize| !core.contains(x, y);
    // Squared column distances (whole cells) on the box only.
    let bw = x1 + 1 - x0;
    let at = |x: usize, y: usize| (y - y0) * bw + (x - x0);
    // u32 squared distances (FAR as u32::MAX): half the memory of u64.
    let mut col = vec![0u32; bw * (y1 + 1 - y0)];
    for x in x0..=x1 {
        let Some(&(lo, hi)) = span.get(x).filter(|s| s.0 <= s.1) else {
            continue;
        };
        let (ya, yb) = (lo.saturating_sub(1).max(y0), (hi + 1).min(y1));
        let mut last: Option<usize> = None;
        for y in ya..=yb {
            if seed(x, y) {
                last = Some(y);
            } else {
                col[at(x, y)] = last.map_or(u32::MAX, |l| {
                    let d = (y - l) as u32;
                    d * d
                });
            }
        }
        let mut next: Option<usize> = None;
        for y in (ya..=yb).rev() {
            if seed(x, y) {
                next = Some(y);
            } else if let Some(nb) = next {
                let d = (nb - y) as u32;
                let k = at(x, y);
                col[k] = col[k].min(d * d);
            }
        }
    }
    let rows = RowPass {
        col: &col,
        bbox,
        rspan,
        nx,
        cell,
        clamp,
    };
    let mut out = vec![0.0f32; n];
    let reach = (clamp / cell).ceil().max(1.0) as usize - 1;
    if reach <= WINDOW_MAX {
        rows.windowed(reach, &mut out);
    } else {
        rows.envelope(reach, &mut out);
    }
    out
}

/// Up to this reach (cells) F_u's row pass works by windows, beyond it by the lower
/// envelope: the window's cost grows with the reach, the envelope's does not.
const WINDOW_MAX: usize = 64;

/// The row pass of [`boundary_distance`]: squared column distances (whole cells, on the
/// box, `u32::MAX` for none) to metres on the core cells of each row. Squared distances
/// from cap = (reach + 1)² on all give the clamp (reach + 1 = ⌈clamp/cell⌉).
struct RowPass<'a> {
    col: &'a [u32],
    bbox: [usize; 4],
    rspan: &'a [(usize, usize)],
    nx: usize,
    cell: f64,
    clamp: f64,
}

impl RowPass<'_> {
    /// Metres of a squared distance in cells.
    fn metres(&self, d: u64) -> f32 {
        ((d as f64).sqrt() * self.cell).min(self.clamp) as f32
    }

    /// For each row with core cells, `f(at, len, values)`: the map index `at` and
    /// length of its core span `lo..=hi` (seeds inside it come out as 0) and its column
    /// values from lo − pad to hi + pad capped at `cap`. Cells of the row outside the
    /// span are seeds (0); beyond the box there is no seed (the box is the corridor's
    /// plus a margin of seeds, or the map edge).
    fn rows(&self, pad: usize, cap: u32, mut f: impl FnMut(usize, usize, &[u32])) {
        let [x0, y0, x1, y1] = self.bbox;
        let bw = x1 + 1 - x0;
        let outside = |x: Option<usize>| match x {
            Some(x) if x >= x0 && x <= x1 => 0,
            _ => cap,
        };
        let mut b = Vec::new();
        for y in y0..=y1 {
            let Some(&(lo, hi)) = self.rspan.get(y).filter(|s| s.0 <= s.1) else {
                continue;
            };
            let crow = (y - y0) * bw;
            b.clear();
            b.extend((0..pad).map(|j| outside((lo + j).checked_sub(pad))));
            let core = self.col.get(crow + lo - x0..crow + hi + 1 - x0);
            b.extend(core.unwrap_or_default().iter().map(|&c| c.min(cap)));
            b.extend((1..=pad).map(|j| outside(Some(hi + j))));
            f(y * self.nx + lo, hi + 1 - lo, &b);
        }
    }

    /// d(x) = min over |o| ≤ reach of col(x + o) + o², one pass over the row per offset
    /// o (a loop the compiler vectorises, on u16: 2·cap fits for reach ≤ WINDOW_MAX), and
    /// metres from a table of the square roots below cap.
    fn windowed(&self, reach: usize, out: &mut [f32]) {
        let cap = ((reach + 1) * (reach + 1)) as u32;
        let table: Vec<f32> = (0..cap as u64).map(|k| self.metres(k)).collect();
        let (mut b, mut d) = (Vec::<u16>::new(), Vec::<u16>::new());
        self.rows(reach, cap, |at, len, col| {
            b.clear();
            b.extend(col.iter().map(|&c| c as u16));
            d.clear();
            d.extend_from_slice(b.get(reach..reach + len).unwrap_or_default());
            for o in 1..=reach {
                let oo = (o * o) as u16;
                let left = b.get(reach - o..reach - o + len).unwrap_or_default();
                let right = b.get(reach + o..reach + o + len).unwrap_or_default();
                for ((dj, &l), &r) in d.iter_mut().zip(left).zip(right) {
                    *dj = (*dj).min(l + oo).min(r + oo);
                }
            }
            if let Some(dst) = out.get_mut(at..at + len) {
                for (o, &dk) in dst.iter_mut().zip(&d) {
                    *o = table.get(dk as usize).copied().unwrap_or(self.clamp as f32);
                }
            }
        });
    }

    /// The exact 1D transform of each row (lower envelope of parabolas), leaving out
    /// the column values at or beyond cap. One cell of padding is enough: a cell beyond
    /// a seed is farther than the seed.
    fn envelope(&self, reach: usize, out: &mut [f32]) {
        let cap = (reach as u64 + 1) * (reach as u64 + 1);
        let (mut f, mut d, mut env) = (Vec::new(), Vec::new(), Envelope::default());
        self.rows(1, u32::MAX, |at, len, col| {
            f.clear();
            f.extend(col.iter().map(|&c| match c as u64 {
                c if c >= cap => FAR,
                c => c,
            }));
            d.resize(f.len(), 0);
            transform_1d(&f, &mut d, &mut env);
            if let (Some(dst), Some(dd)) = (out.get_mut(at..at + len), d.get(1..1 + len)) {
                for (o, &dk) in dst.iter_mut().zip(dd) {
                    *o = if dk >= cap {
                        self.clamp as f32
                    } else {
                        self.metres(dk)
                    };
                }
            }
        });
    }
}
