//! Monte-Carlo disturbances: per-UAV mass and inertia factors (model mismatch for the
//! flight controller) and a gusty wind acting on the UAVs as a horizontal drag force.

use crate::world::WindSpec;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Mass (and inertia) factor of each of `n` UAVs, uniform in [1 − p, 1 + p], seeded.
pub fn mass_factors(p: f64, n: usize, seed: u64) -> Vec<f64> {
    if !(p.is_finite() && p > 0.0) {
        return vec![1.0; n];
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6d61_7373);
    (0..n).map(|_| 1.0 + rng.random_range(-p..=p)).collect()
}

/// Wind w(t) = mean + g(t); g follows an Ornstein–Uhlenbeck process per axis,
/// g_{k+1} = a·g_k + σ·√(1 − a²)·ξ_k with a = e^{−Δt/τ}, so its stationary standard
/// deviation is σ at any step size. It starts in its stationary distribution.
#[derive(Debug, Clone)]
pub struct Wind {
    mean: [f64; 2],
    std: f64,
    tau: f64,
    drag: f64,
    gust: [f64; 2],
    rng: ChaCha8Rng,
}

impl Wind {
    pub fn new(spec: &WindSpec, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0077_696e_6400);
        let mut draw = || -> f64 { StandardNormal.sample(&mut rng) };
        let gust = [spec.gust_std * draw(), spec.gust_std * draw()];
        Self {
            mean: [spec.mean.0, spec.mean.1],
            std: spec.gust_std,
            tau: spec.gust_tau,
            drag: spec.drag,
            gust,
            rng,
        }
    }

    /// Advance the gusts by `dt`.
    pub fn step(&mut self, dt: f64) {
        let a = (-dt / self.tau).exp();
        let b = self.std * (1.0 - a * a).max(0.0).sqrt();
        for g in &mut self.gust {
            let xi: f64 = StandardNormal.sample(&mut self.rng);
            *g = a * *g + b * xi;
        }
    }

    /// Current wind velocity (m/s).
    pub fn velocity(&self) -> [f64; 2] {
        [self.mean[0] + self.gust[0], self.mean[1] + self.gust[1]]
    }

    /// Horizontal force on a UAV moving at horizontal velocity `v`: drag·(w − v).
    pub fn force(&self, v: [f64; 2]) -> [f64; 2] {
        let w = self.velocity();
        [self.drag * (w[0] - v[0]), self.drag * (w[1] - v[1])]
    }
}
