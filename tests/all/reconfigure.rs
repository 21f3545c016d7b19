//! Reconfiguration after a UAV loss: the rebuilt graph's rigidity and the slot
//! assignment's optimality.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skyguide_controllers::graph::{rigidity_rank, Formation};
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::V2;

#[test]
fn the_rebuilt_graph_is_minimally_rigid_for_3_to_8_uavs_after_any_loss() {
    use skyguide_controllers::reconfigure::{reconfigure, SlotRule, POLYGON_TURNS};
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    for n in 3..=8usize {
        let old = Formation::regular_polygon(n, 5.0).unwrap();
        for lost in 1..=n {
            for rule in [
                SlotRule::RegularPolygon {
                    turns: POLYGON_TURNS,
                },
                SlotRule::KeepSlots,
            ] {
                let positions: Vec<V2> = old
                    .slots
                    .iter()
                    .enumerate()
                    .skip(1)
                    .filter(|(i, _)| *i != lost)
                    .map(|(_, s)| {
                        [
                            s[0] + rng.random_range(-1.0..1.0),
                            s[1] + rng.random_range(-1.0..1.0),
                        ]
                    })
                    .collect();
                let r = reconfigure(&old, lost, &positions, rule).unwrap();
                let f = &r.formation;
                let nodes = n; // leader + (n − 1) survivors
                assert_eq!(f.nodes(), nodes, "n {n} lost {lost} {rule:?}");
                assert_eq!(f.edges.len(), 2 * nodes - 3);
                assert_eq!(rigidity_rank(&f.slots, &f.edges), 2 * nodes - 3);
                let mut seen = r.node_of.clone();
                seen.sort_unstable();
                assert_eq!(seen, (1..nodes).collect::<Vec<_>>(), "a permutation");
                Rgc::new(f.clone(), RgcGains::default(), RgcForm::Pseudoinverse).unwrap();
            }
        }
    }
}

#[test]
fn the_slot_assignment_is_optimal_against_brute_force() {
    use skyguide_controllers::reconfigure::hungarian;
    fn permutations(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![vec![]];
        }
        let mut out = Vec::new();
        for p in permutations(n - 1) {
            for k in 0..=p.len() {
                let mut q = p.clone();
                q.insert(k, n - 1);
                out.push(q);
            }
        }
        out
    }
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    for case in 0..300 {
        let n = 1 + case % 6;
        let cost: Vec<f64> = (0..n * n)
            .map(|_| {
                if rng.random_range(0.0..1.0) < 0.1 {
                    f64::INFINITY
                } else {
                    rng.random_range(0.0..10.0f64).floor()
                }
            })
            .collect();
        let total =
            |a: &[usize]| -> f64 { a.iter().enumerate().map(|(r, &c)| cost[r * n + c]).sum() };
        let best = permutations(n)
            .iter()
            .map(|p| total(p))
            .fold(f64::INFINITY, f64::min);
        let got = hungarian(&cost, n);
        let mut cols = got.clone();
        cols.sort_unstable();
        assert_eq!(
            cols,
            (0..n).collect::<Vec<_>>(),
            "case {case}: a permutation"
        );
        let t = total(&got);
        assert!(
            t == best || (t.is_infinite() && best.is_infinite()),
            "case {case}: {t} vs {best}"
        );
    }
}

#[test]
fn a_graph_without_a_lost_link_is_minimally_rigid_on_the_same_slots() {
    use skyguide_controllers::reconfigure::without_edges;
    for n in 3..=8usize {
        let old = Formation::regular_polygon(n, 5.0).unwrap();
        // Every pair of followers, whether an edge or not; and two links at once.
        for a in 1..=n {
            for b in a + 1..=n {
                let mut lost = vec![(a, b)];
                if n >= 5 {
                    lost.push((1 + (b % n), 1 + ((b + 1) % n)));
                }
                let f = without_edges(&old, &lost).unwrap();
                assert_eq!(f.slots, old.slots, "n {n} lost {lost:?}");
                assert_eq!(f.edges.len(), 2 * (n + 1) - 3);
                assert_eq!(rigidity_rank(&f.slots, &f.edges), 2 * (n + 1) - 3);
                for &(p, q) in &lost {
                    assert!(
                        !f.edges.iter().any(|&e| e == (p, q) || e == (q, p)),
                        "n {n}: ({p}, {q}) kept in {:?}",
                        f.edges
                    );
                }
                Rgc::new(f.clone(), RgcGains::default(), RgcForm::Pseudoinverse).unwrap();
            }
        }
    }
}
