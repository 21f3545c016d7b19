//! skyguide-controllers: the control laws of the scheme, free of any physics engine.
//!
//! - [`graph`]: formation templates, minimally rigid edge sets, the rigidity matrix (3)/(4)
//!   and its rank test;
//! - [`shapes`]: polygon, concentric rings, hexagonal lattice and slot lists, with
//!   their Henneberg graphs;
//! - [`rgc`]: the rigid-graph controller (15) with a virtual leader, and the per-agent
//!   gradient form (20);
//! - [`apf`]: the artificial-potential-field baseline;
//! - [`barrier`]: safety barrier certificates between UAVs (RGC's collision avoidance);
//! - [`flight`]: quadrotor flight control (velocity → attitude → rotor thrusts), eqs. (1)–(2);
//! - [`ugv`]: UGV guidance from distances to the UAVs (least squares + PID);
//! - [`convoy`]: the UGVs' slots under the formation and their spacing;
//! - [`drive`]: the UGV driver (localisation, slot, wreck avoidance, speed loop);
//! - [`kinematic`]: single-integrator runner (the paper's "ideal" validation).
//!
//! Every formation law implements [`FormationLaw`].
//!
//! Positions are horizontal 2D vectors `[x, y]` in metres unless stated otherwise.

pub mod apf;
pub mod apf_pairwise;
pub mod barrier;
pub mod convoy;
pub mod drive;
pub mod flight;
pub mod graph;
pub mod kinematic;
pub mod reconfigure;
pub mod rgc;
pub mod shapes;
pub mod ugv;

/// A formation law: velocity commands for the followers from their positions and the
/// reference. Every law of the scheme (RGC (15)/(20), the APF baselines) implements it;
/// the simulator picks one by name from a registry and never knows which it flies.
pub trait FormationLaw {
    /// The name the law is registered under (`rgc`, `apf`, ...).
    fn name(&self) -> &str;
    /// Commands for the followers: `followers[i]` is the position of formation node i + 1
    /// as the law may read it (measured), `out[i]` receives its velocity command.
    fn step(
        &mut self,
        followers: &[V2],
        r: &FormationRef,
        out: &mut [V2],
    ) -> Result<(), ControlError>;

    /// The range (m) within which the law reads obstacles (`None`, the default: it reads
    /// none). Before each step the simulator then hands it what each follower senses
    /// within that range through [`FormationLaw::sense_obstacles`].
    fn obstacle_range(&self) -> Option<f64> {
        None
    }

    /// The obstacles each follower senses for the next step (`senses[i]`: node i + 1).
    fn sense_obstacles(&mut self, _senses: &[Vec<ObstacleSense>]) {}
}

/// An obstacle as one follower senses it: distance and unit direction pointing away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleSense {
    pub distance: f64,
    pub away: V2,
}

/// What the formation should do now: the virtual leader's state on T_r(t) and the
/// formation plan F_r(t).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FormationRef {
    /// Leader (formation centre) position T_r(t).
    pub leader: V2,
    /// Leader velocity v_0 = Ṫ_r(t).
    pub velocity: V2,
    /// Formation turn rate ω_0 of eq. (19): (v_x a_y − v_y a_x)/(v_x² + v_y²).
    pub omega: f64,
    /// Heading ψ(t) of the trajectory (orientation of the template).
    pub heading: f64,
    /// Size F_r(t) ∈ (0, 1].
    pub scale: f64,
    /// Ḟ_r(t).
    pub scale_rate: f64,
}

impl FormationRef {
    /// Desired position of node `i` with template offset `slot`: T_r + F_r·Rot(ψ)·c_i.
    pub fn slot(&self, slot: V2) -> V2 {
        self.slot_turned(slot, self.heading.sin_cos())
    }

    /// [`FormationRef::slot`] with the heading's (sin ψ, cos ψ) given, for many slots of
    /// one reference.
    #[inline]
    pub fn slot_turned(&self, slot: V2, turn: (f64, f64)) -> V2 {
        let r = rotate_sc(slot, turn);
        [
            self.leader[0] + self.scale * r[0],
            self.leader[1] + self.scale * r[1],
        ]
    }

    /// Velocity of that slot: v_0 + ω × (F_r Rot c) + Ḟ_r Rot c.
    pub fn slot_velocity(&self, slot: V2) -> V2 {
        let r = rotate(slot, self.heading);
        [
            self.velocity[0] - self.omega * self.scale * r[1] + self.scale_rate * r[0],
            self.velocity[1] + self.omega * self.scale * r[0] + self.scale_rate * r[1],
        ]
    }

