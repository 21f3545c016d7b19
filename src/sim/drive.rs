//! The driving room (Stage::Drive): the adapter of each UGV's driver law
//! (`skyguide_controllers::drive`) to the state. It hands the law the members' broadcast
//! (measured) positions, the UGV's exact ranges to them, the other UGVs' broadcasts, the
//! expected wrecks and the obstacles its own short-range sensor sees, and writes the
//! law's engine force, steering and brake into the UGV's drive command for the physics'
//! wheels; before them, the convoy's slot assignment as the layout turns.

use crate::sim::core::{Component, DriveCommand, Rate, State, Stop, UgvId};
use crate::world::KnownObstacles;
use skyguide_controllers::convoy::Neighbour;
use skyguide_controllers::drive::{DriveInput, UgvDrive};
use skyguide_controllers::ugv::Avoid;
use skyguide_controllers::V2;

/// One UGV's driver on the scheduler.
pub struct UgvDriver {
    ugv: UgvId,
    law: UgvDrive,
    rate: Rate,
    anchors: Vec<V2>,
    ranges: Vec<f64>,
    neighbours: Vec<Neighbour>,
    /// The world's obstacles, for the UGV's own short-range sensor (exact, as its ranges
    /// to the members are); `None`: it senses none.
    sensor: Option<KnownObstacles>,
    obstacles: Vec<Avoid>,
}

impl UgvDriver {
    /// Drive UGV `ugv` by `law` at `rate`.
    pub fn new(ugv: UgvId, law: UgvDrive, rate: Rate) -> Self {
        Self {
            ugv,
            law,
            rate,
            anchors: Vec::new(),
            ranges: Vec::new(),
            neighbours: Vec::new(),
            sensor: None,
            obstacles: Vec::new(),
        }
    }

    /// Give the UGV a short-range obstacle sensor over `obstacles` (the world's), which
    /// sees those within the law's `obstacle_sense_m` of it.
    pub fn with_obstacle_sensor(mut self, obstacles: KnownObstacles) -> Self {
        self.sensor = Some(obstacles);
        self
    }
}

impl Component for UgvDriver {
    fn name(&self) -> &str {
        "UGV driver"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        let Some(g) = state.ugvs.get(self.ugv) else {
            return Ok(());
        };
        let (p, heading, speed, mass) = (g.position, g.heading, g.speed, g.mass);
        self.anchors.clear();
        self.ranges.clear();
        for (_, u) in state.members() {
            let q = u.position();
            self.anchors.push(u.measured);
            self.ranges.push((q[0] - p[0]).hypot(q[1] - p[1]));
        }
        // The other UGVs as they broadcast themselves: estimate, wheel speed and heading.
        self.neighbours.clear();
        self.neighbours
            .extend(
                state
                    .ugvs
                    .iter()
                    .filter(|(id, _)| *id != self.ugv)
                    .map(|(_, g)| Neighbour {
                        position: g.estimate,
                        velocity: [g.speed * g.heading.cos(), g.speed * g.heading.sin()],
                    }),
            );
        // What its own sensor sees about its true position: offsets, as measured.
        self.obstacles.clear();
        let range = self.law.gains.obstacle_sense_m;
        if let Some(sensor) = self.sensor.as_mut().filter(|_| range > 0.0) {
            sensor.discs(p, range, &mut self.obstacles);
        }
        let out = self.law.step(&DriveInput {
            anchors: &self.anchors,
            ranges: &self.ranges,
            heading,
            speed,
            mass,
            slot: self.ugv.0 as usize,
            convoy: &state.convoy,
            reference: &state.reference.now,
            neighbours: &self.neighbours,
            wrecks: &state.wrecks,
            obstacles: &self.obstacles,
        });
        if let Some(g) = state.ugvs.get_mut(self.ugv) {
            g.estimate = self.law.estimate();
            g.drive = DriveCommand {
                engine_force: out.engine_force,
                steering: out.steering,
                brake: out.brake,
            };
        }
        Ok(())
    }
}

/// The convoy's layout direction (the reference's direction of travel,
/// [`skyguide_controllers::convoy::Convoy::follow_travel`]) and slot assignment
/// ([`skyguide_controllers::convoy::Convoy::reassign`]), once per drive period before
/// the drivers step, from the UGVs' broadcast estimates about the reference's centre.
pub struct ConvoySlots {
    rate: Rate,
    positions: Vec<V2>,
}

impl ConvoySlots {
    pub fn new(rate: Rate) -> Self {
        Self {
            rate,
            positions: Vec::new(),
        }
    }
}

impl Component for ConvoySlots {
    fn name(&self) -> &str {
        "convoy slots"
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    fn step(&mut self, state: &mut State) -> Result<(), Stop> {
        self.positions.clear();
        self.positions
            .extend(state.ugvs.iter().map(|(_, g)| g.estimate));
        let r = state.reference.now;
        state.convoy.follow_travel(&r);
        state.convoy.reassign(&self.positions, r.leader, &r);
        Ok(())
    }
}
