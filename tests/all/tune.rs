//! `skyguide tune`: the compass search over a law's gains, its objective and its seeds.

use skyguide::experiments::iv_b::{iv_b, IvBTuning};
use skyguide::experiments::tune::{gains_of, tune, Objective, Standing, TuneOptions, Tuned};
use skyguide::experiments::ExperimentError;
use skyguide::montecarlo::run_seed;
use skyguide::pipeline::{MissionSetup, SetupOptions};
use skyguide::sim::{Mission, MissionOptions};
use skyguide::World;

/// apf on the protocol, missions to 80 s (acquired near 40 s), two tuning seeds.
fn small(law: &str, evaluations: usize) -> (World, TuneOptions) {
    let w = World::load("paper_iv_b.ron").unwrap();
    let opts = TuneOptions {
        law: law.to_string(),
        objective: Objective::Gmae,
        runs: 100..102,
        time_limit_s: Some(80.0),
        max_evaluations: evaluations,
        max_acquisition_s: None,
        jobs: 2,
    };
    (w, opts)
}

fn search(law: &str, evaluations: usize) -> Tuned {
    let (w, opts) = small(law, evaluations);
    tune(&w, &opts, &|_| {}).unwrap()
}

#[test]
fn the_search_keeps_the_best_candidate_it_flew_and_its_objective_is_what_the_missions_measure() {
    let t = search("apf", 5);
    assert_eq!(t.trace.len(), 5);
    assert_eq!(t.seeds, vec![run_seed(1, 100), run_seed(1, 101)]);
    // The start is the world file's gains and the first candidate flown.
    let w = World::load("paper_iv_b.ron").unwrap();
    let a = &w.spec.control.apf;
    assert_eq!(
        t.start.gains,
        vec![
            ("k_att".to_string(), a.k_att),
            ("e_max".to_string(), a.e_max)
        ]
    );
    // The best is the least of the valid candidates and never worse than the start.
    let valid: Vec<f64> = t
        .trace
        .iter()
        .filter(|c| c.standing == Standing::Valid)
        .map(|c| c.objective)
        .collect();
    assert!(!valid.is_empty());
    let least = valid.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(t.best.objective, least);
    assert!(t.best.objective <= t.start.objective);
    // The first steps move the first gain alone, ×2 and ÷2.
    for (k, f) in [(1, 2.0), (2, 0.5)] {
        let c = &t.trace[k];
        assert_eq!(c.gains[0].1, t.start.gains[0].1 * f, "{c:?}");
        assert_eq!(c.gains[1..], t.start.gains[1..], "{c:?}");
    }
    // Flying the tuned gains on the tuning seeds gives the objective the search reports.
    let mut tuned = w.clone();
    t.apply(&mut tuned.spec.control).unwrap();
    let mut setup = MissionSetup::from_world(&tuned, &SetupOptions::default()).unwrap();
    setup.world.spec.sim.time_limit = 80.0;
    let mean = t
        .seeds
        .iter()
        .map(|s| {
            let n = Mission::new(&setup, &MissionOptions::new("apf", *s))
                .unwrap()
                .run()
                .numbers;
            n.tracking_gmae_x + n.tracking_gmae_y
        })
        .sum::<f64>()
        / t.seeds.len() as f64;
    assert_eq!(mean, t.best.objective);
}

#[test]
fn the_search_is_deterministic_and_prints_a_world_file_section() {
    let (a, b) = (search("rgc", 3), search("rgc", 3));
    let objectives = |t: &Tuned| t.trace.iter().map(|c| c.objective).collect::<Vec<_>>();
    assert_eq!(objectives(&a), objectives(&b));
    assert_eq!(a.best.gains, b.best.gains);
    let ron = a.ron();
    assert!(ron.starts_with("control: (rgc: (k_v: "), "{ron}");
    // The section parses as the world file's control section.
    let src = std::fs::read_to_string(crate::world_path("paper_iv_b.ron")).unwrap();
    let line = src
        .lines()
        .find(|l| l.trim_start().starts_with("control:"))
        .unwrap();
    let changed = src.replace(line, &format!("    {ron},"));
    let w = World::from_str(&changed, std::path::Path::new("tuned.ron")).unwrap();
    let mut expect = World::load("paper_iv_b.ron").unwrap().spec.control;
    a.apply(&mut expect).unwrap();
    assert_eq!(w.spec.control.rgc, expect.rgc);
}

#[test]
fn unknown_laws_empty_seeds_and_overlapping_report_runs_are_refused() {
    assert!(matches!(gains_of("pid"), Err(ExperimentError::Tune(_))));
    let (w, mut opts) = small("apf", 2);
    opts.runs = 5..5;
    assert!(matches!(
        tune(&w, &opts, &|_| {}),
        Err(ExperimentError::Tune(_))
    ));
    let overlapping = IvBTuning {
        runs: 1..4,
        ..IvBTuning::default()
    };
    let r = iv_b([2, 2], 1, Vec::new(), overlapping, &|_, _| {});
    assert!(
        matches!(&r, Err(ExperimentError::Tune(m)) if m.contains("overlap")),
        "{:?}",
        r.err()
    );
}

#[test]
fn tuning_runs_fly_the_worlds_disturbances_as_montecarlo_does() {
    // forest_windy's wind and mass perturbation live in its `montecarlo` section.
    let w = World::load("forest_windy.ron").unwrap();
    let opts = TuneOptions {
        law: "rgc".to_string(),
        objective: Objective::Gmae,
        runs: 0..2,
        time_limit_s: Some(20.0),
        max_evaluations: 1,
        max_acquisition_s: None,
        jobs: 2,
    };
    let t = tune(&w, &opts, &|_| {}).unwrap();
    let mut setup = MissionSetup::from_world(&w, &SetupOptions::default()).unwrap();
    setup.world.spec.sim.time_limit = 20.0;
    let fly = |disturbed: bool| {
        t.seeds
            .iter()
            .map(|s| {
                let o = MissionOptions {
                    disturbed,
                    ..MissionOptions::new("rgc", *s)
                };
                let n = Mission::new(&setup, &o).unwrap().run().numbers;
                n.tracking_gmae_x + n.tracking_gmae_y
            })
            .sum::<f64>()
            / t.seeds.len() as f64
    };
    assert_eq!(t.start.objective, fly(true));
    assert_ne!(t.start.objective, fly(false));
}
