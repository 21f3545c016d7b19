//! The seeded random forest of a world's `obstacles.random`: uniform positions and sizes,
//! rejection around the start and the goal.

use super::{Obstacle, RandomForestSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Draw the seeded random forest: uniform positions and sizes, rejection around
/// start and goal. Deterministic for a given spec.
pub fn random_forest(
    r: &RandomForestSpec,
    size: (f64, f64),
    keep: [(f64, f64); 2],
) -> Vec<Obstacle> {
    let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
    let mut out = Vec::with_capacity(r.count);
    let mut attempts = 0usize;
    while out.len() < r.count && attempts < r.count.saturating_mul(100).max(100) {
        attempts += 1;
        let x = rng.random_range(0.0..=size.0);
        let y = rng.random_range(0.0..=size.1);
        let radius = rng.random_range(r.radius.0..=r.radius.1);
        let height = rng.random_range(r.height.0..=r.height.1);
        let clear = keep
            .iter()
            .all(|k| (x - k.0).hypot(y - k.1) - radius >= r.keep_clear);
        if clear {
            out.push(Obstacle::Cylinder {
                center: [x, y],
                radius,
                height,
            });
        }
    }
    out
}
