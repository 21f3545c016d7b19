//! The potential-field laws' obstacle senses: [`ApfInWorld`] gives APF and
//! `apf_pairwise` the distance and away direction of each obstacle near each UAV's
//! measured position.

use crate::world::Obstacle;
use skyguide_controllers::apf::{Apf, ObstacleSense};
use skyguide_controllers::apf_pairwise::ApfPairwise;
use skyguide_controllers::{ControlError, FormationLaw, FormationRef, V2};

/// APF with obstacle repulsion computed from measured positions and the obstacle list.
pub struct ApfInWorld {
    pub law: PotentialLaw,
    pub obstacles: Vec<Obstacle>,
    senses: Vec<Vec<ObstacleSense>>,
}

/// The potential-field laws that read obstacle senses.
pub enum PotentialLaw {
    /// Slot-tracking APF (`apf`).
    Slots(Apf),
    /// Pairwise potentials on the graph's edges (`apf_pairwise`).
    Pairwise(ApfPairwise),
}

impl ApfInWorld {
    pub fn new(law: PotentialLaw, obstacles: Vec<Obstacle>) -> Self {
        let n = match &law {
            PotentialLaw::Slots(a) => a.formation.followers(),
            PotentialLaw::Pairwise(a) => a.formation.followers(),
        };
        Self {
            law,
            obstacles,
            senses: vec![Vec::new(); n],
        }
    }
}

impl FormationLaw for ApfInWorld {
    fn name(&self) -> &str {
        match &self.law {
            PotentialLaw::Slots(_) => "apf",
            PotentialLaw::Pairwise(_) => "apf_pairwise",
        }
    }

    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        let range = match &self.law {
            PotentialLaw::Slots(a) => a.gains.rho_obs,
            PotentialLaw::Pairwise(a) => a.gains.rho_obs,
        };
        for (p, senses) in followers.iter().zip(self.senses.iter_mut()) {
            senses.clear();
            for o in &self.obstacles {
                let c = o.center();
                if (p[0] - c[0]).abs() > range + o.bounding_radius()
                    || (p[1] - c[1]).abs() > range + o.bounding_radius()
                {
                    continue;
                }
                let d = o.signed_distance(*p);
                if d < range {
                    // Away direction by central differences of the signed distance.
                    let h = 1e-3;
                    let gx =
                        o.signed_distance([p[0] + h, p[1]]) - o.signed_distance([p[0] - h, p[1]]);
                    let gy =
                        o.signed_distance([p[0], p[1] + h]) - o.signed_distance([p[0], p[1] - h]);
                    let n = gx.hypot(gy).max(1e-12);
                    senses.push(ObstacleSense {
                        distance: d.max(1e-3),
                        away: [gx / n, gy / n],
                    });
                }
            }
        }
        let refs: Vec<&[ObstacleSense]> = self.senses.iter().map(Vec::as_slice).collect();
        match &mut self.law {
            PotentialLaw::Slots(a) => a.control(followers, r, &refs, out),
            PotentialLaw::Pairwise(a) => a.control(followers, r, &refs, out),
        }
    }
}
