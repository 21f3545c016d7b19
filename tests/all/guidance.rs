//! The paper's size and UGV claims as metrics (Section IV-B, Fig. 9).

use skyguide::metrics::{inside, GuidanceMetrics, GuidanceTick, UgvTick};

fn tick<'a>(
    t: f64,
    size: (f64, f64),
    ugv: &'a [UgvTick],
    poly: &'a [[f64; 2]],
) -> GuidanceTick<'a> {
    GuidanceTick {
        t,
        dt: 0.02,
        after_acquisition: t >= 1.0,
        ideal_size: size.0,
        actual_size: size.1,
        max_error: if t < 0.5 { 2.0 } else { 0.1 },
        polygon: poly,
        ugvs: ugv,
    }
}

#[test]
fn the_guidance_metrics_measure_what_they_name() {
    let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
    assert!(inside([1.0, 1.0], &square));
    assert!(!inside([3.0, 1.0], &square));
    assert!(!inside([1.0, -0.1], &square));
    let mut g = GuidanceMetrics::default();
    // 200 ticks: size error alternating ±0.1 after t = 1 (std 0.1), steering alternating
    // 0 / 0.2 rad (0.2 per tick), 100 N at 2 m/s (200 W), inside for t < 3 only.
    for k in 0..200 {
        let t = k as f64 * 0.02;
        let e = if k % 2 == 0 { 0.1 } else { -0.1 };
        let steer = if k % 2 == 0 { 0.0 } else { 0.2 };
        let p = if t < 3.0 { [1.0, 1.0] } else { [5.0, 1.0] };
        let u = [UgvTick {
            position: p,
            steering: steer,
            force: 100.0,
            speed: 2.0,
        }];
        g.record(&tick(t, (4.0, 4.0 + e), &u, &square));
    }
    assert!(
        (g.size_error_std() - 0.1).abs() < 1e-9,
        "{}",
        g.size_error_std()
    );
    assert!((g.steering_effort() - 199.0 * 0.2).abs() < 1e-9);
    assert!((g.energy() - 200.0 * 200.0 * 0.02).abs() < 1e-6);
    // After acquisition (t >= 1): 150 ticks, of them t < 3 → 100.
    assert!(
        (g.inside_fraction() - 100.0 / 150.0).abs() < 1e-9,
        "{}",
        g.inside_fraction()
    );
    assert_eq!(g.acquired_at, Some(0.5));
}

#[test]
fn on_narrow_gap_the_ugv_stays_inside_the_formation_and_its_effort_is_counted() {
    let w = skyguide::world::World::load(super::world_path("narrow_gap.ron").to_str().unwrap())
        .unwrap();
    let s = super::sim::setup(&w);
    let r = skyguide::sim::Mission::new(&s, &skyguide::sim::MissionOptions::new("rgc", 1))
        .unwrap()
        .run();
    let n = &r.numbers;
    assert!(r.reached_goal);
    assert!(n.ugv_inside_fraction > 0.9, "{}", n.ugv_inside_fraction);
    assert!(n.ugv_steering_effort > 0.0 && n.ugv_energy_j > 0.0, "{n:?}");
    assert!(n.acquisition_time_s < 10.0, "{}", n.acquisition_time_s);
    assert!(
        n.size_error_std_m > 0.0 && n.size_error_std_m < 1.0,
        "{}",
        n.size_error_std_m
    );
}
