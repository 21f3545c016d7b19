//! Grid cell sets as row bitsets (64 cells per word): the 8-neighbour erosion and the
//! set-bit walk that genCorridor's boundary runs on, and per-row word spans.

/// A set of cells of an `nx × ny` grid, row by row, `words` 64-bit words per row; bit
/// `x % 64` of word `x / 64` is cell x. Bits at or beyond `nx` are always clear.
#[derive(Debug, Clone)]
pub(crate) struct BitRows {
    pub nx: usize,
    pub ny: usize,
    pub words: usize,
    pub bits: Vec<u64>,
}

impl BitRows {
    pub fn new(nx: usize, ny: usize) -> Self {
        let words = nx.div_ceil(64);
        Self {
            nx,
            ny,
            words,
            bits: vec![0; words * ny],
        }
    }

    /// Word `w` of row `y` (0 outside the grid).
    #[inline]
    pub fn word(&self, y: usize, w: usize) -> u64 {
        if w >= self.words {
            return 0;
        }
        self.bits.get(y * self.words + w).copied().unwrap_or(0)
    }

    #[inline]
    pub fn word_mut(&mut self, y: usize, w: usize) -> Option<&mut u64> {
        if w >= self.words {
            return None;
        }
        self.bits.get_mut(y * self.words + w)
    }

    /// Valid-cell mask of word `w` (clears the bits at or beyond `nx`).
    #[inline]
    pub fn valid(&self, w: usize) -> u64 {
        let left = self.nx.saturating_sub(w * 64);
        if left >= 64 {
            u64::MAX
        } else {
            (1u64 << left) - 1
        }
    }

    /// Word `w` of row `y` eroded along the row, cells beyond the grid counting as set:
    /// bit x is set when cells x − 1, x and x + 1 all are (all set for rows outside).
    #[inline]
    pub fn narrow(&self, y: Option<usize>, w: usize) -> u64 {
        let Some(y) = y.filter(|&y| y < self.ny) else {
            return u64::MAX;
        };
        let pad = |v: usize| self.word(y, v) | !self.valid(v);
        let c = pad(w);
        let west = w.checked_sub(1).map_or(1, |v| pad(v) >> 63);
        let east = if w + 1 < self.words {
            pad(w + 1) << 63
        } else {
            1u64 << 63
        };
        c & ((c << 1) | west) & ((c >> 1) | east)
    }
}

/// The positions of the set bits of `word`, lowest first, offset by `base`.
#[inline]
pub(crate) fn set_bits(word: u64, base: usize) -> impl Iterator<Item = usize> {
    let mut b = word;
    std::iter::from_fn(move || {
        (b != 0).then(|| {
            let i = base + b.trailing_zeros() as usize;
            b &= b - 1;
            i
        })
    })
}

/// Per row, the inclusive range of words that may hold set bits (`None`: none).
pub(crate) type WordSpans = Vec<Option<[usize; 2]>>;

/// Widen `span` to cover word `w`.
#[inline]
pub(crate) fn widen(span: &mut Option<[usize; 2]>, w: usize) {
    *span = Some(match *span {
        None => [w, w],
        Some([a, b]) => [a.min(w), b.max(w)],
    });
}
