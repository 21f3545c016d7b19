//! The layer BFS of eq. (6) on row bitsets: B_k = the 8-neighbours of B_{k−1} not in
//! earlier layers and with F_o ≥ d_min, one dilation per layer over the words B_{k−1}
//! touches.

use super::bitrows::{set_bits, widen, BitRows, WordSpans};
use crate::map::DistanceField;

/// The cells with F_o ≥ d_min as row bitsets, each word packed on first use (the layer
/// BFS only ever asks for the words around the corridor).
pub(crate) struct FreeCells<'a> {
    f_o: &'a DistanceField,
    d_min: f32,
    bits: BitRows,
    /// Whether each word of `bits` has been packed.
    packed: Vec<bool>,
}

impl<'a> FreeCells<'a> {
    pub fn new(f_o: &'a DistanceField, d_min: f32) -> Self {
        let bits = BitRows::new(f_o.nx, f_o.ny);
        let packed = vec![false; bits.bits.len()];
        Self {
            f_o,
            d_min,
            bits,
            packed,
        }
    }

    /// Word `w` of row `y`.
    pub fn word(&mut self, y: usize, w: usize) -> u64 {
        let k = y * self.bits.words + w;
        match self.packed.get_mut(k) {
            Some(true) => self.bits.word(y, w),
            Some(p) => {
                *p = true;
                let nx = self.f_o.nx;
                let x0 = (w * 64).min(nx);
                let x1 = (x0 + 64).min(nx);
                let cells = self.f_o.values.get(y * nx + x0..y * nx + x1).unwrap_or(&[]);
                let word = cells
                    .iter()
                    .enumerate()
                    .fold(0u64, |word, (b, &v)| word | ((v >= self.d_min) as u64) << b);
                if let Some(slot) = self.bits.word_mut(y, w) {
                    *slot = word;
                }
                word
            }
            None => 0,
        }
    }
}

/// The layer BFS of eq. (6) on row bitsets: the current layer, everything reached so far,
/// and per row the words each may have bits in.
pub(crate) struct Growth {
    nx: usize,
    front: BitRows,
    next: BitRows,
    /// R_s so far.
    pub visited: BitRows,
    /// B_{k−1} dilated along its rows (scratch of one layer step).
    spread: BitRows,
    front_spans: WordSpans,
    next_spans: WordSpans,
    /// Words of each row that R_s may have bits in (the union over all layers).
    pub seen: WordSpans,
}

impl Growth {
    pub fn new(nx: usize, ny: usize) -> Self {
        Self {
            nx,
            front: BitRows::new(nx, ny),
            next: BitRows::new(nx, ny),
            visited: BitRows::new(nx, ny),
            spread: BitRows::new(nx, ny),
            front_spans: vec![None; ny],
            next_spans: vec![None; ny],
            seen: vec![None; ny],
        }
    }

    /// Put cell (x, y) in B_0.
    pub fn seed(&mut self, x: usize, y: usize, layer: &mut [u16]) {
        if y < self.front.ny && self.front.insert(x, y) {
            self.visited.insert(x, y);
            if let Some(l) = layer.get_mut(y * self.nx + x) {
                *l = 0;
            }
            for s in [&mut self.front_spans, &mut self.seen] {
                if let Some(s) = s.get_mut(y) {
                    widen(s, x / 64);
                }
            }
        }
    }

    /// Grow B_k from B_{k−1}; false when B_k is empty.
    pub fn next_layer(&mut self, free: &mut FreeCells<'_>, k: u16, layer: &mut [u16]) -> bool {
        let ny = self.front.ny;
        let last_word = self.front.words.saturating_sub(1);
        let mut any = false;
        // B_{k−1} spread along its rows once (into `spread`), over its words widened by
        // one each side; the rows it occupies.
        let mut rows: Option<[usize; 2]> = None;
        for (r, s) in self.front_spans.iter().enumerate() {
            let Some([a, b]) = *s else {
                continue;
            };
            let (a, b) = (a.saturating_sub(1), (b + 1).min(last_word));
            for w in a..=b {
                let v = self.front.spread(Some(r), w);
                if let Some(slot) = self.spread.word_mut(r, w) {
                    *slot = v;
                }
            }
            rows = Some(match rows {
                None => [r, r],
                Some([lo, _]) => [lo, r],
            });
        }
        let Some([r0, r1]) = rows else {
            return false;
        };
        for y in r0.saturating_sub(1)..=(r1 + 1).min(ny - 1) {
            // The words row y can gain: those of B_{k−1} in rows y − 1 … y + 1, widened
            // by one each side.
            let mut span = None;
            for r in y.saturating_sub(1)..=(y + 1).min(ny - 1) {
                if let Some(Some([a, b])) = self.front_spans.get(r) {
                    widen(&mut span, a.saturating_sub(1));
                    widen(&mut span, (b + 1).min(last_word));
                }
            }
            let Some([w0, w1]) = span else {
                continue;
            };
            for w in w0..=w1 {
                let grown = y.checked_sub(1).map_or(0, |r| self.spread.word(r, w))
                    | self.spread.word(y, w)
                    | self.spread.word(y + 1, w);
                let mut d = grown & !self.visited.word(y, w);
                if d == 0 {
                    continue;
                }
                d &= free.word(y, w);
                if d == 0 {
                    continue;
                }
                any = true;
                if let Some(v) = self.next.word_mut(y, w) {
                    *v = d;
                }
                if let Some(v) = self.visited.word_mut(y, w) {
                    *v |= d;
                }
                for s in [&mut self.next_spans, &mut self.seen] {
                    if let Some(s) = s.get_mut(y) {
                        widen(s, w);
                    }
                }
                for i in set_bits(d, y * self.nx + w * 64) {
                    if let Some(l) = layer.get_mut(i) {
                        *l = k;
                    }
                }
            }
        }
        // B_{k−1} is done with: clear it where it had bits and make B_k the front.
        let words = self.front.words;
        for (y, s) in self.front_spans.iter_mut().enumerate() {
            if let Some([a, b]) = s.take() {
                if let Some(ws) = self.front.bits.get_mut(y * words + a..=y * words + b) {
                    ws.fill(0);
                }
                let (a, b) = (a.saturating_sub(1), (b + 1).min(last_word));
                if let Some(ws) = self.spread.bits.get_mut(y * words + a..=y * words + b) {
                    ws.fill(0);
                }
            }
        }
        std::mem::swap(&mut self.front, &mut self.next);
        std::mem::swap(&mut self.front_spans, &mut self.next_spans);
        any
    }
}
