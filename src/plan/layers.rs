//! The layer BFS of eq. (6) on row bitsets: B_k = the 8-neighbours of B_{k−1} not in
//! earlier layers and with F_o ≥ d_min, each layer grown from the words of the one
//! before alone.

use super::bitrows::{set_bits, widen, BitRows, WordSpans};
use crate::map::DistanceField;

/// One word of a layer: row `y`, word `w` of the row, the layer's cells in it.
#[derive(Debug, Clone, Copy)]
struct LayerWord {
    y: u32,
    w: u32,
    bits: u64,
}

/// The layers B_0 … B_n as the words they set, layer after layer: a few hundred words per
/// layer, where a layer number per map cell would be a map-sized array written cell by
/// cell.
#[derive(Debug, Clone, Default)]
pub struct LayerWords {
    nx: usize,
    entries: Vec<LayerWord>,
    /// Where each layer's entries start in `entries`.
    starts: Vec<usize>,
}

impl LayerWords {
    /// Layer index of every cell of the map, `u16::MAX` outside R_s.
    pub fn per_cell(&self, ny: usize) -> Vec<u16> {
        let mut out = vec![u16::MAX; self.nx * ny];
        for (k, &start) in self.starts.iter().enumerate() {
            let end = self
                .starts
                .get(k + 1)
                .copied()
                .unwrap_or(self.entries.len());
            for e in self.entries.get(start..end).unwrap_or_default() {
                let base = e.y as usize * self.nx + e.w as usize * 64;
                for i in set_bits(e.bits, base) {
                    if let Some(l) = out.get_mut(i) {
                        *l = k as u16;
                    }
                }
            }
        }
        out
    }
}

/// The layer BFS of eq. (6) on row bitsets, sparse in the layers: B_k is grown from the
/// words of B_{k−1} alone (each spread along its row into the rows above, at and below,
/// into an accumulator), then cut by R_s so far and by the free cells (F_o ≥ d_min).
pub(crate) struct Growth<'a> {
    /// R_s so far.
    visited: BitRows,
    /// B_{k−1} spread to its 8-neighbours, on the words listed in `touched`.
    acc: Vec<u64>,
    touched: Vec<(usize, usize)>,
    /// Free cells, each word packed from F_o on first use (`packed`).
    free: Vec<u64>,
    packed: Vec<bool>,
    f_o: &'a DistanceField,
    d_min: f32,
    /// Words of each row that R_s may have bits in (the union over all layers).
    pub seen: WordSpans,
    /// B_0 … B_k so far.
    pub layers: LayerWords,
}

/// Up to 64 cells of a row as a word: bit b set when `cells[b] ≥ d_min`. The compares
/// fill a byte per cell; each 8 bytes of 0/1 then become a byte of bits by one
/// multiplication (the product's top byte collects bit 8i of the input as bit i).
#[inline]
fn pack_word(cells: &[f32], d_min: f32) -> u64 {
    let mut flags = [0u8; 64];
    for (f, &v) in flags.iter_mut().zip(cells) {
        *f = (v >= d_min) as u8;
    }
    let mut word = 0u64;
    for (k, chunk) in flags.chunks_exact(8).enumerate() {
        let mut eight = [0u8; 8];
        eight.copy_from_slice(chunk);
        let x = u64::from_le_bytes(eight);
        word |= (x.wrapping_mul(0x0102_0408_1020_4080) >> 56) << (8 * k);
    }
    word
}

impl<'a> Growth<'a> {
    pub fn new(f_o: &'a DistanceField, d_min: f32) -> Self {
        let (nx, ny) = (f_o.nx, f_o.ny);
        let visited = BitRows::new(nx, ny);
        let len = visited.bits.len();
        Self {
            visited,
            acc: vec![0; len],
            touched: Vec::new(),
            free: vec![0; len],
            packed: vec![false; len],
            f_o,
            d_min,
            seen: vec![None; ny],
            layers: LayerWords {
                nx,
                ..LayerWords::default()
            },
        }
    }

