//! The mission's state: one plain struct that every component reads and writes, with the
//! vehicles keyed by stable ids. The physics component copies the true state of every
//! body into it after each step; the other components fill in measurements, the
//! reference, commands and the per-tick derived quantities.

use super::plan::PlanReference;
use crate::metrics::{Derived, Metrics};
use crate::sensing::{Scan, SensedMap};
use skyguide_controllers::convoy::Convoy;
use skyguide_controllers::flight::{FlightCommand, QuadState};
use skyguide_controllers::graph::Formation;
use skyguide_controllers::{FormationRef, V2};
use std::marker::PhantomData;
use std::sync::Arc;

/// The scheduler's integer clock: physics steps since the start.
pub type Tick = u64;

/// A UAV's id: the order it was inserted in (stable for the whole mission; never reused).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct UavId(pub u32);

/// A UGV's id, as [`UavId`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct UgvId(pub u32);

impl std::fmt::Display for UavId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "UAV {}", self.0)
    }
}

impl std::fmt::Display for UgvId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "UGV {}", self.0)
    }
}

/// An id handed out by a [`Fleet`].
pub trait VehicleId: Copy {
    fn from_index(i: usize) -> Self;
    fn index(self) -> usize;
}

impl VehicleId for UavId {
    fn from_index(i: usize) -> Self {
        UavId(i as u32)
    }
    fn index(self) -> usize {
        self.0 as usize
    }
}

impl VehicleId for UgvId {
    fn from_index(i: usize) -> Self {
        UgvId(i as u32)
    }
    fn index(self) -> usize {
        self.0 as usize
    }
}

/// Vehicles keyed by id. Ids are issued in insertion order by [`Fleet::insert`] and
/// never reused, so a vehicle keeps its id when others fail or leave the formation.
#[derive(Debug, Clone)]
pub struct Fleet<I, T> {
    items: Vec<T>,
    _id: PhantomData<I>,
}

impl<I: VehicleId, T> Default for Fleet<I, T> {
    fn default() -> Self {
        Self {
            items: Vec::new(),
            _id: PhantomData,
        }
    }
}

impl<I: VehicleId, T> Fleet<I, T> {
    /// Add a vehicle; returns its id.
    pub fn insert(&mut self, item: T) -> I {
        self.items.push(item);
        I::from_index(self.items.len() - 1)
    }

    pub fn get(&self, id: I) -> Option<&T> {
        self.items.get(id.index())
    }

    pub fn get_mut(&mut self, id: I) -> Option<&mut T> {
        self.items.get_mut(id.index())
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Vehicles in id order.
    pub fn iter(&self) -> impl Iterator<Item = (I, &T)> {
        self.items
            .iter()
            .enumerate()
            .map(|(i, v)| (I::from_index(i), v))
    }

    /// Vehicles in id order, mutably.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (I, &mut T)> {
        self.items
            .iter_mut()
            .enumerate()
            .map(|(i, v)| (I::from_index(i), v))
    }

    /// The vehicles alone, in id order.
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.items.iter()
    }

    pub fn values_mut(&mut self) -> impl Iterator<Item = &mut T> {
        self.items.iter_mut()
    }
}

/// A pose as the physics holds it (single precision): position and attitude quaternion
/// (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub position: [f32; 3],
    pub rotation: [f32; 4],
}

/// One quadrotor.
#[derive(Debug, Clone)]
pub struct Uav {
    /// True state (from the physics after each step; what an ideal IMU reads).
    pub body: QuadState,
    pub pose: Pose,
    /// Horizontal position as the formation law and the UGV may read it: the sensor's
    /// reading, through the position filter when there is one.
    pub measured: V2,
    /// What the flight controller is asked to do (velocity from the formation law,
    /// acceleration feed-forward from the reference, altitude, yaw).
    pub command: FlightCommand,
    /// Rotor thrusts the flight controller asks of the motors (N).
    pub rotors: [f64; 4],
    /// Its radio works: the others and the ground station hear its broadcast `measured`.
    pub broadcasting: bool,
    /// Its position sensor gives nothing (it dead-reckons from its IMU); the UAV knows
    /// and flags it in its broadcast.
    pub sensor_dropout: bool,
    /// Its altitude as its altimeter reads it (the ideal one the flight controller
    /// flies by), broadcast with `measured`.
    pub measured_altitude: f64,
    /// Truth the formation does not see: its motors are off (a fault was injected).
    pub failed: bool,
}

impl Uav {
    /// True horizontal position.
    pub fn position(&self) -> V2 {
        [self.body.position.x, self.body.position.y]
    }

