//! F_u of genCorridor (Section III-B, step 6): the exact Euclidean distance from each
//! corridor cell to the corridor's boundary, by a column and a row pass over the runs of
//! core cells (the corridor cells that are not boundary).

use super::bitrows::BitRows;
use crate::map::{transform_1d, Envelope, FAR};

/// Core cells (corridor cells that are not boundary) of row `y` lie in columns
/// `lo..=hi`; the cells between them that are not core are seeds.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Run {
    pub y: usize,
    pub lo: usize,
    pub hi: usize,
}

/// Core cells further apart than this in a row start a new [`Run`] (the F_u passes cost
/// per cell of a run, and a run's row pass pads it by the reach either side).
pub(crate) const RUN_GAP: usize = 64;

/// Exact Euclidean distance (m), clamped at `clamp`, from each non-seed cell of the box
/// `[x0, y0, x1, y1]` to the nearest seed inside the box (0 on seeds and outside the
/// box), in two passes over the runs of core cells (the non-seeds) of each row and the
/// seeds between them. Columns ([`column_pass`]): the squared distance to the nearest
/// seed below and above. Rows, over each run: squared distances (in cells) from
/// `cap = ⌈clamp/cell⌉²` on all give `clamp`, so d(x) = min over |o| < ⌈clamp/cell⌉ of
/// col(x + o) + o² ([`RowPass`]: by windows up to [`WINDOW_MAX`], by the lower envelope
/// beyond). Cost: proportional to the runs (each row's core cells, split where more
/// than [`RUN_GAP`] cells apart), not to the box.
pub(crate) fn boundary_distance(
    core: &BitRows,
    runs: &[Run],
    bbox: [usize; 4],
    cell: f64,
    clamp: f64,
) -> Vec<f32> {
    let nx = core.nx;
    let n = nx * core.ny;
    let col = column_pass(core, runs, bbox);
    let rows = RowPass {
        col: &col,
        bbox,
        runs,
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

/// No seed on the map in a column, in that direction: a distance whose square,
/// 65535², is at least any cap of [`RowPass`] (the corridor has at most `u16::MAX − 1`
/// layers, so cap ≤ 65535²).
const NO_SEED: u32 = 65535;

/// The column pass of [`boundary_distance`]: per box cell, the squared distance in cells
/// to the nearest seed (a non-core cell) in its column, below or above (0 on seeds,
/// [`NO_SEED`]² with none on the map). Run by run of core cells, in row order and then in
/// reverse, keeping per column the last core row and the distance to the seed behind the
/// scan: a core cell whose cell behind it is not core has a seed right there (or the map
/// edge), so the seeds between core cells need no visit, and each run is one loop without
/// branches.
fn column_pass(core: &BitRows, runs: &[Run], bbox: [usize; 4]) -> Vec<u32> {
    let [x0, y0, x1, y1] = bbox;
    let bw = x1 + 1 - x0;
    let mut sweep = ColumnSweep {
        core,
        x0,
        y0,
        bw,
        col: vec![0u32; bw * (y1 + 1 - y0)],
        inside: vec![0; bw],
        last_core: vec![u32::MAX; bw],
        run: vec![0; bw],
    };
    // Upward: the distance to the seed below; downward: the minimum with the one above,
    // squared.
    sweep.run(runs.iter(), false);
    sweep.last_core.fill(u32::MAX);
    sweep.run(runs.iter().rev(), true);
    sweep.col
}

/// The state of one direction of [`column_pass`], per box column.
struct ColumnSweep<'a> {
    core: &'a BitRows,
    x0: usize,
    y0: usize,
    bw: usize,
    col: Vec<u32>,
    /// Scratch: the core bits of one run, as all-ones or zero.
    inside: Vec<u32>,
    /// The last core row seen in each column plus one (`u32::MAX`: none yet).
    last_core: Vec<u32>,
    /// Distance (cells) from the last core cell seen in each column to the seed behind it.
    run: Vec<u32>,
}

impl ColumnSweep<'_> {
    /// Scan the `runs` in order (upward unless `down`: rows in order, or in reverse);
    /// the second scan takes the minimum with the first and squares. The first scan
    /// reads the core bits; it leaves every core cell's distance at 1 or more and every
    /// seed's at 0, which is how the second tells them apart.
    fn run<'r>(&mut self, runs: impl Iterator<Item = &'r Run>, down: bool) {
        let ny = self.core.ny;
        for &Run { y, lo, hi } in runs {
            let (a, b) = (lo - self.x0, hi + 1 - self.x0);
            let r = (y - self.y0) * self.bw;
            let (Some(here), Some(col)) = (self.inside.get_mut(a..b), self.col.get(r + a..r + b))
            else {
                continue;
            };
            if down {
                for (h, &c) in here.iter_mut().zip(col) {
                    *h = 0u32.wrapping_sub((c != 0) as u32);
                }
            } else {
                unpack_span(self.core, y, lo, here);
            }
            // The row behind the scan (plus one, as `last_core` stores it), and the
            // distance to a seed there: 1, or none beyond the map edge.
            let (behind, fresh) = match down {
                false => (y as u32, if y > 0 { 1 } else { NO_SEED }),
                true => (y as u32 + 2, if y + 1 < ny { 1 } else { NO_SEED }),
            };
            let me = y as u32 + 1;
            let (Some(col), Some(lc), Some(run)) = (
                self.col.get_mut(r + a..r + b),
                self.last_core.get_mut(a..b),
                self.run.get_mut(a..b),
            ) else {
                continue;
            };
            for (((c, &h), lc), run) in col.iter_mut().zip(&*here).zip(lc).zip(run) {
                let d = if *lc == behind {
                    (*run + 1).min(NO_SEED)
                } else {
                    fresh
                };
                *run = (d & h) | (*run & !h);
                *lc = (me & h) | (*lc & !h);
                let v = if down {
                    let m = (*c).min(d);
                    m * m
                } else {
                    d
                };
                *c = v & h;
            }
        }
    }
}

