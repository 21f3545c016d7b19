//! Where the UAVs start: at their slots (a small seeded push) or, as in the paper's
//! Section IV-B, scattered over an area several times the formation so that acquiring
//! the formation is part of the mission (`sim.start` of the world file).

use crate::pipeline::MissionSetup;
use crate::world::StartSpec;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skyguide_controllers::FormationRef;

/// Draws per UAV before a scattered start gives up.
const MAX_DRAWS: usize = 100_000;

/// A scattered start that cannot be drawn: bad input, named by the world file's line
/// and field (`sim.start.spread`), as validation names its fields.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{}:{line}: field `sim.start.spread`: no scattered start for UAV {uav} after {MAX_DRAWS} \
     draws: the disc of radius {radius:.1} m around ({x:.1}, {y:.1}) leaves no place at least \
     {slot_m:.1} m from its slot, {pair_m:.1} m from the other UAVs and d_min from the \
     obstacles (expected a larger spread, fewer followers or a smaller safety distance)",
    path.display()
)]
pub struct StartError {
    pub path: std::path::PathBuf,
    pub line: usize,
    pub uav: usize,
    pub radius: f64,
    pub x: f64,
    pub y: f64,
    pub slot_m: f64,
    pub pair_m: f64,
}

/// Each follower's start position for the mission seed `seed` (see [`StartSpec`]).
pub fn start_positions(
    setup: &MissionSetup,
    r0: &FormationRef,
    seed: u64,
) -> Result<Vec<[f64; 3]>, StartError> {
    let s = &setup.world.spec;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005e_ed0f_1417);
    let slots: Vec<[f64; 2]> = setup.world.formation.slots[1..]
        .iter()
        .map(|c| r0.slot(*c))
        .collect();
    match s.sim.start {
        StartSpec::Slots { jitter } => {
            let amp = jitter * s.formation.r_max * r0.scale;
            Ok(jittered(setup, &slots, amp, &mut rng))
        }
        StartSpec::Scattered { spread, altitude } => {
            scattered(setup, r0, &slots, spread, altitude, &mut rng)
        }
    }
}

/// Draws of the push per UAV before it starts at its slot unpushed.
const JITTER_DRAWS: usize = 64;

/// The slot start: each UAV at its slot pushed by up to `amp` per axis, and by no more
/// than half of what the closest pair of slots leaves beyond the safety distance (so
/// that UAVs flying straight to their slots stay that far apart; in a dense formation
/// this caps the push). UAV by UAV in node order, a push is redrawn while it would
/// bring the UAV within the safety distance of a UAV already placed or of a slot still
/// to fill, or nearer an obstacle than d_min (or than its slot is, where the slot
/// itself is nearer). After [`JITTER_DRAWS`]
/// draws the UAV starts at its slot, which always qualifies: F_r never goes below the
/// scale at which the closest pair of slots is the safety distance apart, and every
/// push kept its distance from the slots to fill. A push that qualifies at the first
/// draw consumes the generator as an unchecked one did, so starts that never came
/// near each other are unchanged.
fn jittered(
    setup: &MissionSetup,
    slots: &[[f64; 2]],
    amp: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<[f64; 3]> {
    let s = &setup.world.spec;
    let safety = s.formation.safety_distance;
    let mut closest = f64::INFINITY;
    for (i, p) in slots.iter().enumerate() {
        for q in slots.iter().skip(i + 1) {
            closest = closest.min((p[0] - q[0]).hypot(p[1] - q[1]));
        }
    }
    let reach = (closest - safety).max(0.0) / 2.0;
    let amp = amp.min(reach / std::f64::consts::SQRT_2);
    let clearance = |p: [f64; 2]| {
        setup
            .world
            .obstacles
            .iter()
            .map(|o| o.signed_distance(p))
            .fold(f64::INFINITY, f64::min)
    };
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(slots.len());
    for (i, slot) in slots.iter().enumerate() {
        let need = clearance(*slot).min(s.planner.d_min);
        let others = || {
            let placed = out.iter().map(|q| [q[0], q[1]]);
            placed.chain(slots.iter().skip(i + 1).copied())
        };
        let fits = |p: [f64; 2]| {
            others().all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= safety) && clearance(p) >= need
        };
        let pushed = (0..JITTER_DRAWS).find_map(|_| {
            let p = [
                slot[0] + rng.random_range(-amp..=amp),
                slot[1] + rng.random_range(-amp..=amp),
            ];
            fits(p).then_some(p)
        });
        let p = pushed.unwrap_or(*slot);
        out.push([p[0], p[1], s.mission.altitude]);
    }
    out
}

/// Rejection sampling of the scattered start, UAV by UAV in node order.
fn scattered(
    setup: &MissionSetup,
    r0: &FormationRef,
    slots: &[[f64; 2]],
    spread: f64,
    altitude: f64,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<[f64; 3]>, StartError> {
    let s = &setup.world.spec;
    let radius = spread * s.formation.r_max;
    let (slot_m, pair_m) = (s.formation.r_max, 2.0 * s.formation.safety_distance);
    let d_min = s.planner.d_min;
    let (w, h) = s.map.size;
    let clear = |p: [f64; 2]| {
        p[0] > 0.0
            && p[1] > 0.0
            && p[0] < w
            && p[1] < h
            && setup
                .world
                .obstacles
                .iter()
                .all(|o| o.signed_distance(p) >= d_min)
    };
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(slots.len());
    for (uav, slot) in slots.iter().enumerate() {
        let found = (0..MAX_DRAWS).find_map(|_| {
            // Uniform over the disc: r = R·√u.
            let r = radius * rng.random_range(0.0f64..1.0).sqrt();
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let p = [r0.leader[0] + r * a.cos(), r0.leader[1] + r * a.sin()];
            let z = s.mission.altitude + rng.random_range(-altitude..=altitude);
            let far_from_slot = (p[0] - slot[0]).hypot(p[1] - slot[1]) >= slot_m;
            let apart = out
                .iter()
                .all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= pair_m);
            (far_from_slot && apart && clear(p)).then_some([p[0], p[1], z])
        });
        out.push(found.ok_or_else(|| StartError {
            path: setup.world.source.clone(),
            line: setup.world.field_line("sim.start.spread"),
            uav,
            radius,
            x: r0.leader[0],
            y: r0.leader[1],
            slot_m,
            pair_m,
        })?);
    }
    Ok(out)
}
