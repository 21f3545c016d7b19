//! genCorridor: the layered safe corridor R_s of eq. (6) around W_opt, its boundary and
//! the boundary distance field F_u (Section III-B, steps 5–6).

use super::bitrows::{set_bits, BitRows};
use super::boundary_field::{boundary_distance, Run, RUN_GAP};
use super::layers::{Growth, LayerWords};
use super::lines::{bresenham, supercover};
use crate::map::DistanceField;

/// The safe corridor on the map grid.
#[derive(Debug, Clone)]
pub struct Corridor {
    /// R_s = ∪ B_i (row-major over the whole map).
    pub mask: Vec<bool>,
    /// The layers B_i (see [`Corridor::layer_map`]).
    layers: LayerWords,
    /// Boundary: every corridor cell with an in-map 8-neighbour outside R_s.
    pub boundary: Vec<usize>,
    /// F_u: distance (m) to the boundary, 0 outside the corridor, clamped at (n+1)·cell.
    pub f_u: DistanceField,
    /// Number of corridor cells.
    pub cells: usize,
    /// Bounding box of R_s in cells, `[x0, y0, x1, y1]` inclusive (`None` when empty).
    pub bbox: Option<[usize; 4]>,
    /// Per map row, the first and last column of R_s (`None`: no corridor cell).
    row_spans: Vec<Option<(usize, usize)>>,
}

impl Corridor {
    /// Layer index i of each map cell (B_i), `u16::MAX` outside R_s.
    pub fn layer_map(&self) -> Vec<u16> {
        self.layers.per_cell(self.f_u.ny)
    }

    /// The first and last column of R_s in map row `y` (`None`: no corridor cell).
    pub(crate) fn row_span(&self, y: usize) -> Option<(usize, usize)> {
        self.row_spans.get(y).copied().flatten()
    }

    #[inline]
    pub fn contains(&self, i: usize) -> bool {
        self.mask.get(i).copied().unwrap_or(false)
    }
}

/// Build R_s from the polyline W_opt (cell indices): B_0 = its Bresenham cells,
/// B_k = 8-neighbours of B_{k−1} not in earlier layers and with F_o ≥ d_min, n layers.
/// The layers are grown on row bitsets, each from the words of the one before
/// ([`Growth`]); the boundary is R_s minus its 8-neighbour erosion; F_u comes from
/// [`boundary_distance`].
pub fn gen_corridor(w_opt: &[usize], f_o: &DistanceField, d_min: f64, layers: usize) -> Corridor {
    let (nx, ny) = (f_o.nx, f_o.ny);
    let n = nx * ny;
    let layers = layers.min(u16::MAX as usize - 1);
    let grown = grow_layers(w_opt, f_o, d_min, layers);
    let r_s = grown.visited();
    // Zeroed allocation: only the pages the corridor touches are ever written.
    let mut mask = vec![false; n];
    let mut core = BitRows::new(nx, ny);
    let mut boundary = Vec::new();
    let (mut bx0, mut by0, mut bx1, mut by1) = (nx, ny, 0usize, 0usize);
    let mut cells = 0usize;
    // Per row, the runs of corridor cells that are not boundary (the cells F_u is
    // computed for).
    let mut runs: Vec<Run> = Vec::new();
    let mut row_spans = vec![None; ny];
    for (y, s) in grown.seen.iter().enumerate() {
        let Some([w0, w1]) = *s else {
            continue;
        };
        let row = y * nx;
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
            let (lo, hi) = bit_range(v, w);
            if let Some(s) = row_spans.get_mut(y) {
                *s = Some(s.map_or((lo, hi), |(a, b): (usize, usize)| (a.min(lo), b.max(hi))));
            }
            bx0 = bx0.min(lo);
            bx1 = bx1.max(hi);
            by0 = by0.min(y);
            by1 = by1.max(y);
            let x0 = w * 64;
            if let Some(m) = mask.get_mut(row + x0..row + (x0 + 64).min(nx)) {
                unpack_bits(v, m);
            }
            boundary.extend(set_bits(edge, row + x0));
            if inside != 0 {
                let (lo, hi) = bit_range(inside, w);
                match runs.last_mut() {
                    Some(r) if r.y == y && lo <= r.hi + RUN_GAP => r.hi = hi,
                    _ => runs.push(Run { y, lo, hi }),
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
        boundary_distance(&core, &runs, bbox, f_o.cell, clamp)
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
        layers: grown.layers,
        boundary,
        f_u,
        cells,
        bbox: (cells > 0).then_some([bx0, by0, bx1, by1]),
        row_spans,
    }
}

impl Corridor {
    /// Raise F_u inside R_s to the clearance beyond d_min, F_o − d_min (within F_u's
    /// clamp): the boundary cells genCorridor measures F_u from lie up to √2 cells inside
    /// the d_min contour, so F_u undercounts the room by up to that much. A disc of
    /// radius F_o − d_min about a cell keeps d_min from every obstacle, so a formation
    /// of radius c·F_u (c ≤ 1) sized by the raised F_u still does.
    pub fn widen_to_clearance(&mut self, f_o: &DistanceField, d_min: f64) {
        let clamp = self.f_u.clamp;
        for ((u, &inside), &o) in self.f_u.values.iter_mut().zip(&self.mask).zip(&f_o.values) {
            if inside {
                *u = u.max((o - d_min as f32).clamp(0.0, clamp));
            }
        }
    }
}

/// B_0 = the cells of the W_opt polyline, then up to `layers` layers of eq. (6).
fn grow_layers<'a>(
    w_opt: &[usize],
    f_o: &'a DistanceField,
    d_min: f64,
    layers: usize,
) -> Growth<'a> {
    let nx = f_o.nx;
    let mut grown = Growth::new(f_o, d_min as f32);
    match w_opt {
        [] => {}
        [only] => grown.seed(only % nx, only / nx),
        _ => {
            for w in w_opt.windows(2) {
                bresenham((w[0] % nx, w[0] / nx), (w[1] % nx, w[1] / nx), |c| {
                    grown.seed(c.0, c.1);
                    true
                });
            }
        }
    }
    grown.seeded();
    for _ in 1..=layers {
        if !grown.next_layer() {
            break;
        }
    }
    grown
}

/// The first and last set bit of a non-zero word `w` of a row, as columns.
#[inline]
fn bit_range(v: u64, w: usize) -> (usize, usize) {
    (
        w * 64 + v.trailing_zeros() as usize,
        w * 64 + 63 - v.leading_zeros() as usize,
    )
}

/// Bit k of `v` into `out[k]`.
#[inline]
fn unpack_bits(v: u64, out: &mut [bool]) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = (v >> k) & 1 == 1;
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
            // F_u is 0 outside R_s, so above the slack the F_u test alone rejects every
            // cell outside: the mask is read only for floors within the slack.
            let a = (a % nx, a / nx);
            let b = (b % nx, b / nx);
            let ok = if floor > slack {
                supercover(a, b, |c| value(c.1 * nx + c.0) + slack >= floor)
            } else {
                supercover(a, b, |c| {
                    let k = c.1 * nx + c.0;
                    corridor.contains(k) && value(k) + slack >= floor
                })
            };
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
