//! Gradient sampling of W_fin into fitting nodes (Section III-C): density
//! λ_i = min(s·ω / F_o(W(i)), 1) with ω = min_j F_o(W(j)), dense near obstacles and sparse
//! in the open; every waypoint of W_fin (its turns), the start and the goal are kept.

use crate::map::DistanceField;

/// Fitting nodes and their arclength along the path.
#[derive(Debug, Clone, PartialEq)]
pub struct Nodes {
    pub points: Vec<[f64; 2]>,
    pub s: Vec<f64>,
}

/// Walk the polyline one cell at a time, accumulating λ; emit a node whenever the sum
/// reaches 1, and at every polyline vertex.
pub fn gradient_sampling(path: &[[f64; 2]], f_o: &DistanceField, s_const: f64) -> Nodes {
    let step = f_o.cell;
    let mut walk: Vec<([f64; 2], f64, bool)> = Vec::new();
    let mut s_acc = 0.0;
    for (k, w) in path.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let l = (b[0] - a[0]).hypot(b[1] - a[1]);
        let n = ((l / step).ceil() as usize).max(1);
        for i in 0..n {
            let t = i as f64 / n as f64;
            walk.push((
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])],
                s_acc + t * l,
                i == 0,
            ));
        }
        s_acc += l;
        if k + 2 == path.len() {
            walk.push((b, s_acc, true));
        }
    }
    if walk.is_empty() {
        return Nodes {
            points: path.to_vec(),
            s: vec![0.0; path.len()],
        };
    }
    let clear: Vec<f64> = walk
        .iter()
        .map(|(p, _, _)| f_o.sample(*p).max(1e-6))
        .collect();
    let omega = clear.iter().copied().fold(f64::INFINITY, f64::min);
    let mut points = Vec::new();
    let mut s = Vec::new();
    let mut sum = 0.0;
    let last = walk.len() - 1;
    for (i, ((p, si, vertex), f)) in walk.iter().zip(&clear).enumerate() {
        sum += (s_const * omega / f).min(1.0);
        let keep = *vertex || i == last || sum >= 1.0;
        // A sampled node right before a vertex would only make a tiny piece.
        let near_vertex = walk
            .get(i + 1)
            .is_some_and(|n| n.2 && n.1 - si < 0.5 * step);
        if keep && !(near_vertex && !*vertex && i != last) {
            points.push(*p);
            s.push(*si);
            sum = 0.0;
        }
    }
    Nodes { points, s }
}
