//! Table I: planning time of the proposed method, A* and Theta* on seeded random maps of
//! 400×200 … 800×400 m at 1 m cells, beside the paper's seconds.
//!
//! Criterion measures each (method, size) on the first map of each size; the summary
//! table printed at the end follows the paper's protocol (`table_i_row`, which
//! `skyguide reproduce` uses too): per size, each method's median over repeated runs on
//! each of five seeded maps, averaged over the maps, with the range of proposed/A* over
//! the maps and the time per cell to show the growth.

use criterion::{criterion_group, BenchmarkId, Criterion};
use skyguide::plan::{Method, Problem};

use skyguide::experiments::table_i::{
    table_i_row, table_i_world, PAPER_TABLE_I as PAPER, TABLE_I_MAPS as MAPS,
    TABLE_I_SIZES as SIZES,
};

/// Map `map` of the paper_random setting scaled to a map size (same obstacle density).
pub fn random_map(w: f64, h: f64, map: u64) -> Problem {
    Problem::from_world(&table_i_world(w, h, map).expect("valid bench world"))
}

fn planning(c: &mut Criterion) {
    let mut g = c.benchmark_group("table_i");
    g.sample_size(20);
    for (w, h) in SIZES {
        let pb = random_map(w, h, 0);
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

fn table() {
    println!(
        "\nTable I (ms: per map the median of 15 runs, averaged over {MAPS} maps per size; paper in s on an i5-12th gen)"
    );
    println!(
        "{:<9} {:>10} {:>10} {:>10} {:>10} | {:>8} {:>8} {:>8} | {:>9} {:>11} {:>9}",
        "map",
        "map+F_o",
        "proposed",
        "astar",
        "theta*",
        "paper_p",
        "paper_a",
        "paper_t",
        "prop/A*",
        "per map",
        "ns/cell"
    );
    let mut per_cell = Vec::new();
    for (k, (w, h)) in SIZES.iter().enumerate() {
        let row = table_i_row(*w, *h, 15).expect("Table I row");
        let [p, a, t] = row.mean_ms;
        let (lo, hi) = row.ratio_range;
        let ns = p * 1e6 / (w * h);
        per_cell.push(ns);
        println!(
            "{:<9} {:>10.3} {:>10.3} {:>10.3} {:>10.3} | {:>8.3} {:>8.3} {:>8.3} | {:>9.2} {:>11} {:>9.1}",
            format!("{w}x{h}"),
            row.build_ms,
            p,
            a,
            t,
            PAPER[k][0],
            PAPER[k][1],
            PAPER[k][2],
            p / a,
            format!("{lo:.2}-{hi:.2}"),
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
