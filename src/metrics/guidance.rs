//! The paper's claims about the formation size and the UGV as numbers (Section IV-B,
//! Fig. 9): how much the actual formation size fluctuates about the ideal, how much the
//! UGV steers and how much energy its wheels spend, how often it is inside the
//! formation's ground projection, and when the formation was acquired.

/// Largest slot error (m) at which the formation counts as acquired.
pub const ACQUIRED_ERROR_M: f64 = 0.5;

/// What one control tick adds.
#[derive(Debug, Clone, Copy)]
pub struct GuidanceTick<'a> {
    pub t: f64,
    /// The control period (s).
    pub dt: f64,
    pub after_acquisition: bool,
    /// Ideal F_r·r_max and actual formation size (m).
    pub ideal_size: f64,
    pub actual_size: f64,
    /// Largest slot error of the members (m).
    pub max_error: f64,
    /// The members' true positions in node order (the polygon's corners).
    pub polygon: &'a [[f64; 2]],
    /// The UGV: position, steering angle (rad), total wheel force (N) and speed (m/s).
    pub ugv: Option<([f64; 2], f64, f64, f64)>,
}

/// The running sums.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GuidanceMetrics {
    size_n: usize,
    size_sum: f64,
    size_sq: f64,
    last_steering: Option<f64>,
    /// ∫|δ̇| dt: the total steering-angle change (rad).
    pub steering_effort: f64,
    /// ∫ max(0, F·v) dt (J).
    pub energy: f64,
    inside: usize,
    ugv_ticks: usize,
    /// First time the largest slot error was at most [`ACQUIRED_ERROR_M`].
    pub acquired_at: Option<f64>,
}

impl GuidanceMetrics {
    pub fn record(&mut self, g: &GuidanceTick<'_>) {
        if self.acquired_at.is_none() && g.max_error <= ACQUIRED_ERROR_M {
            self.acquired_at = Some(g.t);
        }
        if g.after_acquisition && g.actual_size.is_finite() && g.ideal_size.is_finite() {
            let e = g.actual_size - g.ideal_size;
            self.size_n += 1;
            self.size_sum += e;
            self.size_sq += e * e;
        }
        if let Some((p, steering, force, speed)) = g.ugv {
            if let Some(last) = self.last_steering {
                self.steering_effort += (steering - last).abs();
            }
            self.last_steering = Some(steering);
            self.energy += (force * speed).max(0.0) * g.dt;
            if g.after_acquisition {
                self.ugv_ticks += 1;
                self.inside += usize::from(inside(p, g.polygon));
            }
        }
    }

    /// Standard deviation of actual − ideal formation size after acquisition (m).
    pub fn size_error_std(&self) -> f64 {
        if self.size_n == 0 {
            return 0.0;
        }
        let n = self.size_n as f64;
        let mean = self.size_sum / n;
        (self.size_sq / n - mean * mean).max(0.0).sqrt()
    }

    /// Share of the ticks after acquisition with the UGV inside the ground projection.
    pub fn inside_fraction(&self) -> f64 {
        match self.ugv_ticks {
            0 => 0.0,
            n => self.inside as f64 / n as f64,
        }
    }
}

/// `p` lies inside the polygon (even-odd rule; corners in order).
pub fn inside(p: [f64; 2], polygon: &[[f64; 2]]) -> bool {
    let mut odd = false;
    for (a, b) in polygon.iter().zip(polygon.iter().cycle().skip(1)) {
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                odd = !odd;
            }
        }
    }
    odd
}