    /// Put cell (x, y) in B_0.
    pub fn seed(&mut self, x: usize, y: usize) {
        if y >= self.visited.ny || x >= self.f_o.nx {
            return;
        }
        if let Some(v) = self.visited.word_mut(y, x / 64) {
            *v |= 1u64 << (x % 64);
        }
        if let Some(s) = self.seen.get_mut(y) {
            widen(s, x / 64);
        }
    }

    /// Record B_0 (once seeding is done: R_s is B_0 so far).
    pub fn seeded(&mut self) {
        self.layers.starts.push(self.layers.entries.len());
        for (y, s) in self.seen.iter().enumerate() {
            let Some([a, b]) = *s else {
                continue;
            };
            for w in a..=b {
                let bits = self.visited.word(y, w);
                if bits != 0 {
                    self.layers.entries.push(LayerWord {
                        y: y as u32,
                        w: w as u32,
                        bits,
                    });
                }
            }
        }
    }

    /// Word `w` of row `y` of the free cells, packed on first use.
    #[inline]
    fn free_word(&mut self, y: usize, w: usize) -> u64 {
        let i = y * self.visited.words + w;
        match self.packed.get_mut(i) {
            Some(true) => return self.free.get(i).copied().unwrap_or(0),
            Some(p) => *p = true,
            None => return 0,
        }
        let nx = self.f_o.nx;
        let x0 = (w * 64).min(nx);
        let cells = self
            .f_o
            .values
            .get(y * nx + x0..y * nx + (x0 + 64).min(nx))
            .unwrap_or_default();
        let word = pack_word(cells, self.d_min);
        if let Some(f) = self.free.get_mut(i) {
            *f = word;
        }
        word
    }

    /// Grow B_k from B_{k−1}; false when B_k is empty.
    pub fn next_layer(&mut self) -> bool {
        let (ny, words) = (self.visited.ny, self.visited.words);
        let from = self.layers.starts.last().copied().unwrap_or(0);
        let to = self.layers.entries.len();
        if from == to {
            return false;
        }
        // B_{k−1} spread: each word along its row (bits 0 and 63 spilling into the
        // words either side), into its own row and the rows above and below.
        self.touched.clear();
        for e in self.layers.entries.get(from..to).unwrap_or_default() {
            let (y, w, b) = (e.y as usize, e.w as usize, e.bits);
            let parts = [
                (w.wrapping_sub(1), b << 63),
                (w, b | (b << 1) | (b >> 1)),
                (w + 1, b >> 63),
            ];
            for r in y.saturating_sub(1)..=(y + 1).min(ny - 1) {
                for &(pw, bits) in &parts {
                    if bits == 0 || pw >= words {
                        continue;
                    }
                    if let Some(a) = self.acc.get_mut(r * words + pw) {
                        if *a == 0 {
                            self.touched.push((r, pw));
                        }
                        *a |= bits;
                    }
                }
            }
        }
        // B_k: the spread cells not yet in R_s and free.
        self.layers.starts.push(to);
        let touched = std::mem::take(&mut self.touched);
        for &(y, w) in &touched {
            let grown = self.acc.get_mut(y * words + w).map_or(0, std::mem::take);
            let d = grown & !self.visited.word(y, w);
            if d == 0 {
                continue;
            }
            let d = d & self.free_word(y, w);
            if d == 0 {
                continue;
            }
            if let Some(v) = self.visited.word_mut(y, w) {
                *v |= d;
            }
            if let Some(s) = self.seen.get_mut(y) {
                widen(s, w);
            }
            self.layers.entries.push(LayerWord {
                y: y as u32,
                w: w as u32,
                bits: d,
            });
        }
        self.touched = touched;
        self.layers.entries.len() > to
    }

    /// R_s as row bitsets.
    pub fn visited(&self) -> &BitRows {
        &self.visited
    }
}
