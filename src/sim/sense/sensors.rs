//! Position sensor interference (Section IV-B): p_M = p_0 + N(0, σ_s²) + R(t),
//! R(t) = β·R(t−1) + ε_t, ε_t ~ N(0, σ_ε²), per UAV and axis, from a seeded RNG; and the
//! optional velocity-aided position filter between the sensor and the formation law; and
//! the sensing component that reads them into the state.

use crate::sim::core::State;
use crate::sim::core::Stop;
use crate::sim::core::{Component, Rate};
use crate::world::SensorSpec;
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

/// Velocity-aided position filter: x̂ ← x̂ + v·Δt + (Δt/τ)·(p_M − x̂ − v·Δt), a first-order
/// complementary filter that trusts the (exact) velocity the flight controller also uses at
/// high frequency and the noisy position at low frequency. τ = 0 passes measurements through.
#[derive(Debug, Clone)]
pub struct PositionFilter {
    tau: f64,
    estimate: Vec<[f64; 2]>,
    started: bool,
}

impl PositionFilter {
    pub fn new(n: usize, tau: f64) -> Self {
        Self {
            tau,
            estimate: vec![[0.0; 2]; n],
            started: false,
        }
    }

    /// Whether the filter does anything (τ > 0).
    pub fn active(&self) -> bool {
        self.tau > 0.0
    }

    /// Fuse one reading (`measured`, in place) with the velocities over `dt` since the last.
    pub fn update(&mut self, measured: &mut [[f64; 2]], velocity: &[[f64; 2]], dt: f64) {
        if !self.active() {
            return;
        }
        let gain = (dt / self.tau).min(1.0);
        for ((m, e), v) in measured.iter_mut().zip(&mut self.estimate).zip(velocity) {
            for k in 0..2 {
                e[k] = if self.started {
                    let predicted = e[k] + v[k] * dt;
                    predicted + gain * (m[k] - predicted)
                } else {
                    m[k]
                };
                m[k] = e[k];
            }
        }
        self.started = true;
    }
}

/// The sensing component: every UAV's horizontal position read through
/// [`PositionSensors`] and, when τ > 0, the [`PositionFilter`], into `Uav::measured`.
pub struct Sensing {
    sensors: PositionSensors,
    filter: PositionFilter,
    rate: Rate,
    /// Time between readings (s).
    period: f64,
    truth: Vec<[f64; 2]>,
    velocity: Vec<[f64; 2]>,
    reading: Vec<[f64; 2]>,
}

impl Sensing {
    /// The world's `sensors` section for `n` UAVs, read at `rate` (ticks of `dt`).
    pub fn new(spec: &SensorSpec, n: usize, seed: u64, rate: Rate, dt: f64) -> Self {
        Self {
            sensors: PositionSensors::new(n, spec.sigma_s, spec.sigma_eps2, spec.beta, seed),
            filter: PositionFilter::new(n, spec.filter_tau_s),
            rate,
            period: rate.ticks() as f64 * dt,
            truth: vec![[0.0; 2]; n],
            velocity: vec![[0.0; 2]; n],
            reading: vec![[0.0; 2]; n],
        }
    }
}

impl Component for Sensing {
    fn name(&self) -> &str {
        "position sensors"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        self.truth.clear();
        self.truth.extend(state.uavs.values().map(|u| u.position()));
        self.reading.resize(self.truth.len(), [0.0; 2]);
        self.sensors.measure(&self.truth, &mut self.reading);
        // A UAV whose sensor has dropped out reads nothing: it dead-reckons its last
        // estimate with its IMU velocity (the noise streams still advance, so the other
        // UAVs' readings do not depend on the fault).
        for (r, u) in self.reading.iter_mut().zip(state.uavs.values()) {
            if u.sensor_dropout {
                let v = u.velocity();
                *r = [
                    u.measured[0] + v[0] * self.period,
                    u.measured[1] + v[1] * self.period,
                ];
            }
        }
        if self.filter.active() {
            self.velocity.clear();
            self.velocity
                .extend(state.uavs.values().map(|u| u.velocity()));
            self.filter
                .update(&mut self.reading, &self.velocity, self.period);
        }
        // A silent UAV's last broadcast is all the others have of it.
        for (u, m) in state.uavs.values_mut().zip(&self.reading) {
            if u.broadcasting {
                u.measured = *m;
                u.measured_altitude = u.body.position.z;
            }
        }
        Ok(())
    }
}