/// Bits `lo .. lo + out.len()` of row `y` of `set` into `out`, as all-ones or zero.
fn unpack_span(set: &BitRows, y: usize, lo: usize, out: &mut [u32]) {
    let mut done = 0;
    while done < out.len() {
        let x = lo + done;
        let shift = x % 32;
        let take = (32 - shift).min(out.len() - done);
        let half = (set.word(y, x / 64) >> (x / 32 % 2 * 32)) as u32;
        if let (Some(o), Some(m)) = (
            out.get_mut(done..done + take),
            masks_of(half).get(shift..shift + take),
        ) {
            // A plain loop: `copy_from_slice` calls memmove for these short runs.
            for (o, &m) in o.iter_mut().zip(m) {
                *o = m;
            }
        }
        done += take;
    }
}

/// Bit k of `v` as all-ones or zero in lane k (a fixed-length loop with no branch on
/// the data).
#[inline]
fn masks_of(v: u32) -> [u32; 32] {
    let mut out = [0u32; 32];
    for (k, o) in out.iter_mut().enumerate() {
        let bit = 1u32 << k;
        *o = if v & bit == bit { u32::MAX } else { 0 };
    }
    out
}

/// Up to this reach (cells) F_u's row pass works by windows, beyond it by the lower
/// envelope: the window's cost grows with the reach, the envelope's does not.
const WINDOW_MAX: usize = 64;

/// The row pass of [`boundary_distance`]: squared column distances (whole cells, on the
/// box, [`NO_SEED`]² for none) to metres on the core cells of each run. Squared distances
/// from cap = (reach + 1)² on all give the clamp (reach + 1 = ⌈clamp/cell⌉).
struct RowPass<'a> {
    col: &'a [u32],
    bbox: [usize; 4],
    runs: &'a [Run],
    nx: usize,
    cell: f64,
    clamp: f64,
}

impl RowPass<'_> {
    /// Metres of a squared distance in cells.
    fn metres(&self, d: u64) -> f32 {
        ((d as f64).sqrt() * self.cell).min(self.clamp) as f32
    }

    /// For each run of core cells, `f(at, len, values)`: the map index `at` and length
    /// of the run `lo..=hi` (seeds inside it come out as 0) and its column values from
    /// lo − pad to hi + pad capped at `cap`, converted by `conv`. The cells of the row
    /// next to a run, up to [`RUN_GAP`] ≥ pad, are seeds (0); beyond the box there is no
    /// seed (the box is the corridor's plus a margin of seeds, or the map edge).
    fn rows<T: Copy>(
        &self,
        pad: usize,
        cap: u32,
        conv: impl Fn(u32) -> T,
        mut f: impl FnMut(usize, usize, &[T]),
    ) {
        let [x0, y0, x1, _] = self.bbox;
        let bw = x1 + 1 - x0;
        let outside = |x: Option<usize>| match x {
            Some(x) if x >= x0 && x <= x1 => conv(0),
            _ => conv(cap),
        };
        let mut b = Vec::new();
        for &Run { y, lo, hi } in self.runs {
            let crow = (y - y0) * bw;
            b.clear();
            b.extend((0..pad).map(|j| outside((lo + j).checked_sub(pad))));
            let core = self.col.get(crow + lo - x0..crow + hi + 1 - x0);
            b.extend(core.unwrap_or_default().iter().map(|&c| conv(c.min(cap))));
            b.extend((1..=pad).map(|j| outside(Some(hi + j))));
            f(y * self.nx + lo, hi + 1 - lo, &b);
        }
    }

    /// d(x) = min over |o| ≤ reach of col(x + o) + o², one pass over the row per offset
    /// o (a loop the compiler vectorises, on i16: 2·cap fits for reach ≤ WINDOW_MAX), and
    /// metres from a table of the square roots below cap.
    fn windowed(&self, reach: usize, out: &mut [f32]) {
        let cap = ((reach + 1) * (reach + 1)) as u32;
        let table: Vec<f32> = (0..cap as u64).map(|k| self.metres(k)).collect();
        let mut d = Vec::<i16>::new();
        // Signed 16 bits (whose minimum SSE2 has, where unsigned needs emulating):
        // 2·(WINDOW_MAX + 1)² fits.
        self.rows(
            reach,
            cap,
            |c| c as i16,
            |at, len, b| {
                d.clear();
                d.extend_from_slice(b.get(reach..reach + len).unwrap_or_default());
                for o in 1..=reach {
                    let oo = (o * o) as i16;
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
            },
        );
    }

    /// The exact 1D transform of each row (lower envelope of parabolas), leaving out
    /// the column values at or beyond cap. One cell of padding is enough: a cell beyond
    /// a seed is farther than the seed.
    fn envelope(&self, reach: usize, out: &mut [f32]) {
        let cap = (reach as u64 + 1) * (reach as u64 + 1);
        let (mut f, mut d, mut env) = (Vec::new(), Vec::new(), Envelope::default());
        self.rows(
            1,
            u32::MAX,
            |c| c,
            |at, len, col| {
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
            },
        );
    }
}
