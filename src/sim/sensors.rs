//! Position sensor interference (Section IV-B): p_M = p_0 + N(0, σ_s²) + R(t),
//! R(t) = β·R(t−1) + ε_t, ε_t ~ N(0, σ_ε²), per UAV and axis, from a seeded RNG.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The noisy horizontal position sensors of all UAVs.
#[derive(Debug, Clone)]
pub struct PositionSensors {
    rng: ChaCha8Rng,
    white: Option<Normal<f64>>,
    innovation: Option<Normal<f64>>,
    beta: f64,
    /// R(t) per UAV and axis.
    drift: Vec<[f64; 2]>,
}

impl PositionSensors {
    /// σ_s, σ_ε² and β as in the world file; zero deviations give an exact sensor.
    pub fn new(n: usize, sigma_s: f64, sigma_eps2: f64, beta: f64, seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            white: Normal::new(0.0, sigma_s).ok().filter(|_| sigma_s > 0.0),
            innovation: Normal::new(0.0, sigma_eps2.sqrt())
                .ok()
                .filter(|_| sigma_eps2 > 0.0),
            beta,
            drift: vec![[0.0; 2]; n],
        }
    }

    /// One reading of every UAV from the true positions (advances R(t) once).
    pub fn measure(&mut self, truth: &[[f64; 2]], out: &mut [[f64; 2]]) {
        for ((t, o), r) in truth.iter().zip(out.iter_mut()).zip(self.drift.iter_mut()) {
            for k in 0..2 {
                let eps = self.innovation.map_or(0.0, |d| d.sample(&mut self.rng));
                r[k] = self.beta * r[k] + eps;
                let w = self.white.map_or(0.0, |d| d.sample(&mut self.rng));
                o[k] = t[k] + w + r[k];
            }
        }
    }
}
