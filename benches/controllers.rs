//! Table II: total controller time over a D = 100 s scenario at Δt = 0.02 s (5000 steps)
//! for FM, DF and DFM with n = 3, 5, 7 followers, RGC and APF in the same run, beside
//! the paper's milliseconds; and one RGC step (eq. (15)) for 5, 20 and 50 followers
//! (issue 27: ≤ 50 µs at 50).

use criterion::{criterion_group, BenchmarkId, Criterion};
use skyguide::experiments::median;
use skyguide::experiments::table_ii::{
    table_ii_controller_ms, table_ii_start, PAPER_TABLE_II_APF as PAPER_APF,
    PAPER_TABLE_II_RGC as PAPER_RGC, TABLE_II_DT as DT, TABLE_II_STEPS as STEPS,
};
use skyguide_controllers::apf::{Apf, ApfGains};
use skyguide_controllers::barrier::Barrier;
use skyguide_controllers::graph::Formation;
use skyguide_controllers::kinematic::{run, Scenario, Trace};
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::shapes::Shape;
use skyguide_controllers::{FormationLaw, FormationRef, V2};
use std::time::Instant;

/// The whole Table II scenario with `law` from the fixed chaotic start.
fn fly<L: FormationLaw>(law: &mut L, f: &Formation, sc: Scenario) -> Trace {
    run(
        law,
        f,
        &table_ii_start(f),
        |t| sc.reference(t),
        DT,
        STEPS,
        false,
    )
    .expect("run")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("table_ii");
    g.sample_size(20);
    for sc in Scenario::ALL {
        for n in [3usize, 5, 7] {
            let f = Formation::regular_polygon(n, 2.0).expect("formation");
            g.bench_with_input(
                BenchmarkId::new(format!("rgc_{}", sc.name()), n),
                &f,
                |b, f| {
                    b.iter(|| {
                        let mut rgc =
                            Rgc::new(f.clone(), RgcGains::default(), RgcForm::Pseudoinverse)
                                .expect("rgc");
                        fly(&mut rgc, f, sc)
                    })
                },
            );
            g.bench_with_input(
                BenchmarkId::new(format!("apf_{}", sc.name()), n),
                &f,
                |b, f| {
                    b.iter(|| {
                        let mut apf = Apf::new(f.clone(), ApfGains::default()).expect("apf");
                        fly(&mut apf, f, sc)
                    })
                },
            );
        }
    }
    g.finish();
}

/// A formation of `n` followers as a swarm flies it (the polygon up to 7, else the
/// lattice), the followers 0.3 m off their slots in a moving reference.
fn swarm_step_inputs(n: usize) -> (Formation, Vec<V2>, FormationRef) {
    let shape = if n <= 7 {
        Shape::Polygon
    } else {
        Shape::Lattice
    };
    let f = Formation::of_shape(&shape, n, 8.0).expect("formation");
    let r = FormationRef {
        leader: [50.0, 20.0],
        velocity: [2.0, 0.5],
        omega: 0.05,
        heading: 0.3,
        scale: 0.8,
        scale_rate: -0.01,
    };
    let p = f.slots[1..]
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let s = r.slot(c);
            let a = i as f64 * 2.4;
            [s[0] + 0.3 * a.cos(), s[1] + 0.3 * a.sin()]
        })
        .collect();
    (f, p, r)
}

const SWARM_SIZES: [usize; 3] = [5, 20, 50];

/// RGC as a mission flies it: with the separation (1.5 safety distances) and the safety
/// barrier (the world file's γ) after (15), for a 1 m safety distance, which the
/// inputs' closest pair (1.44 m at 50 followers) keeps, as F_r does in a mission.
fn mission_gains() -> RgcGains {
    RgcGains {
        separation: 1.5,
        barrier: Barrier {
            gamma: 1.0,
            distance: 1.0,
        },
        ..RgcGains::default()
    }
}

fn bench_swarm(c: &mut Criterion) {
    let mut g = c.benchmark_group("rgc_step");
    for n in SWARM_SIZES {
        let (f, p, r) = swarm_step_inputs(n);
        for (name, gains) in [("", RgcGains::default()), ("_barrier", mission_gains())] {
            let mut rgc = Rgc::new(f.clone(), gains, RgcForm::Pseudoinverse).expect("rgc");
            let mut out = vec![[0.0; 2]; n];
            g.bench_function(BenchmarkId::from_parameter(format!("{n}{name}")), |b| {
                b.iter(|| rgc.step(&p, &r, &mut out).expect("step"))
            });
        }
    }
    g.finish();
}

fn swarm_table() {
    println!(
        "
One RGC step (eq. (15), pseudoinverse), median of 2001 steps (issue 27: <= 50 us at n = 50)"
    );
    for n in SWARM_SIZES {
        let (f, p, r) = swarm_step_inputs(n);
        let us: Vec<f64> = [RgcGains::default(), mission_gains()]
            .into_iter()
            .map(|gains| {
                let mut rgc = Rgc::new(f.clone(), gains, RgcForm::Pseudoinverse).expect("rgc");
                let mut out = vec![[0.0; 2]; n];
                median(
                    (0..2001)
                        .map(|_| {
                            let t = Instant::now();
                            rgc.step(&p, &r, &mut out).expect("step");
                            t.elapsed().as_secs_f64() * 1e6
                        })
                        .collect(),
                )
            })
            .collect();
        println!(
            "  n = {n:>2}: {:8.2} us; with the separation and the safety barrier a mission flies: {:8.2} us",
            us[0], us[1]
        );
    }
}

fn table() {
    println!("\nTable II: total controller time per 100 s scenario, ms (median of 21 runs; paper beside)");
    println!(
        "{:<5} {:>3} {:>10} {:>10} | {:>9} {:>9}",
        "scen", "n", "rgc_ms", "apf_ms", "paper_rgc", "paper_apf"
    );
    for (si, sc) in Scenario::ALL.iter().enumerate() {
        for (ni, n) in [3usize, 5, 7].iter().enumerate() {
            let f = Formation::regular_polygon(*n, 2.0).expect("formation");
            let rgc = median(
                (0..21)
                    .map(|_| {
                        let mut l =
                            Rgc::new(f.clone(), RgcGains::default(), RgcForm::Pseudoinverse)
                                .expect("rgc");
                        table_ii_controller_ms(&mut l, &f, *sc).expect("control")
                    })
                    .collect(),
            );
            let apf = median(
                (0..21)
                    .map(|_| {
                        let mut l = Apf::new(f.clone(), ApfGains::default()).expect("apf");
                        table_ii_controller_ms(&mut l, &f, *sc).expect("control")
                    })
                    .collect(),
            );
            println!(
                "{:<5} {:>3} {:>10.3} {:>10.3} | {:>9.0} {:>9.0}",
                sc.name(),
                n,
                rgc,
                apf,
                PAPER_RGC[si][ni],
                PAPER_APF[si][ni]
            );
        }
    }
}

criterion_group!(benches, bench, bench_swarm);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    table();
    swarm_table();
}