    pub fn is_finite(&self) -> bool {
        [
            self.leader[0],
            self.leader[1],
            self.velocity[0],
            self.velocity[1],
            self.omega,
            self.heading,
            self.scale,
            self.scale_rate,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// Speed below which the heading is held and the turn rate fades out (m/s).
pub const HEADING_SPEED: f64 = 0.3;

/// Turn rate of eq. (19) from velocity and acceleration, regularised at low speed:
/// ω = (v_x a_y − v_y a_x) / max(v_x² + v_y², v_0²) with v_0 = [`HEADING_SPEED`]. As
/// printed, (19) divides by |v|², which blows up as the trajectory starts and stops and
/// would spin the formation in place.
pub fn turn_rate(v: V2, a: V2) -> f64 {
    let s = (v[0] * v[0] + v[1] * v[1]).max(HEADING_SPEED * HEADING_SPEED);
    (v[0] * a[1] - v[1] * a[0]) / s
}

/// A horizontal vector.
pub type V2 = [f64; 2];

/// Errors of the control laws' configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("formation needs at least 3 nodes (leader + 2 followers), got {0}")]
    TooFewNodes(usize),
    #[error("edge ({0}, {1}) is invalid: nodes must differ and be below {2}")]
    BadEdge(usize, usize, usize),
    #[error("edge ({0}, {1}) appears twice")]
    DuplicateEdge(usize, usize),
    #[error("graph is not minimally rigid: {edges} edges for {nodes} nodes need exactly {needed}")]
    WrongEdgeCount {
        edges: usize,
        nodes: usize,
        needed: usize,
    },
    #[error("graph is not rigid: rigidity matrix rank {rank}, needed {needed} (edges are redundant or leave a node free)")]
    NotRigid { rank: usize, needed: usize },
    #[error("non-finite input to the {0} controller")]
    NonFinite(&'static str),
    #[error("expected {expected} agent positions, got {got}")]
    WrongAgentCount { expected: usize, got: usize },
    #[error("{what} must be finite and positive, got {value}")]
    BadParameter { what: &'static str, value: f64 },
    #[error("follower {lost} cannot be lost: the formation has followers 1..={followers}")]
    BadLostNode { lost: usize, followers: usize },
    /// A law written outside Rust (a Python law) failed or returned what it may not.
    #[error("{law}: {msg}")]
    External { law: String, msg: String },
}

/// What a gain must be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum GainRule {
    Positive,
    NonNegative,
}

/// Each named gain finite and positive (or non-negative), else the first that is not.
pub(crate) fn check_gains(
    rule: GainRule,
    gains: &[(&'static str, f64)],
) -> Result<(), ControlError> {
    for &(what, v) in gains {
        let ok = v.is_finite()
            && match rule {
                GainRule::Positive => v > 0.0,
                GainRule::NonNegative => v >= 0.0,
            };
        if !ok {
            return Err(ControlError::BadParameter { what, value: v });
        }
    }
    Ok(())
}

/// The checks every formation law makes of its inputs: one position and one command per
/// follower, everything finite. `law` names the law in the error.
pub(crate) fn check_inputs(
    law: &'static str,
    followers_expected: usize,
    followers: &[V2],
    r: &FormationRef,
    out: &[V2],
) -> Result<(), ControlError> {
    if followers.len() != followers_expected || out.len() != followers_expected {
        return Err(ControlError::WrongAgentCount {
            expected: followers_expected,
            got: followers.len().min(out.len()),
        });
    }
    if !r.is_finite()
        || followers
            .iter()
            .any(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(ControlError::NonFinite(law));
    }
    Ok(())
}

#[inline]
pub(crate) fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
pub(crate) fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
#[inline]
pub(crate) fn norm(a: V2) -> f64 {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}
/// Rotate by angle `psi`.
#[inline]
pub fn rotate(v: V2, psi: f64) -> V2 {
    rotate_sc(v, psi.sin_cos())
}
/// Rotate a 2D vector by the angle whose (sin, cos) is given (for one angle applied to
/// many vectors).
#[inline]
pub fn rotate_sc(v: V2, (s, c): (f64, f64)) -> V2 {
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}
/// Clamp a vector's length to `max`.
#[inline]
pub fn clamp_norm(v: V2, max: f64) -> V2 {
    let n = norm(v);
    if n > max && n > 0.0 {
        [v[0] * max / n, v[1] * max / n]
    } else {
        v
    }
}
