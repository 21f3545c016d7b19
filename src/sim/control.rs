//! Formation-control adapters: the laws live in `skyguide-controllers`; here APF gets its
//! obstacle senses from the world's obstacles, and both plug into one trait.

use crate::world::Obstacle;
use skyguide_controllers::apf::{Apf, ObstacleSense};
use skyguide_controllers::kinematic::FormationLaw;
use skyguide_controllers::rgc::Rgc;
use skyguide_controllers::{ControlError, FormationRef, V2};

/// Which formation controller flies the mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    Rgc,
    Apf,
}

impl ControllerKind {
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Rgc => "rgc",
            ControllerKind::Apf => "apf",
        }
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "rgc" => Ok(ControllerKind::Rgc),
            "apf" => Ok(ControllerKind::Apf),
            other => Err(format!(
                "unknown controller `{other}` (expected rgc or apf)"
            )),
        }
    }
}

/// APF with obstacle repulsion computed from measured positions and the obstacle list.
pub struct ApfInWorld {
    pub apf: Apf,
    pub obstacles: Vec<Obstacle>,
    senses: Vec<Vec<ObstacleSense>>,
}

impl ApfInWorld {
    pub fn new(apf: Apf, obstacles: Vec<Obstacle>) -> Self {
        let n = apf.formation.followers();
        Self {
            apf,
            obstacles,
            senses: vec![Vec::new(); n],
        }
    }
}

impl FormationLaw for ApfInWorld {
    fn name(&self) -> &'static str {
        "apf"
    }

    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError> {
        let range = self.apf.gains.rho_obs;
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
        self.apf.control(followers, r, &refs, out)
    }
}

/// Build the chosen law as a trait object.
pub fn make_law(
    kind: ControllerKind,
    rgc: Rgc,
    apf: Apf,
    obstacles: Vec<Obstacle>,
) -> Box<dyn FormationLaw + Send> {
    match kind {
        ControllerKind::Rgc => Box::new(rgc),
        ControllerKind::Apf => Box::new(ApfInWorld::new(apf, obstacles)),
    }
}