    /// True horizontal velocity.
    pub fn velocity(&self) -> V2 {
        [self.body.velocity.x, self.body.velocity.y]
    }
}

/// What the UGV's drive is asked for, held between guidance steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveCommand {
    /// Engine force per wheel (N).
    pub engine_force: f64,
    /// Front-wheel steering angle (rad).
    pub steering: f64,
    /// Brake per wheel.
    pub brake: f64,
}

/// One ground vehicle.
#[derive(Debug, Clone)]
pub struct Ugv {
    /// True horizontal position, heading and speed along the heading.
    pub position: V2,
    pub heading: f64,
    pub speed: f64,
    pub mass: f64,
    pub pose: Pose,
    pub drive: DriveCommand,
    /// Where it believes it is (trilaterated from the UAVs' ranges), as it broadcasts to
    /// the other UGVs.
    pub estimate: V2,
}

/// The formation: its template and which UAV flies which node.
#[derive(Debug, Clone)]
pub struct FormationState {
    /// Slots (node 0 = the virtual leader) and the rigid graph.
    pub template: Formation,
    /// Node i + 1 of the template is flown by `members[i]`.
    pub members: Vec<UavId>,
    /// Radius at full size (m).
    pub r_max: f64,
    /// Counts the rebuilds (0: the world's formation).
    pub version: u32,
}

impl FormationState {
    /// The members with their template offsets c_i, in node order.
    pub fn slots(&self) -> impl Iterator<Item = (UavId, V2)> + '_ {
        self.members
            .iter()
            .zip(self.template.slots.iter().skip(1))
            .map(|(&id, &c)| (id, c))
    }
}

/// The reference the formation follows now.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Leader state on T_r, heading, F_r and their rates.
    pub now: FormationRef,
    /// Formation acquisition is over: errors count from here on.
    pub acquisition_over: bool,
    /// The reference has come to rest at the goal (T_r has ended).
    pub arrived: bool,
}

/// What kind of plan the reference follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlanKind {
    /// The plan made before the flight.
    #[default]
    Initial,
    /// A plan made in flight on the sensed map.
    Replan,
    /// A stop along the committed path, commanded by the safety monitor.
    Stop,
}

/// What a component may ask of the reference source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum PlanRequest {
    /// Plan again now (the committed trajectory meets something newly seen).
    Replan,
    /// Stop along the committed path within the limits, before any new plan is tried.
    Stop,
}

/// The plan the reference follows, as the reference source publishes it, and the
/// requests other components make of it.
#[derive(Debug, Clone, Default)]
pub struct Planning {
    /// The committed plan (`None` before the reference source's first step).
    pub committed: Option<Arc<PlanReference>>,
    /// Counts the plans committed (0: the plan made before the flight).
    pub version: u32,
    pub kind: PlanKind,
    /// The corridor of the last plan made in flight.
    pub corridor: Option<Arc<crate::plan::Corridor>>,
    /// The strongest request waiting (a stop outranks a replan).
    pub request: Option<PlanRequest>,
}

impl Planning {
    /// Ask for `r` (kept if nothing stronger is waiting).
    pub fn ask(&mut self, r: PlanRequest) {
        self.request = Some(self.request.map_or(r, |q| q.max(r)));
    }
}

/// What made contact with what.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Collision {
    UavUav(UavId, UavId),
    UavGround(UavId),
    UavObstacle(UavId),
    UavUgv(UavId, UgvId),
    UgvObstacle(UgvId),
    UgvUgv(UgvId, UgvId),
}

impl std::fmt::Display for Collision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Collision::UavUav(a, b) => write!(f, "{a} hit {b}"),
            Collision::UavGround(a) => write!(f, "{a} hit the ground"),
            Collision::UavObstacle(a) => write!(f, "{a} hit an obstacle"),
            Collision::UavUgv(a, g) => write!(f, "{a} hit {g}"),
            Collision::UgvObstacle(g) => write!(f, "{g} hit an obstacle"),
            Collision::UgvUgv(g, h) => write!(f, "{g} hit {h}"),
        }
    }
}

/// Something that happened, raised by one component for others to act on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    Collision(Collision),
}

/// A radio link between two UAVs that is down (the injector sets it; the two UAVs know
/// they no longer hear each other and report it in their neighbour lists).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkDown {
    pub a: UavId,
    pub b: UavId,
    /// When it went down (s).
    pub since: f64,
    /// What `a` last heard of `b`: how far `b` was from its slot; and `b` of `a`. Each
    /// carries that offset along with the other's slot on the reference.
    pub a_heard: V2,
    pub b_heard: V2,
}

