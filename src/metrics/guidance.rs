//! The paper's claims about the formation size and the UGV as numbers (Section IV-B,
//! Fig. 9): how much the actual formation size fluctuates about the ideal, how much the
//! UGV steers and how much energy its wheels spend, how often it is inside the
//! formation's ground projection, and when the formation was acquired.

/// Largest slot error (m) at which the formation counts as acquired.
pub const ACQUIRED_ERROR_M: f64 = 0.5;

/// One UGV at one control tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UgvTick {
    pub position: [f64; 2],
    /// Front-wheel steering angle (rad).
    pub steering: f64,
    /// Total wheel force (N) and speed along the heading (m/s).
    pub force: f64,
    pub speed: f64,
}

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
    /// The UGVs, in id order.
    pub ugvs: &'a [UgvTick],
}

/// One UGV's running sums.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UgvGuidance {
    last_steering: Option<f64>,
    /// ∫|δ̇| dt: the total steering-angle change (rad).
    pub steering_effort: f64,
    /// ∫ max(0, F·v) dt (J).
    pub energy: f64,
    inside: usize,
    ticks: usize,
}

impl UgvGuidance {
    fn record(&mut self, u: &UgvTick, polygon: &[[f64; 2]], dt: f64, after: bool) {
        if let Some(last) = self.last_steering {
            self.steering_effort += (u.steering - last).abs();
        }
        self.last_steering = Some(u.steering);
        self.energy += (u.force * u.speed).max(0.0) * dt;
        if after {
            self.ticks += 1;
            self.inside += usize::from(inside(u.position, polygon));
        }
    }

    /// Share of the ticks after acquisition inside the formation's ground projection.
    pub fn inside_fraction(&self) -> f64 {
        match self.ticks {
            0 => 0.0,
            n => self.inside as f64 / n as f64,
        }
    }
}

/// Running sums of actual − ideal formation size.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SizeSums {
    n: usize,
    sum: f64,
    sq: f64,
}

impl SizeSums {
    fn add(&mut self, e: f64) {
        self.n += 1;
        self.sum += e;
        self.sq += e * e;
    }

    /// The standard deviation (0 over no tick).
    pub fn std(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let n = self.n as f64;
        let mean = self.sum / n;
        (self.sq / n - mean * mean).max(0.0).sqrt()
    }

    /// Ticks added.
    pub fn ticks(&self) -> usize {
        self.n
    }
}

/// The running sums.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GuidanceMetrics {
    /// Size error after the hold at the start.
    size: SizeSums,
    /// Size error in the tracking window (after the hold, once acquired).
    pub tracking_size: SizeSums,
    /// Largest slot error before the formation was acquired (m; the whole run when it
    /// never was).
    pub acquisition_max_error: f64,
    /// Each UGV's steering, energy and inside share, in id order.
    pub ugvs: Vec<UgvGuidance>,
    /// First time the largest slot error was at most [`ACQUIRED_ERROR_M`].
    pub acquired_at: Option<f64>,
}

impl GuidanceMetrics {
    pub fn record(&mut self, g: &GuidanceTick<'_>) {
        if self.acquired_at.is_none() {
            self.acquisition_max_error = self.acquisition_max_error.max(g.max_error);
            if g.max_error <= ACQUIRED_ERROR_M {
                self.acquired_at = Some(g.t);
            }
        }
        if g.after_acquisition && g.actual_size.is_finite() && g.ideal_size.is_finite() {
            let e = g.actual_size - g.ideal_size;
            self.size.add(e);
            if self.acquired_at.is_some() {
                self.tracking_size.add(e);
            }
        }
        if self.ugvs.len() < g.ugvs.len() {
            self.ugvs.resize(g.ugvs.len(), UgvGuidance::default());
        }
        for (m, u) in self.ugvs.iter_mut().zip(g.ugvs) {
            m.record(u, g.polygon, g.dt, g.after_acquisition);
        }
    }

    /// Standard deviation of actual − ideal formation size after acquisition (m).
    pub fn size_error_std(&self) -> f64 {
        self.size.std()
    }

    /// Whether the formation has been acquired.
    pub fn acquired(&self) -> bool {
        self.acquired_at.is_some()
    }

    /// Total steering effort of the UGVs (rad).
    pub fn steering_effort(&self) -> f64 {
        self.ugvs.iter().map(|u| u.steering_effort).sum()
    }

    /// Total wheel energy of the UGVs (J).
    pub fn energy(&self) -> f64 {
        self.ugvs.iter().map(|u| u.energy).sum()
    }

    /// The smallest share of the ticks after acquisition with a UGV inside the ground
    /// projection (the UGV least often inside).
    pub fn inside_fraction(&self) -> f64 {
        self.ugvs
            .iter()
            .map(UgvGuidance::inside_fraction)
            .reduce(f64::min)
            .unwrap_or(0.0)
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
