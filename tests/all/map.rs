//! Grid map and distance field: rasterization and the exact EDT against brute force.

use proptest::prelude::*;
use skyguide::map::{distance_transform, DistanceField, GridMap};
use skyguide::world::World;

fn brute(nx: usize, ny: usize, seed: &[bool]) -> Vec<f32> {
    (0..nx * ny)
        .map(|i| {
            let (x, y) = ((i % nx) as f64, (i / nx) as f64);
            seed.iter()
                .enumerate()
                .filter(|(_, &s)| s)
                .map(|(j, _)| {
                    let (sx, sy) = ((j % nx) as f64, (j / nx) as f64);
                    ((x - sx).powi(2) + (y - sy).powi(2)) as f32
                })
                .fold(f32::MAX, f32::min)
        })
        .collect()
}

proptest! {
    #![proptest_config(crate::seeded_cases(64))]
    #[test]
    fn edt_equals_brute_force(nx in 1usize..24, ny in 1usize..24, bits in prop::collection::vec(prop::bool::weighted(0.1), 576)) {
        let seed: Vec<bool> = bits[..nx * ny].to_vec();
        let fast = distance_transform(nx, ny, &seed);
        let slow = brute(nx, ny, &seed);
        for (a, b) in fast.iter().zip(&slow) {
            if *b == f32::MAX {
                prop_assert_eq!(*a, f32::MAX);
            } else {
                prop_assert!((a - b).abs() < 1e-3, "{} vs {}", a, b);
            }
        }
    }
}

#[test]
fn field_is_clamped_and_bilinear() {
    let mut seed = vec![false; 10 * 10];
    seed[0] = true;
    let f = DistanceField::from_seeds(10, 10, 2.0, 5.0, &seed);
    assert_eq!(f.get((0, 0)), 0.0);
    assert_eq!(f.get((1, 0)), 2.0);
    assert_eq!(f.get((9, 9)), 5.0, "clamped at r_F");
    // Halfway between cell centres (0,0) and (1,0): mean of 0 and 2.
    assert!((f.sample([2.0, 1.0]) - 1.0).abs() < 1e-9);
    assert_eq!(f.sample([f64::NAN, 1.0]), 0.0);
    let none = DistanceField::from_seeds(4, 4, 1.0, 3.0, &[false; 16]);
    assert!(none.values.iter().all(|&v| v == 3.0));
}

#[test]
fn rasterized_obstacles_cover_their_footprint() {
    let w = World::load("forest.ron").unwrap();
    let m = GridMap::rasterize(&w);
    assert_eq!((m.nx, m.ny), (400, 200));
    for o in &w.obstacles {
        let c = o.center();
        if let Some(cell) = m.cell_of(c) {
            assert!(
                m.occupied[m.index(cell)],
                "centre of obstacle at {c:?} is occupied"
            );
        }
    }
    // Every occupied cell centre is within half a cell of some obstacle.
    for (i, _) in m.occupied.iter().enumerate().filter(|(_, &o)| o) {
        let p = m.center(m.cell_at(i));
        assert!(w
            .obstacles
            .iter()
            .any(|o| o.signed_distance(p) < 0.5 * m.cell));
    }
    assert_eq!(
        m.cell_of([400.0, 200.0]),
        Some((399, 199)),
        "the far edge belongs to the map"
    );
    assert_eq!(m.cell_of([400.1, 10.0]), None);
}
