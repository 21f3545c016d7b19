//! Formation laws as plug-ins: a registry of law factories by name (`rgc`,
//! `rgc_distributed`, `apf`, and whatever a program registers), each building its law
//! from its own section of the world file's `control`; the APF adapter that gives APF its
//! obstacle senses from the world's obstacles; and the control component that runs the
//! chosen law on the members' measured positions.

use super::outcome::{Failure, Stop};
use super::scheduler::{Component, Rate};
use super::state::State;
use crate::world::{Obstacle, World};
use skyguide_controllers::apf::{Apf, ApfGains, ObstacleSense};
use skyguide_controllers::apf_pairwise::{ApfPairwise, ApfPairwiseGains};
use skyguide_controllers::graph::Formation;
use skyguide_controllers::rgc::{Rgc, RgcForm, RgcGains};
use skyguide_controllers::{ControlError, FormationLaw, FormationRef, V2};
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
                [g.k_v, g.k_heading, g.k_acquire, g.acquire_radius],
                RgcForm::Pseudoinverse,
            )
        });
        r.register("rgc_distributed", |cx| {
            let g = &cx.world.spec.control.rgc_distributed;
            rgc(
                cx,
                [g.k_v, g.k_heading, g.k_acquire, g.acquire_radius],
                RgcForm::Distributed,
            )
        });
        r.register("apf", |cx| {
            let a = &cx.world.spec.control.apf;
            let gains = ApfGains {
                k_att: a.k_att,
                e_max: a.e_max,
                k_rep: a.k_rep,
                rho: a.rho,
                k_obs: a.k_obs,
                rho_obs: a.rho_obs,
                u_max: cx.u_max,
            };
            let apf = Apf::new(cx.formation.clone(), gains).map_err(|e| cx.control_error(e))?;
            Ok(Box::new(ApfInWorld::new(
                PotentialLaw::Slots(apf),
                cx.world.obstacles.clone(),
            )))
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
            Ok(Box::new(ApfInWorld::new(
                PotentialLaw::Pairwise(law),
                cx.world.obstacles.clone(),
            )))
        });
        r
    }
}

/// RGC's separation range over the formation's safety distance.
const SEPARATION_FACTOR: f64 = 1.5;

/// RGC from its section's [k_v, k_heading, k_acquire, acquire_radius], separating UAVs
/// below the formation's safety distance.
fn rgc(cx: &LawContext<'_>, k: [f64; 4], form: RgcForm) -> Result<BoxedLaw, LawError> {
    let [k_v, k_heading, k_acquire, acquire_radius] = k;
    let gains = RgcGains {
        k_v,
        k_heading,
        u_max: cx.u_max,
        k_acquire,
        acquire_radius,
        separation: SEPARATION_FACTOR * cx.world.spec.formation.safety_distance,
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

/// The control component: the chosen law on the members' measured positions, its
/// velocity commands into each member's flight command.
pub struct FormationControl {
    law: BoxedLaw,
    rate: Rate,
    followers: Vec<V2>,
    commands: Vec<V2>,
    /// One member's view of the others (a lost link) and the law's commands for it.
    view: Vec<V2>,
    scratch: Vec<V2>,
    /// How to build the law again for a rebuilt formation, and the formation version
    /// the law was built for.
    rebuild: Option<Rebuild>,
    version: u32,
}

/// What rebuilding the law takes: the registry, the law's name and the world.
pub struct Rebuild {
    pub registry: LawRegistry,
    pub name: String,
    pub world: Arc<World>,
}

impl FormationControl {
    pub fn new(law: BoxedLaw, rate: Rate) -> Self {
        Self {
            law,
            rate,
            followers: Vec::new(),
            commands: Vec::new(),
            view: Vec::new(),
            scratch: Vec::new(),
            rebuild: None,
            version: 0,
        }
    }

    /// Rebuild the law (its precomputation included) whenever the formation is rebuilt.
    pub fn rebuilding(mut self, rebuild: Rebuild) -> Self {
        self.rebuild = Some(rebuild);
        self
    }

    /// Where a radio link between two members is down, each of the two is commanded
    /// from what it last heard of the other: that one's offset from its slot, carried
    /// along with its slot now (the law run again on that view).
    fn without_lost_links(&mut self, state: &State) -> Result<(), Stop> {
        let members = &state.formation.members;
        for l in &state.links_down {
            let (Some(i), Some(j), Some(sa), Some(sb)) = (
                members.iter().position(|&m| m == l.a),
                members.iter().position(|&m| m == l.b),
                state.slot_of(l.a),
                state.slot_of(l.b),
            ) else {
                continue;
            };
            let seen_by_a = [sb[0] + l.a_heard[0], sb[1] + l.a_heard[1]];
            let seen_by_b = [sa[0] + l.b_heard[0], sa[1] + l.b_heard[1]];
            for (me, other, heard) in [(i, j, seen_by_a), (j, i, seen_by_b)] {
                self.view.clone_from(&self.followers);
                if let Some(p) = self.view.get_mut(other) {
                    *p = heard;
                }
                self.scratch.resize(self.view.len(), [0.0; 2]);
                self.law
                    .step(&self.view, &state.reference.now, &mut self.scratch)
                    .map_err(Failure::Controller)?;
                if let (Some(c), Some(&v)) = (self.commands.get_mut(me), self.scratch.get(me)) {
                    *c = v;
                }
            }
        }
        Ok(())
    }
}

impl Component for FormationControl {
    fn name(&self) -> &str {
        self.law.name()
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        if state.formation.version != self.version {
            if let Some(r) = &self.rebuild {
                self.law = r
                    .registry
                    .build_for(&r.name, &r.world, &state.formation.template)
                    .map_err(|e| Failure::Reconfiguration(e.to_string()))?;
            }
            self.version = state.formation.version;
        }
        self.followers.clear();
        self.followers
            .extend(state.members().map(|(_, u)| u.measured));
        self.commands.resize(self.followers.len(), [0.0; 2]);
        self.law
            .step(&self.followers, &state.reference.now, &mut self.commands)
            .map_err(Failure::Controller)?;
        self.without_lost_links(state)?;
        let f = &state.formation;
        for (&id, c) in f.members.iter().zip(&self.commands) {
            if let Some(u) = state.uavs.get_mut(id) {
                u.command.velocity = *c;
            }
        }
        Ok(())
    }
}
