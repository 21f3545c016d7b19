//! Formation laws as plug-ins: a registry of law factories by name (`rgc`,
//! `rgc_distributed`, `apf`, `apf_pairwise`, and whatever a program registers), each
//! building its law from its own section of the world file's `control`.

use super::obstacles::{PotentialField, PotentialLaw};
use crate::world::World;
use skyguide_controllers::apf::{Apf, ApfGains};
use skyguide_controllers::apf_pairwise::{ApfPairwise, ApfPairwiseGains};
use skyguide_controllers::barrier::Barrier;
use skyguide_controllers::graph::Formation;
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::{ControlError, FormationLaw};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Why a law could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LawError {
    #[error("unknown formation law `{name}` (registered: {known})")]
    Unknown { name: String, known: String },
    #[error("formation law `{name}`: {source}")]
    Control { name: String, source: ControlError },
    #[error("formation law `{name}`: `control.plugins.{name}`: {msg}")]
    Config { name: String, msg: String },
}

/// What a law factory may read.
pub struct LawContext<'a> {
    /// The name the law was asked for.
    pub name: &'a str,
    pub world: &'a World,
    /// The formation template the law flies (node 0 = the virtual leader).
    pub formation: &'a Formation,
    /// Saturation of each command (m/s): twice the planner's v_max.
    pub u_max: f64,
}

impl LawContext<'_> {
    /// This law's section of `control.plugins`, deserialized (`None` when absent).
    pub fn plugin_config<T: serde::de::DeserializeOwned>(&self) -> Result<Option<T>, LawError> {
        let Some(v) = self.world.spec.control.plugins.get(self.name) else {
            return Ok(None);
        };
        v.clone()
            .into_rust::<T>()
            .map(Some)
            .map_err(|e| LawError::Config {
                name: self.name.to_string(),
                msg: e.to_string(),
            })
    }

    fn control_error(&self, source: ControlError) -> LawError {
        LawError::Control {
            name: self.name.to_string(),
            source,
        }
    }
}

/// A boxed law as the simulator holds it.
pub type BoxedLaw = Box<dyn FormationLaw + Send>;

type Factory = Arc<dyn Fn(&LawContext<'_>) -> Result<BoxedLaw, LawError> + Send + Sync>;

/// Formation laws by name.
#[derive(Clone)]
pub struct LawRegistry {
    factories: BTreeMap<String, Factory>,
}

impl Default for LawRegistry {
    /// The laws of the scheme: `rgc` (eq. (15)), `rgc_distributed` (eq. (20)), and the
    /// baselines `apf` (slot tracking) and `apf_pairwise` (pairwise potentials).
    fn default() -> Self {
        let mut r = Self::empty();
        r.register("rgc", |cx| {
            let g = &cx.world.spec.control.rgc;
            rgc(
                cx,
                [g.k_v, g.k_heading, g.k_acquire, g.acquire_radius, g.barrier],
                RgcForm::Pseudoinverse,
            )
        });
        r.register("rgc_distributed", |cx| {
            let g = &cx.world.spec.control.rgc_distributed;
            rgc(
                cx,
                [g.k_v, g.k_heading, g.k_acquire, g.acquire_radius, g.barrier],
                RgcForm::Distributed,
            )
        });
        r.register("apf", |cx| {
            let apf =
                Apf::new(cx.formation.clone(), apf_gains(cx)).map_err(|e| cx.control_error(e))?;
            Ok(Box::new(PotentialField::new(PotentialLaw::Slots(apf))))
        });
        r.register("apf_pairwise", |cx| {
            let a = &cx.world.spec.control.apf_pairwise;
            let gains = ApfPairwiseGains {
                k_d: a.k_d,
                k_c: a.k_c,
                k_rep: a.k_rep,
                rho: a.rho,
                k_obs: a.k_obs,
                rho_obs: a.rho_obs,
                u_max: cx.u_max,
            };
            let law =
                ApfPairwise::new(cx.formation.clone(), gains).map_err(|e| cx.control_error(e))?;
            Ok(Box::new(PotentialField::new(PotentialLaw::Pairwise(law))))
        });
        r
    }
}

/// The slot-tracking APF's gains: the world's `control.apf` section and the UAVs'
/// command bound.
pub fn apf_gains(cx: &LawContext<'_>) -> ApfGains {
    let a = &cx.world.spec.control.apf;
    ApfGains {
        k_att: a.k_att,
        e_max: a.e_max,
        k_rep: a.k_rep,
        rho: a.rho,
        k_obs: a.k_obs,
        rho_obs: a.rho_obs,
        u_max: cx.u_max,
    }
}

/// RGC's separation range over the formation's safety distance.
const SEPARATION_FACTOR: f64 = 1.5;

/// RGC from its section's [k_v, k_heading, k_acquire, acquire_radius, barrier],
/// separating UAVs below the formation's safety distance and certifying no pair closes
/// below it.
fn rgc(cx: &LawContext<'_>, k: [f64; 5], form: RgcForm) -> Result<BoxedLaw, LawError> {
    let [k_v, k_heading, k_acquire, acquire_radius, gamma] = k;
    let gains = RgcGains {
        k_v,
        k_heading,
        u_max: cx.u_max,
        k_acquire,
        acquire_radius,
        separation: SEPARATION_FACTOR * cx.world.spec.formation.safety_distance,
        barrier: Barrier {
            gamma,
            distance: cx.world.spec.formation.safety_distance,
        },
    };
    let law = Rgc::new(cx.formation.clone(), gains, form).map_err(|e| cx.control_error(e))?;
    Ok(Box::new(law))
}

impl LawRegistry {
    /// A registry with no law in it.
    pub fn empty() -> Self {
        Self {
            factories: BTreeMap::new(),
        }
    }

    /// Register (or replace) the law `name`.
    pub fn register<F>(&mut self, name: &str, factory: F)
    where
        F: Fn(&LawContext<'_>) -> Result<BoxedLaw, LawError> + Send + Sync + 'static,
    {
        self.factories.insert(name.to_string(), Arc::new(factory));
    }

    /// The registered names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.factories.keys().map(String::as_str)
    }

    /// Whether `name` is registered.
    pub fn contains(&self, name: &str) -> bool {
        self.factories.contains_key(name)
    }

    /// `Ok` when every name is registered, else the first unknown one.
    pub fn check<'a>(&self, names: impl IntoIterator<Item = &'a str>) -> Result<(), LawError> {
        match names.into_iter().find(|n| !self.contains(n)) {
            Some(n) => Err(self.unknown(n)),
            None => Ok(()),
        }
    }

    fn unknown(&self, name: &str) -> LawError {
        LawError::Unknown {
            name: name.to_string(),
            known: self.names().collect::<Vec<_>>().join(", "),
        }
    }

    /// Build the law `name` for the world's formation.
    pub fn build(&self, name: &str, world: &World) -> Result<BoxedLaw, LawError> {
        self.build_for(name, world, &world.formation)
    }

    /// The law `name` for another formation than the world's (a rebuilt one).
    pub fn build_for(
        &self,
        name: &str,
        world: &World,
        formation: &Formation,
    ) -> Result<BoxedLaw, LawError> {
        let factory = self.factories.get(name).ok_or_else(|| self.unknown(name))?;
        factory(&LawContext {
            name,
            world,
            formation,
            u_max: 2.0 * world.spec.planner.v_max,
        })
    }
}
