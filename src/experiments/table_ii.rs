//! Table II: the formation laws' own computing time (RGC, [30] as slot tracking, and
//! beyond the paper [30] as pairwise potentials) over the paper's 100 s scenarios
//! (formation maneuvering, dynamic formation, both), n = 3, 5, 7 followers moved as
//! single integrators.

use super::{median, ExperimentError};
use skyguide_controllers::apf::{Apf, ApfGains};
use skyguide_controllers::apf_pairwise::{ApfPairwise, ApfPairwiseGains};
use skyguide_controllers::graph::Formation;
use skyguide_controllers::kinematic::Scenario;
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::{ControlError, FormationLaw, V2};
use std::time::Instant;

/// Table II of the paper (ms) per scenario (FM, DF, DFM) and n = 3, 5, 7.
pub const PAPER_TABLE_II_RGC: [[f64; 3]; 3] = [
    [213.0, 322.0, 458.0],
    [210.0, 330.0, 494.0],
    [214.0, 343.0, 499.0],
];
pub const PAPER_TABLE_II_APF: [[f64; 3]; 3] = [
    [211.0, 326.0, 469.0],
    [210.0, 348.0, 522.0],
    [211.0, 357.0, 524.0],
];
/// Follower counts of Table II.
pub const TABLE_II_N: [usize; 3] = [3, 5, 7];

/// Steps and step of a Table II scenario: D = 100 s at Δt = 0.02 s.
pub const TABLE_II_STEPS: usize = 5000;
pub const TABLE_II_DT: f64 = 0.02;

/// Table II's chaotic start: each follower slot pushed by a fixed pseudo-random offset.
pub fn table_ii_start(f: &Formation) -> Vec<V2> {
    f.slots
        .iter()
        .skip(1)
        .enumerate()
        .map(|(i, s)| {
            [
                s[0] + 0.3 * (i as f64 * 1.7).sin(),
                s[1] + 0.3 * (i as f64 * 2.3).cos(),
            ]
        })
        .collect()
}

/// Total time (ms) of the law's calls alone over a Table II scenario, the followers
/// moved as single integrators by the commands.
pub fn table_ii_controller_ms<L: FormationLaw>(
    law: &mut L,
    f: &Formation,
    sc: Scenario,
) -> Result<f64, ControlError> {
    const STEPS: usize = TABLE_II_STEPS;
    const DT: f64 = TABLE_II_DT;
    let mut p = table_ii_start(f);
    let mut u = vec![[0.0; 2]; p.len()];
    let mut total = 0.0;
    for k in 0..STEPS {
        let r = sc.reference(k as f64 * DT);
        let t = Instant::now();
        law.step(&p, &r, &mut u)?;
        total += t.elapsed().as_secs_f64();
        for (pi, ui) in p.iter_mut().zip(&u) {
            pi[0] += ui[0] * DT;
            pi[1] += ui[1] * DT;
        }
    }
    Ok(total * 1e3)
}

/// One cell of Table II: our medians beside the paper's.
#[derive(Debug, Clone, Copy)]
pub struct TableIICell {
    pub scenario: Scenario,
    pub n: usize,
    pub rgc_ms: f64,
    pub apf_ms: f64,
    /// The pairwise-potential reading of [30] (not in the paper's table).
    pub apf_pairwise_ms: f64,
    pub paper_rgc_ms: f64,
    pub paper_apf_ms: f64,
}

/// Every cell of Table II, medians of `reps` runs each.
pub fn table_ii(reps: usize) -> Result<Vec<TableIICell>, ExperimentError> {
    let mut cells = Vec::new();
    for (si, sc) in Scenario::ALL.iter().enumerate() {
        for (ni, n) in TABLE_II_N.iter().enumerate() {
            let f = Formation::regular_polygon(*n, 2.0)?;
            let mut rv = Vec::with_capacity(reps);
            let mut av = Vec::with_capacity(reps);
            let mut pv = Vec::with_capacity(reps);
            for _ in 0..reps.max(1) {
                let mut rgc = Rgc::new(f.clone(), RgcGains::default(), RgcForm::Pseudoinverse)?;
                rv.push(table_ii_controller_ms(&mut rgc, &f, *sc)?);
                let mut apf = Apf::new(f.clone(), ApfGains::default())?;
                av.push(table_ii_controller_ms(&mut apf, &f, *sc)?);
                let mut pairwise = ApfPairwise::new(f.clone(), ApfPairwiseGains::default())?;
                pv.push(table_ii_controller_ms(&mut pairwise, &f, *sc)?);
            }
            let paper = |t: &[[f64; 3]; 3]| {
                t.get(si)
                    .and_then(|v| v.get(ni))
                    .copied()
                    .unwrap_or(f64::NAN)
            };
            cells.push(TableIICell {
                scenario: *sc,
                n: *n,
                rgc_ms: median(rv),
                apf_ms: median(av),
                apf_pairwise_ms: median(pv),
                paper_rgc_ms: paper(&PAPER_TABLE_II_RGC),
                paper_apf_ms: paper(&PAPER_TABLE_II_APF),
            });
        }
    }
    Ok(cells)
}
