//! Section IV-B: formation accuracy of RGC against APF under the paper's sensor noise,
//! one mission of each law on the same world and seed.

use super::ExperimentError;
use crate::metrics::Sample;
use crate::pipeline::{MissionSetup, SetupOptions};
use crate::sim::{Mission, MissionOptions, MissionResult};
use crate::world::World;

/// Section IV-B of the paper: GMAE x/y and FSE x/y of the proposed scheme and of \[30\].
pub const PAPER_IV_B_RGC: [f64; 4] = [0.043, 0.089, 0.054, 0.109];
pub const PAPER_IV_B_APF: [f64; 4] = [0.070, 0.148, 0.091, 0.188];

/// One law's mission.
pub struct IvBRun {
    pub law: String,
    pub result: MissionResult,
    /// Every metrics sample (for the figures and `mission.csv`).
    pub samples: Vec<Sample>,
    /// The paper's GMAE x/y and FSE x/y for this law.
    pub paper: [f64; 4],
}

impl IvBRun {
    /// GMAE x/y, FSE x/y.
    pub fn numbers(&self) -> [f64; 4] {
        self.result.numbers.accuracy()
    }
}

/// The comparison on one world.
pub struct IvB {
    pub setup: MissionSetup,
    pub runs: Vec<IvBRun>,
}

/// Fly RGC and APF on the world `name` at its seed.
pub fn iv_b(name: &str) -> Result<IvB, ExperimentError> {
    let world = World::load(name)?;
    let setup = MissionSetup::from_world(&world, &SetupOptions::default())?;
    let mut runs = Vec::new();
    for (law, paper) in [("rgc", PAPER_IV_B_RGC), ("apf", PAPER_IV_B_APF)] {
        let opts = MissionOptions {
            keep_samples: true,
            ..MissionOptions::new(law, world.spec.sim.seed)
        };
        let mut m = Mission::new(&setup, &opts)?;
        let result = m.run();
        let samples = m.take_samples();
        runs.push(IvBRun {
            law: law.to_string(),
            result,
            samples,
            paper,
        });
    }
    Ok(IvB { setup, runs })
}
