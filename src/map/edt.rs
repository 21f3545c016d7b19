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
        let x0 = u.floor() as usize;
        let y0 = v.floor() as usize;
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
/// over the columns, then one over the rows.
pub fn distance_transform(nx: usize, ny: usize, seed: &[bool]) -> Vec<f32> {
    const INF: f64 = 1e30;
    let n = nx * ny;
    let mut grid: Vec<f64> = (0..n)
        .map(|i| {
            if seed.get(i).copied().unwrap_or(false) {
                0.0
            } else {
                INF
            }
        })
        .collect();
    let len = nx.max(ny);
    let mut f = vec![0.0f64; len];
    let mut d = vec![0.0f64; len];
    let mut v = vec![0usize; len];
    let mut z = vec![0.0f64; len + 1];
    // Columns.
    for x in 0..nx {
        for y in 0..ny {
            f[y] = grid[y * nx + x];
        }
        transform_1d(&f[..ny], &mut d[..ny], &mut v, &mut z);
        for y in 0..ny {
            grid[y * nx + x] = d[y];
        }
    }
    // Rows.
    for y in 0..ny {
        let row = &mut grid[y * nx..(y + 1) * nx];
        f[..nx].copy_from_slice(row);
        transform_1d(&f[..nx], &mut d[..nx], &mut v, &mut z);
        row.copy_from_slice(&d[..nx]);
    }
    grid.into_iter()
        .map(|g| if g >= INF * 0.5 { f32::MAX } else { g as f32 })
        .collect()
}

/// 1D squared distance transform of sampled function `f` (lower envelope of parabolas).
/// Work buffers: `v` of `f.len()`, `z` of `f.len() + 1`.
pub fn transform_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    // Skip infinite samples as parabola roots: they never form the envelope.
    let mut k: isize = -1;
    for q in 0..n {
        if f[q] >= 1e29 {
            continue;
        }
        let fq = f[q] + (q * q) as f64;
        loop {
            if k < 0 {
                k = 0;
                v[0] = q;
                z[0] = f64::NEG_INFINITY;
                z[1] = f64::INFINITY;
                break;
            }
            let p = v[k as usize];
            let s = (fq - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k as usize] {
                k -= 1;
                continue;
            }
            k += 1;
            v[k as usize] = q;
            z[k as usize] = s;
            z[k as usize + 1] = f64::INFINITY;
            break;
        }
    }
    if k < 0 {
        d.iter_mut().for_each(|x| *x = 1e30);
        return;
    }
    let mut j = 0usize;
    for (q, dq) in d.iter_mut().enumerate() {
        while z[j + 1] < q as f64 {
            j += 1;
        }
        let p = v[j];
        let dx = q as f64 - p as f64;
        *dq = dx * dx + f[p];
    }
}
