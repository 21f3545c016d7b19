//! Table II: total controller time over a D = 100 s scenario at Δt = 0.02 s (5000 steps)
//! for FM, DF and DFM with n = 3, 5, 7 followers, RGC and APF in the same run, beside
//! the paper's milliseconds.

use criterion::{criterion_group, BenchmarkId, Criterion};
use skyguide_controllers::apf::{Apf, ApfGains};
use skyguide_controllers::graph::Formation;
use skyguide_controllers::kinematic::{run, FormationLaw, Scenario};
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::V2;
use std::hint::black_box;
use std::time::Instant;

const STEPS: usize = 5000;
const DT: f64 = 0.02;
use skyguide::report::reproduce::{
    PAPER_TABLE_II_APF as PAPER_APF, PAPER_TABLE_II_RGC as PAPER_RGC,
};

fn init(f: &Formation) -> Vec<V2> {
    // Chaotic start: each slot pushed by a fixed pseudo-random offset.
    f.slots[1..]
        .iter()
        .enumerate()
        .map(|(i, s)| {
            [
                s[0] + 0.3 * ((i as f64) * 1.7).sin(),
                s[1] + 0.3 * ((i as f64) * 2.3).cos(),
            ]
        })
        .collect()
}

/// Time only the controller calls over the whole scenario.
fn controller_time<L: FormationLaw>(law: &mut L, f: &Formation, sc: Scenario) -> f64 {
    let mut p = init(f);
    let mut u = vec![[0.0; 2]; p.len()];
    let mut total = 0.0;
    for k in 0..STEPS {
        let r = sc.reference(k as f64 * DT);
        let t = Instant::now();
        law.step(black_box(&p), &r, &mut u).expect("control");
        total += t.elapsed().as_secs_f64();
        for (pi, ui) in p.iter_mut().zip(&u) {
            pi[0] += ui[0] * DT;
            pi[1] += ui[1] * DT;
        }
    }
    total * 1e3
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
                        run(&mut rgc, f, &init(f), |t| sc.reference(t), DT, STEPS, false)
                            .expect("run")
                    })
                },
            );
            g.bench_with_input(
                BenchmarkId::new(format!("apf_{}", sc.name()), n),
                &f,
                |b, f| {
                    b.iter(|| {
                        let mut apf = Apf::new(f.clone(), ApfGains::default()).expect("apf");
                        run(&mut apf, f, &init(f), |t| sc.reference(t), DT, STEPS, false)
                            .expect("run")
                    })
                },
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
                        controller_time(&mut l, &f, *sc)
                    })
                    .collect(),
            );
            let apf = median(
                (0..21)
                    .map(|_| {
                        let mut l = Apf::new(f.clone(), ApfGains::default()).expect("apf");
                        controller_time(&mut l, &f, *sc)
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
