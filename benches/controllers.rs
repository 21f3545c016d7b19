//! Table II: total controller time over a D = 100 s scenario at Δt = 0.02 s (5000 steps)
//! for FM, DF and DFM with n = 3, 5, 7 followers, RGC and APF in the same run, beside
//! the paper's milliseconds.

use criterion::{criterion_group, BenchmarkId, Criterion};
use skyguide::experiments::median;
use skyguide::experiments::table_ii::{
    table_ii_controller_ms, table_ii_start, PAPER_TABLE_II_APF as PAPER_APF,
    PAPER_TABLE_II_RGC as PAPER_RGC, TABLE_II_DT as DT, TABLE_II_STEPS as STEPS,
};
use skyguide_controllers::apf::{Apf, ApfGains};
use skyguide_controllers::graph::Formation;
use skyguide_controllers::kinematic::{run, Scenario, Trace};
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::FormationLaw;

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

criterion_group!(benches, bench);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    table();
}
