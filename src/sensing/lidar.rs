//! A scanning range sensor: rings of rays evenly spaced over 360° at given elevations,
//! stabilised in roll and pitch (the rings stay level whatever the UAV's attitude), with
//! Gaussian range noise and random dropouts. The ray cast itself is a closure, so the
//! sensor model does not depend on the physics engine (`sim::physics` casts against the
//! rapier colliders).

use crate::world::SensingSpec;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// One ray of a scan: where it ended and whether it hit something there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// The measured hit point; without a return, the point at full range (or where a
    /// downward ray meets the ground).
    pub end: [f64; 3],
    /// An obstacle return: something was hit at `end` (with the range noise).
    pub hit: bool,
}

/// One scan of one sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// Index of the UAV that carries the sensor (its `UavId`).
    pub uav: u32,
    pub origin: [f64; 3],
    pub rays: Vec<Ray>,
}

/// The ray pattern and noise of one sensor, with its own random stream.
#[derive(Debug, Clone)]
pub struct Lidar {
    /// Unit directions in the world frame.
    directions: Vec<[f64; 3]>,
    range: f64,
    noise: Option<Normal<f64>>,
    dropout: f64,
    rng: ChaCha8Rng,
}

impl Lidar {
    /// The sensor of the world's `sensing` section; `seed` picks its noise stream.
    pub fn new(spec: &SensingSpec, seed: u64) -> Self {
        let mut directions = Vec::with_capacity(spec.rays * spec.elevations_deg.len());
        for &e in &spec.elevations_deg {
            let (se, ce) = e.to_radians().sin_cos();
            for k in 0..spec.rays {
                let a = std::f64::consts::TAU * k as f64 / spec.rays as f64;
                let (sa, ca) = a.sin_cos();
                directions.push([ce * ca, ce * sa, se]);
            }
        }
        Self {
            directions,
            range: spec.range,
            noise: (spec.range_noise > 0.0)
                .then(|| Normal::new(0.0, spec.range_noise).ok())
                .flatten(),
            dropout: spec.dropout,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// Largest range (m).
    pub fn range(&self) -> f64 {
        self.range
    }

    /// Rays per scan.
    pub fn rays(&self) -> usize {
        self.directions.len()
    }

    /// One scan from `origin`: `cast(origin, direction, max_range)` gives the distance to
    /// the first obstacle along the ray, if any within range. Each ray then drops out
    /// with the dropout probability; a return gets the range noise (clamped to
    /// [0, range]). The random draws are made for every ray in a fixed order, so a scan
    /// depends only on the seed and on what the rays hit.
    pub fn scan(
        &mut self,
        uav: u32,
        origin: [f64; 3],
        mut cast: impl FnMut([f64; 3], [f64; 3], f64) -> Option<f64>,
    ) -> Scan {
        let mut rays = Vec::with_capacity(self.directions.len());
        for d in &self.directions {
            let dropped = self.rng.random::<f64>() < self.dropout;
            let noise = self.noise.map_or(0.0, |n| n.sample(&mut self.rng));
            // A ray pointing down ends on the ground (z = 0): no obstacle there.
            let ground = if d[2] < 0.0 {
                (origin[2] / -d[2]).max(0.0)
            } else {
                f64::INFINITY
            };
            let reach = self.range.min(ground);
            let hit = cast(origin, *d, reach)
                .filter(|r| r.is_finite() && *r <= reach && !dropped)
                .map(|r| (r + noise).clamp(0.0, reach));
            let r = hit.unwrap_or(reach);
            rays.push(Ray {
                end: [
                    origin[0] + r * d[0],
                    origin[1] + r * d[1],
                    origin[2] + r * d[2],
                ],
                hit: hit.is_some(),
            });
        }
        Scan { uav, origin, rays }
    }
}
