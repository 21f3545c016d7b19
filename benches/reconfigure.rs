//! Reconfiguration after a UAV loss, 8 followers → 7: slots (regular polygon), Hungarian
//! assignment, Henneberg graph, the RGC precomputation and the formation plan F_r(t)
//! recomputed on forest.ron's T_r for the new formation; and after a lost radio link, the
//! graph rebuilt without its edge with the RGC precomputation. Target ≤ 1 ms.

use criterion::{criterion_group, Criterion};
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::traj::{formation_params, gen_formation_along};
use skyguide::world::World;
use skyguide_controllers::graph::Formation;
use skyguide_controllers::reconfigure::{reconfigure, without_edges, SlotRule, POLYGON_TURNS};
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let world = World::load("forest.ron").expect("forest.ron");
    let setup = MissionSetup::from_world(&world, &SetupOptions::default()).expect("set-up");
    let old = Formation::regular_polygon(8, world.spec.formation.r_max).expect("formation");
    let lost = 3;
    // The survivors a little off their old slots.
    let positions: Vec<[f64; 2]> = old
        .slots
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(i, _)| *i != lost)
        .map(|(i, s)| [s[0] + 0.1 * (i as f64).sin(), s[1] + 0.1 * (i as f64).cos()])
        .collect();
    let traj = setup.traj();
    let corridor = &setup.detail().corridor;
    let mut g = c.benchmark_group("reconfigure");
    for (name, with_plan) in [
        ("8_to_7_graph_and_rgc", false),
        ("8_to_7_with_formation_plan", true),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = reconfigure(
                    &old,
                    lost,
                    &positions,
                    SlotRule::RegularPolygon {
                        turns: POLYGON_TURNS,
                    },
                )
                .expect("reconfigure");
                let rgc = Rgc::new(
                    r.formation.clone(),
                    RgcGains::default(),
                    RgcForm::Pseudoinverse,
                )
                .expect("rgc");
                if with_plan {
                    let mut p = formation_params(&world);
                    p.min_pair_full = r.formation.min_follower_distance();
                    let plan = gen_formation_along(traj, |q| corridor.f_u.sample(q), &p, Some(1.0))
                        .expect("plan");
                    black_box(plan.scale.len());
                }
                black_box((rgc.formation.edges.len(), r.cost))
            })
        });
    }
    // A lost link between nodes 2 and 3 (an edge of the default graph): the graph rebuilt
    // on the same slots without it, and the RGC precomputation.
    g.bench_function("8_link_lost_graph_and_rgc", |b| {
        b.iter(|| {
            let f = without_edges(&old, &[(2, 3)]).expect("graph");
            let rgc = Rgc::new(f, RgcGains::default(), RgcForm::Pseudoinverse).expect("rgc");
            black_box(rgc.formation.edges.len())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    println!("\nReconfiguration target: ≤ 1 ms for 8 UAVs (criterion medians above).");
}
