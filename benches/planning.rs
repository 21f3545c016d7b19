//! Table I: planning time of the proposed method, A* and Theta* on seeded random maps of
//! 400×200 … 800×400 m at 1 m cells, beside the paper's seconds.
//!
//! Criterion measures each (method, size); a summary table of medians over repeated
//! runs is printed at the end, with the time per cell to show the growth.

use criterion::{criterion_group, BenchmarkId, Criterion};
use skyguide::plan::{Method, Problem};
use skyguide::world::World;
use std::path::Path;
use std::time::Instant;

const SIZES: [(f64, f64); 5] = [
    (400.0, 200.0),
    (500.0, 250.0),
    (600.0, 300.0),
    (700.0, 350.0),
    (800.0, 400.0),
];
/// Table I of the paper (seconds): proposed, A*, Theta*.
const PAPER: [[f64; 3]; 5] = [
    [1.009, 0.987, 1.256],
    [1.071, 1.043, 1.468],
    [1.136, 1.097, 1.715],
    [1.305, 1.112, 1.935],
    [1.428, 1.235, 2.172],
];

/// The paper_random setting scaled to a map size (same obstacle density).
pub fn random_map(w: f64, h: f64) -> Problem {
    let src = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/paper_random.ron"),
    )
    .expect("worlds/paper_random.ron");
    let count = (140.0 * w * h / 80_000.0).round() as usize;
    let src = src
        .replace("size: (400.0, 200.0)", &format!("size: ({w:.1}, {h:.1})"))
        .replace("count: 140", &format!("count: {count}"))
        .replace(
            "start: (1.0, 50.0)",
            &format!("start: (1.0, {:.1})", h / 4.0),
        )
        .replace(
            "goal: (400.0, 150.0)",
            &format!("goal: ({w:.1}, {:.1})", 3.0 * h / 4.0),
        );
    let world = World::from_str(&src, Path::new("bench.ron")).expect("valid bench world");
    Problem::from_world(&world)
}

fn planning(c: &mut Criterion) {
    let mut g = c.benchmark_group("table_i");
    g.sample_size(20);
    for (w, h) in SIZES {
        let pb = random_map(w, h);
        for m in Method::ALL {
            g.bench_with_input(
                BenchmarkId::new(m.name(), format!("{w}x{h}")),
                &pb,
                |b, pb| b.iter(|| m.planner().plan(pb).expect("plan")),
            );
        }
    }
    g.finish();
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn table() {
    println!("\nTable I (medians of 15 runs, ms; paper in s on an i5-12th gen)");
    println!(
        "{:<9} {:>10} {:>10} {:>10} {:>10} | {:>8} {:>8} {:>8} | {:>9} {:>9}",
        "map",
        "map+F_o",
        "proposed",
        "astar",
        "theta*",
        "paper_p",
        "paper_a",
        "paper_t",
        "prop/A*",
        "ns/cell"
    );
    let mut per_cell = Vec::new();
    for (k, (w, h)) in SIZES.iter().enumerate() {
        let t0 = Instant::now();
        let pb = random_map(*w, *h);
        let build = t0.elapsed().as_secs_f64() * 1e3;
        let mut med = [0.0; 3];
        for (j, m) in Method::ALL.iter().enumerate() {
            let runs: Vec<f64> = (0..15)
                .map(|_| {
                    let t = Instant::now();
                    let _ = m.planner().plan(&pb).expect("plan");
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            med[j] = median(runs);
        }
        let cells = w * h;
        let ns = med[0] * 1e6 / cells;
        per_cell.push(ns);
        println!(
            "{:<9} {:>10.3} {:>10.3} {:>10.3} {:>10.3} | {:>8.3} {:>8.3} {:>8.3} | {:>9.2} {:>9.1}",
            format!("{w}x{h}"),
            build,
            med[0],
            med[1],
            med[2],
            PAPER[k][0],
            PAPER[k][1],
            PAPER[k][2],
            med[0] / med[1],
            ns
        );
    }
    if let (Some(first), Some(last)) = (per_cell.first(), per_cell.last()) {
        println!(
            "proposed time per cell, 800x400 / 400x200: {:.2} (<= 1 means no worse than linear)",
            last / first
        );
    }
}

criterion_group!(benches, planning);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    table();
}
