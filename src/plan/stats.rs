//! Path quality measures reported by `skyguide plan`: length, turning, clearance.

use crate::map::DistanceField;

/// Quality of a polyline path.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathStats {
    pub length_m: f64,
    pub waypoints: usize,
    /// Sum of the absolute heading changes at the waypoints, degrees.
    pub turning_deg: f64,
    /// Minimum of F_o sampled every quarter cell along the path (bilinear), metres.
    pub min_clearance_m: f64,
    /// Mean of the same samples (F_o is clamped at r_F, so this is too).
    pub mean_clearance_m: f64,
}

/// Measure a polyline against a distance field.
pub fn path_stats(points: &[[f64; 2]], f_o: &DistanceField) -> PathStats {
    let mut length = 0.0;
    let mut turning = 0.0;
    let mut min_c = f64::INFINITY;
    let mut sum_c = 0.0;
    let mut samples = 0usize;
    let step = f_o.cell * 0.25;
    for (k, w) in points.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let seg = (b[0] - a[0]).hypot(b[1] - a[1]);
        length += seg;
        let n = ((seg / step).ceil() as usize).max(1);
        for s in 0..n + usize::from(k + 2 == points.len()) {
            let t = s as f64 / n as f64;
            let c = f_o.sample([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            min_c = min_c.min(c);
            sum_c += c;
            samples += 1;
        }
    }
    for w in points.windows(3) {
        let h1 = (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]);
        let h2 = (w[2][1] - w[1][1]).atan2(w[2][0] - w[1][0]);
        let mut d = h2 - h1;
        while d > std::f64::consts::PI {
            d -= 2.0 * std::f64::consts::PI;
        }
        while d < -std::f64::consts::PI {
            d += 2.0 * std::f64::consts::PI;
        }
        turning += d.abs();
    }
    if samples == 0 {
        if let Some(p) = points.first() {
            min_c = f_o.sample(*p);
            sum_c = min_c;
            samples = 1;
        } else {
            min_c = 0.0;
            samples = 1;
        }
    }
    PathStats {
        length_m: length,
        waypoints: points.len(),
        turning_deg: turning.to_degrees(),
        min_clearance_m: min_c,
        mean_clearance_m: sum_c / samples as f64,
    }
}
