//! Degree-7 pieces on a normalised time τ ∈ [0, 1] and the [`Trajectory`] built from them.

/// Number of coefficients of a degree-7 polynomial.
pub const N_COEF: usize = 8;

/// One piece: duration T and, per axis, p(τ) = Σ c_k τ^k with τ = (t − t0)/T.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    pub t0: f64,
    pub duration: f64,
    pub coef: [[f64; N_COEF]; 2],
}

impl Piece {
    /// d-th derivative (in t) of axis `axis` at local τ.
    #[inline]
    pub fn derivative(&self, axis: usize, tau: f64, d: usize) -> f64 {
        let c = &self.coef[axis];
        let mut acc = 0.0;
        // Horner on the d-th derivative's coefficients k!/(k−d)!·c_k.
        for k in (d..N_COEF).rev() {
            acc = acc * tau + falling(k, d) * c[k];
        }
        acc / self.duration.powi(d as i32)
    }
}

/// k!/(k−d)!.
#[inline]
pub fn falling(k: usize, d: usize) -> f64 {
    (0..d).map(|i| (k - i) as f64).product()
}

/// Step of [`Trajectory::arc_length`] and [`Trajectory::time_to_cover`] (s).
const ARC_DT: f64 = 0.1;

/// Most points of any sampling of a trajectory (`Trajectory::sample_times` widens the step
/// beyond it), so that stats, CSVs and views stay bounded for any duration.
pub const MAX_SAMPLES: usize = 200_000;

/// A piecewise degree-7 trajectory in the plane, T_r(t).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub pieces: Vec<Piece>,
    /// Heading used while the trajectory is at rest: the start direction in the first
    /// half, the arrival direction in the second.
    pub rest_heading: f64,
    pub end_heading: f64,
    /// Speed below which [`Trajectory::heading`] holds the last heading (m/s): the
    /// controllers' [`HEADING_SPEED`](skyguide_controllers::HEADING_SPEED), or half of
    /// v_max when that is lower ([`heading_speed`]), so that a slow plan has a heading.
    pub heading_speed: f64,
}

/// The speed below which a trajectory within `v_max` holds its heading: the controllers'
/// [`HEADING_SPEED`](skyguide_controllers::HEADING_SPEED), at most half of v_max. At the
/// paper's IV-B limits (0.25 m/s) a fixed 0.3 m/s left T_r without a heading: the
/// formation kept its start heading for half the mission, then turned to the arrival
/// heading in one go, 127° at the turn-rate limit, and RGC lost the formation.
pub fn heading_speed(v_max: f64) -> f64 {
    skyguide_controllers::HEADING_SPEED.min(0.5 * v_max)
}

impl Trajectory {
    pub fn duration(&self) -> f64 {
        self.pieces.last().map_or(0.0, |p| p.t0 + p.duration)
    }

    /// Piece index and local τ for time t (clamped to [0, duration]).
    #[inline]
    pub fn locate(&self, t: f64) -> (usize, f64) {
        if self.pieces.is_empty() {
            return (0, 0.0);
        }
        let t = if t.is_finite() {
            t.clamp(0.0, self.duration())
        } else {
            0.0
        };
        let i = self
            .pieces
            .partition_point(|p| p.t0 + p.duration < t)
            .min(self.pieces.len() - 1);
        let p = &self.pieces[i];
        (i, ((t - p.t0) / p.duration).clamp(0.0, 1.0))
    }

    /// d-th derivative at time t: 0 position, 1 velocity, ... 4 snap.
    pub fn derivative(&self, t: f64, d: usize) -> [f64; 2] {
        let (i, tau) = self.locate(t);
        match self.pieces.get(i) {
            Some(p) => [p.derivative(0, tau, d), p.derivative(1, tau, d)],
            None => [0.0, 0.0],
        }
    }

