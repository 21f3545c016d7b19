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

/// A scattered start that cannot be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "no scattered start for UAV {uav} after {MAX_DRAWS} draws: the disc of radius {radius:.1} m \
     around ({x:.1}, {y:.1}) leaves no place at least {slot_m:.1} m from its slot, {pair_m:.1} m \
     from the other UAVs and d_min from the obstacles (raise `sim.start.spread`)"
)]
pub struct StartError {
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
            Ok(slots
                .iter()
                .map(|p| {
                    [
                        p[0] + rng.random_range(-amp..=amp),
                        p[1] + rng.random_range(-amp..=amp),
                        s.mission.altitude,
                    ]
                })
                .collect())
        }
        StartSpec::Scattered { spread, altitude } => {
            scattered(setup, r0, &slots, spread, altitude, &mut rng)
        }
    }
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
        out.push(found.ok_or(StartError {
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
