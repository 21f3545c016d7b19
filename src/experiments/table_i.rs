//! Table I: planning time of the proposed method, A* and Theta* on random maps of five
//! sizes, measured as the paper did: five maps per size, each method's median time on
//! each map, averaged over the maps.

use super::{median, ExperimentError};
use crate::plan::{Method, Problem};
use crate::world::{World, WorldError};
use std::path::Path;
use std::time::Instant;

/// Map sizes of Table I (m).
pub const TABLE_I_SIZES: [(f64, f64); 5] = [
    (400.0, 200.0),
    (500.0, 250.0),
    (600.0, 300.0),
    (700.0, 350.0),
    (800.0, 400.0),
];
/// Table I of the paper (s): proposed, A*, Theta*.
pub const PAPER_TABLE_I: [[f64; 3]; 5] = [
    [1.009, 0.987, 1.256],
    [1.071, 1.043, 1.468],
    [1.136, 1.097, 1.715],
    [1.305, 1.112, 1.935],
    [1.428, 1.235, 2.172],
];

/// The shipped paper_random setting, for Table I's maps.
const PAPER_RANDOM: &str = include_str!("../../worlds/paper_random.ron");

/// Random maps per size in Table I: the paper ran five simulations per map size and
/// averaged their times.
pub const TABLE_I_MAPS: u64 = 5;

/// The paper_random setting scaled to a `w` × `h` m map with the same obstacle density,
/// start and goal at a quarter and three quarters of the height (Table I's maps). `map`
/// (0 … [`TABLE_I_MAPS`] − 1) picks the obstacle seed: the shipped world's seed plus
/// `map`, so map 0 of 400×200 is paper_random.ron itself.
pub fn table_i_world(w: f64, h: f64, map: u64) -> Result<World, WorldError> {
    let count = (140.0 * w * h / 80_000.0).round() as usize;
    let src = PAPER_RANDOM
        .replace("size: (400.0, 200.0)", &format!("size: ({w:.1}, {h:.1})"))
        .replace("count: 140", &format!("count: {count}"))
        .replace("seed: 2025", &format!("seed: {}", 2025 + map))
        .replace(
            "start: (1.0, 50.0)",
            &format!("start: (1.0, {:.1})", h / 4.0),
        )
        .replace(
            "goal: (400.0, 150.0)",
            &format!("goal: ({w:.1}, {:.1})", 3.0 * h / 4.0),
        );
    World::from_str(&src, Path::new("table_i.ron"))
}

/// One map size of Table I.
#[derive(Debug, Clone, Copy)]
pub struct TableIRow {
    /// Mean over the maps of each method's median time (ms), in [`Method::ALL`] order.
    pub mean_ms: [f64; 3],
    /// Smallest and largest proposed/A* over the maps.
    pub ratio_range: (f64, f64),
    /// Mean over the maps of the cells each method explored.
    pub explored: [f64; 3],
    /// Mean time to rasterize a map and compute F_o (ms).
    pub build_ms: f64,
}

/// Measure one Table I size with `reps` timed repetitions per map: the methods
/// interleaved within each repetition after one untimed warm-up round, so that none of
/// them pays for cold caches and fresh pages alone.
pub fn table_i_row(w: f64, h: f64, reps: usize) -> Result<TableIRow, ExperimentError> {
    let maps = TABLE_I_MAPS as f64;
    let mut row = TableIRow {
        mean_ms: [0.0; 3],
        ratio_range: (f64::INFINITY, f64::NEG_INFINITY),
        explored: [0.0; 3],
        build_ms: 0.0,
    };
    for map in 0..TABLE_I_MAPS {
        let world = table_i_world(w, h, map)?;
        let t0 = Instant::now();
        let pb = Problem::from_world(&world);
        row.build_ms += t0.elapsed().as_secs_f64() * 1e3 / maps;
        let mut times: [Vec<f64>; 3] = Default::default();
        for rep in 0..=reps.max(1) {
            for (k, m) in Method::ALL.iter().enumerate() {
                let out = m.planner().plan(&pb)?;
                if rep == 0 {
                    // The untimed warm-up round; the explored cells are the same in every round.
                    if let Some(e) = row.explored.get_mut(k) {
                        *e += out.explored_count as f64 / maps;
                    }
                } else if let Some(v) = times.get_mut(k) {
                    v.push(out.total_time().as_secs_f64() * 1e3);
                }
            }
        }
        let ms = times.map(median);
        for (m, t) in row.mean_ms.iter_mut().zip(ms) {
            *m += t / maps;
        }
        let (lo, hi) = row.ratio_range;
        row.ratio_range = (lo.min(ms[0] / ms[1]), hi.max(ms[0] / ms[1]));
    }
    Ok(row)
}