    pub fn position(&self, t: f64) -> [f64; 2] {
        self.derivative(t, 0)
    }
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        self.derivative(t, 1)
    }
    pub fn acceleration(&self, t: f64) -> [f64; 2] {
        self.derivative(t, 2)
    }
    pub fn jerk(&self, t: f64) -> [f64; 2] {
        self.derivative(t, 3)
    }
    pub fn snap(&self, t: f64) -> [f64; 2] {
        self.derivative(t, 4)
    }

    /// Heading ψ(t) = atan2(v_y, v_x) while the speed is at least `heading_speed`; below it the heading of the
    /// last faster instant is held (the first one at the very start), so that slowing
    /// down, stopping or a tiny reversal of the velocity never flips the formation.
    pub fn heading(&self, t: f64) -> f64 {
        let v0 = self.heading_speed;
        let at = |t: f64| {
            let v = self.velocity(t);
            (v[0].hypot(v[1]) >= v0).then(|| v[1].atan2(v[0]))
        };
        if let Some(h) = at(t) {
            return h;
        }
        let d = self.duration();
        let step = 0.1;
        let mut s = t.min(d);
        while s > 0.0 {
            s -= step;
            if let Some(h) = at(s.max(0.0)) {
                return h;
            }
        }
        let mut s = t.max(0.0);
        while s < d {
            s += step;
            if let Some(h) = at(s.min(d)) {
                return h;
            }
        }
        if t < 0.5 * d {
            self.rest_heading
        } else {
            self.end_heading
        }
    }

    /// Largest jump of each derivative 0..=6 across interior nodes (the continuity
    /// actually achieved), relative to the size of the numbers that evaluate it at the
    /// end of the piece before the node: Σ_k k!/(k−d)!·max(|c_k|, |c_0|)/T^d (at least
    /// 1). Both sides share the node's derivatives by construction, so what is left is
    /// rounding: of the node positions (|c_0|, tens of metres) through the Hermite
    /// inverse into every c_k, amplified by 1/T^d on a short piece. A jump of a few ε
    /// (≈1e-15) is rounding; a real discontinuity is orders of magnitude above it.
    pub fn continuity_jumps(&self) -> [f64; 7] {
        let mut out = [0.0; 7];
        for w in self.pieces.windows(2) {
            for (d, o) in out.iter_mut().enumerate() {
                for axis in 0..2 {
                    let a = w[0].derivative(axis, 1.0, d);
                    let b = w[1].derivative(axis, 0.0, d);
                    let c = &w[0].coef[axis];
                    let terms: f64 = (d..N_COEF)
                        .map(|k| falling(k, d) * c[k].abs().max(c[0].abs()))
                        .sum::<f64>()
                        / w[0].duration.powi(d as i32);
                    let scale = terms.max(a.abs()).max(b.abs()).max(1.0);
                    *o = f64::max(*o, (a - b).abs() / scale);
                }
            }
        }
        out
    }

    /// Path length from time `a` to `b` (points 0.1 s apart).
    pub fn arc_length(&self, a: f64, b: f64) -> f64 {
        let n = (((b - a) / ARC_DT).ceil().max(1.0) as usize).min(MAX_SAMPLES);
        let mut prev = self.position(a);
        let mut len = 0.0;
        for k in 1..=n {
            let p = self.position(a + (b - a) * k as f64 / n as f64);
            len += (p[0] - prev[0]).hypot(p[1] - prev[1]);
            prev = p;
        }
        len
    }

    /// The time at which the path from time `a` on has covered `l` metres (points 0.1 s
    /// apart, interpolated; the end time if it never does).
    pub fn time_to_cover(&self, a: f64, l: f64) -> f64 {
        let end = self.duration();
        let mut prev = self.position(a);
        let (mut t, mut len) = (a, 0.0);
        while t < end {
            let next = (t + ARC_DT).min(end);
            let p = self.position(next);
            let step = (p[0] - prev[0]).hypot(p[1] - prev[1]);
            if len + step >= l && step > 0.0 {
                return t + (next - t) * (l - len) / step;
            }
            (t, len, prev) = (next, len + step, p);
        }
        end
    }

    /// Sample times every `dt` from 0 to the duration (end included).
    pub fn sample_times(&self, dt: f64) -> Vec<f64> {
        let d = self.duration();
        let dt = dt.max(d / MAX_SAMPLES as f64);
        if !(dt.is_finite() && dt > 0.0) {
            return vec![0.0];
        }
        let n = ((d / dt).ceil() as usize).clamp(1, MAX_SAMPLES);
        (0..=n).map(|k| (k as f64 * dt).min(d)).collect()
    }
}