/// What kind of fault was injected (its serde name is the `kind` of `world --json`'s
/// `faults`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// Motors and radio off.
    UavLost,
    /// Motors off, the radio still broadcasting.
    MotorsOff,
    /// The position sensor gives nothing for a while.
    SensorDropout,
    /// The radio link between two UAVs is down.
    LinkLost,
}

impl std::fmt::Display for FaultKind {
    /// Its serde name (`uav_lost`, `motors_off`, `sensor_dropout`, `link_lost`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FaultKind::UavLost => "uav_lost",
            FaultKind::MotorsOff => "motors_off",
            FaultKind::SensorDropout => "sensor_dropout",
            FaultKind::LinkLost => "link_lost",
        })
    }
}

impl FaultKind {
    /// The kind in words (`uav lost`, `motors off`, ...).
    pub fn words(self) -> &'static str {
        match self {
            FaultKind::UavLost => "uav lost",
            FaultKind::MotorsOff => "motors off",
            FaultKind::SensorDropout => "sensor dropout",
            FaultKind::LinkLost => "link lost",
        }
    }
}

/// One injected fault and what the formation made of it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FaultRecord {
    pub kind: FaultKind,
    /// The UAV (its id).
    pub uav: u32,
    /// The other end of a lost link (its id).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other: Option<u32>,
    /// When it was injected (s).
    pub at: f64,
    /// When the formation declared it (`None`: not detected, or nothing to detect).
    pub detected_at: Option<f64>,
    /// From detection until the formation's mean slot error (1 s mean) is back within
    /// 10 % of its mean over the 10 s before the fault (s); `None` if it never was.
    pub recovery_s: Option<f64>,
}

/// The whole mission state at tick `tick`.
#[derive(Debug, Clone)]
pub struct State {
    pub tick: Tick,
    /// Physics step (s).
    pub dt: f64,
    pub uavs: Fleet<UavId, Uav>,
    pub ugvs: Fleet<UgvId, Ugv>,
    pub formation: FormationState,
    pub reference: Reference,
    /// Slot errors, sizes and clearance of this tick, defined in `metrics/`.
    pub derived: Derived,
    /// The running mission metrics.
    pub metrics: Metrics,
    /// Events raised since the mission monitor last looked.
    pub events: Vec<Event>,
    /// The collisions of the mission so far, in the order the monitor saw them.
    pub collisions: Vec<Collision>,
    /// Range scans taken since the map last took them in.
    pub scans: Vec<Scan>,
    /// The scans the map took in last, and how many times it has taken scans in.
    pub mapped_scans: Vec<Scan>,
    pub scan_version: u64,
    /// The map built from the scans (`None`: the map is known, nothing is sensed).
    pub sensed: Option<SensedMap>,
    /// The committed plan and the requests made of the reference source.
    pub planning: Planning,
    /// The faults injected so far.
    pub faults: Vec<FaultRecord>,
    /// Where lost UAVs are expected to lie, as the formation estimates it (their last
    /// broadcast position and velocity, carried through the fall).
    pub wrecks: Vec<V2>,
    /// The UGVs' layout under the formation (UGV j keeps slot j).
    pub convoy: Convoy,
    /// Radio links between UAVs that are down.
    pub links_down: Vec<LinkDown>,
}

impl State {
    /// A state at tick 0 with no vehicles, the formation `formation` (its members to be
    /// inserted), the UGVs' `convoy` layout and `metrics`; nothing sensed, planned or
    /// faulted yet.
    pub fn new(dt: f64, formation: FormationState, convoy: Convoy, metrics: Metrics) -> Self {
        Self {
            tick: 0,
            dt,
            uavs: Fleet::default(),
            ugvs: Fleet::default(),
            formation,
            reference: Reference::default(),
            derived: Derived::default(),
            metrics,
            events: Vec::new(),
            collisions: Vec::new(),
            scans: Vec::new(),
            mapped_scans: Vec::new(),
            scan_version: 0,
            sensed: None,
            planning: Planning::default(),
            faults: Vec::new(),
            wrecks: Vec::new(),
            convoy,
            links_down: Vec::new(),
        }
    }

    /// Simulated time of this tick (s).
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.dt
    }

    /// Where member `id`'s slot is now (`None`: not a member).
    pub fn slot_of(&self, id: UavId) -> Option<V2> {
        let (_, c) = self.formation.slots().find(|&(m, _)| m == id)?;
        Some(self.reference.now.slot(c))
    }

    /// The formation members' states in node order (a member missing from the fleet is
    /// skipped).
    pub fn members(&self) -> impl Iterator<Item = (UavId, &Uav)> + '_ {
        self.formation
            .members
            .iter()
            .filter_map(|&id| self.uavs.get(id).map(|u| (id, u)))
    }
}
