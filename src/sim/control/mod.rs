//! The control room: the formation law chosen by name from the [`registry`], the
//! potential-field laws' obstacle senses ([`obstacles`]), and the control component that
//! runs the law on the members' measured positions (Stage::Control).

pub mod obstacles;
pub mod registry;

pub use crate::world::KnownObstacles;
pub use obstacles::ObstacleSource;
pub use registry::{apf_gains, BoxedLaw, LawContext, LawError, LawRegistry};

use crate::sensing::SensedMap;
use crate::sim::core::{Component, Failure, Rate, State, Stop};
use crate::world::World;
use skyguide_controllers::{ObstacleSense, V2};
use std::sync::Arc;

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
    /// Where the obstacle senses of a law that reads them come from (`None`: it senses
    /// none), and this step's senses.
    obstacles: Option<ObstacleSource>,
    senses: Vec<Vec<ObstacleSense>>,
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
            obstacles: None,
            senses: Vec::new(),
        }
    }

    /// Give a law that reads obstacles ([`skyguide_controllers::FormationLaw::obstacle_range`])
    /// its senses from `source`.
    pub fn sensing_obstacles(mut self, source: ObstacleSource) -> Self {
        self.obstacles = Some(source);
        self
    }

    /// Hand the law what the followers at `positions` sense, if it reads obstacles.
    fn sense(&mut self, positions: &[V2], sensed: Option<&SensedMap>) {
        let (Some(range), Some(source)) = (self.law.obstacle_range(), self.obstacles.as_mut())
        else {
            return;
        };
        source.senses(sensed, positions, range, &mut self.senses);
        self.law.sense_obstacles(&self.senses);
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
                let view = std::mem::take(&mut self.view);
                self.sense(&view, state.sensed.as_ref());
                self.view = view;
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
        let followers = std::mem::take(&mut self.followers);
        self.sense(&followers, state.sensed.as_ref());
        self.followers = followers;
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
