//! Min-snap fitting: 10, 60 and 200 pieces, unconstrained (block-Thomas solve) and with
//! corridor constraints (clarabel) on every piece or on a fifth of the pieces, plus the
//! whole optWP + genFormation of the proposed method on forest.ron.

use criterion::{criterion_group, BenchmarkId, Criterion};
use skyguide::experiments::median;
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::traj::{allocate_times, fit_proposed, solve, Limits, PointConstraint, SolveInput};
use skyguide::world::World;
use std::time::Instant;

const LIM: Limits = Limits {
    v: 3.5,
    a: 1.0,
    j: 0.8,
    s: 0.8,
};

/// A zig-zag of `pieces` pieces, 5–8 m each.
fn nodes(pieces: usize) -> Vec<[f64; 2]> {
    (0..=pieces)
        .map(|i| {
            [
                i as f64 * 6.0,
                if i % 2 == 0 {
                    0.0
                } else {
                    2.0 + (i % 3) as f64
                },
            ]
        })
        .collect()
}

/// Slab constraints (±1 m around the chord, 8 samples, 4 rows each) on every `every`-th piece.
fn slabs(n: &[[f64; 2]], every: usize) -> Vec<PointConstraint> {
    let mut out = Vec::new();
    for (i, w) in n.windows(2).enumerate().filter(|(i, _)| i % every == 0) {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        let l = dx.hypot(dy);
        let (t, nn) = ([dx / l, dy / l], [-dy / l, dx / l]);
        let dot = |u: [f64; 2], p: [f64; 2]| u[0] * p[0] + u[1] * p[1];
        for k in 1..=8 {
            let tau = k as f64 / 9.0;
            out.push(PointConstraint {
                piece: i,
                tau,
                a: nn,
                beta: dot(nn, w[0]) + 1.0,
            });
            out.push(PointConstraint {
                piece: i,
                tau,
                a: [-nn[0], -nn[1]],
                beta: -dot(nn, w[0]) + 1.0,
            });
            out.push(PointConstraint {
                piece: i,
                tau,
                a: t,
                beta: dot(t, w[0]) + l + 0.5,
            });
            out.push(PointConstraint {
                piece: i,
                tau,
                a: [-t[0], -t[1]],
                beta: -dot(t, w[0]) + 0.5,
            });
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("minsnap");
    g.sample_size(30);
    for pieces in [10usize, 60, 200] {
        let n = nodes(pieces);
        let times = allocate_times(&n, 0.0, &LIM, &[]);
        for (label, cons) in [
            ("free", Vec::new()),
            ("corridor_all", slabs(&n, 1)),
            ("corridor_fifth", slabs(&n, 5)),
        ] {
            g.bench_with_input(BenchmarkId::new(label, pieces), &cons, |b, cons| {
                b.iter(|| {
                    solve(&SolveInput {
                        nodes: &n,
                        times: &times,
                        start: [[0.0; 3]; 2],
                        constraints: cons,
                    })
                    .expect("solve")
                })
            });
        }
    }
    g.finish();
    // The whole fit of the proposed trajectory on forest.ron: simplification and corner
    // rounding of W_fin, gradient sampling, the speed profile, min-snap, the corridor
    // loop, local stretching and genFormation (target: 10 ms median).
    let world = World::load("forest.ron").expect("forest.ron");
    let s = MissionSetup::from_world(&world, &SetupOptions::default()).expect("plan and fit");
    let mut g = c.benchmark_group("fit");
    g.sample_size(30);
    for (name, w) in [("forest", &s), ("paper_iv_b", &setup_of("paper_iv_b.ron"))] {
        g.bench_function(BenchmarkId::new("proposed", name), |b| {
            b.iter(|| {
                fit_proposed(
                    &w.problem,
                    &w.world,
                    &w.output().waypoints,
                    &w.detail().corridor,
                )
                .expect("fit")
            })
        });
    }
    g.finish();
}

fn setup_of(name: &str) -> MissionSetup {
    let world = World::load(name).expect("world");
    MissionSetup::from_world(&world, &SetupOptions::default()).expect("plan and fit")
}

fn table() {
    println!("\nmin-snap solve, both axes, median of 31 runs (ms)");
    println!(
        "{:>7} {:>10} {:>14} {:>15}",
        "pieces", "free", "corridor_all", "corridor_fifth"
    );
    for pieces in [10usize, 60, 200] {
        let n = nodes(pieces);
        let times = allocate_times(&n, 0.0, &LIM, &[]);
        let mut row = Vec::new();
        for cons in [Vec::new(), slabs(&n, 1), slabs(&n, 5)] {
            row.push(median(
                (0..31)
                    .map(|_| {
                        let t = Instant::now();
                        let _ = solve(&SolveInput {
                            nodes: &n,
                            times: &times,
                            start: [[0.0; 3]; 2],
                            constraints: &cons,
                        })
                        .expect("solve");
                        t.elapsed().as_secs_f64() * 1e3
                    })
                    .collect(),
            ));
        }
        println!(
            "{:>7} {:>10.4} {:>14.3} {:>15.3}",
            pieces, row[0], row[1], row[2]
        );
    }
    let world = World::load("forest.ron").expect("forest.ron");
    let s = MissionSetup::from_world(&world, &SetupOptions::default()).expect("plan and fit");
    let fit_again = || {
        fit_proposed(
            &s.problem,
            &s.world,
            &s.output().waypoints,
            &s.detail().corridor,
        )
        .expect("fit")
    };
    let t = median(
        (0..11)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(fit_again());
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    );
    let fit = fit_again();
    println!(
        "forest.ron proposed optWP + genFormation: {t:.2} ms ({} pieces, {} corridor rounds, {} constrained pieces)",
        fit.stats.pieces, fit.fit.rounds, fit.fit.constrained_pieces
    );
}

criterion_group!(benches, bench);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    table();
}
