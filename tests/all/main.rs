//! The integration test binary (one binary with modules links faster than many).

mod cli;
mod components;
mod controllers;
mod convoy;
mod faults;
mod guidance;
mod layout;
mod log;
mod map;
mod montecarlo;
mod planning;
mod reconfigure;
mod scheduler;
mod sensing;
mod shapes;
mod sim;
mod traj;
mod tune;
mod world;

use std::path::PathBuf;

/// Path of a shipped world file.
pub fn world_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("worlds")
        .join(name)
}

/// narrow_gap.ron with its gap narrowed from 14 m to 9 m: at its centre F_o = 4.5 m,
/// d_min 4 m, so plain A* still passes it, but no formation fits it even at its
/// smallest scale.
pub fn tight_gap_source() -> String {
    std::fs::read_to_string(world_path("narrow_gap.ron"))
        .unwrap()
        .replace(
            "(x: 100.0, y: 21.5, half_x: 2.0, half_y: 21.5",
            "(x: 100.0, y: 22.75, half_x: 2.0, half_y: 22.75",
        )
        .replace(
            "(x: 100.0, y: 78.5, half_x: 2.0, half_y: 21.5",
            "(x: 100.0, y: 77.25, half_x: 2.0, half_y: 22.75",
        )
}

/// A property test's configuration: `cases` cases drawn from a fixed seed, so that CI
/// runs the same cases every time (failures found while exploring with another seed,
/// `PROPTEST_RNG_SEED=...`, are kept in `tests/proptest-regressions/` and run first).
pub fn seeded_cases(cases: u32) -> proptest::test_runner::Config {
    let seed = std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_261_223);
    proptest::test_runner::Config {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..proptest::test_runner::Config::default()
    }
}
