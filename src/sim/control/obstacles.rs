//! What the formation senses of the obstacles, for the laws that read them
//! ([`FormationLaw::obstacle_range`]): on a known map the world's obstacles near each
//! follower's measured position, found through the world's spatial index and measured
//! exactly ([`KnownObstacles`]); on a sensing world only what the lidars have put into the
//! sensed map, from its F_o ([`ObstacleSource::Sensed`]). [`PotentialField`] carries APF
//! and `apf_pairwise` as laws that read them.

use crate::sensing::SensedMap;
use crate::world::KnownObstacles;
use skyguide_controllers::apf::Apf;
use skyguide_controllers::apf_pairwise::ApfPairwise;
use skyguide_controllers::{ControlError, FormationLaw, FormationRef, ObstacleSense, V2};

/// The potential-field laws that read obstacle senses.
pub enum PotentialLaw {
    /// Slot-tracking APF (`apf`).
    Slots(Apf),
    /// Pairwise potentials on the graph's edges (`apf_pairwise`).
    Pairwise(ApfPairwise),
}

/// APF or `apf_pairwise` with the senses the simulator handed it for this step.
pub struct PotentialField {
    pub law: PotentialLaw,
    senses: Vec<Vec<ObstacleSense>>,
}

impl PotentialField {
    pub fn new(law: PotentialLaw) -> Self {
        let n = match &law {
            PotentialLaw::Slots(a) => a.formation.followers(),
            PotentialLaw::Pairwise(a) => a.formation.followers(),
        };
        Self {
            law,
            senses: vec![Vec::new(); n],
        }
    }
}

impl FormationLaw for PotentialField {
    fn name(&self) -> &str {
        match &self.law {
            PotentialLaw::Slots(_) => "apf",
            PotentialLaw::Pairwise(_) => "apf_pairwise",
        }
    }

    fn obstacle_range(&self) -> Option<f64> {
        Some(match &self.law {
            PotentialLaw::Slots(a) => a.gains.rho_obs,
            PotentialLaw::Pairwise(a) => a.gains.rho_obs,
        })
    }

    fn sense_obstacles(&mut self, senses: &[Vec<ObstacleSense>]) {
        self.senses.resize(senses.len(), Vec::new());
        for (mine, given) in self.senses.iter_mut().zip(senses) {
            mine.clone_from(given);
        }
    }

    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        self.senses.resize(followers.len(), Vec::new());
        let refs: Vec<&[ObstacleSense]> = self.senses.iter().map(Vec::as_slice).collect();
        match &mut self.law {
            PotentialLaw::Slots(a) => a.control(followers, r, &refs, out),
            PotentialLaw::Pairwise(a) => a.control(followers, r, &refs, out),
        }
    }
}

/// Where the control component takes the obstacle senses from.
#[derive(Debug, Clone)]
pub enum ObstacleSource {
    /// The world's obstacles (the map is known).
    Known(KnownObstacles),
    /// The sensed map in the state (a sensing world): only what has been seen.
    Sensed,
}

/// The nearest sensed obstacle within `range` of `p` on `map`: F_o there, and the
/// direction F_o grows fastest (central differences half a cell wide).
pub fn sensed_obstacle(map: &SensedMap, p: V2, range: f64) -> Option<ObstacleSense> {
    let f = &map.f_o;
    let d = f.sample(p);
    if !d.is_finite() || d >= range {
        return None;
    }
    let h = 0.5 * f.cell;
    let gx = f.sample([p[0] + h, p[1]]) - f.sample([p[0] - h, p[1]]);
    let gy = f.sample([p[0], p[1] + h]) - f.sample([p[0], p[1] - h]);
    let n = gx.hypot(gy);
    (n > 1e-9).then(|| ObstacleSense {
        distance: d.max(1e-3),
        away: [gx / n, gy / n],
    })
}

impl ObstacleSource {
    /// What each follower at `followers[i]` senses within `range`, into `out[i]`.
    pub fn senses(
        &mut self,
        sensed: Option<&SensedMap>,
        followers: &[V2],
        range: f64,
        out: &mut Vec<Vec<ObstacleSense>>,
    ) {
        out.resize(followers.len(), Vec::new());
        for (p, o) in followers.iter().zip(out.iter_mut()) {
            match self {
                ObstacleSource::Known(k) => k.senses(*p, range, o),
                ObstacleSource::Sensed => {
                    o.clear();
                    o.extend(sensed.and_then(|m| sensed_obstacle(m, *p, range)));
                }
            }
        }
    }
}
