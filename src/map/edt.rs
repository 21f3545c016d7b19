//! Exact Euclidean distance transform (Felzenszwalb & Huttenlocher, 2012) and the
//! clamped, bilinearly sampled distance field built on it.

/// A distance field in metres on the cell centres of a grid, clamped at `clamp`.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceField {
    pub nx: usize,
    pub ny: usize,
    pub cell: f64,
    pub clamp: f32,
    pub values: Vec<f32>,
}

impl DistanceField {
    /// Distance from every cell centre to the nearest seed cell centre, in metres,
    /// clamped at `clamp` (also the value everywhere when there is no seed).
    pub fn from_seeds(nx: usize, ny: usize, cell: f64, clamp: f64, seed: &[bool]) -> Self {
        let sq = distance_transform(nx, ny, seed);
        let clamp = clamp as f32;
        let values = sq
            .iter()
            .map(|&d2| ((d2 as f64).sqrt() * cell).min(clamp as f64) as f32)
            .collect();
        Self {
            nx,
            ny,
            cell,
            clamp,
            values,
        }
    }

    #[inline]
    pub fn get(&self, c: (usize, usize)) -> f32 {
        self.values.get(c.1 * self.nx + c.0).copied().unwrap_or(0.0)
    }

    /// Bilinear interpolation between cell centres; points outside clamp to the border.
    /// A non-finite point gives 0 (treated as "in an obstacle").
    pub fn sample(&self, p: [f64; 2]) -> f64 {
        if !(p[0].is_finite() && p[1].is_finite()) || self.values.is_empty() {
            return 0.0;
        }
        let u = (p[0] / self.cell - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let v = (p[1] / self.cell - 0.5).clamp(0.0, (self.ny - 1) as f64);
        // u, v ≥ 0: truncation is the floor (and needs no libm call).
        let x0 = u as usize;
        let y0 = v as usize;
        let x1 = (x0 + 1).min(self.nx - 1);
        let y1 = (y0 + 1).min(self.ny - 1);
        let fx = u - x0 as f64;
        let fy = v - y0 as f64;
        let g = |x: usize, y: usize| self.values[y * self.nx + x] as f64;
        let a = g(x0, y0) * (1.0 - fx) + g(x1, y0) * fx;
        let b = g(x0, y1) * (1.0 - fx) + g(x1, y1) * fx;
        a * (1.0 - fy) + b * fy
    }
}

/// Squared Euclidean distance, in cells², from each cell to the nearest seed.
/// Cells with no seed anywhere get `f32::MAX`. Linear time: one 1D lower-envelope pass
/// over the columns, then one over the rows, in exact integer arithmetic.
pub fn distance_transform(nx: usize, ny: usize, seed: &[bool]) -> Vec<f32> {
    let n = nx * ny;
    let mut grid: Vec<u64> = (0..n)
        .map(|i| {
            if seed.get(i).copied().unwrap_or(false) {
                0
            } else {
                FAR
            }
        })
        .collect();
    let len = nx.max(ny);
    let mut f = vec![0u64; len];
    let mut d = vec![0u64; len];
    let mut env = Envelope::with_capacity(len);
    // Columns.
    for x in 0..nx {
        for y in 0..ny {
            f[y] = grid[y * nx + x];
        }
        transform_1d(&f[..ny], &mut d[..ny], &mut env);
        for y in 0..ny {
            grid[y * nx + x] = d[y];
        }
    }
    // Rows.
    for y in 0..ny {
        let row = &mut grid[y * nx..(y + 1) * nx];
        f[..nx].copy_from_slice(row);
        transform_1d(&f[..nx], &mut d[..nx], &mut env);
        row.copy_from_slice(&d[..nx]);
    }
    grid.into_iter()
        .map(|g| if g == FAR { f32::MAX } else { g as f32 })
        .collect()
}

/// "No seed": a sample that never forms the lower envelope, and the result where none does.
pub const FAR: u64 = u64::MAX;

/// Work buffers of [`transform_1d`]: the envelope's parabola roots v and the left ends of
/// their intervals z as fractions num/den (den > 0), so no division is needed.
#[derive(Debug, Default, Clone)]
pub struct Envelope {
    v: Vec<usize>,
    z: Vec<(i64, i64)>,
}

impl Envelope {
    pub fn with_capacity(n: usize) -> Self {
        Self {
            v: Vec::with_capacity(n),
            z: Vec::with_capacity(n),
        }
    }
}

/// 1D squared distance transform of the sampled function `f` (integer squared distances,
/// [`FAR`] for none): d(q) = min_p (q − p)² + f(p), the lower envelope of parabolas
/// (Felzenszwalb & Huttenlocher). The intersection of the parabolas of p < q lies at
/// s = ((f(q) + q²) − (f(p) + p²)) / (2(q − p)); comparisons of such s against each
/// other and against q are made cross-multiplied, exactly in integers.
pub fn transform_1d(f: &[u64], d: &mut [u64], env: &mut Envelope) {
    let n = f.len().min(d.len());
    env.v.resize(n, 0);
    env.z.resize(n, (0, 1));
    let (v, z) = (&mut env.v[..n], &mut env.z[..n]);
    // k + 1 parabolas are on the envelope; parabola p is lifted to f(p) + p².
    let mut k: usize = 0;
    let mut any = false;
    for q in 0..n {
        if f[q] == FAR {
            continue;
        }
        let hq = f[q] as i64 + (q * q) as i64;
        if !any {
            any = true;
            v[0] = q;
            z[0] = (i64::MIN, 1);
            continue;
        }
        // Pop the parabolas the new one hides; z[k] is the left end of parabola k's
        // interval (z[0] = −∞ is never passed).
        let mut s;
        loop {
            let p = v[k];
            let hp = f[p] as i64 + (p * p) as i64;
            s = (hq - hp, 2 * (q - p) as i64);
            let (zn, zd) = z[k];
            if k > 0 && s.0 * zd <= zn * s.1 {
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k] = q;
        z[k] = s;
    }
    if !any {
        d[..n].iter_mut().for_each(|x| *x = FAR);
        return;
    }
    let mut j = 0usize;
    for (q, dq) in d[..n].iter_mut().enumerate() {
        while j < k && z[j + 1].0 < q as i64 * z[j + 1].1 {
            j += 1;
        }
        let p = v[j];
        let dx = q.abs_diff(p) as u64;
        *dq = dx * dx + f[p];
    }
}

impl DistanceField {
    /// Bring the field up to date after seeds were added inside the cells `window`
    /// (`[x0, y0, x1, y1]`, inclusive): a seed changes the clamped distance only of
    /// cells less than `clamp` away, so the distances inside the window grown by the
    /// clamp are recomputed from the seeds of the window grown by twice the clamp (every
    /// seed that can be nearest to one of those cells). Exactly the values a full
    /// [`DistanceField::from_seeds`] gives, at the cost of the window. Returns the window
    /// of cells whose values were recomputed.
    pub fn add_seeds(&mut self, seed: &[bool], window: [usize; 4]) -> Option<[usize; 4]> {
        let (nx, ny) = (self.nx, self.ny);
        if nx == 0 || ny == 0 || seed.len() != nx * ny {
            return None;
        }
        let reach = (self.clamp as f64 / self.cell).ceil() as usize + 1;
        let grow = |w: [usize; 4], r: usize| {
            [
                w[0].saturating_sub(r),
                w[1].saturating_sub(r),
                (w[2] + r).min(nx - 1),
                (w[3] + r).min(ny - 1),
            ]
        };
        let clip = [
            window[0].min(nx - 1),
            window[1].min(ny - 1),
            window[2].min(nx - 1),
            window[3].min(ny - 1),
        ];
        let out = grow(clip, reach);
        let src = grow(clip, 2 * reach);
        let (w, h) = (src[2] - src[0] + 1, src[3] - src[1] + 1);
        let mut local = vec![false; w * h];
        for y in 0..h {
            let row = (src[1] + y) * nx + src[0];
            local[y * w..(y + 1) * w].copy_from_slice(&seed[row..row + w]);
        }
        let sq = distance_transform(w, h, &local);
        for y in out[1]..=out[3] {
            for x in out[0]..=out[2] {
                let d2 = sq[(y - src[1]) * w + (x - src[0])];
                self.values[y * nx + x] =
                    ((d2 as f64).sqrt() * self.cell).min(self.clamp as f64) as f32;
            }
        }
        Some(out)
    }
}
