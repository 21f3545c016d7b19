//! optRecon: reconnection of the A* waypoints by line of sight restricted to the
//! explored region M_k and to cells with F_o ≥ d_min (Section III-B, steps 2–4).

use super::lines::bresenham;
use crate::map::DistanceField;

/// Drop the cells of a dense 8-connected path that lie on a straight run, keeping the
/// start, the goal and every cell where the step direction changes (the sparse W_ini).
pub fn turning_points(path: &[usize], nx: usize) -> Vec<usize> {
    if path.len() <= 2 {
        return path.to_vec();
    }
    let dir = |a: usize, b: usize| {
        (
            (b % nx) as isize - (a % nx) as isize,
            (b / nx) as isize - (a / nx) as isize,
        )
    };
    let mut out = vec![path[0]];
    for w in path.windows(3) {
        if dir(w[0], w[1]) != dir(w[1], w[2]) {
            out.push(w[1]);
        }
    }
    out.push(path[path.len() - 1]);
    out
}

/// Fraction of explored cells in the (2w+1)² window around cell `c` (clipped to the map).
pub fn explored_ratio(explored: &[bool], nx: usize, ny: usize, c: usize, w: usize) -> f64 {
    let (cx, cy) = (c % nx, c / nx);
    let (x0, x1) = (cx.saturating_sub(w), (cx + w).min(nx - 1));
    let (y0, y1) = (cy.saturating_sub(w), (cy + w).min(ny - 1));
    let mut seen = 0usize;
    for y in y0..=y1 {
        seen += explored[y * nx + x0..=y * nx + x1]
            .iter()
            .filter(|&&e| e)
            .count();
    }
    seen as f64 / ((x1 - x0 + 1) * (y1 - y0 + 1)) as f64
}

/// Parameters of the reconnection.
#[derive(Debug, Clone, Copy)]
pub struct ReconParams {
    pub d_min: f64,
    pub explored_ratio: f64,
    pub window: usize,
    /// Scan the whole skippable run (the paper's greedy farthest visible waypoint)
    /// instead of stopping after [`MAX_MISSES`] blocked candidates.
    pub full_scan: bool,
}

/// How many consecutive blocked candidates end the forward scan from one waypoint.
const MAX_MISSES: usize = 6;

/// W_opt = optRecon(M_k, W_ini, F_o): a waypoint whose window is explored at least to the
/// threshold may be skipped; from each kept waypoint P_i the scan moves forward over the
/// skippable run and keeps the farthest P_j whose Bresenham line is visible (every cell
/// explored and F_o ≥ d_min). Start and goal are always kept.
pub fn opt_recon(
    w_ini: &[usize],
    explored: &[bool],
    f_o: &DistanceField,
    p: ReconParams,
) -> Vec<usize> {
    let (nx, ny) = (f_o.nx, f_o.ny);
    if w_ini.len() <= 2 {
        return w_ini.to_vec();
    }
    let flagged: Vec<bool> = w_ini
        .iter()
        .map(|&c| explored_ratio(explored, nx, ny, c, p.window) >= p.explored_ratio)
        .collect();
    let d_min = p.d_min as f32;
    let visible = |a: usize, b: usize| {
        bresenham((a % nx, a / nx), (b % nx, b / nx), |c| {
            let i = c.1 * nx + c.0;
            explored.get(i).copied().unwrap_or(false)
                && f_o.values.get(i).is_some_and(|&f| f >= d_min)
        })
    };
    let last = w_ini.len() - 1;
    let mut out = vec![w_ini[0]];
    let mut i = 0usize;
    while i < last {
        let mut best = i + 1;
        let mut misses = 0usize;
        let mut j = i + 2;
        // Waypoints strictly between i and j are skipped: they must all be flagged.
        while j <= last && flagged[j - 1] {
            if visible(w_ini[i], w_ini[j]) {
                best = j;
                misses = 0;
            } else {
                misses += 1;
                if misses >= MAX_MISSES && !p.full_scan {
                    break;
                }
            }
            j += 1;
        }
        out.push(w_ini[best]);
        i = best;
    }
    out
}
